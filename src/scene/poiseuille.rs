//! Plane Poiseuille flow started from rest, with its series solution.

// f64 maths through `libm` when there is no `std` (the inherent methods need `std`).
#[cfg(not(feature = "std"))]
use num_traits::Float;

use super::{Sample, Scene, SceneInfo, Setup, Table, check_resolution, finite_row, fluid, grid};
use crate::error::Error;
use crate::model::{Eos, Lattice, ModelParticles, Tag};
use crate::particles::{Domain, layout_size};
use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use core::f64::consts::PI;
use nalgebra::Vector2;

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
    /// Refused when `3 · layers` overflows ([`Error::TooManyParticles`]).
    pub fn columns(n: usize, layers: usize) -> Result<usize, Error> {
        let wide = layout_size("layers", layers as f64, layers.checked_mul(3))?;
        Ok((n / 2).max(wide))
    }
    /// Length of the periodic channel section.
    pub fn length(&self, n: usize, layers: usize) -> Result<f64, Error> {
        Ok(Self::columns(n, layers)? as f64 * self.width / n as f64)
    }
    /// Domain: periodic along x, walls included along y.
    pub fn domain(&self, n: usize, layers: usize) -> Result<Domain<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = self.width / n as f64;
        let t = layers as f64 * dx;
        Domain::new(
            [0.0, -t],
            [self.length(n, layers)?, self.width + t],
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
    /// Profile errors of the fluid particles at time `t ≥ 0`, `n` particles across the channel.
    /// Refused for a negative or non-finite `t` (the series grows without bound there) and with
    /// [`Error::NonFiniteDiagnostic`] for velocities so large that the sums overflow.
    pub fn errors(
        &self,
        n: usize,
        t: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<ProfileErrors, Error> {
        if !(t.is_finite() && t >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "t",
                value: t,
                requirement: "finite and non-negative",
            });
        }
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
        let e = ProfileErrors {
            l2: (l2 / count.max(1) as f64).sqrt() / umax,
            linf: linf / umax,
            centre: centre / cn.max(1) as f64,
            centre_exact: self.velocity(0.5 * self.width, t),
        };
        finite_row(
            Scene::columns(self),
            vec![e.l2, e.linf, e.centre, e.centre_exact],
        )?;
        Ok(e)
    }
    /// `n` particles across the channel, `layers` wall layers on each side.
    pub fn particles(&self, n: usize, layers: usize) -> Result<ModelParticles<f64, 2>, Error> {
        check_resolution(n)?;
        let dx = self.width / n as f64;
        let nx = Self::columns(n, layers)?;
        let mut p = ModelParticles::<f64, 2>::default();
        let m = self.rho0 * dx * dx;
        let rows = layers.checked_mul(2).and_then(|w| w.checked_add(n));
        let rows = layout_size("layers", layers as f64, rows)?;
        grid("resolution", n, rows, nx)?;
        for iy in 0..rows {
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
                        slip: false,
                    },
                )?;
            }
        }
        Ok(p)
    }
}

impl Scene for Poiseuille {
    fn info(&self) -> SceneInfo {
        SceneInfo {
            name: "poiseuille",
            resolution: 20,
            t_end: 1.0,
            remeshed: false,
            shifted: false,
            outputs: 20,
            diffusion: 0.0,
            free_surface: false,
        }
    }

    fn setup(&self, n: usize, layers: usize) -> Result<Setup, Error> {
        Ok(Setup {
            particles: self.particles(n, layers)?,
            domain: self.domain(n, layers)?,
            eos: self.eos(),
            mu: self.nu * self.rho0,
            body: Vector2::new(self.force, 0.0),
            dx: self.width / n as f64,
            lattice: Lattice::in_box(
                self.domain(n, layers)?,
                [0.0, 0.0],
                [self.length(n, layers)?, self.width],
                self.width / n as f64,
            )?,
        })
    }

    fn columns(&self) -> &'static [&'static str] {
        &[
            "l2_profile_error",
            "linf_profile_error",
            "u_centre",
            "u_centre_exact",
        ]
    }

    fn diagnostics(
        &self,
        n: usize,
        now: Sample,
        particles: &ModelParticles<f64, 2>,
        _first: Sample,
        _previous: Option<Sample>,
    ) -> Result<Vec<f64>, Error> {
        let e = self.errors(n, now.time, particles)?;
        Ok(vec![e.l2, e.linf, e.centre, e.centre_exact])
    }

    fn summary(
        &self,
        _sample: Sample,
        last: &[f64],
        _n: usize,
        _layers: usize,
        _h: f64,
        _particles: &ModelParticles<f64, 2>,
    ) -> Result<String, Error> {
        Ok(format!(
            "profile L2 {:.3e}, Linf {:.3e} (of u_max), centre {:.4e} vs {:.4e}",
            last[0], last[1], last[2], last[3]
        ))
    }

    /// `profile.csv`: every fluid particle's (y, u_x) beside the series solution, by y.
    fn tables(
        &self,
        _n: usize,
        _layers: usize,
        _h: f64,
        t: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<Vec<Table>, Error> {
        let mut pts: Vec<(f64, f64)> = fluid(particles).map(|(x, u)| (x.y, u.x)).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(vec![Table {
            file: "profile.csv",
            header: &["y", "u_sph", "u_exact"],
            plot: (0, &[1, 2]),
            references: Vec::new(),
            rows: pts
                .into_iter()
                .map(|(y, u)| vec![y, u, self.velocity(y, t)])
                .collect(),
        }])
    }
}
