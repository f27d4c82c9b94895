//! Validation scenes: particle layouts, parameters, analytic solutions and experiments. The 2D
//! scenes implement [`Scene`]; the 3D Taylor–Green vortex ([`TaylorGreen3d`]) is its own type,
//! driven by `sphi_drivers::sph3d`.
//!
//! Each scene builds its particles (fluid, and wall particles tagged as walls, enough layers to
//! cover the support radius), its domain and its equation of state; where an analytic solution
//! exists the scene evaluates it. [`Scene`] is what a driver needs from a scene: its set-up,
//! the columns and values of its diagnostics, when it is steady, its summary and the tables it
//! writes. The driver `sphi_drivers::sph2d` (`drivers/`) drives every scene through it; the
//! tests run them short.

// f64 maths through `libm` when there is no `std` (the inherent methods need `std`).
#[cfg(not(feature = "std"))]
use num_traits::Float;

mod cavity;
mod dam_break;
mod poiseuille;
mod shear_layer;
mod taylor_green;
mod taylor_green_3d;

pub use cavity::{CENTRELINE_POINTS, Cavity, Centrelines, GHIA_U_RE100, GHIA_V_RE100};
pub use dam_break::{DamBreak, FrontRule, KOSHIZUKA_OKA, MARTIN_MOYCE_225, MARTIN_MOYCE_1125};
pub use poiseuille::{Poiseuille, ProfileErrors};
pub use shear_layer::DoubleShearLayer;
pub use taylor_green::{TaylorGreen, TaylorGreenErrors};
pub use taylor_green_3d::{TGV_RE1600, TaylorGreen3d};

use crate::error::Error;
use crate::model::{Eos, Lattice, ModelParticles};
use crate::particles::{Domain, layout_count, layout_size};
use alloc::string::String;
use alloc::vec::Vec;
use nalgebra::{SMatrix, SVector, Vector2};

/// Everything a model needs to run a scene at one resolution (in `D` dimensions; the 2D scenes'
/// by default).
#[derive(Clone)]
pub struct Setup<const D: usize = 2> {
    /// Fluid and wall particles.
    pub particles: ModelParticles<f64, D>,
    /// The box (periodic where the scene is).
    pub domain: Domain<f64, D>,
    /// Equation of state.
    pub eos: Eos<f64>,
    /// Dynamic viscosity μ.
    pub mu: f64,
    /// Body force per unit mass (zero where the scene has none).
    pub body: SVector<f64, D>,
    /// Particle spacing Δx.
    pub dx: f64,
    /// The fluid's lattice, for remeshing (the box the fluid particles start on).
    pub lattice: Lattice<f64, D>,
}

/// A table a scene writes at the end of a run (a profile, a centreline), as CSV.
pub struct Table {
    /// File name (`profile.csv`).
    pub file: &'static str,
    /// Column names.
    pub header: &'static [&'static str],
    /// Rows.
    pub rows: Vec<Vec<f64>>,
    /// Its figure: the column on the x axis and the columns drawn against it.
    pub plot: (usize, &'static [usize]),
    /// Reference points (x, y) drawn over them, each series with its source (none where the
    /// table is its own reference).
    pub references: Vec<(&'static str, Vec<(f64, f64)>)>,
}

/// The time, kinetic energy and enstrophy of a sample, for diagnostics that compare.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Simulated time.
    pub time: f64,
    /// Kinetic energy of the fluid.
    pub kinetic_energy: f64,
    /// The volume mean of ω²/2 ([`enstrophy`]), where the caller computed it.
    pub enstrophy: Option<f64>,
    /// The walls' own internal energy where they carry one
    /// ([`Diagnostics::wall_energy`](crate::model::Diagnostics::wall_energy); zero otherwise),
    /// for a scene's energy balance.
    pub wall_energy: f64,
}

/// A scene's name and the defaults a driver runs it with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneInfo {
    /// Name on command lines and in output paths.
    pub name: &'static str,
    /// Default resolution (particles per unit length, or across the channel).
    pub resolution: usize,
    /// Default end time (for a scene that stops when steady: the longest time to wait).
    pub t_end: f64,
    /// Whether the scene's particles need shifting to stay ordered (the driver's default).
    pub shifted: bool,
    /// Whether remeshing suits the scene (the driver's default for SPH-i): a fluid filling a
    /// periodic box. Next to walls the renormalised kernel of `sphi::model::remesh` conserves
    /// mass and momentum but the cavity goes unstable within a hundred steps with it.
    pub remeshed: bool,
    /// Default number of output times.
    pub outputs: usize,
    /// Default thermal diffusion as δ-SPH's δ (see `Diffusion::from_delta`; 0: off).
    pub diffusion: f64,
    /// Whether the scene has a free surface (a driver then projects shifting at it).
    pub free_surface: bool,
}

