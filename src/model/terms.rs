//! Physics components of a scene, chosen at compile time.
//!
//! Each component is a trait with an associated `const ON: bool` and two implementations:
//! a zero-sized "off" type and a parameterised "on" type. The stepper branches on `ON`, which
//! is a constant, so a component that is off costs nothing: its storage is never allocated,
//! its neighbour passes and its pair terms are removed by the compiler. [`Physics`] bundles the
//! five components a model takes; [`Terms`] is the bundle of five chosen types, and the aliases
//! below name the common ones.

use crate::math::real::Real;
use nalgebra::SVector;

/// The viscous term of the momentum equation, in one of two forms:
///
/// * [`Newtonian`]: the deviatoric stress σ = μ(∇u + ∇uᵀ − (2/ν)(∇·u)I) of the de-filtered
///   velocity gradient, entering through D(σ|φ), as (4.8) writes it. Two first derivatives in
///   sequence cannot see the particle-scale (checkerboard) velocity mode, so this form does not
///   damp particle noise.
/// * [`LaplacianViscosity`]: μΔu by the Brookshaw/Morris-type sum of L(κ,p|φ) (3.27) applied to
///   each velocity component, ½Σ_j V_j[(⟨μ⟩_i+⟨μ⟩_j)(u_i−u_j) + (μ_i+μ_j)(ũ_i−ũ_j)] r_ij·∇φ_ij/r²,
///   the form of Morris, Fox & Zhu (J. Comput. Phys. 136 (1997)); it damps particle noise and
///   conserves momentum. It drops the (weakly compressible) μ(1 − 2/ν)∇(∇·u) part of ∇·σ.
pub trait Viscosity<T: Real>: Copy + Send + Sync {
    /// Whether the term is present.
    const ON: bool;
    /// Whether it is the Laplacian form (else the stress-divergence form).
    const LAPLACIAN: bool = false;
    /// Dynamic viscosity μ.
    fn mu(&self) -> T;
    /// The term of this kind with dynamic viscosity `mu` ([`Inviscid`] ignores it).
    fn with_mu(mu: T) -> Self;
}

/// No viscous stress.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inviscid;

impl<T: Real> Viscosity<T> for Inviscid {
    const ON: bool = false;
    fn mu(&self) -> T {
        T::zero()
    }
    fn with_mu(_: T) -> Self {
        Inviscid
    }
}

/// Newtonian viscosity with dynamic viscosity `mu`.
#[derive(Clone, Copy, Debug)]
pub struct Newtonian<T> {
    /// Dynamic viscosity μ.
    pub mu: T,
}

impl<T: Real> Viscosity<T> for Newtonian<T> {
    const ON: bool = true;
    fn mu(&self) -> T {
        self.mu
    }
    fn with_mu(mu: T) -> Self {
        Newtonian { mu }
    }
}

/// μΔu in the Laplacian (Morris) form, with dynamic viscosity `mu`; see [`Viscosity`].
#[derive(Clone, Copy, Debug)]
pub struct LaplacianViscosity<T> {
    /// Dynamic viscosity μ.
    pub mu: T,
}

impl<T: Real> Viscosity<T> for LaplacianViscosity<T> {
    const ON: bool = true;
    const LAPLACIAN: bool = true;
    fn mu(&self) -> T {
        self.mu
    }
    fn with_mu(mu: T) -> Self {
        LaplacianViscosity { mu }
    }
}

