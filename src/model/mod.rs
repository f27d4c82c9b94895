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
//! [`Terms`]; a term that is off costs no pass over the neighbours, and over growable storage
//! no memory (over a fixed [`Capacity`](crate::particles::Capacity) every scratch column keeps
//! its compile-time capacity, used or not).
//!
//! **Walls** are fixed particles tagged in [`Tag`], treated with the generalised wall boundary
//! condition of Adami, Hu & Adams (J. Comput. Phys. 231 (2012) 7057–7075): before every
//! evaluation each wall particle takes the Shepard-interpolated pressure of the fluid around it
//! plus the hydrostatic correction (b − a_w)·Σ ρ_f r_wf w_wf / Σ w_wf, the density of that
//! pressure, and the velocity 2u_wall − ũ (no-slip; u_wall is the wall's own tangential
//! velocity, so a moving lid is a wall with u_wall ≠ 0). A free-slip wall ([`Tag::slip`])
//! exerts no viscous force, and the FIT sees its velocity with only the normal part mirrored.
//!
//! **Free surfaces** need no boundary condition: the fluid ends where its particles do, with
//! zero background pressure. What the operators do there, where the support is truncated, and
//! which optional terms help ([`SurfaceShifting`], [`PressureFloor`], the difference FIT, the
//! [`AdjointSurfaceOnW`], [`AdjointSurfaceCorrected`] and [`ConsistentSurface`] schemes) is
//! measured in `docs/dam_break.md`; the bundle [`FreeSurface`] names the terms of a dam break.
//!
//! **Time integration** is second-order position Verlet with a midpoint evaluation:
//! y* = yⁿ + Δt/2 f(yⁿ); uⁿ⁺¹ = uⁿ + Δt a(y*), ρ and p likewise, xⁿ⁺¹ = xⁿ + Δt(uⁿ + uⁿ⁺¹)/2
//! (symplectic for the mechanics; the explicit midpoint rule is not, and amplifies the acoustic
//! modes), one neighbour rebuild per step at a radius enlarged by a skin (a cell list, whose
//! candidates every pass of the step replays from a [`VerletList`](crate::VerletList)), and
//! Δt = min(C h/(c₀ + |u|max), 2/(Λν), z/(Λγα), 0.25 √(h/|b|)), C the CFL number, Λ the
//! dissipative sums' spectral radius per unit diffusivity and z = 2 or 4 by the integrator
//! ([`Model::time_step_limits`]). A step is refused as unstable when a fluid particle gets a
//! non-finite value, a density outside [`Params::density_band`], a speed above
//! [`Params::max_mach`] c₀ or a position outside a non-periodic domain.
//!
//! **What it delivers** is measured in `docs/validation.md` (the Taylor–Green vortex at
//! several resolutions, SPH-i at every order beside textbook SPH).
//!
//! **Textbook SPH** ([`Params::textbook`], order 0 only; the alias [`Wcsph`]) skips the FIT:
//! the filtered fields are the particle's own, which gives standard weakly compressible SPH with
//! the same filter.
//!
//! ```
//! use sphi::WendlandC6;
//! use sphi::model::{Eos, FickianShifting, LaplacianViscosity, Params, ShiftedViscous, SphI, Terms};
//! use sphi::scene::TaylorGreen;
//!
//! let tg = TaylorGreen::default();
//! let physics: ShiftedViscous<f64> = Terms::new(
//!     LaplacianViscosity { mu: tg.nu() * tg.rho0 },
//!     Default::default(),
//!     Default::default(),
//!     FickianShifting { coefficient: 0.3 },
//! );
//! let h = 3.0 / 16.0;
//! let mut model = SphI::<WendlandC6, 2, 1, f64>::new(
//!     h, tg.eos(), physics, Params::default(), tg.domain(), sphi::Par::Seq,
//! )?;
//! let mut p = tg.particles(16)?;
//! let dt = model.dt(&p)?;
//! model.step(&mut p, dt)?;
//! assert_eq!(model.steps(), 1);
//! # let _: Eos<f64> = tg.eos();
//! # Ok::<(), sphi::Error>(())
//! ```

pub mod halo;
pub mod remesh;
pub mod scheme;
mod stepper;
mod stepping;
pub mod terms;

