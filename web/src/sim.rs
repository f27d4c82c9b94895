//! One pane of the page: a scene run by one model, stepped exactly as the native driver
//! `sph2d` steps it (the same defaults, time steps, remeshing and output times), so that the
//! page's numbers are the driver's to the bit.

use sphi::model::{
    Adjoint, AtWalls, BodyForce, Diffusion, FickianShifting, HydrostaticDiffusion, Integrator,
    Lambda42, LaplacianViscosity, Lattice, Model, ModelParticles, NoDiffusion, NoShifting,
    NodeDensity, Paper, Params, Physics, Stepper, Terms, ThermalDiffusion, UniformBody,
    remesh_at_walls,
};
use sphi::ops::FitForm;
use sphi::scene::{
    DamBreak, DoubleShearLayer, Sample, Scene, SceneInfo, Setup, TaylorGreen, wall_layers,
};
use sphi::{Error, Filter, Par, Rational, WendlandC6};

/// The scenes the page offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// The Taylor–Green vortex at Re 100, with its analytic solution.
    TaylorGreen,
    /// The double shear layer at Re 10⁴ (Brown & Minion's thick layer).
    DoubleShearLayer,
    /// The dam break (Koshizuka & Oka's column): walls and a free surface, not remeshed.
    DamBreak,
}

/// The filters the page compiles (the native driver's default build compiles the same two).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    /// The rational filter G₉, SPH-i's default.
    Rational9,
    /// Wendland C6, textbook SPH's.
    WendlandC6,
}

impl FilterKind {
    /// The catalogue name.
    pub fn name(self) -> &'static str {
        match self {
            FilterKind::Rational9 => <Rational<9> as Filter>::NAME,
            FilterKind::WendlandC6 => <WendlandC6 as Filter>::NAME,
        }
    }
    fn max_order(self) -> usize {
        match self {
            FilterKind::Rational9 => <Rational<9> as Filter>::MAX_ORDER,
            FilterKind::WendlandC6 => <WendlandC6 as Filter>::MAX_ORDER,
        }
    }
}

/// The orders the page compiles for SPH-i (each is a model of its own in the binary).
pub const MAX_COMPILED_ORDER: usize = 2;

/// The largest resolution the page accepts (a browser tab's memory and patience).
pub const MAX_RESOLUTION: usize = 256;

/// A pane's configuration: what `sph2d <scene> [--baseline] [--filter F --order n]
/// --resolution N --t-end T --outputs K` runs with every other option at its default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The scene.
    pub scene: SceneKind,
    /// SPH-i's filter (textbook SPH runs Wendland C6, the driver's baseline).
    pub filter: FilterKind,
    /// SPH-i's deconvolution order (0 for textbook SPH).
    pub order: usize,
    /// Textbook weakly compressible SPH instead of SPH-i.
    pub baseline: bool,
    /// Particles per unit length.
    pub resolution: usize,
    /// End time.
    pub t_end: f64,
    /// Output times (the driver's time steps stop at each).
    pub outputs: usize,
}

/// The driver's default h/Δx for the configuration's model (textbook SPH: Wendland C6).
fn hdx(cfg: &Config) -> f64 {
    let filter = if cfg.baseline {
        FilterKind::WendlandC6
    } else {
        cfg.filter
    };
    crate::defaults::default_hdx(filter.name(), cfg.order)
}

/// The driver's physics for a periodic scene: Laplacian viscosity, no diffusion, the uniform
/// body force it gives every scene (zero here), Fickian shifting 0.3 where it does not remesh.
type Remeshed = Terms<LaplacianViscosity<f64>, NoDiffusion, UniformBody<f64, 2>, NoShifting>;
type Shifted =
    Terms<LaplacianViscosity<f64>, NoDiffusion, UniformBody<f64, 2>, FickianShifting<f64>>;
/// The driver's physics for a free surface: the artificial (Laplacian) viscosity, δ-SPH's
/// diffusion (the driver's δ, γ = 1.4), gravity, no shifting.
type Surface =
    Terms<LaplacianViscosity<f64>, ThermalDiffusion<f64>, UniformBody<f64, 2>, NoShifting>;
/// The same with the diffusion's hydrostatic form, SPH-i's with dynamic walls.
type SurfaceHydrostatic =
    Terms<LaplacianViscosity<f64>, HydrostaticDiffusion<f64>, UniformBody<f64, 2>, NoShifting>;