/// The thermal-diffusion terms of the pressure equation (4.7): γα L(κ_s, p|φ) − α L(1/ρ, ρ|φ).
pub trait Diffusion<T: Real>: Copy + Send + Sync {
    /// Whether the terms are present.
    const ON: bool;
    /// Whether the continuity equation carries the same terms (over ρc², as dρ = dp/c²), so that
    /// ρ = ρ(p) stays exact: [`BarotropicDiffusion`]. Otherwise they change p alone, and ρ and p
    /// part where they act. With ρ = ρ(p) and the linear [`Eos`](crate::model::Eos), 1/ρ = c₀²κ_s
    /// and ρ's differences are p's over c₀² (the FIT's too: it is linear, and
    /// [`FitForm::Difference`](crate::ops::FitForm::Difference) keeps constants; with `Direct`
    /// the two differ by the FIT's error on a constant), so the two terms are one: the
    /// barotropic forms evaluate (γ − 1)α L(κ_s, p|φ), one FIT and one pair sum fewer than the
    /// thermal form, and their time-step limit reads (γ − 1)α.
    const BAROTROPIC: bool = false;
    /// Whether the resting column's part is taken out of the diffused fields: each pair's
    /// difference p_i − p_j less ρ₀ b·r_ij (and ρ's less that over c₀²), with b the body force,
    /// so that a column in hydrostatic equilibrium is not diffused where its support is cut
    /// ([`HydrostaticDiffusion`]).
    const HYDROSTATIC: bool = false;
    /// Thermal diffusivity α.
    fn alpha(&self) -> T;
    /// Adiabatic index γ.
    fn gamma(&self) -> T;
    /// The term of this kind with diffusivity `alpha` and adiabatic index `gamma`
    /// ([`NoDiffusion`] ignores them).
    fn with_alpha(alpha: T, gamma: T) -> Self;
    /// The term whose net effect in (4.7) is δ-SPH's density diffusion δ h c₀ ∇²ρ: with
    /// p = p_b + c₀²(ρ − ρ₀) the two terms combine to (γ − 1)α ∇·(∇ρ/ρ), so α = δ h c₀/(γ − 1).
    /// γ must exceed 1 (at γ = 1 the terms cancel; the model refuses the infinite α).
    fn from_delta(delta: T, h: T, c0: T, gamma: T) -> Self
    where
        Self: Sized,
    {
        Self::with_alpha(delta * h * c0 / (gamma - T::one()), gamma)
    }
}

/// No thermal diffusion.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoDiffusion;

impl<T: Real> Diffusion<T> for NoDiffusion {
    const ON: bool = false;
    fn alpha(&self) -> T {
        T::zero()
    }
    fn gamma(&self) -> T {
        T::one()
    }
    fn with_alpha(_: T, _: T) -> Self {
        NoDiffusion
    }
}

/// A diffusion with diffusivity `alpha` and adiabatic index `gamma`, its `BAROTROPIC` and
/// `HYDROSTATIC` flags given.
macro_rules! diffusion {
    ($(#[$doc:meta])* $name:ident, $barotropic:literal, $hydrostatic:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name<T> {
            /// Thermal diffusivity α.
            pub alpha: T,
            /// Adiabatic index γ.
            pub gamma: T,
        }

        impl<T: Real> Diffusion<T> for $name<T> {
            const ON: bool = true;
            const BAROTROPIC: bool = $barotropic;
            const HYDROSTATIC: bool = $hydrostatic;
            fn alpha(&self) -> T {
                self.alpha
            }
            fn gamma(&self) -> T {
                self.gamma
            }
            fn with_alpha(alpha: T, gamma: T) -> Self {
                $name { alpha, gamma }
            }
        }
    };
}

diffusion!(
    /// Thermal diffusion with diffusivity `alpha` and adiabatic index `gamma`.
    ///
    /// With the weakly compressible κ_s = 1/(ρc₀²) these terms diffuse pressure and density
    /// noise, in the spirit of δ-SPH or EDAC pressure diffusion. They change p alone.
    ThermalDiffusion,
    false,
    false
);

diffusion!(
    /// The terms of [`ThermalDiffusion`] in the continuity equation too, so that ρ = ρ(p) to
    /// round-off: δ-SPH's density diffusion with the equation of state kept. Where the thermal
    /// form lets ρ run ahead of ρ(p), a group of particles can be squeezed without the pressure
    /// its density says it has (a droplet at the dam break's tongue, `docs/dam_break.md`,
    /// section 7 and its notes).
    BarotropicDiffusion,
    true,
    false
);

