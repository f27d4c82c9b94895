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
//! Particle operators are gathers over a neighbour structure, sequential or parallel with
//! bit-identical results:
//!
//! ```
//! use nalgebra::Vector2;
//! use sphi::{CellList, Domain, FitForm, Par, Particles, Sph, WendlandC6};
//! use sphi::ops::FluidOutputs;
//!
//! // A 32 × 32 lattice in the periodic unit square, ρ = 1, p = sin 2πx.
//! let n = 32;
//! let mut p = Particles::<f64, 2>::new();
//! for k in 0..n * n {
//!     let x = Vector2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) / n as f64;
//!     let dx2 = 1.0 / (n * n) as f64;
//!     p.push(x, Vector2::zeros(), dx2, 1.0, (2.0 * std::f64::consts::PI * x.x).sin())?;
//! }
//! let sph = Sph::<WendlandC6, 2, 1, f64>::new(2.5 / n as f64)?; // h = 2.5 Δx, order 1
//! let mut cells = CellList::new();
//! cells.rebuild(&mut p, &Domain::unit_periodic(), sph.radius())?; // sorts p by cell
//!
//! // FIT: the filtered fields ⟨ρ⟩, ⟨p⟩, ũ ...
//! let len = p.len();
//! let (mut rho_f, mut p_f, mut u_f) = (vec![0.0; len], vec![0.0; len], vec![Vector2::zeros(); len]);
//! let out = FluidOutputs { rho: &mut rho_f, p: &mut p_f, u: &mut u_f };
//! sph.fit(Par::Seq, &cells, FitForm::Direct, &p.fields(), out)?;
//! // ... and the DIT brings the pressure back, much closer than ⟨p⟩ itself.
//! let mut back = vec![0.0; len];
//! sph.dit(Par::Seq, &cells, p.x(), p.vol(), &p_f, &mut back)?;
//! let err = |v: &[f64]| v.iter().zip(p.p()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
//! assert!(err(&back) < 0.1 * err(&p_f));
//! # Ok::<(), sphi::Error>(())
//! ```
//!
//! ## Layers
//!
//! Each layer imports only from the layers above it in this list (a test checks it), and
//! `ARCHITECTURE.md` explains why the crate is shaped this way:
//!
//! * [`math`]: scalars ([`Real`]), dimensions ([`Dim`]) and the `const fn` algebra of
//!   closed-form radial functions the tables are built with.
//! * [`kernel`]: the filters ([`Filter`], zero-sized types), their moment tables
//!   ([`Moments<F, D>`]) and the deconvolution filters ([`Adf<F, D, N>`]), all computed at
//!   compile time; [`filters!`] is the catalogue of every filter with its admissible orders.
//! * [`spectrum`]: the Fourier transfer functions ŵ, φ̂_n, φ̂_nŵ and the paper's dissipation and
//!   instability coefficients (5.45)–(5.46).
//! * [`particles`]: structure-of-arrays storage over `Vec` or `heapless::Vec` columns, the
//!   [`Domain`], and the borrowed [`Fields`] view the operators read.
//! * [`neighbours`]: the cell-linked list and the cached pair list, behind [`Neighbours`].
//! * [`ops`]: [`Sph`], the FIT, DIT and de-filtered operators of section 4, each a
//!   [`PairSum`](ops::PairSum) run by one gather loop, [`Sph::gather`].
//! * [`model`]: the SPH-i flow model (4.6)–(4.9) as a time stepper whose physical terms are
//!   compile-time components bundled in a [`model::Physics`], over growable storage or, without
//!   an allocator, over the fixed capacities of a [`particles::Capacity`].
//! * [`scene`] (feature `alloc`): the 2D validation scenes with their analytic solutions;
//!   the driver `sphi_drivers::sph2d` (`drivers/`) is built on them.
//!
//! [`error`] and [`par`] (the execution policy [`Par`]) sit beside the layers and import
//! nothing from them.
//!
//! Why gathers: every particle sums only its own neighbours in a fixed order, so parallel runs
//! need no atomics or reductions and reproduce the sequential result bit for bit.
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
//! | `libm` | no | float maths from `libm`, for `#![no_std]` (in this repository: `cargo build -p sphi --no-default-features --features libm`) |
//! | `alloc` | with `std` | growable storage, the scenes and the corrected surfaces (with `libm`, also without `std`); the model runs without it over fixed storage |
//! | `rayon` | no | parallel particle loops (implies `std`) |
//!
//! ## Accuracy notes
//!
//! * Moments of polynomial filters are computed from factored forms (Beta integrals with
//!   positive terms), those of the Gaussian in closed form, those of the rational filter by
//!   const Gauss–Legendre quadrature ([`math::quad`]); the test suite checks all of them against an
//!   independent run-time quadrature to 1e-11 relative.
//! * The Gaussian is cut off at run time (see [`Gaussian`]); its tables are those of the full
//!   Gaussian, as in (5.25).
//! * What the orders buy in the particle operators is measured in `docs/accuracy.md` and
//!   summarised in [`ops`]; what they buy in a flow, in `docs/validation.md`.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
#![deny(unsafe_code)]
// Nothing reachable from the API may panic on finite input: failures are `Error`s. The few
// panics left are in const evaluation (compile errors) and are allowed where they stand.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
// Per-axis loops index several `[T; D]` arrays in lockstep; an index reads like the formulas.
#![allow(clippy::needless_range_loop)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("sphi needs float maths: enable the `std` feature (default) or `libm`");

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod error;
pub mod kernel;
pub mod math;
pub mod model;
pub mod neighbours;
pub mod ops;
pub mod par;
pub mod particles;
#[cfg(feature = "alloc")]
pub mod scene;
pub mod spectrum;

pub use error::{Error, Quantity};
pub use kernel::{
    Adf, CubicSpline, Filter, Gaussian, Kernel, Moments, Polynomial7, Profile, QuinticSpline,
    Rational, Scaled, Smoothing, WendlandC2, WendlandC4, WendlandC6,
};
pub use math::tables::TABLE_LEN;
pub use math::{Dim, Real};
pub use neighbours::{CellList, Neighbours, PairList, PointNeighbours, VerletList};
pub use ops::{FitForm, Sph, VolumeElement};
pub use par::Par;
pub use particles::{Domain, Fields, Particles};

/// The README's code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