pub use halo::{Halo, NoHalo};
pub use remesh::{
    AtWalls, Lambda42, Lattice, M4, M4Prime, NodeDensity, RemeshKernel, remesh, remesh_at_walls,
    remesh_bounded, remesh_nodes, remesh_with,
};
pub use scheme::{
    Adjoint, AdjointOnW, AdjointSurfaceCorrected, AdjointSurfaceOnW, AdmRelaxation,
    ConsistentSurface, CorrectedSurface, DissipationOnW, NoRelaxation, Operators, Paper,
    PlainSurface, Relaxation, Scheme, Surface, SurfaceOnW,
};
pub use stepper::{Diagnostics, MAX_CFL, Model, Rates, SphI, TimeStepLimits, Wcsph};
pub use stepping::Stepper;
pub use terms::{
    BarotropicDiffusion, BodyForce, Diffusion, Driven, Euler, FickianShifting, FreeSurface,
    HydrostaticDiffusion, Inviscid, LaplacianViscosity, Newtonian, NoBodyForce, NoDiffusion,
    NoShifting, NoTensileTreatment, Physics, PressureFloor, ShiftedViscous, Shifting,
    SurfaceShifting, Tensile, Terms, ThermalDiffusion, UniformBody, Viscosity, Viscous,
};

use crate::error::Error;
use crate::math::real::Real;
use crate::ops::FitForm;
use crate::particles::{DefaultStore, Particles};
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
        let eos = Eos {
            rho0,
            c0,
            p_background,
        };
        eos.check()?;
        Ok(eos)
    }

    /// The constructor's checks, for an equation of state written as a struct literal
    /// ([`Model::new`](crate::model::Model::new) makes them too): ρ₀ and c₀ finite and positive,
    /// p_b finite.
    pub fn check(&self) -> Result<(), Error> {
        let Eos {
            rho0,
            c0,
            p_background,
        } = *self;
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
        Ok(())
    }

    /// p(ρ).
    pub fn pressure(&self, rho: T) -> T {
        self.p_background + self.c0 * self.c0 * (rho - self.rho0)
    }

    /// ρ(p).
    pub fn density(&self, p: T) -> T {
        self.rho0 + (p - self.p_background) / (self.c0 * self.c0)
    }

    /// `rho` and `p` of a dynamic wall under [`Params::wall_cap`] κ, with `p_fluid` Adami's
    /// extrapolation: ρ into [ρ*, ρ* + κ (ρ_A − ρ*)⁺] (ρ* = ρ(0), ρ_A = ρ(p_fluid)), p moved by
    /// c₀² times ρ's change. The interval holds ρ*, so ρ moves towards ρ* and never past it.
    pub(crate) fn cap_wall(&self, kappa: T, p_fluid: T, rho: &mut T, p: &mut T) {
        let star = self.density(T::zero());
        let high = star + (self.density(p_fluid) - star).max(T::zero()) * kappa;
        let capped = rho.max(star).min(high);
        if capped != *rho {
            *p += self.c0 * self.c0 * (capped - *rho);
            *rho = capped;
        }
    }

    /// The specific internal energy e(ρ) with de = (p/ρ²) dρ and e(ρ₀) = 0:
    /// e = p_b (1/ρ₀ − 1/ρ) + c₀² (ln(ρ/ρ₀) + ρ₀/ρ − 1). The last bracket is evaluated as a
    /// series near ρ₀, where it is ½x² − ⅔x³ + … with x = (ρ − ρ₀)/ρ and cancels badly.
    pub fn internal_energy(&self, rho: T) -> T {
        let x = (rho - self.rho0) / rho; // ρ₀/ρ = 1 − x, ln(ρ/ρ₀) = −ln(1 − x)
        let bracket = if x.abs() < T::of(1e-2) {
            // −ln(1 − x) − x = Σ_{k≥2} x^k/k
            let mut s = T::zero();
            let mut xk = x * x;
            for k in 2..12 {
                s += xk / T::of(k as f64);
                xk *= x;
            }
            s
        } else {
            -(T::one() - x).ln() - x
        };
        self.p_background * x / self.rho0 + self.c0 * self.c0 * bracket
    }
}

/// The per-particle record the model keeps beside the fluid fields.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tag<T: Real, const D: usize> {
    /// Whether the particle is a (fixed) wall particle.
    pub wall: bool,
    /// The wall's own velocity (tangential for a moving lid; zero for a resting wall).
    pub wall_velocity: SVector<T, D>,
    /// A free-slip wall: it exerts no viscous force on the fluid (Adami, Hu & Adams 2012: the
    /// viscous interaction is left out), and in the FIT its velocity mirrors only the normal
    /// component of the fluid's, so that the filtered velocity next to it keeps the tangential
    /// flow (the continuity equation sees the full mirror, as for a no-slip wall).
    pub slip: bool,
}

impl<T: Real, const D: usize> Default for Tag<T, D> {
    fn default() -> Self {
        Tag {
            wall: false,
            wall_velocity: SVector::zeros(),
            slip: false,
        }
    }
}

