//! The 2D dam break: a water column collapsing under gravity in a tank, against the surge-front
//! measurements of Martin & Moyce (1952) and Koshizuka & Oka (1996).

// f64 maths through `libm` when there is no `std` (the inherent methods need `std`).
#[cfg(not(feature = "std"))]
use num_traits::Float;

use super::{Sample, Scene, SceneInfo, Setup, Table, check_resolution, finite_row, fluid};
use crate::error::Error;
use crate::model::{Eos, Lattice, ModelParticles, Tag};
use crate::particles::{Domain, layout_count, layout_size};
use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::Vector2;

/// Martin & Moyce (Phil. Trans. R. Soc. A 244 (1952) 312–324), figure 3, the n² = 2 column of
/// base a = 2.25 in: (T = t√(2g/a), z/a), the points up to z = 4.2a. Digitised from the figure
/// as tabulated in PySPH (`pysph/examples/db_exp_data.py`, `mm_data_2`).
pub const MARTIN_MOYCE_225: [(f64, f64); 5] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
];

/// Martin & Moyce (1952), figure 3, n² = 2, a = 1.125 in, up to z = 4.6a (the same source as
/// [`MARTIN_MOYCE_225`], `mm_data_1`).
pub const MARTIN_MOYCE_1125: [(f64, f64); 6] = [
    (0.849, 1.245),
    (1.212, 1.443),
    (1.602, 1.884),
    (2.283, 2.689),
    (2.950, 3.728),
    (3.598, 4.528),
];

/// Koshizuka & Oka (Nucl. Sci. Eng. 123 (1996) 421–434), the experiment's surge front
/// (T = t√(2g/L), z/L) of the L × 2L column in a 4L tank (the same source as
/// [`MARTIN_MOYCE_225`], `ko_data`).
pub const KOSHIZUKA_OKA: [(f64, f64); 9] = [
    (0.0, 1.000),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// How [`DamBreak::front`] reads the surge front from the particles. The experiments read the
/// leading edge of the water on the floor from photographs; a particle method also has single
/// particles and drops ahead of that edge, which the rules count differently.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FrontRule {
    /// The largest x + Δx/2 of a fluid particle whose centre is within 1.5Δx of the floor.
    #[default]
    Floor,
    /// The largest x + Δx/2 of any fluid particle, on the floor or not (PySPH's example reads
    /// the largest x).
    Leading,
    /// The floor rule for the water joined to the column: the particles within 1.5Δx of the floor
    /// walked in x from the left wall, the front ending at the first gap wider than 2Δx between
    /// consecutive ones, so that drops and fragments ahead of the tongue do not count.
    Connected,
}

impl FrontRule {
    /// Every rule, in declaration order.
    pub const ALL: [FrontRule; 3] = [FrontRule::Floor, FrontRule::Leading, FrontRule::Connected];
}

/// A water column of width L and height 2L at rest against the left wall of a tank `tank`·L
/// wide, collapsing under gravity g. Walls (Adami et al., free-slip: the experiments are water at
/// Re ~ 10⁵, where the boundary layer is far below the particle scale) on the left, right and
/// bottom, up to `walls`·L; a particle above them has left the tank. Zero background pressure:
/// the free surface is where the fluid ends. The initial pressure is hydrostatic,
/// p = ρ₀ g (2L − y), with the density of the equation of state and volumes Δx², so that the
/// column starts in equilibrium except at the dam.
///
/// The viscous term is an artificial viscosity ν = α c₀ Δx/4 (Monaghan's α at h = 2Δx,
/// ν = α h c₀/(2(ν + 2)) in 2D, in the Laplacian form); T = t√(2g/L) is the time unit of the
/// references.
#[derive(Clone, Copy, Debug)]
pub struct DamBreak {
    /// Column width L.
    pub column: f64,
    /// Gravity g.
    pub g: f64,
    /// Water density ρ₀.
    pub rho0: f64,
    /// Tank width over L (4: Koshizuka & Oka's tank; 1: the column fills a closed tank).
    pub tank: f64,
    /// Wall height over L (at least the column's 2).
    pub walls: f64,
    /// Mach number √(2gH)/c₀ with H = 2L, the free-fall speed from the column's top (at most 0.1:
    /// c₀ ≥ 10√(2gH)).
    pub mach: f64,
    /// Artificial-viscosity coefficient α (ν = α c₀ Δx/4).
    pub alpha: f64,
    /// Whether the run uses the pressure floor (`model::PressureFloor`): its momentum equation
    /// sees max(p, 0), so its stored energy is that of compression alone,
    /// e⁺(ρ) = e(max(ρ, ρ₀)), and the energy diagnostics count that.
    pub pressure_floor: bool,
    /// Whether the walls are no-slip (they exert the viscous term, with the scene's artificial
    /// viscosity) instead of free-slip.
    pub no_slip: bool,
    /// How the diagnostics read the surge front.
    pub front_rule: FrontRule,
}

