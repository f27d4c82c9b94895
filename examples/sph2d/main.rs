//! `sph2d`: the bundled 2D driver for the SPH-i model.
//!
//! ```text
//! cargo run --release --features rayon --example sph2d -- taylor-green
//! cargo run --release --features rayon --example sph2d -- poiseuille --filter wendland-c4 --order 1
//! cargo run --release --features rayon --example sph2d -- cavity --resolution 40
//! cargo run --release --features rayon --example sph2d -- taylor-green --order 0 --baseline
//! ```
//!
//! Writes to `--out` (default `out/<scene>`): `particles.pvd` + `frame_*.vtp` (ParaView),
//! `diagnostics.csv`, `snapshot.png` (final speed field with a colour bar), `diagnostics.png`,
//! and per scene `profile.csv` (Poiseuille) or `centerline_u.csv`/`centerline_v.csv` (cavity).

mod output;
mod plot;

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::Vector2;
use output::{Csv, Frame, VtkSeries};
use sphi::model::{
    Diffusion, Eos, FickianShifting, LaplacianViscosity, Model, ModelParticles, Newtonian,
    NoDiffusion, NoShifting, Params, Shifting, Terms, ThermalDiffusion, UniformBody, Viscosity,
};
use sphi::scene::{Cavity, GHIA_U_RE100, GHIA_V_RE100, Poiseuille, TaylorGreen};
use sphi::{Domain, Filter, Par};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ViscousForm {
    Laplacian,
    Stress,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Scene {
    TaylorGreen,
    Poiseuille,
    Cavity,
}

impl Scene {
    fn name(self) -> &'static str {
        match self {
            Scene::TaylorGreen => "taylor-green",
            Scene::Poiseuille => "poiseuille",
            Scene::Cavity => "cavity",
        }
    }
}

/// The 2D SPH-i driver: Taylor–Green vortex, Poiseuille flow, lid-driven cavity.
#[derive(Parser, Debug)]
#[command(name = "sph2d", allow_negative_numbers = true)]
struct Cli {
    /// Scene to run.
    #[arg(value_enum)]
    scene: Scene,
    /// Filter: gaussian (cut at 4h), wendland-c2, wendland-c4, wendland-c6, cubic-spline,
    /// quintic-spline, rational-9.
    #[arg(long)]
    filter: Option<String>,
    /// Deconvolution order n (0 up to the filter's maximum).
    #[arg(long)]
    order: Option<usize>,
    /// Textbook weakly compressible SPH (order 0, FIT skipped): the baseline for comparisons.
    #[arg(long)]
    baseline: bool,
    /// Particles per unit length (across the channel for Poiseuille).
    #[arg(long)]
    resolution: Option<usize>,
    /// End time (for the cavity: the longest time to wait for a steady state).
    #[arg(long)]
    t_end: Option<f64>,
    /// CFL number of the acoustic time-step limit, in (0, 1].
    #[arg(long)]
    cfl: Option<f64>,
    /// Smoothing length over particle spacing h/Δx.
    #[arg(long)]
    hdx: Option<f64>,
    /// Fickian shifting coefficient A (0 turns shifting off).
    #[arg(long)]
    shifting: Option<f64>,
    /// Thermal diffusion of (4.7) as δ-SPH's δ: α = δ h c₀/(γ − 1) with γ = 1.4, so that the net
    /// density diffusion is δ h c₀ ∇²ρ (0, the default, turns the terms off; 0.1–1 damps
    /// pressure noise, at a smaller time step).
    #[arg(long, default_value_t = 0.0)]
    diffusion: f64,
    /// Viscous term: laplacian (Morris form, damps particle noise) or stress (D(σ|φ) of the
    /// de-filtered velocity gradient, as (4.8) writes it).
    #[arg(long, value_enum, default_value_t = ViscousForm::Laplacian)]
    viscosity: ViscousForm,
    /// Number of output times.
    #[arg(long, default_value_t = 20)]
    outputs: usize,
    /// Output directory (default out/<scene>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run on one thread (the default uses rayon on every core; results are identical).
    #[arg(long)]
    serial: bool,
}

