//! What is wrong with a geometry, and where in the config: the error every check returns.

use crate::files::number;

/// What is wrong, and where in the config.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryError {
    pub key: String,
    pub reason: String,
}

pub fn err<T>(key: impl Into<String>, reason: impl Into<String>) -> Result<T, GeometryError> {
    Err(GeometryError {
        key: key.into(),
        reason: reason.into(),
    })
}

/// Checks `lo < x < hi`, finite; the error names the key, the value and `what` is allowed.
pub fn range(key: &str, x: f64, lo: f64, hi: f64, what: &str) -> Result<(), GeometryError> {
    if x.is_finite() && x > lo && x < hi {
        Ok(())
    } else {
        err(
            key,
            format!("= {}: out of range, allowed {what}", number(x)),
        )
    }
}