impl Default for DamBreak {
    fn default() -> Self {
        DamBreak {
            column: 1.0,
            g: 9.81,
            rho0: 1000.0,
            tank: 4.0,
            walls: 3.0,
            mach: 0.1,
            alpha: 0.02,
            pressure_floor: false,
            no_slip: false,
            front_rule: FrontRule::Floor,
        }
    }
}

fn bad(name: &'static str, value: f64, requirement: &'static str) -> Error {
    Error::InvalidParameter {
        name,
        value,
        requirement,
    }
}

impl DamBreak {
    /// The column in a closed tank of its own width: the hydrostatic test case.
    pub fn hydrostatic() -> Self {
        DamBreak {
            tank: 1.0,
            ..DamBreak::default()
        }
    }

    /// Every parameter finite and in range.
    pub fn check(&self) -> Result<(), Error> {
        for (name, v) in [("column", self.column), ("g", self.g), ("rho0", self.rho0)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, v, "finite and positive"));
            }
        }
        if !(self.tank.is_finite() && self.tank >= 1.0 && self.tank <= 64.0) {
            return Err(bad("tank", self.tank, "in [1, 64] column widths"));
        }
        if !(self.walls.is_finite() && self.walls >= 2.0 && self.walls <= 64.0) {
            return Err(bad("walls", self.walls, "in [2, 64] column widths"));
        }
        if !(self.mach.is_finite() && self.mach > 0.0 && self.mach <= 0.1) {
            return Err(bad(
                "mach",
                self.mach,
                "in (0, 0.1]: c0 at least 10 sqrt(2 g H)",
            ));
        }
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return Err(bad("alpha", self.alpha, "finite and non-negative"));
        }
        Ok(())
    }

    /// Column height H = 2L.
    pub fn height(&self) -> f64 {
        2.0 * self.column
    }

    /// The time unit: T = t·`time_scale()` = t√(2g/L).
    pub fn time_scale(&self) -> f64 {
        (2.0 * self.g / self.column).sqrt()
    }

    /// The equation of state: ρ₀, c₀ = √(2gH)/Ma, zero background pressure.
    pub fn eos(&self) -> Eos<f64> {
        Eos {
            rho0: self.rho0,
            c0: (2.0 * self.g * self.height()).sqrt() / self.mach,
            p_background: 0.0,
        }
    }

    /// Particle spacing at resolution `n` (particles across the column).
    pub fn dx(&self, n: usize) -> f64 {
        self.column / n as f64
    }

    /// Tank width in spacings at resolution `n` (the tank rounded to whole spacings).
    fn tank_cells(&self, n: usize) -> Result<usize, Error> {
        layout_count("resolution", n as f64, (self.tank * n as f64).round())
    }

    /// Wall height in spacings.
    fn wall_cells(&self, n: usize) -> Result<usize, Error> {
        layout_count("resolution", n as f64, (self.walls * n as f64).round())
    }

    /// The tank with `layers` wall layers; its top is the walls' top.
    pub fn domain(&self, n: usize, layers: usize) -> Result<Domain<f64, 2>, Error> {
        self.check()?;
        check_resolution(n)?;
        let dx = self.dx(n);
        let t = layers as f64 * dx;
        Domain::new(
            [-t, -t],
            [
                self.tank_cells(n)? as f64 * dx + t,
                self.wall_cells(n)? as f64 * dx,
            ],
            [false, false],
        )
    }

    /// The n × 2n column (hydrostatic, at rest) and the wall particles, `layers` thick.
    pub fn particles(&self, n: usize, layers: usize) -> Result<ModelParticles<f64, 2>, Error> {
        self.check()?;
        check_resolution(n)?;
        let (dx, eos) = (self.dx(n), self.eos());
        let (tank, top) = (self.tank_cells(n)?, self.wall_cells(n)?);
        // The rectangle the loops walk, (tank + 2 layers) × (top + layers), checked: then every
        // index below fits an isize.
        let wide = layers.checked_mul(2).and_then(|w| w.checked_add(tank));
        let wide = layout_size("layers", layers as f64, wide)?;
        let high = layout_size("layers", layers as f64, top.checked_add(layers))?;
        layout_size("resolution", n as f64, wide.checked_mul(high))?;
        let (tank, top, l) = (tank as isize, top as isize, layers as isize);
        let mut p = ModelParticles::<f64, 2>::default();
        for iy in -l..top {
            for ix in -l..tank + l {
                let x = Vector2::new((ix as f64 + 0.5) * dx, (iy as f64 + 0.5) * dx);
                let wall = ix < 0 || ix >= tank || iy < 0;
                let water = !wall && ix < n as isize && iy < 2 * n as isize;
                if !(wall || water) {
                    continue;
                }
                let (rho, pressure) = if water {
                    let pressure = self.rho0 * self.g * (self.height() - x.y);
                    (eos.density(pressure), pressure)
                } else {
                    (self.rho0, 0.0)
                };
                let tag = Tag {
                    wall,
                    slip: wall && !self.no_slip,
                    ..Tag::default()
                };
                p.push_with(x, Vector2::zeros(), rho * dx * dx, rho, pressure, tag)?;
            }
        }
        Ok(p)
    }

    /// Surge front z by the scene's [`FrontRule`] and remaining column height (the largest
    /// y + Δx/2 of a fluid particle in the first column, x < Δx), at resolution `n`.
    pub fn front(&self, n: usize, particles: &ModelParticles<f64, 2>) -> (f64, f64) {
        let dx = self.dx(n);
        let height = fluid(particles)
            .filter(|(x, _)| x.x < dx)
            .map(|(x, _)| x.y + 0.5 * dx)
            .fold(f64::NAN, f64::max);
        (self.front_by(self.front_rule, n, particles), height)
    }

    /// Surge front z by `rule` at resolution `n` (NaN without fluid on the floor).
    pub fn front_by(&self, rule: FrontRule, n: usize, particles: &ModelParticles<f64, 2>) -> f64 {
        let dx = self.dx(n);
        let floor = fluid(particles)
            .filter(|(x, _)| x.y < 1.5 * dx)
            .map(|(x, _)| x.x);
        match rule {
            FrontRule::Floor => floor.fold(f64::NAN, f64::max) + 0.5 * dx,
            FrontRule::Leading => {
                fluid(particles).map(|(x, _)| x.x).fold(f64::NAN, f64::max) + 0.5 * dx
            }
            FrontRule::Connected => {
                let mut xs: Vec<f64> = floor.collect();
                xs.sort_by(f64::total_cmp);
                // Joined to the column: starts within a gap of the left wall (x = 0).
                let mut end = 0.0;
                for x in xs {
                    if x - end > 2.0 * dx {
                        break;
                    }
                    end = x;
                }
                if end > 0.0 { end + 0.5 * dx } else { f64::NAN }
            }
        }
    }

    /// Potential energy Σ m g y and internal energy Σ m e(ρ) of the fluid (e⁺ under the
    /// pressure floor).
    pub fn energies(&self, particles: &ModelParticles<f64, 2>) -> (f64, f64) {
        let eos = self.eos();
        let (mut pot, mut int) = (0.0, 0.0);
        for i in 0..particles.len() {
            if particles.extra()[i].wall {
                continue;
            }
            let m = particles.m()[i];
            pot += m * self.g * particles.x()[i].y;
            let rho = particles.rho()[i];
            let rho = if self.pressure_floor {
                rho.max(self.rho0)
            } else {
                rho
            };
            int += m * eos.internal_energy(rho);
        }
        (pot, int)
    }

    /// The reference fronts at T: (least, largest) z/L of the three experimental series, linearly
    /// interpolated (`None` outside the range they all cover).
    pub fn reference_front(t: f64) -> Option<(f64, f64)> {
        let at = |data: &[(f64, f64)]| -> Option<f64> {
            data.windows(2)
                .find(|w| w[0].0 <= t && t <= w[1].0)
                .map(|w| w[0].1 + (w[1].1 - w[0].1) * (t - w[0].0) / (w[1].0 - w[0].0))
        };
        let values = [
            at(&MARTIN_MOYCE_225)?,
            at(&MARTIN_MOYCE_1125)?,
            at(&KOSHIZUKA_OKA)?,
        ];
        Some((
            values.iter().copied().fold(f64::INFINITY, f64::min),
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ))
    }

    /// Total energy (kinetic + potential + internal) of the initial state, in units of
    /// M g L (M the fluid's mass).
    fn initial_energy(&self, n: usize) -> Result<(f64, f64), Error> {
        let p = self.particles(n, 0)?;
        let (pot, int) = self.energies(&p);
        let mass: f64 = fluid_mass(&p);
        Ok((pot + int, mass * self.g * self.column))
    }
}

