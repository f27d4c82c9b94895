//! `sph3d`: the 3D driver, for the Taylor–Green vortex at Re 1600 (`sphi::scene::TaylorGreen3d`).
//!
//! ```text
//! cargo run --release --features rayon --example sph3d -- taylor-green --resolution 32
//! cargo run --release --features rayon --example sph3d -- taylor-green --baseline --resolution 48
//! ```
//!
//! Writes to `--out` (default `out/taylor-green-3d`): `diagnostics.csv` (time, step, kinetic
//! energy K, enstrophy Ω from the scheme's velocity gradient, 2νΩ, momentum, the internal energy
//! and what the remeshing alone has changed of K and of the internal energy since t = 0, all per
//! unit mass, and the mass over its initial value), `dissipation.csv`
//! (between consecutive outputs: ε = −ΔK/Δt, the mean 2νΩ and the numerical dissipation
//! ε − 2νΩ), `dissipation.png` (ε and 2νΩ against time with the workshop's DNS points),
//! `kinetic_energy.png`, and `particles.pvd` + `frame_*.vtp` every `--vtk-every` outputs.
//!
//! The same conventions as `sph2d`: SPH-i (rational-9, n = 1, adjoint operators, remeshed every
//! step, symplectic) by default, `--baseline` for textbook SPH (Wendland C6, h/Δx 1.5, midpoint
//! rule); h/Δx defaults per order as in 2D. The build compiles rational-9 and wendland-c6 at
//! n ≤ 2, without shifting for SPH-i and with or without it for the baseline.

use crate::backend::{Backend, Remeshing, Serial};
use crate::defaults::default_hdx;
use crate::sph2d::cli::{RemeshDensityName, RemeshKernelName, RemeshWallsName};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use sphi::model::{
    Adjoint, FickianShifting, Integrator, LaplacianViscosity, Model, ModelParticles, NoBodyForce,
    NoDiffusion, NoShifting, Paper, Params, Physics, Scheme, Shifting, Stepper, Terms, Viscosity,
};
use sphi::scene::{Sample, TGV_RE1600, TaylorGreen3d, energy_budget, enstrophy};
use sphi::{Filter, FitForm, Par};
use sphi_support::files::{Csv, Frame, VtkSeries};
use sphi_support::plot::{self, Axis, Figure, Series, Style};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// The command line of `sph3d`.
#[derive(Parser, Debug, Clone)]
#[command(
    name = "sph3d",
    about = "The 3D SPH-i driver: the Taylor–Green vortex at Re 1600"
)]
pub struct Cli {
    /// The scene (taylor-green).
    pub scene: String,
    /// Particles per box length 2π (N³ particles; default 32).
    #[arg(long, default_value_t = 32)]
    pub resolution: usize,
    /// End time in L/U (default 20, the workshop's).
    #[arg(long, default_value_t = 20.0)]
    pub t_end: f64,
    /// Filter: rational-9 or wendland-c6 (default rational-9 for SPH-i, wendland-c6 for
    /// --baseline).
    #[arg(long)]
    pub filter: Option<String>,
    /// Deconvolution order n (0 to 2; default 1).
    #[arg(long)]
    pub order: Option<usize>,
    /// Textbook SPH (order 0, the FIT replaced by the identity).
    #[arg(long)]
    pub baseline: bool,
    /// h/Δx (default per order, as sph2d: 1.5 at n = 0, 3 at n = 1, 2).
    #[arg(long)]
    pub hdx: Option<f64>,
    /// CFL number of the acoustic limit (default 0.25).
    #[arg(long, default_value_t = 0.25)]
    pub cfl: f64,
    /// Remesh onto the lattice every k steps (0: never; default 1 for SPH-i, 0 for --baseline).
    #[arg(long)]
    pub remesh: Option<usize>,
    /// The remeshing kernel.
    #[arg(long, value_enum, default_value_t = RemeshKernelName::Lambda42)]
    pub remesh_kernel: RemeshKernelName,
    /// The remeshed nodes' density: their remeshed mass over the cell volume (mass exact), or
    /// ρ(p) of their remeshed pressure (ρ and p agree; mass no longer exact).
    #[arg(long, value_enum, default_value_t = RemeshDensityName::Mass)]
    pub remesh_density: RemeshDensityName,
    /// Fickian shifting coefficient (--baseline only; default 0).
    #[arg(long, default_value_t = 0.0)]
    pub shifting: f64,
    /// Mach number U/c₀ (default 0.1).
    #[arg(long, default_value_t = 0.1)]
    pub mach: f64,
    /// Reynolds number (default 1600).
    #[arg(long, default_value_t = 1600.0)]
    pub reynolds: f64,
    /// Number of output times (default 40: every 0.5 of the default run).
    #[arg(long, default_value_t = 40)]
    pub outputs: usize,
    /// A VTK frame every k outputs (0: none; default 8).
    #[arg(long, default_value_t = 8)]
    pub vtk_every: usize,
    /// Output directory (default out/taylor-green-3d).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// One thread (the default uses rayon on every core; results are identical).
    #[arg(long)]
    pub serial: bool,
    /// No progress bar, no estimate.
    #[arg(long)]
    pub quiet: bool,
    /// Check the configuration and print its estimate (particles, steps, memory, output), but
    /// do not run.
    #[arg(long)]
    pub dry_run: bool,
}

