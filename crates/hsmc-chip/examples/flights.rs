//! The chip's flights flown on the host: the same text the chip image
//! prints (`scripts/on_chip.sh` compares the two).
//!
//! ```sh
//! cargo run --release -p hsmc-chip --example flights [-- NAME...]
//! ```

use hsmc_chip::{report, NoProbe, FLIGHTS};

fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    for n in &names {
        if !FLIGHTS.iter().any(|f| f.name == n) {
            let known: Vec<&str> = FLIGHTS.iter().map(|f| f.name).collect();
            eprintln!("error: unknown flight '{n}' ({})", known.join(", "));
            std::process::exit(2);
        }
    }
    let mut text = String::new();
    for f in FLIGHTS
        .iter()
        .filter(|f| names.is_empty() || names.iter().any(|n| n == f.name))
    {
        if report(f, &mut NoProbe, &mut text).is_err() {
            eprintln!("error: {}: the report could not be written", f.name);
            std::process::exit(1);
        }
    }
    print!("{text}");
}