/// SPH-i at the configuration's filter and order with `physics` and `params`, the adjoint
/// scheme; `h` the smoothing length.
fn sph_i<P: Physics<f64, 2> + 'static>(
    cfg: &Config,
    h: f64,
    setup: &Setup,
    physics: P,
    params: Params<f64>,
) -> Result<Box<dyn Stepper<f64, 2>>, Error> {
    let (eos, domain) = (setup.eos, setup.domain);
    macro_rules! build {
        ($f:ty, $n:literal) => {
            Box::new(Model::<$f, 2, $n, f64, P, Adjoint>::new(
                h,
                eos,
                physics,
                params,
                domain,
                Par::Seq,
            )?)
        };
    }
    Ok(match (cfg.filter, cfg.order) {
        (FilterKind::Rational9, 0) => build!(Rational<9>, 0),
        (FilterKind::Rational9, 1) => build!(Rational<9>, 1),
        (FilterKind::Rational9, 2) => build!(Rational<9>, 2),
        (FilterKind::WendlandC6, 0) => build!(WendlandC6, 0),
        (FilterKind::WendlandC6, 1) => build!(WendlandC6, 1),
        (FilterKind::WendlandC6, 2) => build!(WendlandC6, 2),
        (_, n) => return Err(order_refused(cfg.filter, n)),
    })
}

/// Textbook SPH as the driver's baseline runs it: Wendland C6, order 0, the paper's scheme.
fn textbook<P: Physics<f64, 2> + 'static>(
    h: f64,
    setup: &Setup,
    physics: P,
    cfl: f64,
) -> Result<Box<dyn Stepper<f64, 2>>, Error> {
    let m = Model::<WendlandC6, 2, 0, f64, P, Paper>::new(
        h,
        setup.eos,
        physics,
        Params {
            cfl,
            ..Params::textbook()
        },
        setup.domain,
        Par::Seq,
    )?;
    Ok(Box::new(m))
}

/// The model the driver builds for the configuration (`sph2d`'s defaults, `dispatch.rs`).
fn model(cfg: &Config, setup: &Setup) -> Result<Box<dyn Stepper<f64, 2>>, Error> {
    let h = hdx(cfg) * setup.dx;
    let mu = setup.mu;
    let body = UniformBody::with_acceleration(setup.body);
    let name = cfg.scene.info().name;
    let cfl = crate::defaults::default_cfl(name);
    let symplectic = Params {
        integrator: Integrator::Symplectic,
        cfl,
        ..Params::default()
    };
    if cfg.scene == SceneKind::DamBreak {
        let delta = cfg.scene.info().diffusion;
        let thermal = |delta| ThermalDiffusion::from_delta(delta, h, setup.eos.c0, 1.4);
        if cfg.baseline {
            let physics: Surface =
                Terms::new(LaplacianViscosity { mu }, thermal(delta), body, NoShifting);
            return textbook(h, setup, physics, cfl);
        }
        // The truncated support of a free surface wants the FIT exact for constants, and the
        // walls and the diffusion's form are the driver's (all three defaults are the driver's).
        let walls = crate::defaults::sph_i_walls(name, cfg.order);
        let params = Params {
            fit_form: FitForm::Difference,
            walls,
            wall_cap: crate::defaults::wall_cap(walls),
            ..symplectic
        };
        if crate::defaults::hydrostatic_diffusion(name, walls, delta, 0.0, false) {
            let diffusion = HydrostaticDiffusion::from_delta(delta, h, setup.eos.c0, 1.4);
            let physics: SurfaceHydrostatic =
                Terms::new(LaplacianViscosity { mu }, diffusion, body, NoShifting);
            return sph_i(cfg, h, setup, physics, params);
        }
        let physics: Surface =
            Terms::new(LaplacianViscosity { mu }, thermal(delta), body, NoShifting);
        return sph_i(cfg, h, setup, physics, params);
    }
    if cfg.baseline {
        let shifting = FickianShifting { coefficient: 0.3 };
        let physics: Shifted = Terms::new(LaplacianViscosity { mu }, NoDiffusion, body, shifting);
        return textbook(h, setup, physics, cfl);
    }
    let physics: Remeshed = Terms::new(LaplacianViscosity { mu }, NoDiffusion, body, NoShifting);
    sph_i(cfg, h, setup, physics, symplectic)
}

/// The refusal of an order this page does not run.
fn order_refused(filter: FilterKind, n: usize) -> Error {
    let requirement = match (filter, n <= filter.max_order()) {
        (FilterKind::Rational9, false) => "admissible for rational-9: 0..=4",
        (FilterKind::WendlandC6, false) => "admissible for wendland-c6: 0..=3",
        (_, true) => {
            "compiled into the page: 0..=2 (the native driver runs every admissible order)"
        }
    };
    Error::InvalidParameter {
        name: "order",
        value: n as f64,
        requirement,
    }
}