diffusion!(
    /// [`BarotropicDiffusion`] with the resting column's part taken out: each pair diffuses
    /// p_i − p_j − ρ₀ b·r_ij, not p_i − p_j, so that a column in hydrostatic equilibrium under
    /// the body force b has no diffusion, whether or not its support is cut (Fourtakas,
    /// Domínguez, Vacondio & Rogers, Comput. Fluids 190 (2019) 346–361, for δ-SPH's density
    /// diffusion; the plain form diffuses the hydrostatic density where the support is cut, so
    /// that a resting tank moves: Antuono et al., Comput. Phys. Commun. 183 (2012) 2570–2580).
    HydrostaticDiffusion,
    true,
    true
);

/// A body force per unit mass b.
pub trait BodyForce<T: Real, const D: usize>: Copy + Send + Sync {
    /// Whether the term is present.
    const ON: bool;
    /// b.
    fn acceleration(&self) -> SVector<T, D>;
    /// The term of this kind with acceleration `b` ([`NoBodyForce`] ignores it).
    fn with_acceleration(b: SVector<T, D>) -> Self;
}

/// No body force.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoBodyForce;

impl<T: Real, const D: usize> BodyForce<T, D> for NoBodyForce {
    const ON: bool = false;
    fn acceleration(&self) -> SVector<T, D> {
        SVector::zeros()
    }
    fn with_acceleration(_: SVector<T, D>) -> Self {
        NoBodyForce
    }
}

/// A uniform body force per unit mass (gravity, a pressure gradient driving a channel).
#[derive(Clone, Copy, Debug)]
pub struct UniformBody<T: Real, const D: usize> {
    /// b.
    pub b: SVector<T, D>,
}

impl<T: Real, const D: usize> BodyForce<T, D> for UniformBody<T, D> {
    const ON: bool = true;
    fn acceleration(&self) -> SVector<T, D> {
        self.b
    }
    fn with_acceleration(b: SVector<T, D>) -> Self {
        UniformBody { b }
    }
}

/// Particle regularisation: after each step particles move by δr_i = −A h² ∇C_i, with the
/// concentration gradient ∇C_i = Σ_j V_j ∇w_ij (Fickian shifting, Lind, Xu, Stansby & Rogers,
/// J. Comput. Phys. 231 (2012) 1499–1523; the form with a fixed coefficient follows Sun et al.'s
/// δ⁺-SPH, Comput. Phys. Commun. 224 (2018)). Weakly compressible SPH loses particle order
/// on the Taylor–Green vortex without such a term.
pub trait Shifting<T: Real>: Copy + Send + Sync {
    /// Whether particles are shifted.
    const ON: bool;
    /// Whether the shift is projected onto the free surface's tangent where the particle is at
    /// a free surface (see [`SurfaceShifting`]).
    const SURFACE: bool = false;
    /// The dimensionless coefficient A.
    fn coefficient(&self) -> T;
    /// The divergence of position ∇·r below which a particle counts as at the free surface
    /// (only read when [`Shifting::SURFACE`]).
    fn surface_threshold(&self) -> T {
        T::zero()
    }
    /// The term of this kind with coefficient `a` ([`NoShifting`] ignores it).
    fn with_coefficient(a: T) -> Self;
}

/// No shifting.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoShifting;

impl<T: Real> Shifting<T> for NoShifting {
    const ON: bool = false;
    fn coefficient(&self) -> T {
        T::zero()
    }
    fn with_coefficient(_: T) -> Self {
        NoShifting
    }
}

/// Fickian shifting δr = −A h² ∇C, with |δr| capped at 0.1 h per step.
#[derive(Clone, Copy, Debug)]
pub struct FickianShifting<T> {
    /// The dimensionless coefficient A. δ⁺-SPH's δr = −C·Ma·(2h)²∇C is A = 4·C·Ma (0.1 at
    /// C = 0.25, Ma = 0.1); the `sph2d` driver defaults to 0.3 (see
    /// `docs/validation.md` for what it does to the Taylor–Green errors).
    pub coefficient: T,
}

