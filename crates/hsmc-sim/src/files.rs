//! Reading input files (configurations, references, noise sequences,
//! Monte Carlo partial files) with a size cap.

/// Largest input file read (configurations, CSV inputs): 256 MiB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Reads a whole input file, refusing more than [`MAX_INPUT_BYTES`] (a
/// device such as /dev/zero would otherwise be read forever).
pub fn read_capped(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let f = std::fs::File::open(path)?;
    if f.metadata()?.is_dir() {
        return Err(std::io::Error::other("is a directory"));
    }
    let mut buf = Vec::new();
    f.take(MAX_INPUT_BYTES + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > MAX_INPUT_BYTES {
        return Err(std::io::Error::other(format!(
            "larger than the input cap of {} MiB",
            MAX_INPUT_BYTES >> 20
        )));
    }
    Ok(buf)
}