/// A particle set for the model: fluid and wall particles, tagged, in the store `S` (the
/// [`ModelStore::Particles`](crate::particles::ModelStore::Particles) of the model that steps
/// it).
pub type ModelParticles<T, const D: usize, S = DefaultStore> = Particles<T, D, S, Tag<T, D>>;

/// The time integrator of [`Model::step`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// Position Verlet for (x, u) with a midpoint evaluation for u, ρ and p: two evaluations per
    /// step. For the acoustic pair (ρ or p, u) this is the explicit midpoint rule, which
    /// amplifies an undamped oscillation by √(1 + (ωΔt)⁴/4) per step: the viscous and
    /// regularising terms must damp the acoustic modes faster than that (`docs/diagnosis.md`
    /// measures where they do not).
    #[default]
    Midpoint,
    /// Störmer–Verlet with (x, ρ, p) as positions and u as momentum: half a drift of (x, ρ, p)
    /// with the rates at the start, a kick of u with the rates there, half a drift with the
    /// rates at the new (x, u). Symplectic for the acoustic pair (no amplification for
    /// ωΔt < 2), second order; three evaluations per step.
    Symplectic,
}

/// How wall particles enter the pressure terms of [`Model`]: the continuity equation, the FIT
/// and the momentum equation. Both take the walls' pressure and density by Adami, Hu & Adams
/// (2012)'s extrapolation from the fluid, and the viscous term's u_i − u_j sees the mirrored
/// velocity 2u_wall − ū either way (its ũ_i − ũ_j the wall's filtered velocity, which is the
/// wall's own with [`Walls::Adjoint`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Walls {
    /// The continuity equation sees the mirrored velocity (the FIT too, with only its normal
    /// part mirrored at a free-slip wall), and each wall particle's p/ρ pushes the fluid through
    /// the second term of the adjoint momentum. The mirror depends on the fluid's velocities and
    /// the walls have no energy, so these pair terms are not the adjoint of each other: the
    /// walls do work on the fluid that nothing accounts for, and at n ≥ 1 enough of it to feed
    /// an instability (`docs/dam_break.md`, section 6).
    #[default]
    Mirrored,
    /// The walls' own velocity in the continuity equation and the FIT, and no term of theirs in
    /// the adjoint momentum: the fluid is pushed off a wall by its own pressure (the first
    /// term, which still sums over the wall particles), the compression it makes against the
    /// wall is what raises that pressure, and the pair terms with walls are the exact negative
    /// adjoint of the continuity equation's. The adjoint scheme then conserves K + Σ m e(ρ) with
    /// walls as it does without (to the integrator's order, where nothing dissipates). The
    /// walls' velocity in the FIT makes it drag the filtered velocity beside a free-slip wall
    /// towards the wall's, as the full mirror would. Requires the adjoint scheme.
    Adjoint,
    /// Dynamic boundary particles (Crespo, Gómez-Gesteira & Dalrymple 2007): each wall
    /// particle is a fluid particle whose velocity is prescribed. Its own velocity is its u in
    /// the continuity equation and the FIT (its ũ is the FIT over its neighbours, as a fluid
    /// particle's), its density and pressure are its own, evolved by its own continuity
    /// equation (a resting wall is compressed by the fluid that moves towards it), and its p/ρ
    /// and Q push the fluid as a fluid particle's do. The pair terms with walls are then the
    /// negative adjoint of the continuity equation's with the walls' internal energy in the
    /// balance: K + Σ m e(ρ) over fluid *and* walls is conserved ([`Model::diagnostics`] counts
    /// the walls' e(ρ) in its internal energy), and the second sum of the adjoint momentum is
    /// whole at a wall, which [`Walls::Adjoint`] cuts. Start the walls' ρ and p from the fluid
    /// ([`Model::start_walls`]) or the scene's own values. A wall's own rates carry no
    /// diffusion ([`Diffusion`]); the fluid's diffusion sees the walls as neighbours. Requires
    /// the adjoint scheme.
    Dynamic,
}

