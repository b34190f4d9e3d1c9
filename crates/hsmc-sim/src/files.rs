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

/// Longest line of a streamed input (a row of a Monte Carlo file).
pub const MAX_LINE_BYTES: usize = 64 << 10;

/// Opens a line-oriented input to stream (any size), refusing a folder;
/// a line longer than [`MAX_LINE_BYTES`] is an error, so a device without
/// newlines (/dev/zero) is not buffered without end.
pub fn open_lines(path: &std::path::Path) -> std::io::Result<impl std::io::Read> {
    let f = std::fs::File::open(path)?;
    if f.metadata()?.is_dir() {
        return Err(std::io::Error::other("is a directory"));
    }
    Ok(LineCapped {
        inner: std::io::BufReader::new(f),
        run: 0,
    })
}

struct LineCapped<R> {
    inner: R,
    /// Bytes since the last newline.
    run: usize,
}

impl<R: std::io::Read> std::io::Read for LineCapped<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            self.run = if b == b'\n' { 0 } else { self.run + 1 };
            if self.run > MAX_LINE_BYTES {
                return Err(std::io::Error::other(format!(
                    "a line longer than {} KiB",
                    MAX_LINE_BYTES >> 10
                )));
            }
        }
        Ok(n)
    }
}
