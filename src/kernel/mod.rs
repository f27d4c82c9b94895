//! The kernel layer: convolution filters w, their moment tables, and the approximate
//! deconvolution filters φ_n, all computed at compile time.
//!
//! * [`filter`]: the filters as zero-sized types carrying closed-form data ([`Profile`]).
//! * [`moments`]: J_k, Θ_k, c_k, M_k, M̃_k, L_k as associated consts of [`Moments<F, D>`].
//! * [`adf`]: [`Adf<F, D, N>`], the kernel every particle loop calls, and [`Scaled`] for
//!   physical units. `Adf<F, D, 0>` is w itself ([`Smoothing`]), so smoothing and
//!   deconvolution share one code path.
//! * [`filters!`](crate::filters): the catalogue of every filter with its name and orders.

pub mod adf;
mod catalogue;
pub mod filter;
pub mod moments;

pub use adf::{Adf, Kernel, Scaled, Smoothing};
pub use filter::{
    CubicSpline, Filter, Gaussian, ORDER_LIMIT, Polynomial7, Profile, QuinticSpline,
    RATIONAL_MAX_P, Rational, WendlandC2, WendlandC4, WendlandC6,
};
pub use moments::Moments;
