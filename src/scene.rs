//! Validation scenes in 2D: particle layouts, parameters and analytic solutions.
//!
//! Each scene builds its particles (fluid, and wall particles tagged as walls, enough layers to
//! cover the support radius), its domain and its equation of state; where an analytic solution
//! exists the scene evaluates it. The `sph2d` example drives them; the tests run them short.

use crate::error::Error;
use crate::model::{Eos, ModelParticles, Tag};
use crate::particles::Domain;
use core::f64::consts::PI;
use nalgebra::Vector2;

fn check_resolution(n: usize) -> Result<(), Error> {
    if n < 4 {
        return Err(Error::InvalidParameter {
            name: "resolution",
            value: n as f64,
            requirement: "at least 4 particles per unit length",
        });
    }
    Ok(())
}

/// The Taylor–Green vortex in the periodic unit square:
/// u = U sin 2πx cos 2πy, v = −U cos 2πx sin 2πy, decaying as e^{−8π²νt}.
#[derive(Clone, Copy, Debug)]
pub struct TaylorGreen {
    /// Velocity scale U.
    pub u0: f64,
    /// Reynolds number U L/ν (L = 1).
    pub reynolds: f64,
    /// Reference density.
    pub rho0: f64,
    /// Mach number U/c₀ (0.1: the usual "c₀ ≥ 10 U" rule).
    pub mach: f64,
}

impl Default for TaylorGreen {
    fn default() -> Self {
        TaylorGreen {
            u0: 1.0,
            reynolds: 100.0,
            rho0: 1.0,
            mach: 0.1,
        }
    }
}

impl TaylorGreen {
    /// Kinematic viscosity ν = U/Re.
    pub fn nu(&self) -> f64 {
        self.u0 / self.reynolds
    }
    /// Decay rate b = −8π²ν of the velocity.
    pub fn decay(&self) -> f64 {
        -8.0 * PI * PI * self.nu()
    }
    /// Equation of state (no background pressure).
    pub fn eos(&self) -> Eos<f64> {
        Eos {
            rho0: self.rho0,
            c0: self.u0 / self.mach,
            p_background: 0.0,
        }
    }
    /// The periodic unit square.
    pub fn domain(&self) -> Domain<f64, 2> {
        Domain::unit_periodic()
    }
    /// Exact velocity at `x`, time `t`.
    pub fn velocity(&self, x: &Vector2<f64>, t: f64) -> Vector2<f64> {
        let (s, c) = ((2.0 * PI * x.x).sin(), (2.0 * PI * x.x).cos());
        let (sy, cy) = ((2.0 * PI * x.y).sin(), (2.0 * PI * x.y).cos());
        Vector2::new(s * cy, -c * sy) * (self.u0 * (self.decay() * t).exp())
    }
    /// Exact pressure at `x`, time `t`.
    pub fn pressure(&self, x: &Vector2<f64>, t: f64) -> f64 {
        self.rho0 * self.u0 * self.u0 / 4.0
            * ((4.0 * PI * x.x).cos() + (4.0 * PI * x.y).cos())
            * (2.0 * self.decay() * t).exp()
    }
    /// Kinetic energy at t relative to t = 0: e^{2bt} = e^{−16π²νt}.
    pub fn energy_ratio(&self, t: f64) -> f64 {
        (2.0 * self.decay() * t).exp()
    }
    /// Velocity errors of the fluid particles against the exact solution at time `t`.
    pub fn errors(&self, t: f64, particles: &ModelParticles<f64, 2>) -> TaylorGreenErrors {
        let (mut l2, mut norm, mut linf, mut umax, mut l1, mut l1n) =
            (0.0, 0.0, 0.0f64, 0.0f64, 0.0, 0.0);
        for (x, u) in fluid(particles) {
            let ex = self.velocity(x, t);
            let e = (u - ex).norm();
            l2 += e * e;
            norm += ex.norm_squared();
            linf = linf.max(e);
            umax = umax.max(u.norm());
            l1 += (u.norm() - ex.norm()).abs();
            l1n += ex.norm();
        }
        let amp = self.u0 * (self.decay() * t).exp();
        TaylorGreenErrors {
            l2: (l2 / norm.max(f64::MIN_POSITIVE)).sqrt(),
            linf: linf / amp,
            decay_amplitude: (umax - amp).abs() / amp,
            l1_speed: l1 / l1n.max(f64::MIN_POSITIVE),
        }
    }
    /// `n × n` particles on a regular lattice, with the exact fields at t = 0.
    pub fn particles(&self, n: usize) -> Result<ModelParticles<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = 1.0 / n as f64;
        let eos = self.eos();
        let mut p = ModelParticles::<f64, 2>::default();
        for k in 0..n * n {
            let x = Vector2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx;
            let pr = self.pressure(&x, 0.0);
            let rho = eos.density(pr);
            p.push(x, self.velocity(&x, 0.0), rho * dx * dx, rho, pr)?;
        }
        Ok(p)
    }
}

