//! How the model discretises (4.6)–(4.8): choices that change no physics, only the operators.
//!
//! The paper's operators ([`Paper`]) are (3.24)–(3.27) with φ_n everywhere. The alternatives
//! answer the measured failures of that form (`docs/validation.md`, "Diagnosis"):
//!
//! * **Adjoint momentum** (`ADJOINT`): the pressure gradient (and the stress divergence) as the
//!   negative adjoint of D(u|φ) (and of the velocity gradient) under the particle-volume inner
//!   product Σ_i V_i f_i g_i. Then Σ_i V_i (u_i·G_i + p_i D_i) = 0 exactly, so the inviscid model
//!   conserves total energy (kinetic plus weakly compressible internal) in the semi-discrete
//!   sense, as textbook SPH does, while (3.24) leaves the source term of (3.23) that the paper
//!   neglects. The adjoint is
//!
//!   G'_i = a_i Σ_j V_j ⟨ρ⟩_j ∇φ_ij − ρ_i ⟨Q⟩_i,   Q_j = Σ_k V_k a_k ∇φ_kj,   a = p/ρ,
//!
//!   (with ⟨·⟩ the FIT with w in the model's form: the direct and the difference form are both
//!   self-adjoint in that product, diag(1 − Σ_j w_ij V_j) + (w_ij V_j) as well as (w_ij V_j)), whose continuum limit is a∇(φ∗w∗ρ) + ρ∇(w∗φ∗a) = ∇p + O(h^{2n+2}):
//!   it gains order with n like D(u|φ), where (3.24) stays O(h²). It conserves momentum (the
//!   adjoint of an operator that annihilates constants), and for textbook SPH (ũ = u, no FIT) it
//!   is the classic symmetric gradient. It costs one more gather with w per evaluation.
//! * **Dissipation on w** (`DISSIPATION_ON_W`): the Laplacian viscosity and the thermal diffusion
//!   of (4.7) built on w instead of φ_n. The pair weights r·∇φ_n/r² change sign where φ_n rises
//!   from its negative lobe, and a Brookshaw-type sum with such weights is anti-diffusive for part
//!   of the lattice modes; with w (positive, decreasing) every mode is damped.
//! * **Surface on w** (`SURFACE_ON_W`, [`AdjointSurfaceOnW`]): near a free surface, every
//!   pair term on w, so that the order falls to 0 where the support is truncated.
//! * **Relaxation** ([`AdmRelaxation`]): the approximate-deconvolution-model regularisation of
//!   Stolz & Adams (Phys. Fluids 11 (1999) 1699; Stolz, Adams & Kleiser, Phys. Fluids 13 (2001)
//!   997), du/dt += −χ (I − S)^{n+1} u with S the Shepard-normalised filter with w: it damps only
//!   scales below the filter width, so the order of the operators on smooth fields is kept. It
//!   does not conserve momentum exactly. n + 1 more gathers with w per evaluation.

use crate::math::real::Real;

/// A regularisation of the velocity by relaxation towards its filtered field.
pub trait Relaxation<T: Real>: Copy + Send + Sync {
    /// Whether the term is present.
    const ON: bool;
    /// The rate χ (per unit time).
    fn chi(&self) -> T;
    /// The term of this kind with rate `chi` ([`NoRelaxation`] ignores it).
    fn with_chi(chi: T) -> Self;
}

/// No relaxation.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoRelaxation;

impl<T: Real> Relaxation<T> for NoRelaxation {
    const ON: bool = false;
    fn chi(&self) -> T {
        T::zero()
    }
    fn with_chi(_: T) -> Self {
        NoRelaxation
    }
}

/// The ADM relaxation −χ (I − S)^{n+1} u (Stolz & Adams 1999), S the Shepard filter with w.
#[derive(Clone, Copy, Debug)]
pub struct AdmRelaxation<T> {
    /// The rate χ (per unit time; the references scan about 1–40 U/L).
    pub chi: T,
}

impl<T: Real> Relaxation<T> for AdmRelaxation<T> {
    const ON: bool = true;
    fn chi(&self) -> T {
        self.chi
    }
    fn with_chi(chi: T) -> Self {
        AdmRelaxation { chi }
    }
}

/// The discretisation choices of a model; see the [module docs](self).
pub trait Scheme<T: Real>: Copy + Send + Sync {
    /// Momentum by the negative adjoint of D(u|φ) and of the velocity gradient.
    const ADJOINT: bool;
    /// The Laplacian viscosity and the thermal diffusion on w instead of φ_n.
    const DISSIPATION_ON_W: bool;
    /// Every pair term on w instead of φ_n where either particle's support is truncated by a
    /// free surface: the order falls to 0 there (see [`AdjointSurfaceOnW`]).
    const SURFACE_ON_W: bool = false;
    /// The relaxation term.
    type Relaxation: Relaxation<T>;
    /// Its parameters.
    fn relaxation(&self) -> &Self::Relaxation;
}

/// A scheme by its flags: `Operators<ADJOINT, DISSIPATION_ON_W, R, SURFACE_ON_W>`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Operators<
    const ADJOINT: bool,
    const DISSIPATION_ON_W: bool,
    R = NoRelaxation,
    const SURFACE_ON_W: bool = false,
> {
    /// The relaxation term.
    pub relaxation: R,
}

impl<T: Real, const ADJOINT: bool, const ON_W: bool, R: Relaxation<T>, const SURFACE: bool>
    Scheme<T> for Operators<ADJOINT, ON_W, R, SURFACE>
{
    const ADJOINT: bool = ADJOINT;
    const DISSIPATION_ON_W: bool = ON_W;
    const SURFACE_ON_W: bool = SURFACE;
    type Relaxation = R;
    fn relaxation(&self) -> &R {
        &self.relaxation
    }
}

/// The paper's operators (3.24)–(3.27), φ_n everywhere.
pub type Paper = Operators<false, false>;

/// The adjoint (energy-conserving, high-order) momentum operators, the rest as the paper.
pub type Adjoint = Operators<true, false>;

/// The paper's operators with the dissipative terms on w.
pub type DissipationOnW = Operators<false, true>;

/// Adjoint momentum and dissipation on w.
pub type AdjointOnW = Operators<true, true>;

/// The adjoint scheme whose pair terms fall back to w near a free surface: a particle is near
/// it when its divergence of position with w, ∇·r_i = −Σ_j V_j r_ij·∇w_ij (ν in a full
/// support, walls included), is below 0.95 ν, and a pair with either particle near it uses ∇w
/// instead of ∇φ_n. The pair kernel stays symmetric, so momentum and the adjoint energy
/// balance are kept; where the support is truncated φ_n's negative lobe is cut off one-sidedly
/// and its operators lose their consistency (`docs/dam_break.md` measures it), which w's do
/// less. One more gather per evaluation.
pub type AdjointSurfaceOnW = Operators<true, false, NoRelaxation, true>;