/// The filters the driver compiles, with the orders it monomorphises for each (every
/// admissible order, except the Gaussian's, which stops at 3 to bound the build time).
macro_rules! filters {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        const FILTER_NAMES: &[&str] = &[$($name),*];

        /// The highest order the driver runs for `filter`.
        fn max_order(filter: &str) -> Option<usize> {
            match filter {
                $($name => [$($n),*].last().copied(),)*
                _ => None,
            }
        }

        fn dispatch(cfg: &Config) -> Result<String, String> {
            match (cfg.filter.as_str(), cfg.order) {
                $($(($name, $n) => run::<$f, $n>(cfg),)*)*
                (f, n) => Err(format!("order {n} is not admissible for {f}")),
            }
        }
    };
}

filters! {
    "gaussian" => sphi::Gaussian<4>: [0 1 2 3];
    "wendland-c2" => sphi::WendlandC2: [0 1];
    "wendland-c4" => sphi::WendlandC4: [0 1 2];
    "wendland-c6" => sphi::WendlandC6: [0 1 2 3];
    "cubic-spline" => sphi::CubicSpline: [0 1];
    "quintic-spline" => sphi::QuinticSpline: [0 1 2];
    "rational-9" => sphi::Rational<9>: [0 1 2 3 4];
}

/// Default h/Δx per order, from `docs/accuracy.md` ("where deconvolution pays", 2D): order 0
/// at the usual 1.5; order n ≥ 1 where it starts to beat order 0 on a regular lattice with
/// margin. Below these, the deconvolved kernels alias on the lattice and lose.
fn default_hdx(filter: &str, order: usize) -> f64 {
    match (filter, order) {
        (_, 0) => 1.5,
        ("gaussian", _) => 2.0,
        ("rational-9", 1) => 2.5,
        ("rational-9", _) => 3.0,
        _ => 3.0,
    }
}

#[derive(Clone, Debug)]
struct Config {
    scene: Scene,
    filter: String,
    order: usize,
    baseline: bool,
    resolution: usize,
    t_end: f64,
    cfl: f64,
    hdx: f64,
    shifting: f64,
    diffusion: f64,
    viscosity: ViscousForm,
    outputs: usize,
    out: PathBuf,
    par: Par,
}

