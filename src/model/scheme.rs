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
//! * **Corrected surface** ([`CorrectedSurface`], [`AdjointSurfaceCorrected`]): where the
//!   support is truncated, the kernel gradients corrected on the actual neighbours
//!   (`sphi::ops::corrected`) inside the adjoint pairing, which keeps energy and momentum; and
//!   [`ConsistentSurface`], consistent rows that balance the resting column exactly but are
//!   not adjoint and grow unstable (a measured negative). The [`Surface`] marker of
//!   [`Operators`] chooses among them.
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

/// What the operators do where a free surface truncates a particle's support: where its
/// divergence of position with w, ∇·r_i = −Σ_j V_j r_ij·∇w_ij (ν in a full support, walls
/// included), is below 0.95 ν.
pub trait Surface: Copy + Send + Sync + Default {
    /// Every pair with a truncated particle on w ([`SurfaceOnW`]).
    const ON_W: bool = false;
    /// The degree of the moment-corrected rows of [`CorrectedSurface`] and
    /// [`ConsistentSurface`], if any.
    const CORRECTED: Option<usize> = None;
    /// Whether those rows are the consistent ones of [`ConsistentSurface`].
    const CONSISTENT: bool = false;
}

/// No treatment: the same operators everywhere.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlainSurface;

impl Surface for PlainSurface {}

/// Every pair with either particle truncated on w; see [`AdjointSurfaceOnW`].
#[derive(Clone, Copy, Debug, Default)]
pub struct SurfaceOnW;

impl Surface for SurfaceOnW {
    const ON_W: bool = true;
}

/// Moment-corrected kernels where a free surface truncates the support, in the adjoint
/// pairing: a truncated fluid particle i takes ∇̃φ_ij, the kernel gradient corrected on its
/// actual neighbours towards ∇(φ_n ∗ ·) to degree `M` (`sphi::ops::corrected`,
/// `Targets::Kernels`), in its D(u|φ) row and in the first term of its adjoint momentum; the
/// second term transposes the same kernels (row j's ∇̃φ_ji in Q_i), so the momentum stays the
/// exact negative adjoint of the continuity equation: energy and momentum are conserved as by
/// [`Adjoint`]. The correction fades where the support fills, so no operator switches at the
/// edge of the truncated region. What it cannot fix is the adjoint's own error at a free
/// surface, a column sum weighted by the pressure of the particles next to it
/// (`docs/dam_break.md` measures both). Requires the adjoint scheme. One correction gather
/// over the truncated particles per evaluation; their pairs cost a K-term correction each.
#[derive(Clone, Copy, Debug, Default)]
pub struct CorrectedSurface<const M: usize>;

impl<const M: usize> Surface for CorrectedSurface<M> {
    const CORRECTED: Option<usize> = Some(degree_check(M));
}

/// Consistent rows where the support is truncated, a measured negative: a truncated fluid
/// particle i takes its pressure gradient and velocity divergence in difference form with the
/// gradient corrected towards ∇δ (degree `M`; the reproducing-kernel gradient),
///
/// ```text
/// ∇p_i = Σ_j V_j (p_j − p_i) ∇̃w_ij,   ∇·u_i = Σ_j V_j (u_j − u_i)·∇̃w_ij,
/// ```
///
/// exact for polynomials of degree `M` on any neighbour set that determines the correction
/// (an isolated particle keeps the plain difference form). Every other row is the scheme's own.
/// The resting column is then balanced to 1e-4 g where the support is cut, but the rows are
/// not the adjoint of each other, and the semi-discrete system grows: the resting tank goes
/// unstable at the same physical time at any CFL number and any diffusion
/// (`docs/dam_break.md`). Kept for that measurement. Requires the adjoint scheme.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConsistentSurface<const M: usize>;

impl<const M: usize> Surface for ConsistentSurface<M> {
    const CORRECTED: Option<usize> = Some(degree_check(M));
    const CONSISTENT: bool = true;
}

/// The degree of a corrected surface, checked at compile time.
const fn degree_check(m: usize) -> usize {
    assert!(
        m >= 1 && m <= crate::ops::MAX_DEGREE,
        "the degree of a corrected surface is 1 to 5"
    );
    m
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
    /// The degree of the corrected kernels where the support is truncated (see
    /// [`CorrectedSurface`]).
    const SURFACE_CORRECTED: Option<usize> = None;
    /// Whether those rows are consistent rather than adjoint (see [`ConsistentSurface`]).
    const SURFACE_CONSISTENT: bool = false;
    /// The relaxation term.
    type Relaxation: Relaxation<T>;
    /// Its parameters.
    fn relaxation(&self) -> &Self::Relaxation;
}

/// A scheme by its flags: `Operators<ADJOINT, DISSIPATION_ON_W, R, Surface>`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Operators<
    const ADJOINT: bool,
    const DISSIPATION_ON_W: bool,
    R = NoRelaxation,
    Sf = PlainSurface,
> {
    /// The relaxation term.
    pub relaxation: R,
    /// The free-surface treatment (a zero-sized marker).
    pub surface: Sf,
}

impl<const ADJOINT: bool, const ON_W: bool, R, Sf: Default> Operators<ADJOINT, ON_W, R, Sf> {
    /// The scheme with the relaxation term `relaxation` (the surface marker is zero-sized).
    pub fn with_relaxation(relaxation: R) -> Self {
        Operators {
            relaxation,
            surface: Sf::default(),
        }
    }
}

impl<T: Real, const ADJOINT: bool, const ON_W: bool, R: Relaxation<T>, Sf: Surface> Scheme<T>
    for Operators<ADJOINT, ON_W, R, Sf>
{
    const ADJOINT: bool = ADJOINT;
    const DISSIPATION_ON_W: bool = ON_W;
    const SURFACE_ON_W: bool = Sf::ON_W;
    const SURFACE_CORRECTED: Option<usize> = Sf::CORRECTED;
    const SURFACE_CONSISTENT: bool = Sf::CONSISTENT;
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
pub type AdjointSurfaceOnW = Operators<true, false, NoRelaxation, SurfaceOnW>;

/// The adjoint scheme with kernels corrected to degree 1 where a free surface truncates the
/// support ([`CorrectedSurface`]).
pub type AdjointSurfaceCorrected = Operators<true, false, NoRelaxation, CorrectedSurface<1>>;
