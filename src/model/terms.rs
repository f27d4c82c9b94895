//! Physics components of a scene, chosen at compile time.
//!
//! Each component is a trait with an associated `const ON: bool` and two implementations:
//! a zero-sized "off" type and a parameterised "on" type. The stepper branches on `ON`, which
//! is a constant, so a component that is off costs nothing: its storage is never allocated,
//! its neighbour passes and its pair terms are removed by the compiler.

use crate::real::Real;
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
}

/// No viscous stress.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inviscid;

impl<T: Real> Viscosity<T> for Inviscid {
    const ON: bool = false;
    fn mu(&self) -> T {
        T::zero()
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
}

/// The thermal-diffusion terms of the pressure equation (4.7): γα L(κ_s, p|φ) − α L(1/ρ, ρ|φ).
pub trait Diffusion<T: Real>: Copy + Send + Sync {
    /// Whether the terms are present.
    const ON: bool;
    /// Thermal diffusivity α.
    fn alpha(&self) -> T;
    /// Adiabatic index γ.
    fn gamma(&self) -> T;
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
}

/// Thermal diffusion with diffusivity `alpha` and adiabatic index `gamma`.
///
/// With the weakly compressible κ_s = 1/(ρc₀²) these terms diffuse pressure and density
/// noise, in the spirit of δ-SPH or EDAC pressure diffusion.
#[derive(Clone, Copy, Debug)]
pub struct ThermalDiffusion<T> {
    /// Thermal diffusivity α.
    pub alpha: T,
    /// Adiabatic index γ.
    pub gamma: T,
}

impl<T: Real> ThermalDiffusion<T> {
    /// The diffusion whose net effect in (4.7) is δ-SPH's density diffusion δ h c₀ ∇²ρ: with
    /// p = p_b + c₀²(ρ − ρ₀) the two terms combine to (γ − 1)α ∇·(∇ρ/ρ), so α = δ h c₀/(γ − 1).
    /// γ must exceed 1 (at γ = 1 the terms cancel; the model refuses the infinite α).
    pub fn from_delta(delta: T, h: T, c0: T, gamma: T) -> Self {
        ThermalDiffusion {
            alpha: delta * h * c0 / (gamma - T::one()),
            gamma,
        }
    }
}

impl<T: Real> Diffusion<T> for ThermalDiffusion<T> {
    const ON: bool = true;
    fn alpha(&self) -> T {
        self.alpha
    }
    fn gamma(&self) -> T {
        self.gamma
    }
}

/// A body force per unit mass b.
pub trait BodyForce<T: Real, const D: usize>: Copy + Send + Sync {
    /// Whether the term is present.
    const ON: bool;
    /// b.
    fn acceleration(&self) -> SVector<T, D>;
}

/// No body force.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoBodyForce;

impl<T: Real, const D: usize> BodyForce<T, D> for NoBodyForce {
    const ON: bool = false;
    fn acceleration(&self) -> SVector<T, D> {
        SVector::zeros()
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
}

/// Particle regularisation: after each step particles move by δr_i = −A h² ∇C_i, with the
/// concentration gradient ∇C_i = Σ_j V_j ∇w_ij (Fickian shifting, Lind, Xu, Stansby & Rogers,
/// J. Comput. Phys. 231 (2012) 1499–1523; the form with a fixed coefficient follows Sun et al.'s
/// δ⁺-SPH, Comput. Phys. Commun. 224 (2018)). Weakly compressible SPH loses particle order
/// on the Taylor–Green vortex without such a term.
pub trait Shifting<T: Real>: Copy + Send + Sync {
    /// Whether particles are shifted.
    const ON: bool;
    /// The dimensionless coefficient A.
    fn coefficient(&self) -> T;
}

/// No shifting.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoShifting;

impl<T: Real> Shifting<T> for NoShifting {
    const ON: bool = false;
    fn coefficient(&self) -> T {
        T::zero()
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
}

/// The physics a scene models.
#[derive(Clone, Copy, Debug, Default)]
pub struct Terms<V, H, B, S> {
    /// Viscous stress.
    pub viscosity: V,
    /// Thermal diffusion.
    pub diffusion: H,
    /// Body force.
    pub body: B,
    /// Particle shifting.
    pub shifting: S,
}
