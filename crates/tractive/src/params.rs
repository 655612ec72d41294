//! Validation of parameters read from files: the one error type every component's
//! `validate`/`TryFrom` returns, and the range checks they share.
//!
//! Field names are dotted paths as they appear in the vehicle file (`battery.cell.capacity_ah`),
//! so the CLI can point at the file, line and key.

pub mod plausible;

use thiserror::Error;

/// A parameter that is missing, not a number, or outside its allowed range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// The value lies outside the allowed range.
    #[error("`{field}` = {} is out of range; allowed: {allowed}", Number(*value))]
    OutOfRange {
        /// Dotted path of the key.
        field: String,
        /// The value found.
        value: f64,
        /// The allowed range in words, e.g. `> 0` or `(0, 1]`.
        allowed: String,
    },
    /// The value is NaN or infinite.
    #[error("`{field}` is not a finite number")]
    NotFinite {
        /// Dotted path of the key.
        field: String,
    },
    /// Anything else wrong with a key: a missing companion key, inconsistent tables, …
    #[error("`{field}`: {message}")]
    Invalid {
        /// Dotted path of the key.
        field: String,
        /// What is wrong and what is expected.
        message: String,
    },
}

impl ParamError {
    /// A free-form error on `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid { field: field.into(), message: message.into() }
    }

    /// The dotted path of the offending key.
    pub fn field(&self) -> &str {
        match self {
            Self::OutOfRange { field, .. } | Self::NotFinite { field } | Self::Invalid { field, .. } => field,
        }
    }

    /// The same error with `prefix` before its dotted key (a sub-table validated on its own:
    /// `motor_controller.` + `current_limit.ratings[0]`).
    pub fn prefixed(self, prefix: &str) -> Self {
        match self {
            Self::OutOfRange { field, value, allowed } => {
                Self::OutOfRange { field: format!("{prefix}{field}"), value, allowed }
            }
            Self::NotFinite { field } => Self::NotFinite { field: format!("{prefix}{field}") },
            Self::Invalid { field, message } => Self::Invalid { field: format!("{prefix}{field}"), message },
        }
    }
}

fn finite(field: &str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() { Ok(v) } else { Err(ParamError::NotFinite { field: field.to_owned() }) }
}

fn out_of_range(field: &str, value: f64, allowed: &str) -> ParamError {
    ParamError::OutOfRange { field: field.to_owned(), value, allowed: allowed.to_owned() }
}

/// `v > 0`.
pub fn positive(field: &str, v: f64) -> Result<f64, ParamError> {
    if finite(field, v)? > 0.0 { Ok(v) } else { Err(out_of_range(field, v, "> 0")) }
}

/// `v >= 0`.
pub fn non_negative(field: &str, v: f64) -> Result<f64, ParamError> {
    if finite(field, v)? >= 0.0 { Ok(v) } else { Err(out_of_range(field, v, ">= 0")) }
}

/// `0 < v <= 1`, e.g. an efficiency.
pub fn fraction_open_closed(field: &str, v: f64) -> Result<f64, ParamError> {
    let v = finite(field, v)?;
    if v > 0.0 && v <= 1.0 { Ok(v) } else { Err(out_of_range(field, v, "(0, 1]")) }
}

/// `0 <= v <= 1`, e.g. a state of charge.
pub fn unit_interval(field: &str, v: f64) -> Result<f64, ParamError> {
    let v = finite(field, v)?;
    if (0.0..=1.0).contains(&v) { Ok(v) } else { Err(out_of_range(field, v, "[0, 1]")) }
}

/// `min <= v <= max`.
pub fn within(field: &str, v: f64, min: f64, max: f64) -> Result<f64, ParamError> {
    let v = finite(field, v)?;
    if v >= min && v <= max {
        Ok(v)
    } else {
        Err(out_of_range(field, v, &format!("[{}, {}]", Number(min), Number(max))))
    }
}

/// `v >= min`.
pub fn at_least(field: &str, v: f64, min: f64) -> Result<f64, ParamError> {
    if finite(field, v)? >= min { Ok(v) } else { Err(out_of_range(field, v, &format!(">= {}", Number(min)))) }
}

/// A number as a person reads it in a message: plain between 1e-5 and 1e15 (`0.46`, `1195`),
/// else in exponent form (`1e-7`, `1e300` — not 301 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number(pub f64);

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e15).contains(&a) || !a.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_field_and_range() {
        let e = positive("body.curb_mass_kg", -3.0).unwrap_err();
        assert_eq!(e.to_string(), "`body.curb_mass_kg` = -3 is out of range; allowed: > 0");
        assert_eq!(e.field(), "body.curb_mass_kg");
        assert!(matches!(positive("x", f64::NAN), Err(ParamError::NotFinite { .. })));
        assert!(fraction_open_closed("x", 0.0).is_err());
        assert!(fraction_open_closed("x", 1.0).is_ok());
        assert!(unit_interval("x", 1.01).is_err());
        assert!(within("x", 2.0, 1.0, 3.0).is_ok());
        assert!(at_least("x", 0.5, 1.0).is_err());
    }

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        assert_eq!(
            within("x", 1e300, 1e-7, 1.0).unwrap_err().to_string(),
            "`x` = 1e300 is out of range; allowed: [1e-7, 1]"
        );
        assert_eq!(Number(-1195.0).to_string(), "-1195");
        assert_eq!(Number(0.46).to_string(), "0.46");
        assert_eq!(Number(2.5e-9).to_string(), "2.5e-9");
        assert_eq!(Number(0.0).to_string(), "0");
    }
}
