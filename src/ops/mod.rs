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
//!
//! ∇φ_ij is the gradient with respect to x_i of φ_h(x_i − x_j). G and D(σ) are antisymmetric
//! in i ↔ j, so Σ_i V_i G_i = 0: total momentum is conserved to round-off.
//!
//! **Textbook SPH** is `Sph<F, D, 0, T>` with [`Fields::textbook`] (the FIT skipped: the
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

mod defiltered;
mod filtering;

pub use defiltered::{LaplacianInputs, OperatorOutputs};
// For the model (`alloc`), which fuses these pair terms with its own.
#[cfg(feature = "alloc")]
pub(crate) use defiltered::{divergence_term, gradient_term, laplacian_pair, stress_term};
pub use filtering::{FitForm, FluidOutputs};

use crate::adf::Adf;
use crate::error::{Error, Quantity};
use crate::filter::Filter;
use crate::neighbors::Neighbours;
use crate::real::{Real, powu};
use core::marker::PhantomData;
use nalgebra::SVector;

/// The per-particle fields an operator reads, as borrowed slices of equal length.
///
/// `rho`, `p`, `u` are the de-filtered fields, `rho_f`, `p_f`, `u_f` the filtered ⟨ρ⟩, ⟨p⟩, ũ.
#[derive(Clone, Copy, Debug)]
pub struct Fields<'a, T, const D: usize> {
    /// Positions.
    pub x: &'a [SVector<T, D>],
    /// Volume elements V.
    pub vol: &'a [T],
    /// De-filtered density ρ.
    pub rho: &'a [T],
    /// De-filtered pressure p.
    pub p: &'a [T],
    /// De-filtered velocity u.
    pub u: &'a [SVector<T, D>],
    /// Filtered density ⟨ρ⟩.
    pub rho_f: &'a [T],
    /// Filtered pressure ⟨p⟩.
    pub p_f: &'a [T],
    /// Filtered velocity ũ.
    pub u_f: &'a [SVector<T, D>],
}

impl<'a, T: Real, const D: usize> Fields<'a, T, D> {
    /// Fields for textbook SPH: the filtered fields are the de-filtered ones (FIT skipped).
    pub fn textbook(
        x: &'a [SVector<T, D>],
        vol: &'a [T],
        rho: &'a [T],
        p: &'a [T],
        u: &'a [SVector<T, D>],
    ) -> Self {
        Fields {
            x,
            vol,
            rho,
            p,
            u,
            rho_f: rho,
            p_f: p,
            u_f: u,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Checks that every field has one entry per particle.
    pub fn check_lengths(&self) -> Result<(), Error> {
        let n = self.x.len();
        for (quantity, len) in [
            (Quantity::Volume, self.vol.len()),
            (Quantity::Density, self.rho.len()),
            (Quantity::Pressure, self.p.len()),
            (Quantity::Velocity, self.u.len()),
            (Quantity::FilteredDensity, self.rho_f.len()),
            (Quantity::FilteredPressure, self.p_f.len()),
            (Quantity::FilteredVelocity, self.u_f.len()),
        ] {
            check_len(quantity, n, len)?;
        }
        Ok(())
    }
}

pub(crate) fn check_len(quantity: Quantity, expected: usize, found: usize) -> Result<(), Error> {
    if expected == found {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            quantity,
            expected,
            found,
        })
    }
}

pub(crate) fn check_neighbours<T: Real, const D: usize, Nb: Neighbours<T, D>>(
    nb: &Nb,
    n: usize,
    radius: T,
) -> Result<(), Error> {
    if nb.built_for() != n {
        return Err(Error::StaleNeighbours {
            built_for: nb.built_for(),
            given: n,
        });
    }
    // A structure built for a smaller radius would silently drop pairs.
    if nb.radius() < radius {
        return Err(Error::InvalidSmoothingLength { h: radius.as_f64() });
    }
    Ok(())
}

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

    fn prepare<Nb: Neighbours<T, D>>(&self, nb: &Nb, n: usize) -> Result<(), Error> {
        check_neighbours(nb, n, self.radius)
    }
}