/// A checked configuration.
#[derive(Clone, Debug)]
pub struct Config {
    /// The command line, every option filled in.
    pub cli: Cli,
    /// Filter name.
    pub filter: String,
    /// Order.
    pub order: usize,
    /// h/Δx.
    pub hdx: f64,
    /// Remeshing period (0: never).
    pub remesh: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Thread choice.
    pub par: Par,
}

/// Checks the command line; every refusal names the option and its allowed range.
pub fn config(cli: Cli) -> Result<Config, String> {
    if cli.scene != "taylor-green" {
        return Err(format!(
            "unknown scene '{}': sph3d runs taylor-green",
            cli.scene
        ));
    }
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("--{name} {v} must be finite and positive"))
        }
    };
    if !(4..=1024).contains(&cli.resolution) {
        return Err(format!(
            "--resolution {} is out of range: choose 4..=1024 particles per box length",
            cli.resolution
        ));
    }
    positive("t-end", cli.t_end)?;
    positive("cfl", cli.cfl)?;
    positive("reynolds", cli.reynolds)?;
    if !(cli.mach.is_finite() && cli.mach > 0.0 && cli.mach <= 0.3) {
        return Err(format!(
            "--mach {} must be in (0, 0.3] (weakly compressible)",
            cli.mach
        ));
    }
    if !(cli.shifting.is_finite() && (0.0..=1.0).contains(&cli.shifting)) {
        return Err(format!("--shifting {} must be in [0, 1]", cli.shifting));
    }
    if cli.shifting > 0.0 && !cli.baseline {
        return Err("--shifting is compiled for --baseline only (SPH-i remeshes)".into());
    }
    if cli.outputs == 0 {
        return Err("--outputs must be at least 1".into());
    }
    let filter = cli.filter.clone().unwrap_or_else(|| {
        if cli.baseline {
            "wendland-c6"
        } else {
            "rational-9"
        }
        .to_string()
    });
    if filter != "rational-9" && filter != "wendland-c6" {
        return Err(format!(
            "--filter {filter}: sph3d compiles rational-9 and wendland-c6"
        ));
    }
    let order = match (cli.order, cli.baseline) {
        (Some(n), true) if n != 0 => {
            return Err(format!(
                "--baseline is textbook SPH and needs --order 0, not {n}"
            ));
        }
        (Some(n), _) if n > 2 => return Err(format!("--order {n}: sph3d compiles n <= 2")),
        (Some(n), _) => n,
        (None, true) => 0,
        (None, false) => 1,
    };
    let hdx = cli.hdx.unwrap_or_else(|| default_hdx(&filter, order));
    positive("hdx", hdx)?;
    let remesh = cli.remesh.unwrap_or(if cli.baseline { 0 } else { 1 });
    let out = cli
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/taylor-green-3d"));
    #[allow(unused_mut)]
    let mut par = Par::Seq;
    #[cfg(feature = "rayon")]
    if !cli.serial {
        par = Par::rayon();
    }
    Ok(Config {
        cli,
        filter,
        order,
        hdx,
        remesh,
        out,
        par,
    })
}

