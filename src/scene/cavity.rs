//! The lid-driven cavity, against the benchmark of Ghia, Ghia & Shin (1982).

// f64 maths through `libm` when there is no `std` (the inherent methods need `std`).
#[cfg(not(feature = "std"))]
use num_traits::Float;

use super::{Sample, Scene, SceneInfo, Setup, Table, check_resolution, finite_row, grid};
use crate::error::Error;
use crate::kernel::WendlandC4;
use crate::model::{Eos, Lattice, ModelParticles, Tag};
use crate::neighbours::CellList;
use crate::ops::Sph;
use crate::particles::{Domain, layout_size};
use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::Vector2;

/// Points per centreline of [`Cavity::centrelines`].
pub const CENTRELINE_POINTS: usize = 101;

/// The velocity on the cavity's centrelines, sampled on [`CENTRELINE_POINTS`] equidistant
/// points, in units of the lid speed.
#[derive(Clone, Debug, PartialEq)]
pub struct Centrelines {
    /// u/U on the vertical centreline x = ½, at y = k/(points − 1).
    pub u: Vec<f64>,
    /// v/U on the horizontal centreline y = ½, at x = k/(points − 1).
    pub v: Vec<f64>,
}

impl Centrelines {
    /// Linear interpolation of a line at s ∈ [0, 1].
    pub fn at(line: &[f64], s: f64) -> f64 {
        let k = line.len();
        let f = s * (k - 1) as f64;
        let i = (f.floor() as usize).min(k - 2);
        let t = f - i as f64;
        line[i] * (1.0 - t) + line[i + 1] * t
    }

    /// Largest |u − u_Ghia| and |v − v_Ghia| over all of Ghia's points, the wall points
    /// included (in units of U).
    pub fn deviation(&self) -> (f64, f64) {
        let worst = |line: &[f64], table: &[(f64, f64)]| {
            table
                .iter()
                .map(|&(s, g)| (Self::at(line, s) - g).abs())
                .filter(|e| e.is_finite())
                .fold(0.0, f64::max)
        };
        (worst(&self.u, &GHIA_U_RE100), worst(&self.v, &GHIA_V_RE100))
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
        let side = layers.checked_mul(2).and_then(|w| w.checked_add(n));
        let total = layout_size("layers", layers as f64, side)?;
        for (ix, iy) in (0..grid("resolution", n, total, total)?).map(|k| (k % total, k / total)) {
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
                    slip: false,
                },
            )?;
        }
        Ok(p)
    }
}

impl Cavity {
    /// The centreline velocities of `particles` by Shepard interpolation (Wendland C4 at
    /// smoothing length `h`), for a run at resolution `n` with `layers` wall layers. The wall
    /// particles take part with their prescribed velocity (the lid's U, zero elsewhere), not the
    /// extrapolated ghost velocity the model gives them, so that the profiles meet the no-slip
    /// condition; on the walls themselves (the first and last point of each line) the sampler
    /// returns the wall's velocity.
    pub fn centrelines(
        &self,
        n: usize,
        layers: usize,
        h: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<Centrelines, Error> {
        let sph = Sph::<WendlandC4, 2, 0, f64>::new(h)?;
        let mut cells = CellList::new();
        // A private copy for the query structure (rebuilding reorders it).
        let mut copy = particles.clone();
        cells.rebuild(&mut copy, &self.domain(n, layers)?, sph.radius())?;
        // Volumes m/ρ; walls carry their prescribed velocity.
        let vol: Vec<f64> = copy
            .m()
            .iter()
            .zip(copy.rho())
            .map(|(m, r)| m / r)
            .collect();
        let velocity = |i: usize| {
            let t = copy.extra()[i];
            if t.wall { t.wall_velocity } else { copy.u()[i] }
        };
        let ux: Vec<f64> = (0..copy.len()).map(|i| velocity(i).x).collect();
        let uy: Vec<f64> = (0..copy.len()).map(|i| velocity(i).y).collect();
        let k = CENTRELINE_POINTS;
        let s = |i: usize| i as f64 / (k - 1) as f64;
        let ys: Vec<Vector2<f64>> = (0..k).map(|i| Vector2::new(0.5, s(i))).collect();
        let xs: Vec<Vector2<f64>> = (0..k).map(|i| Vector2::new(s(i), 0.5)).collect();
        let (mut u, mut v) = (vec![0.0; k], vec![0.0; k]);
        sph.interpolate(&cells, copy.x(), &vol, &ux, &ys, &mut u)?;
        sph.interpolate(&cells, copy.x(), &vol, &uy, &xs, &mut v)?;
        // On the walls: no slip (u = 0 at the bottom, U at the lid; v = 0 on both sides).
        (u[0], u[k - 1], v[0], v[k - 1]) = (0.0, self.lid, 0.0, 0.0);
        for x in u.iter_mut().chain(v.iter_mut()) {
            *x /= self.lid;
        }
        Ok(Centrelines { u, v })
    }
}

impl Scene for Cavity {
    fn info(&self) -> SceneInfo {
        SceneInfo {
            name: "cavity",
            resolution: 40,
            t_end: 40.0,
            remeshed: false,
            shifted: true,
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
            mu: self.nu() * self.rho0,
            body: Vector2::zeros(),
            dx: 1.0 / n as f64,
            lattice: Lattice::in_box(
                self.domain(n, layers)?,
                [0.0, 0.0],
                [1.0, 1.0],
                1.0 / n as f64,
            )?,
        })
    }