fn fluid_mass(p: &ModelParticles<f64, 2>) -> f64 {
    p.m()
        .iter()
        .zip(p.extra())
        .filter(|(_, t)| !t.wall)
        .map(|(m, _)| m)
        .sum()
}

impl Scene for DamBreak {
    fn info(&self) -> SceneInfo {
        SceneInfo {
            name: "dam-break",
            resolution: 40,
            t_end: 3.2 / self.time_scale(),
            remeshed: false,
            shifted: false,
            outputs: 64,
            diffusion: 0.1,
            free_surface: true,
        }
    }

    fn setup(&self, n: usize, layers: usize) -> Result<Setup, Error> {
        let eos = self.eos();
        let dx = self.dx(n);
        let domain = self.domain(n, layers)?;
        Ok(Setup {
            particles: self.particles(n, layers)?,
            domain,
            eos,
            mu: self.rho0 * self.alpha * eos.c0 * dx / 4.0,
            body: Vector2::new(0.0, -self.g),
            dx,
            lattice: Lattice::in_box(domain, [0.0, 0.0], [self.column, self.height()], dx)?,
        })
    }

    fn columns(&self) -> &'static [&'static str] {
        &[
            "T",
            "front_over_L",
            "height_over_L",
            "potential_energy",
            "internal_energy",
            "energy_change",
        ]
    }

    /// T, z/L, height/L, the potential and internal energies, and the change of the total
    /// energy since the start in units of M g L.
    fn diagnostics(
        &self,
        n: usize,
        now: Sample,
        particles: &ModelParticles<f64, 2>,
        first: Sample,
        _previous: Option<Sample>,
    ) -> Result<Vec<f64>, Error> {
        let (z, height) = self.front(n, particles);
        let (pot, int) = self.energies(particles);
        let (e0, scale) = self.initial_energy(n)?;
        // Dynamic walls' energy counts from the first sample (their state is the model's).
        let walls = now.wall_energy - first.wall_energy;
        let change = (now.kinetic_energy + pot + int + walls - e0) / scale;
        let row = vec![
            now.time * self.time_scale(),
            z / self.column,
            height / self.column,
            pot,
            int,
            change,
        ];
        finite_row(self.columns(), row)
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
        let reference = match Self::reference_front(last[0]) {
            Some((lo, hi)) => format!(" (experiments {lo:.3}..{hi:.3})"),
            None => String::new(),
        };
        Ok(format!(
            "T {:.3}: front z/L {:.3}{reference}, height/L {:.3}, energy change {:+.2e} M g L",
            last[0], last[1], last[2], last[5]
        ))
    }

    /// `front.csv`: t, T, z, z/L, height/L at every output time, drawn as z/L against T beside
    /// the three experimental series.
    fn series(&self, _n: usize, rows: &[(Sample, Vec<f64>)]) -> Vec<Table> {
        let references = vec![
            (
                "Martin & Moyce (1952), a = 2.25 in",
                MARTIN_MOYCE_225.to_vec(),
            ),
            (
                "Martin & Moyce (1952), a = 1.125 in",
                MARTIN_MOYCE_1125.to_vec(),
            ),
            ("Koshizuka & Oka (1996)", KOSHIZUKA_OKA.to_vec()),
        ];
        vec![Table {
            file: "front.csv",
            header: &["t", "T", "z", "z_over_L", "height_over_L"],
            rows: rows
                .iter()
                .map(|(s, d)| vec![s.time, d[0], d[1] * self.column, d[1], d[2]])
                .collect(),
            plot: (1, &[3]),
            references,
        }]
    }
}
