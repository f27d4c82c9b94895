//! Typed errors: every rejected input says what was wrong and where.

use core::fmt;

/// What a checked constructor or operator rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The smoothing length must be finite and strictly positive.
    InvalidSmoothingLength {
        /// The rejected value, widened to `f64`.
        h: f64,
    },
    /// The smoothing length is valid but h^{−(ν+2)} overflows or underflows the scalar type.
    SmoothingLengthOutOfRange {
        /// The rejected value, widened to `f64`.
        h: f64,
        /// Spatial dimension ν.
        dim: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidSmoothingLength { h } => {
                write!(f, "smoothing length h = {h} is not finite and positive")
            }
            Error::SmoothingLengthOutOfRange { h, dim } => write!(
                f,
                "smoothing length h = {h} is out of range: h^-{} is not a normal number of the scalar type",
                dim + 2
            ),
        }
    }
}

impl core::error::Error for Error {}