/// A 2D scene as a driver runs it. Object safe: a driver holds `&dyn Scene` and monomorphises
/// only the model, not the scene.
pub trait Scene {
    /// Name and defaults.
    fn info(&self) -> SceneInfo;
    /// The set-up at resolution `n` with `layers` wall layers (ignored by periodic scenes).
    fn setup(&self, n: usize, layers: usize) -> Result<Setup, Error>;
    /// Names of the scene's diagnostics, in the order [`Scene::diagnostics`] returns them.
    fn columns(&self) -> &'static [&'static str];
    /// The diagnostics of `particles` (resolution `n`) at the sample `now`, given the first
    /// sample and the previous one. Refused with [`Error::NonFiniteDiagnostic`] when a value
    /// is not finite (a finite but extreme state, or a time far beyond the scene's, can
    /// overflow the formulas), and with the scene's own errors where it checks its inputs.
    fn diagnostics(
        &self,
        n: usize,
        now: Sample,
        particles: &ModelParticles<f64, 2>,
        first: Sample,
        previous: Option<Sample>,
    ) -> Result<Vec<f64>, Error>;
    /// Whether a run whose diagnostics rows (this scene's columns only) are `rows` has reached
    /// a steady state.
    fn steady(&self, _rows: &[Vec<f64>]) -> bool {
        false
    }
    /// One line of results from the last sample, the last diagnostics row (this scene's
    /// columns) and the final state, at resolution `n` with `layers` wall layers and smoothing
    /// length `h`.
    fn summary(
        &self,
        sample: Sample,
        last: &[f64],
        n: usize,
        layers: usize,
        h: f64,
        particles: &ModelParticles<f64, 2>,
    ) -> Result<String, Error>;
    /// The tables the scene writes from its diagnostics over the run: `rows` holds every
    /// output time's sample and diagnostics (this scene's columns), at resolution `n`.
    fn series(&self, _n: usize, _rows: &[(Sample, Vec<f64>)]) -> Vec<Table> {
        Vec::new()
    }
    /// The times at which a driver should write the flow's fields as figures (the vorticity and
    /// the energy spectrum of `sph2d`): none by default.
    fn snapshot_times(&self) -> &'static [f64] {
        &[]
    }
    /// The tables the scene writes from the final state at time `t`.
    fn tables(
        &self,
        _n: usize,
        _layers: usize,
        _h: f64,
        _t: f64,
        _particles: &ModelParticles<f64, 2>,
    ) -> Result<Vec<Table>, Error> {
        Ok(Vec::new())
    }
}

/// `n × n` fluid particles on the lattice of the periodic unit square, particle k at
/// ((k mod n) + ½, ⌊k/n⌋ + ½)/n with the velocity and pressure `fields(k, x)` and the density of
/// that pressure by `eos`: the layout of the periodic scenes.
pub(crate) fn unit_square_lattice(
    n: usize,
    eos: &Eos<f64>,
    mut fields: impl FnMut(usize, &Vector2<f64>) -> (Vector2<f64>, f64),
) -> Result<ModelParticles<f64, 2>, Error> {
    check_resolution(n)?;
    let dx = 1.0 / n as f64;
    let mut p = ModelParticles::<f64, 2>::default();
    for k in 0..grid("resolution", n, n, n)? {
        let x = Vector2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx;
        let (u, pr) = fields(k, &x);
        let rho = eos.density(pr);
        p.push(x, u, rho * dx * dx, rho, pr)?;
    }
    Ok(p)
}

/// The set-up of a periodic unit-square scene at resolution `n`: no walls, no body force,
/// remeshing onto the particles' own lattice.
pub(crate) fn unit_square_setup(
    particles: ModelParticles<f64, 2>,
    eos: Eos<f64>,
    mu: f64,
    n: usize,
) -> Result<Setup, Error> {
    let domain = Domain::unit_periodic();
    Ok(Setup {
        particles,
        domain,
        eos,
        mu,
        body: Vector2::zeros(),
        dx: 1.0 / n as f64,
        lattice: Lattice::new(domain, 1.0 / n as f64)?,
    })
}

