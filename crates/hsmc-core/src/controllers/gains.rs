//! Range and sign checks of controller gains, without allocation: each gains
//! type checks itself next to its definition ([`Validate`]) and names the
//! first field that fails.

use core::fmt;

/// What a gain must satisfy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    Finite,
    NonNegative,
    Positive,
    NonZero,
    /// Strictly between 0 and 1.
    Fraction,
}

impl Rule {
    fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Finite => true,
                Rule::NonNegative => v >= 0.0,
                Rule::Positive => v > 0.0,
                Rule::NonZero => v != 0.0,
                Rule::Fraction => v > 0.0 && v < 1.0,
            }
    }
}

/// The first gain that breaks its rule; `why` says which condition of the
/// law (or its stability proof) needs the rule, when there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainError {
    pub field: &'static str,
    pub index: Option<usize>,
    pub value: f64,
    pub rule: Rule,
    pub why: &'static str,
}

impl GainError {
    /// `field` or `field[i]`.
    pub fn path(&self) -> FieldPath<'_> {
        FieldPath(self)
    }
}

/// Displays a [`GainError`]'s field as `name` or `name[i]`.
pub struct FieldPath<'a>(&'a GainError);

impl fmt::Display for FieldPath<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.index {
            Some(i) => write!(f, "{}[{i}]", self.0.field),
            None => f.write_str(self.0.field),
        }
    }
}

impl fmt::Display for GainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.value;
        match self.rule {
            Rule::Finite => write!(f, "must be finite (got {v})")?,
            Rule::NonNegative => write!(f, "must be a finite number >= 0 (got {v})")?,
            Rule::Positive => write!(f, "must be a finite number > 0 (got {v})")?,
            Rule::NonZero => write!(f, "must be finite and non-zero (got {v})")?,
            Rule::Fraction => write!(f, "must be a finite number in (0, 1) (got {v})")?,
        }
        if !self.why.is_empty() {
            write!(f, ": {}", self.why)?;
        }
        Ok(())
    }
}

/// A gains type that checks its own ranges and the sign conditions its
/// law's stability argument needs.
pub trait Validate {
    fn validate(&self) -> Result<(), GainError>;
}

/// Checks one gain.
pub fn check(field: &'static str, v: f64, rule: Rule, why: &'static str) -> Result<(), GainError> {
    if rule.holds(v) {
        Ok(())
    } else {
        Err(GainError {
            field,
            index: None,
            value: v,
            rule,
            why,
        })
    }
}

/// Checks every element of an array gain.
pub fn check_each(
    field: &'static str,
    vals: &[f64],
    rule: Rule,
    why: &'static str,
) -> Result<(), GainError> {
    for (i, &v) in vals.iter().enumerate() {
        check(field, v, rule, why).map_err(|e| GainError {
            index: Some(i),
            ..e
        })?;
    }
    Ok(())
}

/// One gain a tuner may move in its controller's gains section: a scalar
/// field, or elements of an array field that move together, keeping their
/// ratios to the first (e.g. the paper's equal x and y gains).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TunableGain {
    pub field: &'static str,
    /// The array elements it sets (empty: a scalar field).
    pub elements: &'static [usize],
}

impl TunableGain {
    pub const fn scalar(field: &'static str) -> Self {
        Self {
            field,
            elements: &[],
        }
    }
    pub const fn elements(field: &'static str, elements: &'static [usize]) -> Self {
        Self { field, elements }
    }
}

/// The gains of a section that `hsmc tune` searches (structural switches
/// such as sign conventions are left out).
pub trait Tunable {
    const TUNABLE: &'static [TunableGain];
}