fn config(cli: Cli) -> Result<Config, String> {
    let scene = cli.scene;
    let filter = cli.filter.unwrap_or_else(|| "wendland-c6".into());
    let max = max_order(&filter).ok_or_else(|| {
        format!(
            "unknown filter '{filter}': choose {}",
            FILTER_NAMES.join(", ")
        )
    })?;
    let order = match (cli.order, cli.baseline) {
        (Some(n), true) if n != 0 => {
            return Err(format!(
                "--baseline is textbook SPH and needs --order 0, not {n}"
            ));
        }
        (Some(n), _) => n,
        (None, true) => 0,
        (None, false) => max.min(1),
    };
    if order > max {
        return Err(format!(
            "order {order} is not admissible for {filter}: choose 0..={max}"
        ));
    }
    let resolution = cli.resolution.unwrap_or(match scene {
        Scene::TaylorGreen => 32,
        Scene::Poiseuille => 20,
        Scene::Cavity => 40,
    });
    if !(4..=4096).contains(&resolution) {
        return Err(format!(
            "--resolution {resolution} is out of range: choose 4..=4096 particles per unit length"
        ));
    }
    let t_end = cli.t_end.unwrap_or(match scene {
        Scene::TaylorGreen => 1.0,
        Scene::Poiseuille => 1.0,
        Scene::Cavity => 40.0,
    });
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("--t-end {t_end} must be finite and positive"));
    }
    let cfl = cli.cfl.unwrap_or(0.25);
    if !(cfl > 0.0 && cfl <= 1.0) {
        return Err(format!("--cfl {cfl} must be in (0, 1]"));
    }
    let hdx = cli.hdx.unwrap_or_else(|| default_hdx(&filter, order));
    if !(hdx.is_finite() && (1.0..=6.0).contains(&hdx)) {
        return Err(format!("--hdx {hdx} must be in [1, 6]"));
    }
    let shifting = cli.shifting.unwrap_or(match scene {
        Scene::Poiseuille => 0.0,
        _ => 0.3,
    });
    if !(shifting.is_finite() && shifting >= 0.0) {
        return Err(format!(
            "--shifting {shifting} must be finite and non-negative"
        ));
    }
    if !(cli.diffusion.is_finite() && (0.0..=10.0).contains(&cli.diffusion)) {
        return Err(format!("--diffusion {} must be in [0, 10]", cli.diffusion));
    }
    if cli.outputs == 0 || cli.outputs > 10_000 {
        return Err(format!("--outputs {} must be in 1..=10000", cli.outputs));
    }
    let out = cli
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(scene.name()));
    std::fs::create_dir_all(&out)
        .and_then(|()| std::fs::write(out.join(".write-test"), b""))
        .and_then(|()| std::fs::remove_file(out.join(".write-test")))
        .map_err(|e| format!("cannot write to output directory {}: {e}", out.display()))?;
    #[allow(unused_mut)]
    let mut par = Par::Seq;
    #[cfg(feature = "rayon")]
    if !cli.serial {
        par = Par::rayon();
    }
    let _ = cli.serial;
    Ok(Config {
        scene,
        filter,
        order,
        baseline: cli.baseline,
        resolution,
        t_end,
        cfl,
        hdx,
        shifting,
        diffusion: cli.diffusion,
        viscosity: cli.viscosity,
        outputs: cli.outputs,
        out,
        par,
    })
}

/// What a scene contributes to the generic run loop. The driver gives every scene the same
/// body-force type (zero where a scene has none) to halve the number of monomorphisations;
/// the library's `NoBodyForce` removes the term entirely (see `benches/steps.rs`).
struct Setup<B> {
    particles: ModelParticles<f64, 2>,
    domain: Domain<f64, 2>,
    eos: Eos<f64>,
    mu: f64,
    body: B,
    /// Particle spacing.
    dx: f64,
    /// Column names of the diagnostics rows (after time, step, kinetic energy).
    columns: Vec<&'static str>,
}

type Diag<'a> = dyn FnMut(f64, &ModelParticles<f64, 2>, &mut Vec<f64>) + 'a;

struct Outcome {
    particles: ModelParticles<f64, 2>,
    time: f64,
    steps: usize,
    rows: Vec<Vec<f64>>,
    wall_seconds: f64,
    stopped: Option<String>,
}

