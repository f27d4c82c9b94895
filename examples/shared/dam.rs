//! Runs of the dam break (`sphi::scene::DamBreak`) for `docs/dam_break.md` and
//! `tests/suite/dam_break.rs`: one model, one scene, the front and the energy sampled as it goes.

#![allow(dead_code)]

use sphi::model::{
    Diffusion, Integrator, LaplacianViscosity, Model, ModelParticles, NoShifting, Params, Scheme,
    Shifting, Tensile, Terms, ThermalDiffusion, UniformBody, Walls,
};
use sphi::scene::{DamBreak, FrontRule, Scene, wall_layers};
use sphi::{Error, Filter, FitForm, Par};
use std::time::Instant;

/// Adiabatic index of the thermal diffusion (the driver's).
pub const GAMMA: f64 = 1.4;

/// How a run is discretised (the physics is the scene's).
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// Textbook SPH (order 0, FIT skipped).
    pub textbook: bool,
    /// h/Δx.
    pub hdx: f64,
    /// Form of the FIT (SPH-i).
    pub fit: FitForm,
    /// Time integrator.
    pub integrator: Integrator,
    /// Thermal diffusion as δ-SPH's δ (0: the term computes zero).
    pub delta: f64,
    /// Shifting coefficient (read only by a shifting type that is on).
    pub shifting: f64,
    /// CFL number.
    pub cfl: f64,
    /// How the walls enter the pressure terms.
    pub walls: Walls,
    /// The dynamic walls' pressure cap (`Params::wall_cap`).
    pub wall_cap: Option<f64>,
}

impl Variant {
    /// Textbook weakly compressible SPH at h/Δx = `hdx`: midpoint rule, δ = 0.1.
    pub fn textbook(hdx: f64) -> Self {
        Variant {
            textbook: true,
            hdx,
            fit: FitForm::Direct,
            integrator: Integrator::Midpoint,
            delta: 0.1,
            shifting: 0.0,
            cfl: super::defaults::default_cfl("dam-break"),
            walls: Walls::Mirrored,
            wall_cap: None,
        }
    }

    /// SPH-i n = 1's dam-break setting: h/Δx 3, the difference FIT, the dynamic walls capped at
    /// `defaults::WALL_CAP`, δ = 0.1.
    pub fn capped_sph_i() -> Self {
        Variant {
            walls: Walls::Dynamic,
            wall_cap: Some(super::defaults::WALL_CAP),
            ..Variant::sph_i(3.0, FitForm::Difference)
        }
    }

    /// SPH-i at h/Δx = `hdx` with the FIT `fit`: symplectic, δ = 0.1.
    pub fn sph_i(hdx: f64, fit: FitForm) -> Self {
        Variant {
            textbook: false,
            hdx,
            fit,
            integrator: Integrator::Symplectic,
            delta: 0.1,
            shifting: 0.0,
            cfl: super::defaults::default_cfl("dam-break"),
            walls: Walls::Mirrored,
            wall_cap: None,
        }
    }
}

/// One output time.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// t√(2g/L).
    pub t: f64,
    /// Front z/L by the scene's rule.
    pub front: f64,
    /// Front z/L by each of `FrontRule::ALL`.
    pub fronts: [f64; 3],
    /// Column height / L.
    pub height: f64,
    /// Kinetic energy over M g L.
    pub kinetic: f64,
    /// Total energy change since the start over M g L.
    pub energy_change: f64,
}

/// What a run leaves.
pub struct Run {
    /// One row per output time reached.
    pub rows: Vec<Row>,
    /// The final particles.
    pub particles: ModelParticles<f64, 2>,
    /// Steps taken.
    pub steps: usize,
    /// Particles (fluid and wall).
    pub count: usize,
    /// Wall-clock seconds of the stepping (outputs excluded).
    pub seconds: f64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<Error>,
}

impl Run {
    /// The front at T = `t`, linearly interpolated between output times.
    pub fn front_at(&self, t: f64) -> Option<f64> {
        self.interpolate(t, |r| r.front)
    }

    /// The front by `FrontRule::ALL[k]` at T = `t`.
    pub fn front_by_at(&self, k: usize, t: f64) -> Option<f64> {
        self.interpolate(t, |r| r.fronts[k])
    }