/// The fluid particles' (position, velocity).
fn fluid(p: &ModelParticles<f64, 2>) -> impl Iterator<Item = (&Vector2<f64>, &Vector2<f64>)> + '_ {
    p.x()
        .iter()
        .zip(p.u())
        .zip(p.extra())
        .filter(|(_, t)| !t.wall)
        .map(|(xu, _)| xu)
}

/// Taylor–Green velocity errors, the metrics SPH codes report for this case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaylorGreenErrors {
    /// ‖u − u_exact‖₂ / ‖u_exact‖₂ over the particles.
    pub l2: f64,
    /// max |u − u_exact| / (U e^{bt}).
    pub linf: f64,
    /// Decay-amplitude error |max|u| − U e^{bt}| / (U e^{bt}).
    pub decay_amplitude: f64,
    /// L1 speed error mean(| |u| − |u_exact| |) / mean(|u_exact|).
    pub l1_speed: f64,
}

/// Poiseuille profile errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileErrors {
    /// RMS of u_x − u_exact over the fluid particles, relative to the steady peak u_max.
    pub l2: f64,
    /// max |u_x − u_exact| / u_max.
    pub linf: f64,
    /// Mean u_x of the particles within one spacing of the centreline.
    pub centre: f64,
    /// Exact centreline velocity.
    pub centre_exact: f64,
}

/// Plane Poiseuille flow between walls at y = 0 and y = L, driven by a body force F along x,
/// started from rest (Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214–226: L = 10⁻³ m,
/// ν = 10⁻⁶ m²/s, ρ = 10³ kg/m³, F = 2·10⁻⁴ m/s²). Periodic along x.
#[derive(Clone, Copy, Debug)]
pub struct Poiseuille {
    /// Channel width L.
    pub width: f64,
    /// Kinematic viscosity ν.
    pub nu: f64,
    /// Density.
    pub rho0: f64,
    /// Driving body force per unit mass F.
    pub force: f64,
    /// Mach number of the steady peak velocity.
    pub mach: f64,
}

impl Default for Poiseuille {
    fn default() -> Self {
        Poiseuille {
            width: 1e-3,
            nu: 1e-6,
            rho0: 1e3,
            force: 2e-4,
            mach: 0.1,
        }
    }
}

impl Poiseuille {
    /// Steady centreline velocity F L²/(8ν).
    pub fn u_max(&self) -> f64 {
        self.force * self.width * self.width / (8.0 * self.nu)
    }
    /// Equation of state.
    pub fn eos(&self) -> Eos<f64> {
        Eos {
            rho0: self.rho0,
            c0: self.u_max() / self.mach,
            p_background: 0.0,
        }
    }
    /// Particle columns of the periodic channel section: half the width, or enough for the
    /// periodic axis to hold the support (with margin) at wide kernels.
    pub fn columns(n: usize, layers: usize) -> usize {
        (n / 2).max(3 * layers)
    }
    /// Length of the periodic channel section.
    pub fn length(&self, n: usize, layers: usize) -> f64 {
        Self::columns(n, layers) as f64 * self.width / n as f64
    }
    /// Wall layers needed for a support radius of `radius_over_dx` particle spacings.
    pub fn layers(radius_over_dx: f64) -> usize {
        radius_over_dx.ceil() as usize + 1
    }
    /// Domain: periodic along x, walls included along y.
    pub fn domain(&self, n: usize, layers: usize) -> Result<Domain<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = self.width / n as f64;
        let t = layers as f64 * dx;
        Domain::new(
            [0.0, -t],
            [self.length(n, layers), self.width + t],
            [true, false],
        )
    }
    /// The analytic series solution u_x(y, t) (40 terms: error below 1e-6 of u_max for t > 0).
    pub fn velocity(&self, y: f64, t: f64) -> f64 {
        let (l, nu, f) = (self.width, self.nu, self.force);
        let mut u = f / (2.0 * nu) * y * (l - y);
        for k in 0..40 {
            let m = (2 * k + 1) as f64;
            u -= 4.0 * f * l * l / (nu * PI.powi(3) * m.powi(3))
                * (PI * y * m / l).sin()
                * (-m * m * PI * PI * nu * t / (l * l)).exp();
        }
        u
    }
    /// Profile errors of the fluid particles at time `t`, `n` particles across the channel.
    pub fn errors(&self, n: usize, t: f64, particles: &ModelParticles<f64, 2>) -> ProfileErrors {
        let (mut l2, mut linf, mut count) = (0.0, 0.0f64, 0usize);
        let (mut centre, mut cn) = (0.0, 0usize);
        let dy = self.width / n.max(1) as f64;
        for (x, u) in fluid(particles) {
            let e = u.x - self.velocity(x.y, t);
            l2 += e * e;
            linf = linf.max(e.abs());
            count += 1;
            if (x.y - 0.5 * self.width).abs() < dy {
                centre += u.x;
                cn += 1;
            }
        }
        let umax = self.u_max();
        ProfileErrors {
            l2: (l2 / count.max(1) as f64).sqrt() / umax,
            linf: linf / umax,
            centre: centre / cn.max(1) as f64,
            centre_exact: self.velocity(0.5 * self.width, t),
        }
    }
    /// `n` particles across the channel, `layers` wall layers on each side.
    pub fn particles(&self, n: usize, layers: usize) -> Result<ModelParticles<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = self.width / n as f64;
        let nx = Self::columns(n, layers);
        let mut p = ModelParticles::<f64, 2>::default();
        let m = self.rho0 * dx * dx;
        for iy in 0..n + 2 * layers {
            let y = (iy as f64 - layers as f64 + 0.5) * dx;
            let wall = iy < layers || iy >= n + layers;
            for ix in 0..nx {
                let x = Vector2::new((ix as f64 + 0.5) * dx, y);
                p.push_with(
                    x,
                    Vector2::zeros(),
                    m,
                    self.rho0,
                    0.0,
                    Tag {
                        wall,
                        wall_velocity: Vector2::zeros(),
                    },
                )?;
            }
        }
        Ok(p)
    }
}