/// The run loop shared by every scene; the viscosity and diffusion get their coefficients
/// from the scene (μ) and the run (`--diffusion` δ, with h and c₀) here.
fn simulate<F: Filter, const N: usize, V: WithMu, H: WithDelta, S: Shifting<f64>>(
    cfg: &Config,
    setup: Setup<UniformBody<f64, 2>>,
    viscosity: V,
    diffusion: H,
    shifting: S,
    diag: &mut Diag<'_>,
    steady: &mut dyn FnMut(&[Vec<f64>]) -> bool,
) -> Result<Outcome, String> {
    let h = cfg.hdx * setup.dx;
    let terms = Terms {
        viscosity: viscosity.with_mu(setup.mu),
        diffusion: diffusion.with_delta(cfg.diffusion, h, setup.eos.c0),
        body: setup.body,
        shifting,
    };
    let params = Params {
        cfl: cfg.cfl,
        textbook: cfg.baseline,
        ..Params::default()
    };
    let mut model =
        Model::<F, 2, N, f64, _, _, _, _>::new(h, setup.eos, terms, params, setup.domain, cfg.par)
            .map_err(|e| e.to_string())?;
    let mut p = setup.particles;
    let mut header = vec!["time", "step", "kinetic_energy"];
    header.extend(&setup.columns);
    let mut csv =
        Csv::create(&cfg.out.join("diagnostics.csv"), &header).map_err(|e| e.to_string())?;
    let mut vtk = VtkSeries::new(&cfg.out);
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .unwrap(),
    );
    let mut rows = Vec::new();
    let mut record = |model: &Model<F, 2, N, f64, V, H, UniformBody<f64, 2>, S>,
                      p: &ModelParticles<f64, 2>,
                      vtk: &mut VtkSeries,
                      rows: &mut Vec<Vec<f64>>|
     -> Result<(), String> {
        let t = model.time();
        let mut row = vec![t, model.steps() as f64, model.diagnostics(p).kinetic_energy];
        diag(t, p, &mut row);
        csv.row(&row).map_err(|e| e.to_string())?;
        rows.push(row);
        let (x, u) = columns(p);
        let frame = Frame {
            x: &x,
            u: &u,
            p: p.p(),
            rho: p.rho(),
            wall: &walls(p),
        };
        vtk.write(t, &frame).map_err(|e| e.to_string())
    };
    record(&model, &p, &mut vtk, &mut rows)?;
    let start = Instant::now();
    let mut next = 1;
    let mut stopped = None;
    while model.time() < cfg.t_end * (1.0 - 1e-12) {
        let target = cfg.t_end * next as f64 / cfg.outputs as f64;
        let dt = model.dt(&p).min(target - model.time());
        if let Err(e) = model.step(&mut p, dt) {
            stopped = Some(e.to_string());
            break;
        }
        if model.time() >= target * (1.0 - 1e-12) {
            record(&model, &p, &mut vtk, &mut rows)?;
            next += 1;
            if steady(&rows) {
                break;
            }
        }
        bar.set_position((1000.0 * model.time() / cfg.t_end) as u64);
        bar.set_message(format!(
            "{:.4} / {} ({} steps)",
            model.time(),
            cfg.t_end,
            model.steps()
        ));
    }
    bar.finish_and_clear();
    Ok(Outcome {
        time: model.time(),
        steps: model.steps(),
        particles: p,
        rows,
        wall_seconds: start.elapsed().as_secs_f64(),
        stopped,
    })
}

fn columns(p: &ModelParticles<f64, 2>) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    (
        p.x().iter().map(|x| [x.x, x.y]).collect(),
        p.u().iter().map(|u| [u.x, u.y]).collect(),
    )
}

fn walls(p: &ModelParticles<f64, 2>) -> Vec<bool> {
    p.extra().iter().map(|t| t.wall).collect()
}

/// The scene's setup, diagnostics and reports, for one (filter, order).
fn run<F: Filter, const N: usize>(cfg: &Config) -> Result<String, String> {
    let shift = FickianShifting {
        coefficient: cfg.shifting,
    };
    let (lap, stress) = (LaplacianViscosity { mu: 0.0 }, Newtonian { mu: 0.0 });
    let thermal = ThermalDiffusion {
        alpha: 0.0,
        gamma: GAMMA,
    };
    // Every (viscosity, diffusion, shifting) is its own monomorphisation: a term that is off
    // is absent from the compiled step.
    macro_rules! with_terms {
        ($v:expr) => {
            match (cfg.diffusion > 0.0, cfg.shifting > 0.0) {
                (true, true) => run_with::<F, N, _, _, _>(cfg, $v, thermal, shift),
                (true, false) => run_with::<F, N, _, _, _>(cfg, $v, thermal, NoShifting),
                (false, true) => run_with::<F, N, _, _, _>(cfg, $v, NoDiffusion, shift),
                (false, false) => run_with::<F, N, _, _, _>(cfg, $v, NoDiffusion, NoShifting),
            }
        };
    }
    match cfg.viscosity {
        ViscousForm::Laplacian => with_terms!(lap),
        ViscousForm::Stress => with_terms!(stress),
    }
}

/// Adiabatic index γ of the thermal-diffusion terms.
const GAMMA: f64 = 1.4;

