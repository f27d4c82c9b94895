//! The scalar type: `f32` or `f64`, with float maths from `std` or from `libm`.
//!
//! [`Real`] is `num_traits::Float` plus the few things the kernels need. `num-traits` forwards
//! every transcendental to `std` or `libm` depending on the crate features, so the same code runs
//! on a desktop and on a bare-metal target.

use core::fmt::{Debug, Display};
use num_traits::{Float, FloatConst};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A floating-point scalar: implemented for `f32` and `f64` only.
///
/// The `nalgebra` closure traits make vector and matrix arithmetic on `SVector<T, D>` available
/// in generic code (nalgebra's `RealField` is avoided on purpose: its methods would shadow
/// `Float`'s and make every call ambiguous).
pub trait Real:
    Float
    + FloatConst
    + nalgebra::Scalar
    + nalgebra::ClosedAddAssign
    + nalgebra::ClosedSubAssign
    + nalgebra::ClosedMulAssign
    + nalgebra::ClosedDivAssign
    + Default
    + Display
    + Debug
    + Send
    + Sync
    + sealed::Sealed
{
    /// Machine epsilon as `f64` (for tolerances written once for both precisions).
    const EPS: f64;

    /// Converts an `f64` constant, rounding to nearest for `f32`.
    fn of(x: f64) -> Self;

    /// Widens to `f64` (exact for both implementors).
    fn as_f64(self) -> f64;
}

impl Real for f32 {
    const EPS: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        self as f64
    }
}

impl Real for f64 {
    const EPS: f64 = f64::EPSILON;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        self
    }
}

/// `xⁿ` by repeated squaring.
///
/// Written out rather than taken from `Float::powi`, which without `std` becomes a call to
/// `libm::pow`. With a constant `n` the loop unrolls into a few multiplications.
#[inline(always)]
pub fn powu<T: Real>(x: T, mut n: u32) -> T {
    let mut acc = T::one();
    let mut base = x;
    while n > 0 {
        if n & 1 == 1 {
            acc *= base;
        }
        base = base * base;
        n >>= 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powu_matches_repeated_product() {
        for n in 0..20u32 {
            let direct: f64 = (0..n).fold(1.0, |a, _| a * 1.1);
            assert!((powu(1.1f64, n) - direct).abs() <= 1e-14 * direct);
        }
    }
}