impl SceneKind {
    /// The scene's description in the library.
    fn info(self) -> SceneInfo {
        match self {
            SceneKind::TaylorGreen => TaylorGreen::default().info(),
            SceneKind::DoubleShearLayer => DoubleShearLayer::default().info(),
            SceneKind::DamBreak => DamBreak::default().info(),
        }
    }

    /// The scene's default resolution and end time in the driver (`SceneInfo`).
    pub fn defaults(self) -> (usize, f64) {
        let info = self.info();
        (info.resolution, info.t_end)
    }
}

/// One scene run by one model.
pub struct Pane {
    cfg: Config,
    scene: Box<dyn Scene>,
    model: Box<dyn Stepper<f64, 2>>,
    particles: ModelParticles<f64, 2>,
    lattice: Lattice<f64, 2>,
    /// SPH-i on a periodic scene: remeshed after every step.
    remeshed: bool,
    /// The scene's velocity scale (c₀ Ma), for colours.
    speed_scale: f64,
    /// The domain's box: lo, hi.
    bounds: [f64; 4],
    /// The particle spacing Δx.
    dx: f64,
    layers: usize,
    h: f64,
    /// The next output time's index (1-based, as the driver counts).
    next: usize,
    /// The first output's sample, and the last output's with its diagnostics.
    first: Sample,
    last: (Sample, Vec<f64>),
    /// Why the run stopped early (an unstable step, a failed remeshing).
    stopped: Option<Error>,
    /// Positions (x, y interleaved) and speeds for drawing, filled by [`Pane::draw_buffers`].
    xy: Vec<f64>,
    speed: Vec<f64>,
}