    fn columns(&self) -> &'static [&'static str] {
        &["max_speed", "relative_energy_change"]
    }

    fn diagnostics(
        &self,
        _n: usize,
        now: Sample,
        particles: &ModelParticles<f64, 2>,
        _first: Sample,
        previous: Option<Sample>,
    ) -> Result<Vec<f64>, Error> {
        let umax = particles
            .u()
            .iter()
            .zip(particles.extra())
            .filter(|(_, t)| !t.wall)
            .map(|(u, _)| u.norm())
            .fold(0.0, f64::max);
        let (t, e) = (now.time, now.kinetic_energy);
        let change = match previous {
            Some(p) if t > p.time => ((e - p.kinetic_energy) / e.max(1e-300)).abs() / (t - p.time),
            _ => f64::NAN,
        };
        // The change is NaN, by definition, at the first output time.
        finite_row(&self.columns()[..1], vec![umax])?;
        Ok(vec![umax, change])
    }

    /// Steady: the kinetic energy changes by less than 1e-3 of itself per unit time, at two
    /// consecutive output times.
    fn steady(&self, rows: &[Vec<f64>]) -> bool {
        rows.len() > 3 && rows[rows.len() - 2..].iter().all(|r| r[1] < 1e-3)
    }

    fn summary(
        &self,
        _sample: Sample,
        last: &[f64],
        n: usize,
        layers: usize,
        h: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<String, Error> {
        let (du, dv) = self.centrelines(n, layers, h, particles)?.deviation();
        let steady = last[1];
        Ok(format!(
            "max |u - Ghia| {du:.3e}, max |v - Ghia| {dv:.3e} (of U), energy change {steady:.2e}/unit time{}",
            if steady < 1e-3 {
                " (steady)"
            } else {
                " (NOT steady by t-end)"
            }
        ))
    }

    /// `centerline_u.csv` (y, u/U) and `centerline_v.csv` (x, v/U).
    fn tables(
        &self,
        n: usize,
        layers: usize,
        h: f64,
        _t: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<Vec<Table>, Error> {
        let c = self.centrelines(n, layers, h, particles)?;
        let s = |i: usize| i as f64 / (CENTRELINE_POINTS - 1) as f64;
        let line = |l: &[f64]| l.iter().enumerate().map(|(i, &v)| vec![s(i), v]).collect();
        Ok(vec![
            Table {
                file: "centerline_u.csv",
                header: &["y", "u"],
                rows: line(&c.u),
                plot: (0, &[1]),
                references: vec![("Ghia et al. (1982)", GHIA_U_RE100.to_vec())],
            },
            Table {
                file: "centerline_v.csv",
                header: &["x", "v"],
                rows: line(&c.v),
                plot: (0, &[1]),
                references: vec![("Ghia et al. (1982)", GHIA_V_RE100.to_vec())],
            },
        ])
    }
}
