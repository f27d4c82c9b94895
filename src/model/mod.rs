//! The SPH-i model (4.6)–(4.9) as a time stepper.
//!
//! ```text
//! dρ/dt = −ρ D(u|φ)                                              (4.6)
//! κ_s dp/dt = −D(u|φ) + γα L(κ_s, p|φ) − α L(1/ρ, ρ|φ)           (4.7)
//! ρ du/dt = −G(p|φ) + D(σ|φ) + ρ b                               (4.8)
//! dr/dt = u                                                      (4.9)
//! ```
//!
//! with the weakly compressible equation of state p = p_b + c₀²(ρ − ρ₀), κ_s = 1/(ρc₀²),
//! σ the Newtonian deviatoric stress of the de-filtered velocity gradient (or the viscous term
//! in Laplacian form, see [`Viscosity`]), and the filtered
//! fields from the FIT at every stage. Which terms a scene has is fixed at compile time by
//! [`Terms`]; a term that is off costs no memory and no pass over the neighbours.
//!
//! **Walls** are fixed particles tagged in [`Tag`], treated with the generalised wall boundary
//! condition of Adami, Hu & Adams (J. Comput. Phys. 231 (2012) 7057–7075): before every
//! evaluation each wall particle takes the Shepard-interpolated pressure of the fluid around it
//! plus the hydrostatic correction (b − a_w)·Σ ρ_f r_wf w_wf / Σ w_wf, the density of that
//! pressure, and the velocity 2u_wall − ũ (no-slip; u_wall is the wall's own tangential
//! velocity, so a moving lid is a wall with u_wall ≠ 0).
//!
//! **Time integration** is second-order position Verlet with a midpoint evaluation:
//! y* = yⁿ + Δt/2 f(yⁿ); uⁿ⁺¹ = uⁿ + Δt a(y*), ρ and p likewise, xⁿ⁺¹ = xⁿ + Δt(uⁿ + uⁿ⁺¹)/2
//! (symplectic for the mechanics; the explicit midpoint rule is not, and amplifies the acoustic
//! modes), one neighbour rebuild per step at a radius enlarged by a skin, and
//! Δt = min(C h/(c₀ + |u|max), 0.125 h²/ν, 0.125 h²/((1 + γ)α), 0.25 √(h/|b|)), C the CFL
//! number. A step is refused as unstable when a fluid particle gets a non-finite value, a
//! density outside [`Params::density_band`], a speed above [`Params::max_mach`] c₀ or a
//! position outside a non-periodic domain.
//!
//! **What it delivers**: `docs/validation.md` (Taylor–Green, N = 20–80): with particle
//! shifting, textbook SPH converges to L2 = 1.1e-2 at N = 80 (h/Δx = 3), SPH-i n = 1 reaches
//! 1.2e-1, n = 3 runs away. The orders' static accuracy does not survive particle disorder.
//!
//! **Textbook SPH** ([`Params::textbook`], order 0 only) skips the FIT: the filtered fields are
//! the particle's own, which gives standard weakly compressible SPH with the same filter.

mod stepper;
pub mod terms;

pub use stepper::{Diagnostics, Model};
pub use terms::{
    BodyForce, Diffusion, FickianShifting, Inviscid, LaplacianViscosity, Newtonian, NoBodyForce,
    NoDiffusion, NoShifting, Shifting, Terms, ThermalDiffusion, UniformBody, Viscosity,
};

use crate::error::Error;
use crate::real::Real;
use crate::store::Heap;
use nalgebra::SVector;

/// Weakly compressible equation of state p = p_b + c₀²(ρ − ρ₀).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eos<T> {
    /// Reference density ρ₀.
    pub rho0: T,
    /// Artificial sound speed c₀ (at least ten times the flow's velocity scale).
    pub c0: T,
    /// Background pressure p_b.
    pub p_background: T,
}

impl<T: Real> Eos<T> {
    /// Checked constructor.
    pub fn new(rho0: T, c0: T, p_background: T) -> Result<Self, Error> {
        for (name, v) in [("rho0", rho0), ("c0", c0)] {
            if !(v.is_finite() && v > T::zero()) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v.as_f64(),
                    requirement: "finite and positive",
                });
            }
        }
        if !p_background.is_finite() {
            return Err(Error::InvalidParameter {
                name: "p_background",
                value: p_background.as_f64(),
                requirement: "finite",
            });
        }
        Ok(Eos {
            rho0,
            c0,
            p_background,
        })
    }

    /// p(ρ).
    pub fn pressure(&self, rho: T) -> T {
        self.p_background + self.c0 * self.c0 * (rho - self.rho0)
    }

    /// ρ(p).
    pub fn density(&self, p: T) -> T {
        self.rho0 + (p - self.p_background) / (self.c0 * self.c0)
    }
}

/// The per-particle record the model keeps beside the fluid fields.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tag<T: Real, const D: usize> {
    /// Whether the particle is a (fixed) wall particle.
    pub wall: bool,
    /// The wall's own velocity (tangential for a moving lid; zero for a resting wall).
    pub wall_velocity: SVector<T, D>,
}

impl<T: Real, const D: usize> Default for Tag<T, D> {
    fn default() -> Self {
        Tag {
            wall: false,
            wall_velocity: SVector::zeros(),
        }
    }
}

/// A particle set for the model: fluid and wall particles, tagged.
pub type ModelParticles<T, const D: usize> = crate::particles::Particles<T, D, Heap, Tag<T, D>>;

/// Run-time parameters of the stepper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<T> {
    /// CFL number C of the acoustic limit (0 < C ≤ 1; 0.25 is safe).
    pub cfl: T,
    /// Textbook weakly compressible SPH: skip the FIT (requires order 0).
    pub textbook: bool,
    /// Form of the FIT.
    pub fit_form: crate::ops::FitForm,
    /// Sane density band (ρ_min/ρ₀, ρ_max/ρ₀): a step leaving it is reported as unstable.
    pub density_band: (T, T),
    /// Largest sane Mach number |u|/c₀: a step that exceeds it is reported as unstable. A
    /// weakly compressible run is meant to stay near Ma = 0.1 (c₀ ≥ 10 U), and its density
    /// error grows like Ma², so a particle at Ma 0.5 means the flow has run away even when
    /// the density is still in its band.
    pub max_mach: T,
}

impl<T: Real> Default for Params<T> {
    fn default() -> Self {
        Params {
            cfl: T::of(0.25),
            textbook: false,
            fit_form: crate::ops::FitForm::Direct,
            density_band: (T::of(0.5), T::of(2.0)),
            max_mach: T::of(0.5),
        }
    }
}