/// A thermal diffusion of the chosen kind with the run's δ.
trait WithDelta: Diffusion<f64> {
    fn with_delta(self, delta: f64, h: f64, c0: f64) -> Self;
}
impl WithDelta for NoDiffusion {
    fn with_delta(self, _: f64, _: f64, _: f64) -> Self {
        self
    }
}
impl WithDelta for ThermalDiffusion<f64> {
    fn with_delta(self, delta: f64, h: f64, c0: f64) -> Self {
        ThermalDiffusion::from_delta(delta, h, c0, self.gamma)
    }
}

/// A viscosity of the chosen form with the scene's μ.
trait WithMu: Viscosity<f64> {
    fn with_mu(self, mu: f64) -> Self;
}
impl WithMu for LaplacianViscosity<f64> {
    fn with_mu(self, mu: f64) -> Self {
        LaplacianViscosity { mu }
    }
}
impl WithMu for Newtonian<f64> {
    fn with_mu(self, mu: f64) -> Self {
        Newtonian { mu }
    }
}

fn run_with<F: Filter, const N: usize, V: WithMu, H: WithDelta, S: Shifting<f64>>(
    cfg: &Config,
    visc: V,
    diffusion: H,
    shift: S,
) -> Result<String, String> {
    let n = cfg.resolution;
    let radius_over_dx = cfg.hdx * F::SUPPORT;
    let layers = Poiseuille::layers(radius_over_dx);
    let summary;
    let outcome = match cfg.scene {
        Scene::TaylorGreen => {
            let tg = TaylorGreen::default();
            let setup = Setup {
                particles: tg.particles(n).map_err(|e| e.to_string())?,
                domain: tg.domain(),
                eos: tg.eos(),
                mu: tg.nu() * tg.rho0,
                body: UniformBody {
                    b: Vector2::zeros(),
                },
                dx: 1.0 / n as f64,
                columns: vec![
                    "kinetic_energy_exact",
                    "l2_velocity_error",
                    "linf_velocity_error",
                    "decay_amplitude_error",
                    "l1_speed_error",
                ],
            };
            let mut e0 = None;
            let mut diag = |t: f64, p: &ModelParticles<f64, 2>, row: &mut Vec<f64>| {
                let e = tg.errors(t, p);
                let ke0 = *e0.get_or_insert(row[2]);
                row.extend([
                    ke0 * tg.energy_ratio(t),
                    e.l2,
                    e.linf,
                    e.decay_amplitude,
                    e.l1_speed,
                ]);
            };
            let o = simulate::<F, N, _, _, _>(
                cfg,
                setup,
                visc,
                diffusion,
                shift,
                &mut diag,
                &mut |_| false,
            )?;
            let last = o.rows.last().cloned().unwrap_or_default();
            summary = format!(
                "L2 {:.3e}, Linf {:.3e}, decay-amplitude {:.3e}, L1 speed {:.3e}, KE {:.4} of exact",
                last[4],
                last[5],
                last[6],
                last[7],
                last[2] / last[3]
            );
            o
        }
        Scene::Poiseuille => {
            let pf = Poiseuille::default();
            let setup = Setup {
                particles: pf.particles(n, layers).map_err(|e| e.to_string())?,
                domain: pf.domain(n, layers).map_err(|e| e.to_string())?,
                eos: pf.eos(),
                mu: pf.nu * pf.rho0,
                body: UniformBody {
                    b: Vector2::new(pf.force, 0.0),
                },
                dx: pf.width / n as f64,
                columns: vec![
                    "l2_profile_error",
                    "linf_profile_error",
                    "u_centre",
                    "u_centre_exact",
                ],
            };
            let mut diag = |t: f64, p: &ModelParticles<f64, 2>, row: &mut Vec<f64>| {
                let e = pf.errors(n, t, p);
                row.extend([e.l2, e.linf, e.centre, e.centre_exact]);
            };
            let o = simulate::<F, N, _, _, _>(
                cfg,
                setup,
                visc,
                diffusion,
                shift,
                &mut diag,
                &mut |_| false,
            )?;
            write_profile(cfg, &pf, &o)?;
            let last = o.rows.last().cloned().unwrap_or_default();
            summary = format!(
                "profile L2 {:.3e}, Linf {:.3e} (of u_max), centre {:.4e} vs {:.4e}",
                last[3], last[4], last[5], last[6]
            );
            o
        }
        Scene::Cavity => {
            let cav = Cavity::default();
            let setup = Setup {
                particles: cav.particles(n, layers).map_err(|e| e.to_string())?,
                domain: cav.domain(n, layers).map_err(|e| e.to_string())?,
                eos: cav.eos(),
                mu: cav.nu() * cav.rho0,
                body: UniformBody {
                    b: Vector2::zeros(),
                },
                dx: 1.0 / n as f64,
                columns: vec!["max_speed", "relative_energy_change"],
            };
            let mut last_e: Option<(f64, f64)> = None;
            let mut diag = |t: f64, p: &ModelParticles<f64, 2>, row: &mut Vec<f64>| {
                let e = row[2];
                let umax = p
                    .u()
                    .iter()
                    .zip(p.extra())
                    .filter(|(_, t)| !t.wall)
                    .map(|(u, _)| u.norm())
                    .fold(0.0, f64::max);
                let change = match last_e {
                    Some((t0, e0)) if t > t0 => ((e - e0) / e.max(1e-300)).abs() / (t - t0),
                    _ => f64::NAN,
                };
                last_e = Some((t, e));
                row.extend([umax, change]);
            };
            // Steady: the kinetic energy changes by less than 1e-3 of itself per unit time,
            // at two consecutive output times.
            let mut steady = |rows: &[Vec<f64>]| {
                rows.len() > 3 && rows[rows.len() - 2..].iter().all(|r| r[4] < 1e-3)
            };
            let o = simulate::<F, N, _, _, _>(
                cfg,
                setup,
                visc,
                diffusion,
                shift,
                &mut diag,
                &mut steady,
            )?;
            summary = cavity_report(cfg, &cav, layers, &o)?;
            o
        }
    };
    finish(cfg, &outcome)?;
    let fluid = walls(&outcome.particles).iter().filter(|w| !**w).count();
    let rate =
        outcome.particles.len() as f64 * outcome.steps as f64 / outcome.wall_seconds.max(1e-9);
    let line = format!(
        "{} | {} n={}{} h/dx={} shifting={} diffusion={} | {} particles ({} fluid) | {} steps to t={:.4} | {} | {:.1} s, {:.3e} particle-steps/s",
        cfg.scene.name(),
        F::NAME,
        N,
        if cfg.baseline { " (textbook SPH)" } else { "" },
        cfg.hdx,
        cfg.shifting,
        cfg.diffusion,
        outcome.particles.len(),
        fluid,
        outcome.steps,
        outcome.time,
        summary,
        outcome.wall_seconds,
        rate
    );
    match &outcome.stopped {
        Some(e) => Err(format!(
            "{line} | STOPPED: {e} (output so far is in {})",
            cfg.out.display()
        )),
        None => Ok(line),
    }
}