/// [`config`] of the arguments `args` (without the program name), as the executable parses
/// them.
pub fn parse<I, S>(args: I) -> Result<Config, String>
where
    I: IntoIterator<Item = S>,
    S: Into<std::ffi::OsString> + Clone,
{
    let argv =
        std::iter::once(std::ffi::OsString::from("sph3d")).chain(args.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(argv).map_err(|e| crate::sph2d::cli::one_line(&e))?;
    config(cli)
}

impl Config {
    /// The run as the budget sees it ([`crate::budget::estimate`]): a frame every `--vtk-every`
    /// outputs and one at the start, with the fields `simulate` writes (three scalars and the
    /// velocity).
    pub fn budget(&self) -> crate::budget::Run<'_> {
        let frames = match self.cli.vtk_every {
            0 => 0,
            k => (self.cli.outputs / k) as u64 + 1,
        };
        crate::budget::Run {
            t_end: self.cli.t_end,
            outputs: self.cli.outputs,
            frames,
            frame_fields: (3, 1),
            bytes_per_particle: crate::budget::BYTES_PER_PARTICLE_3D,
            out: &self.out,
        }
    }
}

/// A finished run (or, with `--dry-run`, an empty one: no line, no steps).
#[derive(Clone, Debug)]
pub struct Summary {
    /// The line the driver prints.
    pub line: String,
    /// Time steps taken.
    pub steps: usize,
    /// Per output: (t, K, Ω).
    pub samples: Vec<[f64; 3]>,
    /// Σ m u at every output (periodic box, no body force: conserved).
    pub momentum: Vec<[f64; 3]>,
    /// Σ m |u| at the start, the scale of the momentum's round-off.
    pub momentum_scale: f64,
}

/// Runs the configuration with its monomorphised model in this process.
pub fn run(cfg: &Config) -> Result<Summary, String> {
    run_on(cfg, &mut Serial::default())
}

/// Runs the configuration with its monomorphised model on `backend`.
pub fn run_on(cfg: &Config, backend: &mut dyn Backend<3>) -> Result<Summary, String> {
    type R9 = sphi::Rational<9>;
    type C6 = sphi::WendlandC6;
    let b = backend;
    match (cfg.filter.as_str(), cfg.order, cfg.cli.baseline) {
        ("rational-9", 0, true) => baseline::<R9>(cfg, b),
        ("wendland-c6", 0, true) => baseline::<C6>(cfg, b),
        ("rational-9", 0, false) => sph_i::<R9, 0>(cfg, b),
        ("rational-9", 1, false) => sph_i::<R9, 1>(cfg, b),
        ("rational-9", 2, false) => sph_i::<R9, 2>(cfg, b),
        ("wendland-c6", 0, false) => sph_i::<C6, 0>(cfg, b),
        ("wendland-c6", 1, false) => sph_i::<C6, 1>(cfg, b),
        ("wendland-c6", 2, false) => sph_i::<C6, 2>(cfg, b),
        (f, n, _) => Err(format!(
            "filter {f} at order {n} is not compiled into sph3d"
        )),
    }
}

type Viscous = LaplacianViscosity<f64>;

fn baseline<F: Filter>(cfg: &Config, b: &mut dyn Backend<3>) -> Result<Summary, String> {
    if cfg.cli.shifting > 0.0 {
        model::<F, 0, FickianShifting<f64>, Paper>(cfg, b)
    } else {
        model::<F, 0, NoShifting, Paper>(cfg, b)
    }
}

fn sph_i<F: Filter, const N: usize>(
    cfg: &Config,
    b: &mut dyn Backend<3>,
) -> Result<Summary, String> {
    model::<F, N, NoShifting, Adjoint>(cfg, b)
}