    fn interpolate(&self, t: f64, f: impl Fn(&Row) -> f64) -> Option<f64> {
        self.rows
            .windows(2)
            .find(|w| w[0].t <= t && t <= w[1].t)
            .map(|w| f(&w[0]) + (f(&w[1]) - f(&w[0])) * (t - w[0].t) / (w[1].t - w[0].t))
    }

    /// The largest total-energy change after the start and the last one (M g L).
    pub fn energy_changes(&self) -> (f64, f64) {
        let largest = self.rows[1..]
            .iter()
            .map(|r| r.energy_change)
            .fold(f64::MIN, f64::max);
        (
            largest,
            self.rows.last().map_or(f64::NAN, |r| r.energy_change),
        )
    }

    /// Particle-steps per second.
    pub fn rate(&self) -> f64 {
        self.count as f64 * self.steps as f64 / self.seconds.max(1e-9)
    }
}

/// The thermal diffusion of (4.7), the dam break's default form.
pub type Thermal = ThermalDiffusion<f64>;

/// The dam break's physics: Laplacian (artificial) viscosity, diffusion `H`, gravity, shifting
/// `Sh`, tensile treatment `W`.
pub type Physics<H, Sh, W> = Terms<LaplacianViscosity<f64>, H, UniformBody<f64, 2>, Sh, W>;

/// A dam-break model (filter `F`, order `N`, scheme `S`, the physics [`Physics`]) and its
/// particles, as [`model`] starts them.
pub type Started<F, const N: usize, S, H, Sh, W> = (
    Model<F, 2, N, f64, Physics<H, Sh, W>, S>,
    ModelParticles<f64, 2>,
);

/// The model of a run of `scene` at resolution `n` in the variant `v` (filter `F`, order `N`,
/// scheme `S`, shifting `Sh`, tensile treatment `W`, diffusion `H` at δ = `v.delta`), with its
/// particles, the walls started ([`Model::start_walls`]).
pub fn model<F, const N: usize, S, Sh, W, H>(
    scene: &DamBreak,
    n: usize,
    v: Variant,
    par: Par,
) -> Result<Started<F, N, S, H, Sh, W>, Error>
where
    F: Filter,
    S: Scheme<f64> + Default,
    Sh: Shifting<f64>,
    W: Tensile + Default,
    H: Diffusion<f64>,
{
    let layers = wall_layers(v.hdx * F::SUPPORT)?;
    let setup = scene.setup(n, layers)?;
    let h = v.hdx * setup.dx;
    let physics = Terms::new(
        LaplacianViscosity { mu: setup.mu },
        H::from_delta(v.delta, h, setup.eos.c0, GAMMA),
        UniformBody { b: setup.body },
        Sh::with_coefficient(v.shifting),
    )
    .with_tensile(W::default());
    let params = Params {
        cfl: v.cfl,
        textbook: v.textbook,
        fit_form: v.fit,
        integrator: v.integrator,
        walls: v.walls,
        wall_cap: v.wall_cap,
        ..Params::default()
    };
    let mut model =
        Model::<F, 2, N, f64, _, S>::new(h, setup.eos, physics, params, setup.domain, par)?;
    let mut p = setup.particles;
    model.start_walls(&mut p)?;
    Ok((model, p))
}

