//! The discrete SPH-i operators of section 4.
//!
//! [`Sph<F, D, N, T>`] binds the filter w = φ₀ of `F` and its order-`N` deconvolution filter
//! φ_N to a smoothing length and provides, as gathers over a [`Neighbours`] structure:
//!
//! | method | formula | paper |
//! |---|---|---|
//! | [`Sph::fit`] | ⟨ρ⟩, ⟨p⟩, ũ from ρ, p, u with w, direct or difference form | (4.1)–(4.5) |
//! | [`Sph::dit`], [`Sph::dit_fields`] | f_i = Σ_j ⟨f⟩_j φ_ij V_j | (5.7) |
//! | [`Sph::divergence`] | D(u\|φ)_i = −(1/ρ_i) Σ_j V_j ⟨ρ⟩_j (u_i − ũ_j)·∇φ_ij | (3.25) |
//! | [`Sph::gradient`] | G(p\|φ)_i = Σ_j V_j (p_i⟨ρ⟩_j/ρ_i + p_j⟨ρ⟩_i/ρ_j) ∇φ_ij | (3.24) |
//! | [`Sph::stress_divergence`] | D(σ\|φ)_i = Σ_j V_j (σ_i⟨ρ⟩_j/ρ_i + σ_j⟨ρ⟩_i/ρ_j)·∇φ_ij | (3.26) |
//! | [`Sph::laplacian`] | L(κ,p\|φ)_i = ½ Σ_j V_j [(⟨κ⟩_i+⟨κ⟩_j)(p_i−p_j) + (κ_i+κ_j)(⟨p⟩_i−⟨p⟩_j)] r_ij·∇φ_ij/r_ij² | (3.27) |
//! | [`Sph::operators`] | all four in one pass over the pairs | |
//! | [`Sph::kernel_volumes`] | V_i = 1/√(Σ_j φ_ij Σ_j w_ij) | (5.8) |
//! | [`Sph::sub_particle_stress`] | ⟨F⟩_i = ⟨ρ⟩(ũ⊗u~ − ũ⊗ũ)_i, direct or difference form | (2.13) |
//!
//! ∇φ_ij is the gradient with respect to x_i of φ_h(x_i − x_j). G and D(σ) are antisymmetric
//! in i ↔ j, so Σ_i V_i G_i = 0: total momentum is conserved to round-off.
//!
//! **Textbook SPH** is `Sph<F, D, 0, T>` with [`Fields::textbook`](crate::Fields::textbook) (the FIT skipped: the
//! "filtered" fields are the particle's own). Then, with V = m/ρ, G(p|w) is the classic
//! ρ_i Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²)∇W_ij and −ρ_i D(u|w) the classic continuity sum
//! Σ_j m_j (u_i − u_j)·∇W_ij. `N = 0` with a real FIT is the paper's zeroth-order
//! deconvolution, which smooths twice.
//!
//! **What the orders buy** (continuum analysis, confirmed by the accuracy tests): DIT∘FIT has
//! the transfer function φ̂_N ŵ = 1 + O((kh)^{2N+2}), and D(u|φ) reads only filtered neighbour
//! fields (⟨ρ⟩ũ is the filtered momentum), so both gain accuracy with N. G(p|φ) and D(σ|φ)
//! read the *de-filtered* p_j/ρ_j at the neighbours (that is what makes them antisymmetric), so
//! for smooth fields they equal ∇(φ_N ∗ p) = ∇p + M₁h²/2 ∇Δp + …: an O(h²) error with
//! M₁ = −c₁, the size of textbook SPH's (+c₁) with the opposite sign, for every N. L is a
//! Brookshaw-type difference formula, O(h²) for every N. See `docs/accuracy.md`.
//!
//! ## At the extremes
//!
//! What every operator promises, tested in `tests/suite/extremes.rs` and searched by the fuzz targets
//! of `fuzz/` (`docs/stability.md`):
//!
//! * **Any smoothing length** whose h^−(ν+2) is a normal number of `T` (1e-6 to 1e6 and beyond, in
//!   f32 and f64): the results on a lattice measured in units of h are the same numbers
//!   (gradients scale as 1/h) to round-off. Outside that range [`Sph::new`] refuses h.
//! * **Any positions**: clustered, coincident (a pair at r = 0 has no gradient term), fully
//!   random; G and D(σ) conserve momentum to round-off while their numbers stay normal (gradual
//!   underflow in a product that a large factor multiplies afterwards is an absolute error no
//!   relative bound covers), and the difference-form FIT reproduces a constant exactly.
//! * **Any finite values**: an output that is not finite (a zero or non-finite input where an
//!   operator divides, or sums that overflow near the float limits) is
//!   [`Error::NonFinite`] with
//!   [`Quantity::Output`](crate::Quantity::Output) and the first such particle, never an
//!   infinity returned as a result. The one deliberate NaN is [`Sph::interpolate`] at a point
//!   with no particle near.
//! * **Empty and single-particle sets** succeed; a lone particle sees only itself.
//! * **The highest admissible order** of every filter is finite everywhere, but its accuracy
//!   needs resolution: below h/Δx ≈ 5 the lattice sums of the top-order φ_n alias and the DIT can
//!   be worse than no deconvolution (`tests/suite/extremes.rs` has the numbers).