impl Pane {
    /// The scene set up and its model built; every parameter checked (the library's errors).
    pub fn new(cfg: Config) -> Result<Pane, Error> {
        if cfg.baseline && cfg.order != 0 {
            return Err(Error::InvalidParameter {
                name: "order",
                value: cfg.order as f64,
                requirement: "0 for textbook SPH",
            });
        }
        if cfg.resolution > MAX_RESOLUTION {
            return Err(Error::InvalidParameter {
                name: "resolution",
                value: cfg.resolution as f64,
                requirement: "at most 256 particles per unit length in the browser",
            });
        }
        if !(cfg.t_end.is_finite() && cfg.t_end > 0.0) {
            return Err(Error::InvalidParameter {
                name: "t_end",
                value: cfg.t_end,
                requirement: "finite and positive",
            });
        }
        if !(1..=10_000).contains(&cfg.outputs) {
            return Err(Error::InvalidParameter {
                name: "outputs",
                value: cfg.outputs as f64,
                requirement: "1 to 10000",
            });
        }
        let (scene, mach): (Box<dyn Scene>, f64) = match cfg.scene {
            SceneKind::TaylorGreen => {
                let s = TaylorGreen::default();
                (Box::new(s), s.mach)
            }
            SceneKind::DoubleShearLayer => {
                let s = DoubleShearLayer::default();
                (Box::new(s), s.mach)
            }
            SceneKind::DamBreak => {
                let s = DamBreak::default();
                (Box::new(s), s.mach)
            }
        };
        let filter_support = if cfg.baseline {
            WendlandC6::SUPPORT
        } else {
            match cfg.filter {
                FilterKind::Rational9 => Rational::<9>::SUPPORT,
                FilterKind::WendlandC6 => WendlandC6::SUPPORT,
            }
        };
        let layers = wall_layers(hdx(&cfg) * filter_support)?;
        let mut setup = scene.setup(cfg.resolution, layers)?;
        let mut model = model(&cfg, &setup)?;
        model.start_walls(&mut setup.particles)?;
        let d = model.diagnostics(&setup.particles)?;
        let now = Sample {
            time: model.time(),
            kinetic_energy: d.kinetic_energy,
            enstrophy: None,
            wall_energy: d.wall_energy,
        };
        let diag = scene.diagnostics(cfg.resolution, now, &setup.particles, now, None)?;
        let (lo, hi) = (setup.domain.lo(), setup.domain.hi());
        Ok(Pane {
            cfg,
            remeshed: !cfg.baseline && scene.info().remeshed,
            speed_scale: setup.eos.c0 * mach,
            bounds: [lo[0], lo[1], hi[0], hi[1]],
            dx: setup.dx,
            scene,
            model,
            h: hdx(&cfg) * setup.dx,
            particles: setup.particles,
            lattice: setup.lattice,
            layers,
            next: 1,
            first: now,
            last: (now, diag),
            stopped: None,
            xy: Vec::new(),
            speed: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Whether the run reached its end time or stopped.
    pub fn done(&self) -> bool {
        self.stopped.is_some() || self.model.time() >= self.cfg.t_end * (1.0 - 1e-12)
    }

    /// Up to `max_steps` steps of the driver's loop: Δt = min(the model's, the next output
    /// time − t), a step, the remeshing (SPH-i: Λ₄,₂, mass density, every step), the diagnostics
    /// at each output time. Returns the steps taken; an error stops the run for good (the
    /// state is the one the failed step started from).
    pub fn advance(&mut self, max_steps: usize) -> Result<usize, Error> {
        if let Some(e) = self.stopped {
            return Err(e);
        }
        let mut taken = 0;
        while taken < max_steps && !self.done() {
            match self.one_step() {
                Ok(()) => taken += 1,
                Err(e) => {
                    self.stopped = Some(e);
                    return Err(e);
                }
            }
        }
        Ok(taken)
    }

    fn one_step(&mut self) -> Result<(), Error> {
        let target = self.cfg.t_end * self.next as f64 / self.cfg.outputs as f64;
        let dt = self
            .model
            .dt(&self.particles)?
            .min(target - self.model.time());
        self.model.step(&mut self.particles, dt)?;
        if self.remeshed {
            remesh_at_walls::<Lambda42, f64, 2>(
                &mut self.particles,
                &self.lattice,
                NodeDensity::Mass,
                AtWalls::Mirror,
            )?;
        }
        if self.model.time() >= target * (1.0 - 1e-12) {
            let now = self.sample()?;
            let diag = self.scene.diagnostics(
                self.cfg.resolution,
                now,
                &self.particles,
                self.first,
                Some(self.last.0),
            )?;
            self.last = (now, diag);
            self.next += 1;
        }
        Ok(())
    }

    fn sample(&self) -> Result<Sample, Error> {
        let d = self.model.diagnostics(&self.particles)?;
        Ok(Sample {
            time: self.model.time(),
            kinetic_energy: d.kinetic_energy,
            enstrophy: None,
            wall_energy: d.wall_energy,
        })
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.model.time()
    }
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.model.steps()
    }
    /// Particles.
    pub fn len(&self) -> usize {
        self.particles.len()
    }
    /// Whether the set is empty (never, for a scene).
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }
    /// Σ ½ m |u|² of the fluid now, as the driver's `kinetic_energy` column.
    pub fn kinetic_energy(&self) -> Result<f64, Error> {
        Ok(self.model.diagnostics(&self.particles)?.kinetic_energy)
    }
    /// The exact kinetic energy now (the Taylor–Green vortex's; `None` for a scene without).
    pub fn exact_kinetic_energy(&self) -> Option<f64> {
        (self.cfg.scene == SceneKind::TaylorGreen).then(|| {
            self.first.kinetic_energy * TaylorGreen::default().energy_ratio(self.model.time())
        })
    }
    /// The relative L2 velocity error now (the Taylor–Green vortex's; `None` for a scene
    /// without an analytic solution).
    pub fn l2_error(&self) -> Result<Option<f64>, Error> {
        if self.cfg.scene != SceneKind::TaylorGreen {
            return Ok(None);
        }
        Ok(Some(
            TaylorGreen::default()
                .errors(self.model.time(), &self.particles)?
                .l2,
        ))
    }
    /// The scene's summary at the last output time: the numbers of the driver's summary line.
    pub fn summary(&self) -> Result<String, Error> {
        let (sample, last) = &self.last;
        self.scene.summary(
            *sample,
            last,
            self.cfg.resolution,
            self.layers,
            self.h,
            &self.particles,
        )
    }
    /// Why the run stopped early, if it did.
    pub fn stopped(&self) -> Option<Error> {
        self.stopped
    }

    /// The scene's velocity scale, for colours.
    pub fn speed_scale(&self) -> f64 {
        self.speed_scale
    }
    /// The domain's box: x_lo, y_lo, x_hi, y_hi.
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }
    /// The particle spacing Δx.
    pub fn spacing(&self) -> f64 {
        self.dx
    }

    /// The speeds of the last [`Pane::draw_buffers`].
    pub fn speeds(&self) -> &[f64] {
        &self.speed
    }

    /// Positions (x, y interleaved) and speeds of every particle (NaN for a wall particle),
    /// for drawing.
    pub fn draw_buffers(&mut self) -> (&[f64], &[f64]) {
        self.xy.clear();
        self.speed.clear();
        for (u, t) in self.particles.u().iter().zip(self.particles.extra()) {
            self.speed.push(if t.wall { f64::NAN } else { u.norm() });
        }
        for x in self.particles.x() {
            self.xy.extend([x.x, x.y]);
        }
        (&self.xy, &self.speed)
    }
}
