//! # sphi: SPH-i, unsmoothed particle hydrodynamics
//!
//! Standard SPH smooths every field with a kernel w and loses everything below the kernel's
//! length. SPH-i pairs w with a compatible *approximate deconvolution filter* φ_n built from
//! w's moments and evolves the de-filtered fields; the order n buys accuracy for cost and
//! stability. This crate implements the method of K. Chola, *Unsmoothed particle
//! hydrodynamics* (2021); equation numbers in the docs refer to that paper.
//!
//! Everything is chosen at compile time and monomorphised: the spatial dimension `D` ∈ {1, 2, 3},
//! the filter (a zero-sized type implementing [`Filter`]) and the order `N`. Moment tables and
//! the closed form of every φ_n are computed in `const fn`, so a kernel costs nothing to set up
//! and evaluates as a Horner loop over constants, on a desktop or on a `#![no_std]` target
//! without an allocator.
//!
//! ```
//! use sphi::{Adf, Moments, Smoothing, WendlandC4};
//! use nalgebra::Vector2;
//!
//! // The order-2 deconvolution filter of Wendland C4 in 2D, at smoothing length h = 0.1.
//! type Phi = Adf<WendlandC4, 2, 2>;
//! let phi = Phi::scaled(0.1_f64)?;
//! let w = Smoothing::<WendlandC4, 2>::scaled(0.1_f64)?;
//!
//! // φ₂ is taller than w at the centre, and both vanish from r = 2h on.
//! assert!(phi.value(0.0) > w.value(0.0));
//! assert_eq!(phi.value(0.2), 0.0);
//! let g = phi.gradient(&Vector2::new(0.03, 0.04));
//! assert!((g.x / g.y - 0.75).abs() < 1e-12); // radial
//!
//! // Its moments L_k reproduce the exact deconvolution moments M_k/Θ_k for k ≤ 2 (5.40).
//! for k in 0..=2 {
//!     let exact = Moments::<WendlandC4, 2>::L[k];
//!     assert!((Phi::MOMENTS[k] - exact).abs() <= 1e-12 * exact.abs());
//! }
//! # Ok::<(), sphi::Error>(())
//! ```
//!
//! ## Architecture
//!
//! * [`poly`] and [`radial`]: a small `const fn` algebra of closed-form radial functions,
//!   "envelope × q^m × polynomial" on each knot interval. It computes Laplacians exactly, so
//!   φ_n is never differentiated numerically, and a singular Laplacian (an order the filter
//!   cannot support) is detected by the same code that builds φ_n.
//! * [`filter`]: the filters as data ([`Profile`]) behind zero-sized types.
//! * [`moments`]: J_k, Θ_k, c_k, M_k, M̃_k, L_k as associated consts of [`Moments<F, D>`].
//! * [`adf`]: [`Adf<F, D, N>`], the kernel the particle loops call, and [`Scaled`] for physical
//!   units. `Adf<F, D, 0>` is w itself, so smoothing and deconvolution share one code path.
//!
//! Why consts rather than run-time tables: the tables depend only on (filter, ν, n), which are
//! types, so computing them at compile time removes every set-up cost and every error path,
//! and lets the optimiser see the polynomial coefficients as literals.
//!
//! ## Features
//!
//! | feature | default | effect |
//! |---|---|---|
//! | `std` | yes | float maths from `std` |
//! | `libm` | no | float maths from `libm`, for `#![no_std]` (build with `--no-default-features --features libm`) |
//! | `alloc` | with `std` | growable storage |
//! | `rayon` | no | parallel particle loops (implies `std`) |
//!
//! ## Accuracy notes
//!
//! * Moments of polynomial filters are computed from factored forms (Beta integrals with
//!   positive terms), those of the Gaussian in closed form, those of the rational filter by
//!   const Gauss–Legendre quadrature ([`quad`]); the test suite checks all of them against an
//!   independent run-time quadrature to 1e-11 relative.
//! * The Gaussian is cut off at run time (see [`Gaussian`]); its tables are those of the full
//!   Gaussian, as in (5.25).
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
#![deny(unsafe_code)]
// Per-axis loops index several `[T; D]` arrays in lockstep; an index reads like the formulas.
#![allow(clippy::needless_range_loop)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("sphi needs float maths: enable the `std` feature (default) or `libm`");

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod adf;
mod dd;
pub mod dim;
pub mod error;
pub mod filter;
pub mod moments;
pub mod neighbors;
pub mod ops;
pub mod par;
pub mod particles;
pub mod poly;
pub mod quad;
pub mod radial;
pub mod real;
pub mod store;

pub use adf::{Adf, AdfTable, Kernel, Scaled, Smoothing};
pub use dim::Dim;
pub use error::{Error, Quantity};
pub use filter::{
    CubicSpline, Filter, Gaussian, Profile, QuinticSpline, Rational, WendlandC2, WendlandC4,
    WendlandC6,
};
pub use moments::{K, Moments, TABLE_LEN};
pub use neighbors::{CellList, Neighbours, PairList};
pub use ops::{Fields, FitForm, Sph};
pub use par::Par;
pub use particles::{Domain, Particles, VolumeElement};
pub use real::Real;

/// The README's code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