impl<T: Real> Shifting<T> for FickianShifting<T> {
    const ON: bool = true;
    fn coefficient(&self) -> T {
        self.coefficient
    }
    fn with_coefficient(coefficient: T) -> Self {
        FickianShifting { coefficient }
    }
}

/// Fickian shifting that respects a free surface: δr = −A h² ∇C as [`FickianShifting`] in
/// the bulk, and (I − n nᵀ) δr, its part along the surface, at a particle whose divergence of
/// position ∇·r_i = −Σ_j V_j r_ij·∇w_ij (ν in a full support) is below `threshold`, n =
/// −∇C/|∇C| the outward normal. Without the projection the shift pushes surface particles
/// outwards, where ∇C points, and the surface expands. The detection and the projection are
/// those of Lind, Xu, Stansby & Rogers (J. Comput. Phys. 231 (2012) 1499–1523, section 3.3:
/// ∇·r < 1.5 in 2D marks the surface).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceShifting<T> {
    /// The dimensionless coefficient A (as [`FickianShifting::coefficient`]).
    pub coefficient: T,
    /// The free-surface threshold of ∇·r (1.5 in 2D in Lind et al.; [`SurfaceShifting::LIND_2D`]).
    pub threshold: T,
}

impl<T: Real> SurfaceShifting<T> {
    /// Lind et al.'s 2D threshold ∇·r < 1.5 (of ν = 2 in a full support).
    pub const LIND_2D: f64 = 1.5;
}

impl<T: Real> Shifting<T> for SurfaceShifting<T> {
    const ON: bool = true;
    const SURFACE: bool = true;
    fn coefficient(&self) -> T {
        self.coefficient
    }
    fn surface_threshold(&self) -> T {
        self.threshold
    }
    fn with_coefficient(coefficient: T) -> Self {
        SurfaceShifting {
            coefficient,
            threshold: T::of(Self::LIND_2D),
        }
    }
}

/// A treatment of the tensile instability: SPH with a kernel whose gradient peaks inside the
/// support is unstable under tension (negative pressure), where particles pair and clump
/// (Swegle, Hicks & Attaway, J. Comput. Phys. 116 (1995) 123–134). A free surface with zero
/// background pressure puts every particle near it under small tensions.
pub trait Tensile: Copy + Send + Sync {
    /// Whether the momentum equation sees max(p, 0) instead of p.
    const ON: bool;
}

/// No treatment: the momentum equation sees the pressure as it is.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoTensileTreatment;

impl Tensile for NoTensileTreatment {
    const ON: bool = false;
}

/// The pressure floor: the momentum equation (both sides of every pair) sees max(p, 0), so no
/// pair attracts, which removes the negative-stiffness mode. The pair terms stay antisymmetric
/// (momentum is conserved); energy is not exactly (the internal energy still counts tension),
/// and the fluid cannot hold tension, which a free-surface flow of water at atmospheric
/// pressure hardly does anyway. A blunter and cheaper relative of Monaghan's artificial stress
/// (J. Comput. Phys. 159 (2000) 290–311); `docs/dam_break.md` measures what it changes.
#[derive(Clone, Copy, Debug, Default)]
pub struct PressureFloor;

impl Tensile for PressureFloor {
    const ON: bool = true;
}

/// The physics a model evolves: its five compile-time components, bundled (the way rstar
/// bundles its tree parameters), so that a model is `Model<F, D, N, T, P>`.
///
/// [`Terms`] implements it for any five components; a downstream crate may implement it for its
/// own bundle.
pub trait Physics<T: Real, const D: usize>: Copy + Send + Sync {
    /// The viscous term.
    type Viscosity: Viscosity<T>;
    /// The thermal-diffusion terms of (4.7).
    type Diffusion: Diffusion<T>;
    /// The body force.
    type Body: BodyForce<T, D>;
    /// Particle regularisation.
    type Shifting: Shifting<T>;
    /// The treatment of the tensile instability.
    type Tensile: Tensile;
    /// The viscous term's parameters.
    fn viscosity(&self) -> &Self::Viscosity;
    /// The thermal diffusion's parameters.
    fn diffusion(&self) -> &Self::Diffusion;
    /// The body force's parameters.
    fn body(&self) -> &Self::Body;
    /// The shifting's parameters.
    fn shifting(&self) -> &Self::Shifting;
}

