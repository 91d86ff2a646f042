//! Parameter errors: every one names the field, the offending value and the rule it broke.

use core::fmt;

/// A parameter that failed validation.
///
/// `field` is the public name of the parameter (with its unit), `index` the element of a
/// vector parameter, `value` what was given and `rule` what it must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamError {
    pub field: &'static str,
    pub index: Option<usize>,
    pub value: f64,
    pub rule: &'static str,
}

impl ParamError {
    pub const fn new(field: &'static str, value: f64, rule: &'static str) -> Self {
        Self {
            field,
            index: None,
            value,
            rule,
        }
    }
    pub const fn at(field: &'static str, index: usize, value: f64, rule: &'static str) -> Self {
        Self {
            field,
            index: Some(index),
            value,
            rule,
        }
    }
}

/// A number as a person would write it: plain in `[1e-3, 1e6)`, scientific outside.
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-3..1e6).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "invalid {}[{}] = {}: {}", self.field, i, Num(self.value), self.rule),
            None => write!(f, "invalid {} = {}: {}", self.field, Num(self.value), self.rule),
        }
    }
}

#[cfg(all(feature = "std", not(target_os = "none")))]
impl std::error::Error for ParamError {}

/// Checks shared by every constructor (and by the simulation layer's own parameter types).
pub mod check {
    use super::ParamError;

    pub fn finite(field: &'static str, v: f64) -> Result<f64, ParamError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ParamError::new(field, v, "must be a finite number"))
        }
    }
    pub fn positive(field: &'static str, v: f64) -> Result<f64, ParamError> {
        finite(field, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(ParamError::new(field, v, "must be > 0"))
        }
    }
    pub fn non_negative(field: &'static str, v: f64) -> Result<f64, ParamError> {
        finite(field, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(ParamError::new(field, v, "must be >= 0"))
        }
    }
    pub fn each_positive(field: &'static str, vs: &[f64]) -> Result<(), ParamError> {
        if vs.is_empty() {
            return Err(ParamError::new(field, 0.0, "needs at least one element (length is 0)"));
        }
        for (i, &v) in vs.iter().enumerate() {
            if !v.is_finite() {
                return Err(ParamError::at(field, i, v, "must be a finite number"));
            }
            if v <= 0.0 {
                return Err(ParamError::at(field, i, v, "must be > 0"));
            }
        }
        Ok(())
    }
}