fn model<F: Filter, const N: usize, Sh: Shifting<f64>, S: Scheme<f64> + Default>(
    cfg: &Config,
    backend: &mut dyn Backend<3>,
) -> Result<Summary, String> {
    let scene = TaylorGreen3d {
        reynolds: cfg.cli.reynolds,
        mach: cfg.cli.mach,
        ..TaylorGreen3d::default()
    };
    // The memory first: the particle set itself can exceed the machine.
    crate::budget::memory(
        cfg.cli.resolution.pow(3),
        crate::budget::BYTES_PER_PARTICLE_3D,
    )?;
    let setup = scene.setup(cfg.cli.resolution).map_err(io)?;
    let h = cfg.hdx * setup.dx;
    let physics = Terms::new(
        Viscous::with_mu(setup.mu),
        NoDiffusion,
        NoBodyForce,
        Sh::with_coefficient(cfg.cli.shifting),
    );
    let params = Params {
        cfl: cfg.cli.cfl,
        textbook: cfg.cli.baseline,
        fit_form: FitForm::Direct,
        integrator: if cfg.cli.baseline {
            Integrator::Midpoint
        } else {
            Integrator::Symplectic
        },
        ..Params::default()
    };
    let mut m =
        Model::<F, 3, N, f64, _, S>::new(h, setup.eos, physics, params, setup.domain, cfg.par)
            .map_err(io)?;
    let limits = m.worst_time_step_limits();
    let estimate = crate::budget::estimate(&cfg.budget(), setup.particles.len(), limits)?;
    if !cfg.cli.quiet {
        eprintln!("sph3d: {estimate}");
    }
    if cfg.cli.dry_run {
        return Ok(Summary {
            line: String::new(),
            steps: 0,
            samples: Vec::new(),
            momentum: Vec::new(),
            momentum_scale: 0.0,
        });
    }
    let label = format!(
        "{} n={}{} h/dx={} remesh={}/{}{}{}",
        F::NAME,
        N,
        if cfg.cli.baseline {
            " (textbook SPH)"
        } else {
            " adjoint"
        },
        cfg.hdx,
        cfg.remesh,
        format!("{:?}", cfg.cli.remesh_kernel).to_lowercase(),
        if cfg.cli.remesh_density == RemeshDensityName::Pressure {
            "/density-from-pressure"
        } else {
            ""
        },
        if cfg.cli.shifting > 0.0 {
            format!(" shifting={}", cfg.cli.shifting)
        } else {
            String::new()
        },
    );
    simulate(
        cfg,
        &mut m,
        setup.particles,
        &setup.lattice,
        &scene,
        &label,
        backend,
    )
}