/// The lid-driven cavity: the unit square, no-slip walls, the lid y = 1 moving at U along x.
#[derive(Clone, Copy, Debug)]
pub struct Cavity {
    /// Lid velocity U.
    pub lid: f64,
    /// Reynolds number U/ν.
    pub reynolds: f64,
    /// Density.
    pub rho0: f64,
    /// Mach number U/c₀.
    pub mach: f64,
}

impl Default for Cavity {
    fn default() -> Self {
        Cavity {
            lid: 1.0,
            reynolds: 100.0,
            rho0: 1.0,
            mach: 0.1,
        }
    }
}

/// Ghia, Ghia & Shin (J. Comput. Phys. 48 (1982) 387–411), Re = 100: u on the vertical
/// centreline x = ½, as (y, u/U).
pub const GHIA_U_RE100: [(f64, f64); 17] = [
    (0.0000, 0.00000),
    (0.0547, -0.03717),
    (0.0625, -0.04192),
    (0.0703, -0.04775),
    (0.1016, -0.06434),
    (0.1719, -0.10150),
    (0.2813, -0.15662),
    (0.4531, -0.21090),
    (0.5000, -0.20581),
    (0.6172, -0.13641),
    (0.7344, 0.00332),
    (0.8516, 0.23151),
    (0.9531, 0.68717),
    (0.9609, 0.73722),
    (0.9688, 0.78871),
    (0.9766, 0.84123),
    (1.0000, 1.00000),
];

/// Ghia, Ghia & Shin (1982), Re = 100: v on the horizontal centreline y = ½, as (x, v/U).
pub const GHIA_V_RE100: [(f64, f64); 17] = [
    (0.0000, 0.00000),
    (0.0625, 0.09233),
    (0.0703, 0.10091),
    (0.0781, 0.10890),
    (0.0938, 0.12317),
    (0.1563, 0.16077),
    (0.2266, 0.17507),
    (0.2344, 0.17527),
    (0.5000, 0.05454),
    (0.8047, -0.24533),
    (0.8594, -0.22445),
    (0.9063, -0.16914),
    (0.9453, -0.10313),
    (0.9531, -0.08864),
    (0.9609, -0.07391),
    (0.9688, -0.05906),
    (1.0000, 0.00000),
];

impl Cavity {
    /// Kinematic viscosity.
    pub fn nu(&self) -> f64 {
        self.lid / self.reynolds
    }
    /// Equation of state.
    pub fn eos(&self) -> Eos<f64> {
        Eos {
            rho0: self.rho0,
            c0: self.lid / self.mach,
            p_background: 0.0,
        }
    }
    /// The box including `layers` wall layers of spacing 1/n.
    pub fn domain(&self, n: usize, layers: usize) -> Result<Domain<f64, 2>, Error> {
        check_resolution(n)?;
        let t = layers as f64 / n as f64;
        Domain::new([-t, -t], [1.0 + t, 1.0 + t], [false, false])
    }
    /// `n × n` fluid particles and `layers` wall layers (the top ones moving with the lid).
    pub fn particles(&self, n: usize, layers: usize) -> Result<ModelParticles<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = 1.0 / n as f64;
        let m = self.rho0 * dx * dx;
        let mut p = ModelParticles::<f64, 2>::default();
        let total = n + 2 * layers;
        for (ix, iy) in (0..total * total).map(|k| (k % total, k / total)) {
            let x = Vector2::new(
                (ix as f64 - layers as f64 + 0.5) * dx,
                (iy as f64 - layers as f64 + 0.5) * dx,
            );
            let inside = |i: usize| i >= layers && i < n + layers;
            let wall = !(inside(ix) && inside(iy));
            // The lid: wall particles above the cavity (corners included).
            let lid = wall && iy >= n + layers;
            let wall_velocity = if lid {
                Vector2::new(self.lid, 0.0)
            } else {
                Vector2::zeros()
            };
            p.push_with(
                x,
                Vector2::zeros(),
                m,
                self.rho0,
                0.0,
                Tag {
                    wall,
                    wall_velocity,
                },
            )?;
        }
        Ok(p)
    }
}