/// The volume mean of |ω|²/2 over the fluid particles, the vorticity ω = ∇ × u taken from the
/// velocity gradient `grad_u` (entry (a, b) = ∂u_a/∂x_b) of the caller's scheme (for SPH-i,
/// [`Sph::velocity_gradient`](crate::Sph::velocity_gradient) of the de-filtered fields), with
/// volumes m/ρ. In any dimension |ω|² = Σ_{a<b} (∂u_b/∂x_a − ∂u_a/∂x_b)²: in 2D the square of
/// ω = ∂v/∂x − ∂u/∂y, in 3D that of the curl's three components. Refused unless `grad_u` has one
/// entry per particle, and with [`Error::NonFiniteDiagnostic`] for a non-finite mean.
pub fn enstrophy<const D: usize>(
    particles: &ModelParticles<f64, D>,
    grad_u: &[SMatrix<f64, D, D>],
) -> Result<f64, Error> {
    crate::particles::check_len(
        crate::error::Quantity::Coefficient,
        particles.len(),
        grad_u.len(),
    )?;
    let (mut z, mut vol) = (0.0, 0.0);
    for (i, g) in grad_u.iter().enumerate() {
        if particles.extra()[i].wall {
            continue;
        }
        let v = particles.m()[i] / particles.rho()[i];
        let mut w2 = 0.0;
        for a in 0..D {
            for b in a + 1..D {
                let w = g[(b, a)] - g[(a, b)];
                w2 += w * w;
            }
        }
        z += 0.5 * w2 * v;
        vol += v;
    }
    finite_row(&["enstrophy"], alloc::vec![z / vol]).map(|r| r[0])
}

/// The kinetic energy's budget between consecutive samples that carry the enstrophy Ω: rows
/// [t_mid, −ΔK/Δt, 2ν·(Ω_a + Ω_b)/2, their difference] at each interval's midpoint, with K the
/// samples' `kinetic_energy` as given (the caller's mean). In an incompressible periodic flow
/// dK/dt = −2νΩ, so the last column is the numerical dissipation ε_num (zero for an exact
/// scheme). Intervals of zero length and samples without Ω give no row.
pub fn energy_budget(samples: &[Sample], nu: f64) -> Vec<[f64; 4]> {
    samples
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let (za, zb) = (a.enstrophy?, b.enstrophy?);
            let dt = b.time - a.time;
            (dt > 0.0).then(|| {
                let rate = -(b.kinetic_energy - a.kinetic_energy) / dt;
                let physical = nu * (za + zb);
                [0.5 * (a.time + b.time), rate, physical, rate - physical]
            })
        })
        .collect()
}

/// Wall layers needed for a support radius of `radius_over_dx` particle spacings: enough that a
/// fluid particle at the wall sees a full support of wall particles, plus one. Refused unless
/// `radius_over_dx` is finite, non-negative and the count fits ([`layout_count`]).
pub fn wall_layers(radius_over_dx: f64) -> Result<usize, Error> {
    let name = "radius_over_dx";
    let layers = layout_count(name, radius_over_dx, radius_over_dx.ceil())?;
    layout_size(name, radius_over_dx, layers.checked_add(1))
}

/// `a × b` particles, checked against `name` = `value`.
pub(crate) fn grid(name: &'static str, value: usize, a: usize, b: usize) -> Result<usize, Error> {
    layout_size(name, value as f64, a.checked_mul(b))
}

/// A diagnostics row of `columns`, refused at its first value that is not finite.
pub(crate) fn finite_row(
    columns: &'static [&'static str],
    values: Vec<f64>,
) -> Result<Vec<f64>, Error> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(Error::NonFiniteDiagnostic {
            column: columns.get(k).copied().unwrap_or("?"),
            value: values[k],
        }),
        None => Ok(values),
    }
}

/// At least 4 particles per unit length, and no more than a layout can hold.
pub(crate) fn check_resolution(n: usize) -> Result<(), Error> {
    if n < 4 {
        return Err(Error::InvalidParameter {
            name: "resolution",
            value: n as f64,
            requirement: "at least 4 particles per unit length",
        });
    }
    layout_size("resolution", n as f64, Some(n)).map(|_| ())
}

/// The fluid particles' (position, velocity).
pub(crate) fn fluid(
    p: &ModelParticles<f64, 2>,
) -> impl Iterator<Item = (&Vector2<f64>, &Vector2<f64>)> + '_ {
    p.x()
        .iter()
        .zip(p.u())
        .zip(p.extra())
        .filter(|(_, t)| !t.wall)
        .map(|(xu, _)| xu)
}