fn write_profile(cfg: &Config, pf: &Poiseuille, o: &Outcome) -> Result<(), String> {
    let mut csv = Csv::create(&cfg.out.join("profile.csv"), &["y", "u_sph", "u_exact"])
        .map_err(|e| e.to_string())?;
    let mut pts: Vec<(f64, f64)> = o
        .particles
        .x()
        .iter()
        .zip(o.particles.u())
        .zip(o.particles.extra())
        .filter(|(_, t)| !t.wall)
        .map(|((x, u), _)| (x.y, u.x))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (y, u) in pts {
        csv.row(&[y, u, pf.velocity(y, o.time)])
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Centreline profiles by the library's Shepard interpolation (Wendland C4 at the run's h,
/// fluid particles only), against Ghia et al. (1982).
fn cavity_report(cfg: &Config, cav: &Cavity, layers: usize, o: &Outcome) -> Result<String, String> {
    let h = cfg.hdx / cfg.resolution as f64;
    let sph = sphi::Sph::<sphi::WendlandC4, 2, 0, f64>::new(h).map_err(|e| e.to_string())?;
    let mut cells = sphi::CellList::new();
    // A private copy for the query structure (rebuilding reorders it).
    let mut copy = o.particles.clone();
    let domain = cav
        .domain(cfg.resolution, layers)
        .map_err(|e| e.to_string())?;
    cells
        .rebuild(&mut copy, &domain, sph.radius())
        .map_err(|e| e.to_string())?;
    // Walls get zero volume: the profiles interpolate the fluid only.
    let fluid_only = |f: fn(f64, &Vector2<f64>) -> f64| -> Vec<f64> {
        copy.vol()
            .iter()
            .zip(copy.u())
            .zip(copy.extra())
            .map(|((&v, u), t)| if t.wall { 0.0 } else { f(v, u) })
            .collect()
    };
    let (vol, ux, uy) = (
        fluid_only(|v, _| v),
        fluid_only(|_, u| u.x),
        fluid_only(|_, u| u.y),
    );
    let k = 101;
    let ys: Vec<Vector2<f64>> = (0..k)
        .map(|i| Vector2::new(0.5, i as f64 / (k - 1) as f64))
        .collect();
    let xs: Vec<Vector2<f64>> = (0..k)
        .map(|i| Vector2::new(i as f64 / (k - 1) as f64, 0.5))
        .collect();
    let (mut u_line, mut v_line) = (vec![0.0; k], vec![0.0; k]);
    sph.interpolate(&cells, copy.x(), &vol, &ux, &ys, &mut u_line)
        .map_err(|e| e.to_string())?;
    sph.interpolate(&cells, copy.x(), &vol, &uy, &xs, &mut v_line)
        .map_err(|e| e.to_string())?;
    let mut cu =
        Csv::create(&cfg.out.join("centerline_u.csv"), &["y", "u"]).map_err(|e| e.to_string())?;
    let mut cv =
        Csv::create(&cfg.out.join("centerline_v.csv"), &["x", "v"]).map_err(|e| e.to_string())?;
    for i in 0..k {
        cu.row(&[ys[i].y, u_line[i] / cav.lid])
            .map_err(|e| e.to_string())?;
        cv.row(&[xs[i].x, v_line[i] / cav.lid])
            .map_err(|e| e.to_string())?;
    }
    // Deviation from Ghia at their interior points (linear interpolation of our profile).
    let at = |line: &[f64], s: f64| {
        let f = s * (k - 1) as f64;
        let i = (f.floor() as usize).min(k - 2);
        let t = f - i as f64;
        line[i] * (1.0 - t) + line[i + 1] * t
    };
    let du = GHIA_U_RE100[1..16]
        .iter()
        .map(|&(y, u)| (at(&u_line, y) / cav.lid - u).abs())
        .filter(|e| e.is_finite())
        .fold(0.0, f64::max);
    let dv = GHIA_V_RE100[1..16]
        .iter()
        .map(|&(x, v)| (at(&v_line, x) / cav.lid - v).abs())
        .filter(|e| e.is_finite())
        .fold(0.0, f64::max);
    let steady = o.rows.last().map_or(f64::NAN, |r| r[4]);
    Ok(format!(
        "max |u - Ghia| {du:.3e}, max |v - Ghia| {dv:.3e} (of U), energy change {steady:.2e}/unit time{}",
        if steady < 1e-3 {
            " (steady)"
        } else {
            " (NOT steady by t-end)"
        }
    ))
}

fn finish(cfg: &Config, o: &Outcome) -> Result<(), String> {
    let p = &o.particles;
    let (x, _) = columns(p);
    let speed: Vec<f64> = p.u().iter().map(|u| u.norm()).collect();
    let (lo, hi) = x
        .iter()
        .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), x| {
            (
                [lo[0].min(x[0]), lo[1].min(x[1])],
                [hi[0].max(x[0]), hi[1].max(x[1])],
            )
        });
    let title = format!("{} t = {:.3}", cfg.scene.name(), o.time);
    plot::snapshot(
        &cfg.out.join("snapshot.png"),
        &x,
        &speed,
        &walls(p),
        lo,
        hi,
        &title,
    )
    .map_err(|e| e.to_string())?;
    let ke: Vec<(f64, f64)> = o.rows.iter().map(|r| (r[0], r[2])).collect();
    let mut series: Vec<plot::Series<'_>> = vec![("kinetic energy", &ke, plot::colormap(0.1))];
    let exact: Vec<(f64, f64)>;
    if cfg.scene == Scene::TaylorGreen {
        exact = o.rows.iter().map(|r| (r[0], r[3])).collect();
        series.push(("exact", &exact, plot::colormap(0.8)));
    }
    plot::lines(
        &cfg.out.join("diagnostics.png"),
        &series,
        "time",
        cfg.scene == Scene::TaylorGreen,
        "kinetic energy",
    )
    .map_err(|e| e.to_string())
}