fn io(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// What the run loop needs from a model beyond the library's [`Stepper`]: object safe, so that
/// the loop and its outputs compile once for every model type.
trait Gradient: Stepper<f64, 3> {
    /// The scheme's velocity gradient of `q`, sorted by a cell list of its own: the de-filtered
    /// one of SPH-i from a fresh FIT, the textbook one for the baseline.
    fn velocity_gradient(
        &self,
        par: Par,
        q: &mut ModelParticles<f64, 3>,
    ) -> Result<Vec<nalgebra::Matrix3<f64>>, sphi::Error>;
}

impl<F: Filter, const N: usize, P: Physics<f64, 3>, S: Scheme<f64>> Gradient
    for Model<F, 3, N, f64, P, S>
{
    fn velocity_gradient(
        &self,
        par: Par,
        q: &mut ModelParticles<f64, 3>,
    ) -> Result<Vec<nalgebra::Matrix3<f64>>, sphi::Error> {
        crate::gradient::velocity_gradient(self, par, q)
    }
}

fn simulate(
    cfg: &Config,
    model: &mut dyn Gradient,
    p: ModelParticles<f64, 3>,
    lattice: &sphi::model::Lattice<f64, 3>,
    scene: &TaylorGreen3d,
    label: &str,
    backend: &mut dyn Backend<3>,
) -> Result<Summary, String> {
    let writes = backend.writes();
    if writes {
        std::fs::create_dir_all(&cfg.out).map_err(io)?;
    }
    let header = [
        "time",
        "step",
        "kinetic_energy",
        "enstrophy",
        "two_nu_enstrophy",
        "momentum_x",
        "momentum_y",
        "momentum_z",
        "internal_energy",
        "kinetic_energy_by_remeshing",
        "internal_energy_by_remeshing",
        "mass_over_initial",
    ];
    let mut csv = if writes {
        Some(Csv::create(&cfg.out.join("diagnostics.csv"), &header).map_err(io)?)
    } else {
        None
    };
    let mut vtk = VtkSeries::new(&cfg.out);
    let nu = scene.nu();
    // K as the mean of |u|²/2 per unit mass (the volume mean at ρ = ρ₀).
    let mass: f64 = p.m().iter().sum();
    let momentum_scale: f64 = p.m().iter().zip(p.u()).map(|(m, u)| m * u.norm()).sum();
    let n = p.len();
    backend.start(model, p)?;
    let mut samples = Vec::new();
    let mut momentum = Vec::new();
    let mut outputs = 0usize;
    // What the remeshing alone changed of the energies (per unit mass, summed since t = 0).
    let mut by_remeshing = [0.0; 2];
    let mut record = |model: &dyn Gradient,
                      p: &ModelParticles<f64, 3>,
                      by_remeshing: [f64; 2]|
     -> Result<(), String> {
        let Some(csv) = csv.as_mut() else {
            return Ok(());
        };
        let mut q = p.clone();
        let grad = model.velocity_gradient(cfg.par, &mut q).map_err(io)?;
        let omega = enstrophy(&q, &grad).map_err(io)?;
        let d = model.diagnostics(p).map_err(io)?;
        let mom: [f64; 3] = d.momentum.into();
        let k = d.kinetic_energy / mass;
        csv.row(&[
            model.time(),
            model.steps() as f64,
            k,
            omega,
            2.0 * nu * omega,
            mom[0],
            mom[1],
            mom[2],
            d.internal_energy / mass,
            by_remeshing[0],
            by_remeshing[1],
            d.mass / mass,
        ])
        .map_err(io)?;
        samples.push([model.time(), k, omega]);
        momentum.push(mom);
        if cfg.cli.vtk_every > 0 && outputs.is_multiple_of(cfg.cli.vtk_every) {
            let x: Vec<[f64; 3]> = q.x().iter().map(|v| (*v).into()).collect();
            let u: Vec<[f64; 3]> = q.u().iter().map(|v| (*v).into()).collect();
            let curl: Vec<f64> = grad
                .iter()
                .map(|g| {
                    let w = [
                        g[(2, 1)] - g[(1, 2)],
                        g[(0, 2)] - g[(2, 0)],
                        g[(1, 0)] - g[(0, 1)],
                    ];
                    (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
                })
                .collect();
            let wall = vec![false; q.len()];
            let frame = Frame {
                x: &x,
                scalars: &[
                    ("vorticity_magnitude", &curl),
                    ("pressure", q.p()),
                    ("density", q.rho()),
                ],
                vectors: &[("velocity", &u)],
                wall: &wall,
            };
            vtk.write(model.time(), &frame).map_err(io)?;
        }
        outputs += 1;
        Ok(())
    };
    // Recorded where the whole set is; every process learns whether that worked.
    let mut checkpoint = |model: &dyn Gradient, backend: &mut dyn Backend<3>, by: [f64; 2]| {
        let done = match backend.whole() {
            Some(p) => record(model, &p, by),
            None => Ok(()),
        };
        let go_on = backend.agree(done.is_ok());
        done.map(|()| go_on)
    };
    let mut go_on = checkpoint(model, backend, by_remeshing)?;
    let bar = if cfg.cli.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .map_err(io)?,
    );
    let start = Instant::now();
    let t_end = cfg.cli.t_end;
    let mut next = 1;
    let mut stopped = None;
    while go_on && model.time() < t_end * (1.0 - 1e-12) {
        let target = t_end * next as f64 / cfg.cli.outputs as f64;
        let left = target - model.time();
        let step = backend
            .dt(model)
            .and_then(|dt| backend.step(model, dt.min(left)));
        if let Err(e) = step {
            stopped = Some(e);
            break;
        }
        if cfg.remesh > 0 && model.steps().is_multiple_of(cfg.remesh) {
            let energies = |backend: &mut dyn Backend<3>| {
                backend
                    .diagnostics(model)
                    .map(|d| [d.kinetic_energy / mass, d.internal_energy / mass])
            };
            let before = energies(backend);
            let how = Remeshing {
                kernel: cfg.cli.remesh_kernel,
                density: cfg.cli.remesh_density,
                // The 3D vortex is periodic: no walls to mirror.
                walls: RemeshWallsName::Renormalise,
            };
            if let Err(e) = backend.remesh(how, model, lattice) {
                stopped = Some(format!("remeshing failed: {e}"));
                break;
            }
            match (before, energies(backend)) {
                (Ok(b), Ok(a)) => {
                    by_remeshing[0] += a[0] - b[0];
                    by_remeshing[1] += a[1] - b[1];
                }
                (Err(e), _) | (_, Err(e)) => {
                    stopped = Some(e);
                    break;
                }
            }
        }
        if model.time() >= target * (1.0 - 1e-12) {
            go_on = checkpoint(model, backend, by_remeshing)?;
            next += 1;
        }
        bar.set_position((1000.0 * model.time() / t_end) as u64);
        bar.set_message(format!(
            "{:.3} / {t_end} ({} steps)",
            model.time(),
            model.steps()
        ));
    }
    bar.finish_and_clear();
    let wall_seconds = start.elapsed().as_secs_f64();
    if !writes {
        // A process that does not write: the run's outcome without the outputs.
        return match stopped {
            Some(e) => Err(format!("STOPPED: {e}")),
            None => Ok(Summary {
                line: String::new(),
                steps: model.steps(),
                samples: Vec::new(),
                momentum: Vec::new(),
                momentum_scale,
            }),
        };
    }
    let budget: Vec<Sample> = samples
        .iter()
        .map(|&[time, kinetic_energy, omega]| Sample {
            time,
            kinetic_energy,
            enstrophy: Some(omega),
            wall_energy: 0.0,
        })
        .collect();
    let rates = energy_budget(&budget, nu);
    Csv::write(
        &cfg.out.join("dissipation.csv"),
        &[
            "time",
            "dissipation",
            "two_nu_enstrophy",
            "numerical_dissipation",
        ],
        &rates.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
    )
    .map_err(io)?;
    figures(cfg, &samples, &rates)?;
    let peak = rates
        .iter()
        .max_by(|a, b| a[1].total_cmp(&b[1]))
        .map_or("–".to_string(), |r| {
            format!("{:.5} at t={:.2}", r[1], r[0])
        });
    let last = samples.last().copied().unwrap_or([0.0; 3]);
    let line = format!(
        "taylor-green-3d | {label} | {n} particles | {} steps to t={:.3} | K {:.5}, peak ε {peak} (DNS {:.5} at {:.2}) | {:.1} s, {:.3e} particle-steps/s",
        model.steps(),
        last[0],
        last[1],
        TGV_RE1600[3][2],
        TGV_RE1600[3][0],
        wall_seconds,
        n as f64 * model.steps() as f64 / wall_seconds.max(1e-9),
    );
    let summary = Summary {
        line,
        steps: model.steps(),
        samples,
        momentum,
        momentum_scale,
    };
    match stopped {
        Some(e) => Err(format!(
            "{} | STOPPED: {e} (output so far is in {})",
            summary.line,
            cfg.out.display()
        )),
        None => Ok(summary),
    }
}

fn figures(cfg: &Config, samples: &[[f64; 3]], rates: &[[f64; 4]]) -> Result<(), String> {
    let col = |rows: &[[f64; 4]], c: usize| rows.iter().map(|r| (r[0], r[c])).collect::<Vec<_>>();
    let (eps, phys) = (col(rates, 1), col(rates, 2));
    let dns_eps: Vec<(f64, f64)> = TGV_RE1600.iter().map(|r| (r[0], r[2])).collect();
    let dns_k: Vec<(f64, f64)> = TGV_RE1600.iter().map(|r| (r[0], r[1])).collect();
    let k: Vec<(f64, f64)> = samples.iter().map(|s| (s[0], s[1])).collect();
    let fig = Figure {
        title: "Taylor–Green vortex, Re 1600: dissipation rate".into(),
        x: Axis::linear("t U/L"),
        y: Axis::linear("rate"),
        series: vec![
            Series {
                label: "ε = −dK/dt".into(),
                points: &eps,
                style: Style::nth(0),
            },
            Series {
                label: "2νΩ".into(),
                points: &phys,
                style: Style::nth(1),
            },
            Series {
                label: "DNS ε (workshop, 512³)".into(),
                points: &dns_eps,
                style: Style::nth(2).points(),
            },
        ],
    };
    plot::lines(&cfg.out.join("dissipation.png"), &fig).map_err(io)?;
    let fig = Figure {
        title: "Taylor–Green vortex, Re 1600: kinetic energy".into(),
        x: Axis::linear("t U/L"),
        y: Axis::linear("K / U²"),
        series: vec![
            Series {
                label: "K".into(),
                points: &k,
                style: Style::nth(0),
            },
            Series {
                label: "DNS (workshop, 512³)".into(),
                points: &dns_k,
                style: Style::nth(2).points(),
            },
        ],
    };
    plot::lines(&cfg.out.join("kinetic_energy.png"), &fig).map_err(io)
}

/// The driver's `main`: parses `std::env::args`, runs, prints the summary line (or the refusal,
/// in one line) and returns the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!(
                "sph3d: {} (scene: taylor-green; --help for options)",
                crate::sph2d::cli::one_line(&e)
            );
            return ExitCode::FAILURE;
        }
    };
    match config(cli).and_then(|cfg| run(&cfg)) {
        Ok(s) => {
            if !s.line.is_empty() {
                println!("{}", s.line);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sph3d: {e}");
            ExitCode::FAILURE
        }
    }
}