#[cfg(feature = "alloc")]
pub mod corrected;

/// The largest degree of the corrected kernels' polynomial basis (`corrected::Polynomials`;
/// K = 56 basis functions in 3D). Degrees 7 and 9 were tried: in f64 their moment matrices
/// near a corner of the support lose too many digits (reproduction errors up to 4e-4 at degree
/// 7 and 7e-3 at degree 9 on random sets, against 3e-7 at degree 5; `docs/boundaries.md`), so
/// orders n ≥ 2 are corrected to degree 5, exact for polynomials of degree 5.
pub const MAX_DEGREE: usize = 5;
pub mod defiltered;
pub mod filtering;
mod gather;
mod subparticle;
mod volume;
mod weights;

pub use defiltered::{LaplacianInputs, OperatorOutputs};
pub use filtering::{FitForm, FluidOutputs};
pub use gather::{Finite, PairSum, Rows};
pub use volume::VolumeElement;
pub(crate) use weights::Weights;

use crate::error::Error;
use crate::kernel::{Adf, Filter};
use crate::math::real::{Real, powu};
use crate::neighbours::{Neighbours, check_source};
use core::marker::PhantomData;
use nalgebra::SVector;

/// w = φ₀ and φ_N of filter `F` in `D` dimensions at smoothing length h.
///
/// ```
/// use sphi::{ops::Sph, WendlandC6};
/// let sph = Sph::<WendlandC6, 2, 2, f64>::new(0.05).unwrap();
/// assert_eq!(sph.radius(), 0.1);
/// assert!(sph.phi(0.0) > sph.w(0.0)); // φ₂ is taller than w
/// ```
pub struct Sph<F, const D: usize, const N: usize, T> {
    h: T,
    inv_h: T,
    w_norm: T,
    g_norm: T,
    radius: T,
    _f: PhantomData<fn() -> F>,
}

impl<F, const D: usize, const N: usize, T: Copy> Clone for Sph<F, D, N, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F, const D: usize, const N: usize, T: Copy> Copy for Sph<F, D, N, T> {}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// Checked constructor (same rules as [`Adf::scaled`]).
    pub fn new(h: T) -> Result<Self, Error> {
        Adf::<F, D, N>::scaled(h)?;
        let inv_h = h.recip();
        let w_norm = powu(inv_h, D as u32);
        Ok(Sph {
            h,
            inv_h,
            w_norm,
            g_norm: w_norm * inv_h * inv_h,
            radius: h * T::of(F::SUPPORT),
            _f: PhantomData,
        })
    }

    /// The smoothing length.
    pub fn h(&self) -> T {
        self.h
    }

    /// Support radius (of both w and φ_N).
    pub fn radius(&self) -> T {
        self.radius
    }

    /// w(r) in physical units.
    #[inline(always)]
    pub fn w(&self, r: T) -> T {
        self.w_norm * Adf::<F, D, 0>::phi(r * self.inv_h)
    }

    /// φ_N(r) in physical units.
    #[inline(always)]
    pub fn phi(&self, r: T) -> T {
        self.w_norm * Adf::<F, D, N>::phi(r * self.inv_h)
    }

    /// The factor g with ∇φ_N(r_ij) = g · r_ij, for r > 0.
    #[inline(always)]
    pub fn grad_factor(&self, r: T) -> T {
        self.g_norm * Adf::<F, D, N>::dphi_over_q(r * self.inv_h)
    }

    /// The factor g with ∇w(r_ij) = g · r_ij, for r > 0.
    #[inline(always)]
    pub fn grad_factor_w(&self, r: T) -> T {
        self.g_norm * Adf::<F, D, 0>::dphi_over_q(r * self.inv_h)
    }

    /// `Ok` when `nb` was built for the particles at `x` (their count, and positions that have
    /// not moved farther than it allows) at a radius covering the support.
    pub(crate) fn check_neighbours<Nb: Neighbours<T, D>>(
        &self,
        nb: &Nb,
        x: &[SVector<T, D>],
    ) -> Result<(), Error> {
        check_source(nb, x)?;
        // A structure built for a smaller radius would silently drop pairs.
        if nb.radius() < self.radius {
            return Err(Error::NeighbourRadiusTooSmall {
                radius: nb.radius().as_f64(),
                support: self.radius.as_f64(),
            });
        }
        nb.check_positions(x, self.radius)
    }
}