fn one_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("Usage") && !l.starts_with("For more"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> ExitCode {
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
                "sph2d: {} (scenes: taylor-green, poiseuille, cavity; --help for options)",
                one_line(&e)
            );
            return ExitCode::FAILURE;
        }
    };
    let cfg = match config(cli) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("sph2d: {e}");
            return ExitCode::FAILURE;
        }
    };
    let result = dispatch(&cfg);
    match result {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sph2d: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &str) -> Result<Config, String> {
        let tmp = std::env::temp_dir().join("sph2d-config-test");
        let argv = format!("sph2d {args} --out {}", tmp.display());
        let cli = Cli::try_parse_from(argv.split_whitespace()).map_err(|e| one_line(&e))?;
        config(cli)
    }

    fn refused(args: &str, needle: &str) {
        match parse(args) {
            Ok(c) => panic!("'{args}' was accepted: {c:?}"),
            Err(e) => assert!(e.contains(needle), "'{args}': '{e}' lacks '{needle}'"),
        }
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        let c = parse("taylor-green").unwrap();
        assert_eq!(
            (c.filter.as_str(), c.order, c.resolution),
            ("wendland-c6", 1, 32)
        );
        assert_eq!((c.hdx, c.cfl, c.t_end, c.shifting), (3.0, 0.25, 1.0, 0.3));
        let c = parse("cavity --baseline").unwrap();
        assert_eq!((c.order, c.hdx, c.resolution), (0, 1.5, 40));
    }

    #[test]
    fn configurations_that_cannot_run_are_refused_before_the_run() {
        refused("taylor-green --resolution 0", "resolution");
        refused("taylor-green --t-end 0", "t-end");
        refused("taylor-green --t-end -1", "t-end");
        refused("taylor-green --t-end NaN", "t-end");
        refused("taylor-green --cfl 0", "cfl");
        refused("taylor-green --cfl 1.5", "cfl");
        refused("taylor-green --hdx 0.5", "hdx");
        refused("taylor-green --order 4", "choose 0..=3");
        refused(
            "taylor-green --filter wendland-c2 --order 2",
            "choose 0..=1",
        );
        refused("taylor-green --baseline --order 1", "--order 0");
        refused("taylor-green --filter nope", "wendland-c4");
        refused("taylor-green --shifting -1", "shifting");
        refused("taylor-green --diffusion -0.1", "diffusion");
        refused("taylor-green --diffusion nan", "diffusion");
        refused("vortex", "taylor-green");
    }

    #[test]
    fn an_output_directory_that_cannot_be_written_is_refused() {
        let file = std::env::temp_dir().join("sph2d-not-a-directory");
        std::fs::write(&file, b"").unwrap();
        let cli = Cli::try_parse_from([
            "sph2d",
            "poiseuille",
            "--out",
            file.join("sub").to_str().unwrap(),
        ])
        .unwrap();
        let e = config(cli).unwrap_err();
        assert!(e.contains("cannot write to output directory"), "{e}");
    }
}