/// Run-time parameters of the stepper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<T> {
    /// CFL number C of the acoustic limit (0 < C ≤ 1; 0.25 is safe).
    pub cfl: T,
    /// Textbook weakly compressible SPH: skip the FIT (requires order 0).
    pub textbook: bool,
    /// Form of the FIT.
    pub fit_form: FitForm,
    /// Sane density band (ρ_min/ρ₀, ρ_max/ρ₀): a step leaving it is reported as unstable.
    pub density_band: (T, T),
    /// Largest sane Mach number |u|/c₀: a step that exceeds it is reported as unstable. A
    /// weakly compressible run is meant to stay near Ma = 0.1 (c₀ ≥ 10 U), and its density
    /// error grows like Ma², so a particle at Ma 0.5 means the flow has run away even when
    /// the density is still in its band.
    pub max_mach: T,
    /// The time integrator.
    pub integrator: Integrator,
    /// Keep a step's neighbour lists for the next steps while no particle has moved more than
    /// a quarter of their skin (a step whose moves they do not cover is rerun with fresh
    /// lists). Off by default: it saves 13 % of the instructions of a textbook Taylor–Green
    /// run (`docs/bench-steps.md`), but the particles stay in the order of the last build, so
    /// the sums add the same terms in another order, and a run that disorders its particles
    /// amplifies that round-off (the textbook vortex's L2 error moved by 3–5 % by t = 2).
    /// Remeshed runs, which rebuild on their lattice anyway, are unchanged to the bit.
    pub reuse_neighbours: bool,
    /// How the walls enter the pressure terms.
    pub walls: Walls,
    /// Bounds on a [`Walls::Dynamic`] wall's density after every update of its ρ and p: with
    /// `Some(κ)` (κ ≥ 1) ρ is kept in [ρ*, ρ* + κ (ρ_A − ρ*)⁺], where ρ* is the density of zero
    /// pressure and ρ_A that of Adami's extrapolation from the fluid beside the wall (computed
    /// at every evaluation anyway), and p moves with it by c₀². A wall then holds no tension
    /// (DualSPHysics clamps its boundary particles' density at ρ₀ for the same reason), and
    /// no more than κ times the pressure of the fluid it supports: the impact of a surge or
    /// the weight of water that has left no longer stays in it. Each bound moves ρ towards ρ*
    /// without crossing it, so it can only lower the wall's e(ρ): the energy balance of the
    /// pairing stays exact and the bounds only dissipate. `None` (the default) leaves the
    /// walls to their own continuity equation. Refused unless the walls are dynamic.
    /// `docs/dam_break.md` (section 7) measures it.
    pub wall_cap: Option<T>,
}

impl<T: Real> Params<T> {
    /// The defaults with the FIT skipped: textbook weakly compressible SPH (order 0 only).
    pub fn textbook() -> Self {
        Params {
            textbook: true,
            ..Params::default()
        }
    }
}

impl<T: Real> Default for Params<T> {
    fn default() -> Self {
        Params {
            cfl: T::of(0.25),
            textbook: false,
            fit_form: FitForm::Direct,
            density_band: (T::of(0.5), T::of(2.0)),
            max_mach: T::of(0.5),
            integrator: Integrator::Midpoint,
            reuse_neighbours: false,
            walls: Walls::Mirrored,
            wall_cap: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Eos;

    /// The cap against its definition, on a grid of wall states, fluid pressures and κ, with a
    /// background pressure so that ρ* differs from ρ₀: ρ ends in [ρ*, ρ* + κ (ρ_A − ρ*)⁺], is
    /// left alone (to the bit) inside it, p moves by c₀² Δρ, ρ moves towards ρ* and never past
    /// it, and e(ρ) by its closed form (`Eos::internal_energy`) never rises.
    #[test]
    fn the_wall_cap_keeps_its_interval_and_only_lowers_the_internal_energy() {
        let eos = Eos::new(1000.0, 20.0, 800.0).unwrap();
        let star = eos.density(0.0);
        let c2 = eos.c0 * eos.c0;
        for a in 0..=40 {
            let rho = star * (0.96 + 0.002 * a as f64);
            for b in 0..=20 {
                let p_fluid = -4e4 + 6e3 * b as f64;
                for kappa in [1.0, 1.5, 4.0] {
                    let p = eos.pressure(rho) + 3.0; // a wall whose p has drifted from p(ρ)
                    let (mut r, mut q) = (rho, p);
                    eos.cap_wall(kappa, p_fluid, &mut r, &mut q);
                    let high = star + kappa * (eos.density(p_fluid) - star).max(0.0);
                    let inside = rho >= star && rho <= high;
                    if inside {
                        assert_eq!((r, q), (rho, p), "ρ {rho}, p_A {p_fluid}, κ {kappa}");
                        continue;
                    }
                    assert!(r >= star && r <= high * (1.0 + 1e-15), "{r} outside");
                    assert!(((q - p) - c2 * (r - rho)).abs() <= 1e-9 * p.abs().max(1.0));
                    // Towards ρ*, never past it.
                    assert!((r - star).abs() < (rho - star).abs() + 1e-12);
                    assert!((r - star) * (rho - star) >= 0.0);
                    let (e0, e1) = (eos.internal_energy(rho), eos.internal_energy(r));
                    assert!(e1 <= e0 + 1e-12 * e0.abs(), "e {e0} → {e1}");
                }
            }
        }
    }
}