/// Physics components chosen by type: the usual [`Physics`] bundle. The fifth, the tensile
/// treatment, defaults to none; [`Terms::with_tensile`] sets it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Terms<V, H, B, S, W = NoTensileTreatment> {
    /// Viscous stress.
    pub viscosity: V,
    /// Thermal diffusion.
    pub diffusion: H,
    /// Body force.
    pub body: B,
    /// Particle shifting.
    pub shifting: S,
    /// Tensile-instability treatment.
    pub tensile: W,
}

impl<T, const D: usize, V, H, B, S, W> Physics<T, D> for Terms<V, H, B, S, W>
where
    T: Real,
    V: Viscosity<T>,
    H: Diffusion<T>,
    B: BodyForce<T, D>,
    S: Shifting<T>,
    W: Tensile,
{
    type Viscosity = V;
    type Diffusion = H;
    type Body = B;
    type Shifting = S;
    type Tensile = W;
    fn viscosity(&self) -> &V {
        &self.viscosity
    }
    fn diffusion(&self) -> &H {
        &self.diffusion
    }
    fn body(&self) -> &B {
        &self.body
    }
    fn shifting(&self) -> &S {
        &self.shifting
    }
}

impl<V, H, B, S> Terms<V, H, B, S> {
    /// The bundle of four components, without a tensile treatment.
    pub const fn new(viscosity: V, diffusion: H, body: B, shifting: S) -> Self {
        Terms {
            viscosity,
            diffusion,
            body,
            shifting,
            tensile: NoTensileTreatment,
        }
    }
}

impl<V, H, B, S, W> Terms<V, H, B, S, W> {
    /// The same bundle with the tensile treatment `tensile`.
    pub fn with_tensile<W2: Tensile>(self, tensile: W2) -> Terms<V, H, B, S, W2> {
        Terms {
            viscosity: self.viscosity,
            diffusion: self.diffusion,
            body: self.body,
            shifting: self.shifting,
            tensile,
        }
    }
}

/// Laplacian (Morris) viscosity and Fickian shifting, nothing else: the physics of a periodic
/// viscous flow such as the Taylor–Green vortex, and the default bundle of [`Model`](super::Model).
pub type ShiftedViscous<T> =
    Terms<LaplacianViscosity<T>, NoDiffusion, NoBodyForce, FickianShifting<T>>;

/// Laplacian viscosity alone, on an ordered lattice that needs no shifting.
pub type Viscous<T> = Terms<LaplacianViscosity<T>, NoDiffusion, NoBodyForce, NoShifting>;

/// Laplacian viscosity and a uniform body force: a driven channel (Poiseuille) or a tank
/// under gravity.
pub type Driven<T, const D: usize> =
    Terms<LaplacianViscosity<T>, NoDiffusion, UniformBody<T, D>, NoShifting>;

/// A free-surface flow under gravity (the dam break): Laplacian viscosity as the artificial
/// viscosity, thermal diffusion in the role of δ-SPH's density diffusion, gravity, shifting
/// projected at the surface and the pressure floor.
pub type FreeSurface<T, const D: usize> = Terms<
    LaplacianViscosity<T>,
    ThermalDiffusion<T>,
    UniformBody<T, D>,
    SurfaceShifting<T>,
    PressureFloor,
>;

/// No physics beyond the Euler equations: inviscid, adiabatic, unforced, unshifted (for
/// energy and stability studies).
pub type Euler = Terms<Inviscid, NoDiffusion, NoBodyForce, NoShifting>;