/// Runs `scene` at resolution `n` to T = `t_end` (in units of √(L/2g)) with `outputs` output
/// times, the model of [`model`].
pub fn run<F, const N: usize, S, Sh, W, H>(
    scene: &DamBreak,
    n: usize,
    v: Variant,
    t_end: f64,
    outputs: usize,
    par: Par,
) -> Result<Run, Error>
where
    F: Filter,
    S: Scheme<f64> + Default,
    Sh: Shifting<f64>,
    W: Tensile + Default,
    H: Diffusion<f64>,
{
    let (mut model, mut p) = model::<F, N, S, Sh, W, H>(scene, n, v, par)?;
    let scale = scene.time_scale();
    let mass: f64 = (0..p.len())
        .filter(|&i| !p.extra()[i].wall)
        .map(|i| p.m()[i])
        .sum();
    let unit = mass * scene.g * scene.column;
    let now = |model: &Model<F, 2, N, f64, _, S>, p: &ModelParticles<f64, 2>| {
        let d = model.diagnostics(p)?;
        Ok::<_, Error>(sphi::scene::Sample {
            time: model.time(),
            kinetic_energy: d.kinetic_energy,
            enstrophy: None,
            wall_energy: d.wall_energy,
        })
    };
    let first = now(&model, &p)?;
    let sample = |model: &Model<F, 2, N, f64, _, S>, p: &ModelParticles<f64, 2>| {
        let now = now(model, p)?;
        let ke = now.kinetic_energy;
        let d = scene.diagnostics(n, now, p, first, None)?;
        Ok::<_, Error>(Row {
            t: d[0],
            front: d[1],
            fronts: FrontRule::ALL.map(|r| scene.front_by(r, n, p) / scene.column),
            height: d[2],
            kinetic: ke / unit,
            energy_change: d[5],
        })
    };
    let mut rows = vec![sample(&model, &p)?];
    let t_end = t_end / scale;
    let mut seconds = 0.0;
    let mut stopped = None;
    'outer: for k in 1..=outputs {
        let target = t_end * k as f64 / outputs as f64;
        let start = Instant::now();
        while model.time() < target * (1.0 - 1e-12) {
            let stepped = model
                .dt(&p)
                .and_then(|dt| model.step(&mut p, dt.min(target - model.time())));
            if let Err(e) = stepped {
                seconds += start.elapsed().as_secs_f64();
                stopped = Some(e);
                break 'outer;
            }
        }
        seconds += start.elapsed().as_secs_f64();
        rows.push(sample(&model, &p)?);
    }
    Ok(Run {
        rows,
        count: p.len(),
        particles: p,
        steps: model.steps(),
        seconds,
        stopped,
    })
}

/// The hydrostatic probe: the fluid particles' pressure against ρ₀ g d at their depth d below
/// the column's top (2L), as the mean and the largest |p − ρ₀ g d| over ρ₀ g H of the particles
/// deeper than `skip`·H (the top layer's pressure is of the order of the mismatch there).
pub fn hydrostatic_error(scene: &DamBreak, p: &ModelParticles<f64, 2>, skip: f64) -> (f64, f64) {
    let h = scene.height();
    let unit = scene.rho0 * scene.g * h;
    let (mut sum, mut max, mut count) = (0.0, 0.0_f64, 0);
    for i in 0..p.len() {
        if p.extra()[i].wall {
            continue;
        }
        let d = h - p.x()[i].y;
        if d < skip * h {
            continue;
        }
        let e = (p.p()[i] - scene.rho0 * scene.g * d).abs() / unit;
        sum += e;
        max = max.max(e);
        count += 1;
    }
    (sum / count.max(1) as f64, max)
}

/// The mean |du/dt|/g of the resting hydrostatic column (`n` particles across, closed tank)
/// per depth band d/(2h) ∈ [0, ¼), [¼, ½), [½, 1), ≥ 1: how far each variant's operators are
/// from balancing gravity where the support is truncated.
pub fn balance<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    n: usize,
    textbook: bool,
    fit: FitForm,
    hdx: f64,
) -> Result<[f64; 4], sphi::Error> {
    let scene = DamBreak::hydrostatic();
    let setup = scene.setup(n, wall_layers(hdx * F::SUPPORT)?)?;
    let h = hdx * setup.dx;
    let physics = Terms::new(
        LaplacianViscosity { mu: setup.mu },
        ThermalDiffusion::from_delta(0.1, h, setup.eos.c0, GAMMA),
        UniformBody { b: setup.body },
        NoShifting,
    );
    let params = Params {
        textbook,
        fit_form: fit,
        ..Params::default()
    };
    let mut model =
        Model::<F, 2, N, f64, _, S>::new(h, setup.eos, physics, params, setup.domain, Par::Seq)?;
    let mut p = setup.particles;
    let rates = model.rates(&mut p)?;
    let mut sum = [0.0; 4];
    let mut count = [0usize; 4];
    for i in 0..p.len() {
        if p.extra()[i].wall {
            continue;
        }
        let d = (scene.height() - p.x()[i].y) / (2.0 * h);
        let band = if d < 0.25 {
            0
        } else if d < 0.5 {
            1
        } else if d < 1.0 {
            2
        } else {
            3
        };
        let a: nalgebra::Vector2<f64> = rates.velocity[i];
        sum[band] += a.norm() / scene.g;
        count[band] += 1;
    }
    Ok(core::array::from_fn(|k| sum[k] / count[k].max(1) as f64))
}
