//! The configuration's error type, shared by the modules that check what
//! they are configured with (configuration, fault models).

/// A configuration problem, naming the field.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: {msg}")]
    Parse { file: String, msg: String },
    #[error("cannot read config {file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("config field {field}: {msg}")]
    Invalid { field: String, msg: String },
}

pub fn invalid(field: &str, msg: String) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        msg,
    }
}

/// `v` is finite and above 0, or the error names `field`.
pub(crate) fn positive(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a finite number > 0 (got {v})"),
        ))
    }
}

/// `v` is finite and at least 0.
pub(crate) fn non_negative(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a finite number >= 0 (got {v})"),
        ))
    }
}

/// `v` is finite.
pub(crate) fn finite(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite (got {v})")))
    }
}

/// Most characters of a one-line error message.
pub const MAX_MESSAGE: usize = 300;

/// An error message as one short line: newlines become spaces, a number
/// written out in more than 24 characters is printed in its shortest
/// exponent form (`5e-324`, not 330 digits), a word longer than 80
/// characters (a pasted file, a huge string) is cut with its length said,
/// and the whole is cut at [`MAX_MESSAGE`] characters.
/// `v` as Rust writes it, or in exponent form where that is longer than 24
/// characters (1e-300 is 302 characters written out).
pub fn short_number(v: f64) -> String {
    let s = v.to_string();
    if s.chars().count() > 24 {
        format!("{v:e}")
    } else {
        s
    }
}

/// `v` with `digits` decimals where that keeps its first significant
/// digits (|v| in [1e-3, 1e9), or 0), else in exponent form with as many.
pub fn fixed(v: f64, digits: usize) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-3..1e9).contains(&a) || !a.is_finite() {
        format!("{v:.digits$}")
    } else {
        format!("{v:.digits$e}")
    }
}

pub fn tidy_message(msg: &str) -> String {
    let words: Vec<String> = msg
        .split_whitespace()
        .map(|w| {
            let core = w.trim_end_matches([',', ')', ';', ':', '.', '\'', '"', ']']);
            let start = core.trim_start_matches(['(', '\'', '"', '[']);
            let lead = &core[..core.len() - start.len()];
            let tail = &w[core.len()..];
            if start.chars().count() > 24 {
                if let Ok(v) = start.parse::<f64>() {
                    return format!("{lead}{v:e}{tail}");
                }
            }
            let n = w.chars().count();
            if n > 80 {
                let head: String = w.chars().take(40).collect();
                return format!("{head}… ({n} characters)");
            }
            w.to_string()
        })
        .collect();
    let line = words.join(" ");
    if line.chars().count() <= MAX_MESSAGE {
        return line;
    }
    let mut cut: String = line.chars().take(MAX_MESSAGE - 1).collect();
    cut.push('…');
    cut
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_numbers_stay_short_and_keep_their_digits() {
        assert_eq!(short_number(0.6), "0.6");
        assert_eq!(short_number(1e-300), "1e-300");
        assert_eq!(fixed(12.0, 4), "12.0000");
        assert_eq!(fixed(1e-300, 4), "1.0000e-300");
        assert_eq!(fixed(0.0, 2), "0.00");
    }

    #[test]
    fn long_numbers_and_words_are_shortened_and_the_line_capped() {
        let tiny = format!("{}", 5e-324_f64);
        assert!(tiny.len() > 300);
        let m = tidy_message(&format!("simulation.ts: must be > 0 (got {tiny})"));
        assert_eq!(m, "simulation.ts: must be > 0 (got 5e-324)");
        let huge = "x".repeat(1_000_000);
        let m = tidy_message(&format!("unknown controller '{huge}'\nnext line"));
        assert!(m.starts_with("unknown controller 'xxxx"), "{m}");
        assert!(
            m.contains("(1000002 characters)") && m.ends_with("next line"),
            "{m}"
        );
        let many = "word ".repeat(200);
        let m = tidy_message(&many);
        assert_eq!(m.chars().count(), MAX_MESSAGE);
        assert!(m.ends_with('…'));
        assert_eq!(tidy_message("plain 1.5 and 0.001"), "plain 1.5 and 0.001");
    }
}
