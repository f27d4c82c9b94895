//! One run of a scene and everything it writes: the diagnostics CSV and VTK series while it
//! runs, then the scene's tables, a snapshot and a diagnostics plot, and the summary line.

use super::cli::{Config, FitName, IntegratorName, WallsName};
use crate::backend::{Backend, Remeshing};
use crate::budget::{self, Estimate};
use indicatif::{ProgressBar, ProgressStyle};
use sphi::model::{Integrator, Lattice, Model, ModelParticles, Params, Physics, Scheme, Stepper};
use sphi::scene::{Sample, Scene, Setup};
use sphi::{CellList, Filter, FitForm, Real};
use sphi_support::files::{Csv, Frame, VtkSeries};
use sphi_support::plot::{self, Axis, Figure, Series, Style};
use std::time::Instant;

/// What a finished (or stopped) run leaves.
struct Outcome {
    /// The whole set at the end (`None` on a process that does not write).
    particles: Option<ModelParticles<f64, 2>>,
    time: f64,
    steps: usize,
    /// Per output time: (sample, the scene's diagnostics).
    rows: Vec<(Sample, Vec<f64>)>,
    wall_seconds: f64,
    stopped: Option<String>,
}

fn io(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// What the outputs need from a model beyond the library's [`Stepper`]. Object safe: the run
/// loop, the outputs and the summary are compiled once, not once per model type (each of which
/// costs compile time).
pub trait Outputs: Stepper<f64, 2> {
    /// The sub-particle stress (2.13) of `q`, which it sorts by a cell list of its own.
    fn sub_particle_stress(
        &self,
        par: sphi::Par,
        q: &mut ModelParticles<f64, 2>,
    ) -> Result<Vec<nalgebra::Matrix2<f64>>, sphi::Error>;
    /// The scheme's velocity gradient of `q` (sorted as for [`Outputs::sub_particle_stress`]):
    /// the de-filtered one of SPH-i from a fresh FIT, the textbook one for the baseline.
    fn velocity_gradient(
        &self,
        par: sphi::Par,
        q: &mut ModelParticles<f64, 2>,
    ) -> Result<Vec<nalgebra::Matrix2<f64>>, sphi::Error>;
    /// The velocity of `q` (sorted as for [`Outputs::sub_particle_stress`]) on the m × m grid
    /// of cell centres of the domain's box, row-major with rows along y, by the Shepard
    /// interpolation with w.
    fn grid_velocity(
        &self,
        q: &mut ModelParticles<f64, 2>,
        m: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), sphi::Error>;
}

impl<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64>> Outputs
    for Model<F, 2, N, f64, P, S>
{
    fn sub_particle_stress(
        &self,
        par: sphi::Par,
        q: &mut ModelParticles<f64, 2>,
    ) -> Result<Vec<nalgebra::Matrix2<f64>>, sphi::Error> {
        let cells = sorted_by_cells(self, q)?;
        let mut stress = vec![nalgebra::Matrix2::zeros(); q.len()];
        self.sph()
            .sub_particle_stress(par, &cells, FitForm::Direct, &q.fields(), &mut stress)?;
        Ok(stress)
    }
    fn velocity_gradient(
        &self,
        par: sphi::Par,
        q: &mut ModelParticles<f64, 2>,
    ) -> Result<Vec<nalgebra::Matrix2<f64>>, sphi::Error> {
        crate::gradient::velocity_gradient(self, par, q)
    }
    fn grid_velocity(
        &self,
        q: &mut ModelParticles<f64, 2>,
        m: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), sphi::Error> {
        let cells = sorted_by_cells(self, q)?;
        let (lo, hi) = (self.domain().lo(), self.domain().hi());
        let points: Vec<nalgebra::Vector2<f64>> = (0..m * m)
            .map(|k| {
                let at = |a: usize, i: usize| lo[a] + (hi[a] - lo[a]) * (i as f64 + 0.5) / m as f64;
                nalgebra::Vector2::new(at(0, k % m), at(1, k / m))
            })
            .collect();
        let vol: Vec<f64> = q.m().iter().zip(q.rho()).map(|(m, r)| m / r).collect();
        let mut out = [vec![0.0; m * m], vec![0.0; m * m]];
        for (a, o) in out.iter_mut().enumerate() {
            let c: Vec<f64> = q.u().iter().map(|u| u[a]).collect();
            self.sph()
                .interpolate(&cells, q.x(), &vol, &c, &points, o)?;
        }
        let [u, v] = out;
        Ok((u, v))
    }
}

/// A cell list of the model's support radius and domain for `q`, which it sorts: the outputs
/// computed on a copy of the state ([`Outputs::sub_particle_stress`],
/// [`Outputs::velocity_gradient`]).
fn sorted_by_cells<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64>>(
    model: &Model<F, 2, N, f64, P, S>,
    q: &mut ModelParticles<f64, 2>,
) -> Result<CellList<f64, 2>, sphi::Error> {
    let mut cells = CellList::new();
    cells.rebuild(q, model.domain(), model.sph().radius())?;
    Ok(cells)
}

/// The remeshing the command line names.
fn remeshing(cfg: &Config) -> Remeshing {
    Remeshing {
        kernel: cfg.remesh_kernel,
        density: cfg.remesh_density,
        walls: cfg.remesh_walls,
    }
}

/// The run's parameters for [`Model`].
fn params(cfg: &Config) -> Params<f64> {
    Params {
        cfl: cfg.cfl,
        textbook: cfg.baseline,
        fit_form: match cfg.fit {
            FitName::Direct => FitForm::Direct,
            FitName::Difference => FitForm::Difference,
        },
        integrator: match cfg.integrator {
            IntegratorName::Midpoint => Integrator::Midpoint,
            IntegratorName::Symplectic => Integrator::Symplectic,
        },
        reuse_neighbours: cfg.reuse_neighbours,
        walls: cfg.walls.into(),
        wall_cap: cfg.wall_cap,
        ..Params::default()
    }
}

/// A finished run: its summary line, the steps it took and the estimate it was given.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The line the driver prints (empty for `--dry-run`).
    pub line: String,
    /// Time steps taken.
    pub steps: usize,
    /// The estimate printed before the run.
    pub estimate: Estimate,
}

/// Runs `scene` with filter `F`, order `N` and `physics`, writes every output and returns the
/// summary (an error, with the line, when the run stopped early).
pub fn run<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64> + Default>(
    cfg: &Config,
    scene: &dyn Scene,
    mut setup: Setup,
    layers: usize,
    physics: P,
    backend: &mut dyn Backend<2>,
) -> Result<Summary, String> {
    let h = cfg.hdx * setup.dx;
    let mut model =
        Model::<F, 2, N, f64, P, S>::new(h, setup.eos, physics, params(cfg), setup.domain, cfg.par)
            .map_err(io)?;
    model.start_walls(&mut setup.particles).map_err(io)?;
    report(
        cfg,
        scene,
        &mut model,
        setup,
        layers,
        h,
        (F::NAME, N),
        backend,
    )
}

/// Runs the model and writes everything: the part of [`run`] that does not depend on the
/// model's type.
#[allow(clippy::too_many_arguments)]
fn report(
    cfg: &Config,
    scene: &dyn Scene,
    model: &mut dyn Outputs,
    setup: Setup,
    layers: usize,
    h: f64,
    (filter, order): (&str, usize),
    backend: &mut dyn Backend<2>,
) -> Result<Summary, String> {
    let estimate = budget::estimate(
        &cfg.budget(),
        setup.particles.len(),
        model.worst_time_step_limits(),
    )?;
    if !cfg.quiet {
        eprintln!("sph2d: {estimate}");
    }
    if cfg.dry_run {
        return Ok(Summary {
            line: String::new(),
            steps: 0,
            estimate,
        });
    }
    let o = simulate(cfg, scene, model, setup.particles, &setup.lattice, backend)?;
    let Some(particles) = &o.particles else {
        // A process that does not write: the run's outcome without the outputs.
        return match o.stopped {
            Some(e) => Err(format!("STOPPED: {e}")),
            None => Ok(Summary {
                line: String::new(),
                steps: o.steps,
                estimate,
            }),
        };
    };
    let n = cfg.resolution;
    for t in scene.tables(n, layers, h, o.time, particles).map_err(io)? {
        Csv::write(&cfg.out.join(t.file), t.header, &t.rows).map_err(io)?;
        table_figure(cfg, scene, &t)?;
    }
    for t in scene.series(n, &o.rows) {
        Csv::write(&cfg.out.join(t.file), t.header, &t.rows).map_err(io)?;
        table_figure(cfg, scene, &t)?;
    }
    figures(cfg, scene, &o, particles)?;
    let (sample, last) = o.rows.last().cloned().ok_or("no output was recorded")?;
    let summary = scene
        .summary(sample, &last, n, layers, h, particles)
        .map_err(io)?;
    let fluid = particles.extra().iter().filter(|t| !t.wall).count();
    let rate = particles.len() as f64 * o.steps as f64 / o.wall_seconds.max(1e-9);
    let variant = if cfg.baseline {
        " (textbook SPH)".to_string()
    } else {
        let walls = match cfg.walls {
            WallsName::Mirrored => "",
            WallsName::Adjoint => " walls=adjoint",
            WallsName::Dynamic => match cfg.wall_cap {
                Some(k) => &format!(" walls=dynamic wall-cap={k}"),
                None => " walls=dynamic",
            },
        };
        format!(" {:?} fit={:?}{walls}", cfg.scheme, cfg.fit).to_lowercase()
    };
    let remeshing = if cfg.remesh > 0 {
        format!(" remesh={}/{:?}", cfg.remesh, cfg.remesh_kernel).to_lowercase()
    } else {
        String::new()
    };
    let line = format!(
        "{} | {} n={}{} h/dx={} shifting={} diffusion={}{}{} {:?} | {} particles ({} fluid) | {} steps to t={:.4} | {} | {:.1} s, {:.3e} particle-steps/s",
        scene.info().name,
        filter,
        order,
        variant,
        cfg.hdx,
        cfg.shifting,
        cfg.diffusion,
        if scene.info().free_surface {
            // A form other than the default (thermal) named after its δ.
            let form = match cfg.diffusion_form {
                super::cli::DiffusionForm::Thermal => String::new(),
                f => format!("/{}", f.name()),
            };
            format!("{form} tensile={:?}", cfg.tensile).to_lowercase()
        } else {
            String::new()
        },
        remeshing,
        cfg.integrator,
        particles.len(),
        fluid,
        o.steps,
        o.time,
        summary,
        o.wall_seconds,
        rate
    );
    match &o.stopped {
        Some(e) => Err(format!(
            "{line} | STOPPED: {e} (output so far is in {})",
            cfg.out.display()
        )),
        None => Ok(Summary {
            line,
            steps: o.steps,
            estimate,
        }),
    }
}

/// Steps the model to the end time (or a steady state), recording at every output time (on
/// the process that writes).
fn simulate(
    cfg: &Config,
    scene: &dyn Scene,
    model: &mut dyn Outputs,
    p: ModelParticles<f64, 2>,
    lattice: &Lattice<f64, 2>,
    backend: &mut dyn Backend<2>,
) -> Result<Outcome, String> {
    backend.start(model, p)?;
    let writes = backend.writes();
    let mut header = vec![
        "time",
        "step",
        "kinetic_energy",
        "enstrophy",
        "sub_particle_stress",
    ];
    header.extend(scene.columns());
    let mut csv = if writes {
        Some(Csv::create(&cfg.out.join("diagnostics.csv"), &header).map_err(io)?)
    } else {
        None
    };
    let mut vtk = VtkSeries::new(&cfg.out);
    let bar = if cfg.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .map_err(io)?,
    );
    let mut rows: Vec<(Sample, Vec<f64>)> = Vec::new();
    let mut record = |model: &dyn Outputs,
                      p: &ModelParticles<f64, 2>,
                      rows: &mut Vec<(Sample, Vec<f64>)>|
     -> Result<(), String> {
        let Some(csv) = csv.as_mut() else {
            return Ok(());
        };
        // The enstrophy from the scheme's velocity gradient, on a copy of its own (sorted by
        // its own cell list).
        let mut qg = p.clone();
        let grad = model.velocity_gradient(cfg.par, &mut qg).map_err(io)?;
        let enstrophy = sphi::scene::enstrophy(&qg, &grad).map_err(io)?;
        let vorticity: Vec<f64> = grad.iter().map(|g| g[(1, 0)] - g[(0, 1)]).collect();
        let d = model.diagnostics(p).map_err(io)?;
        let now = Sample {
            time: model.time(),
            kinetic_energy: d.kinetic_energy,
            enstrophy: Some(enstrophy),
            wall_energy: d.wall_energy,
        };
        let first = rows.first().map_or(now, |r| r.0);
        let previous = rows.last().map(|r| r.0);
        let diag = scene
            .diagnostics(cfg.resolution, now, p, first, previous)
            .map_err(io)?;
        // The sub-particle stress (2.13) on the same copy (already in the order of its cell
        // list, which the rebuild keeps), so that every column of a frame is in one order.
        let mut q = qg;
        let stress = model.sub_particle_stress(cfg.par, &mut q).map_err(io)?;
        let rho0 = model.eos().rho0;
        let norm: Vec<f64> = stress.iter().map(|f| f.norm() / rho0).collect();
        let fluid: Vec<f64> = norm
            .iter()
            .zip(q.extra())
            .filter(|(_, t)| !t.wall)
            .map(|(n, _)| *n)
            .collect();
        let mean = fluid.iter().sum::<f64>() / fluid.len().max(1) as f64;
        let mut row = vec![
            now.time,
            model.steps() as f64,
            now.kinetic_energy,
            enstrophy,
            mean,
        ];
        row.extend(&diag);
        csv.row(&row).map_err(io)?;
        rows.push((now, diag));
        let (x, u) = (xy(q.x()), xy(q.u()));
        let wall: Vec<bool> = q.extra().iter().map(|t| t.wall).collect();
        let component = |r: usize, c: usize| stress.iter().map(|f| f[(r, c)]).collect::<Vec<_>>();
        let (fxx, fxy, fyy) = (component(0, 0), component(0, 1), component(1, 1));
        let frame = Frame {
            x: &x,
            scalars: &[
                ("vorticity", &vorticity),
                ("pressure", q.p()),
                ("density", q.rho()),
                ("sub_particle_stress", &norm),
                ("sub_particle_stress_xx", &fxx),
                ("sub_particle_stress_xy", &fxy),
                ("sub_particle_stress_yy", &fyy),
            ],
            vectors: &[("velocity", &u)],
            wall: &wall,
        };
        vtk.write(now.time, &frame).map_err(io)?;
        let due = scene
            .snapshot_times()
            .iter()
            .find(|&&t| (now.time - t).abs() <= 1e-9 * t.max(1.0));
        match due {
            Some(&t) => fields_at(cfg, scene, model, &mut q, &vorticity, t),
            None => Ok(()),
        }
    };
    // Recorded where the whole set is; every process learns whether the writer went on (an
    // output that failed there ends the run everywhere).
    let mut checkpoint = |model: &dyn Outputs, backend: &mut dyn Backend<2>, rows: &mut Vec<_>| {
        let outcome = match backend.whole() {
            Some(p) => record(model, &p, rows).map(|()| {
                let own: Vec<Vec<f64>> = rows
                    .iter()
                    .map(|r: &(Sample, Vec<f64>)| r.1.clone())
                    .collect();
                !scene.steady(&own)
            }),
            None => Ok(true),
        };
        let go_on = backend.agree(matches!(outcome, Ok(true)));
        outcome.map(|_| go_on)
    };
    checkpoint(model, backend, &mut rows)?;
    let start = Instant::now();
    let mut next = 1;
    let mut stopped = None;
    while model.time() < cfg.t_end * (1.0 - 1e-12) {
        let target = cfg.t_end * next as f64 / cfg.outputs as f64;
        let dt = match backend.dt(model) {
            Ok(dt) => dt.min(target - model.time()),
            Err(e) => {
                stopped = Some(e);
                break;
            }
        };
        if let Err(e) = backend.step(model, dt) {
            stopped = Some(e);
            break;
        }
        if cfg.remesh > 0
            && model.steps().is_multiple_of(cfg.remesh)
            && let Err(e) = backend.remesh(remeshing(cfg), model, lattice)
        {
            stopped = Some(format!("remeshing failed: {e}"));
            break;
        }
        if model.time() >= target * (1.0 - 1e-12) {
            next += 1;
            if !checkpoint(model, backend, &mut rows)? {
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
        particles: backend.whole(),
        rows,
        wall_seconds: start.elapsed().as_secs_f64(),
        stopped,
    })
}

/// At a scene's snapshot time `t`: `vorticity_t{t}.png` (every particle coloured by its ω, in
/// the order of `q`), and the energy spectrum of the velocity interpolated onto the
/// resolution's grid, `spectrum_t{t}.csv` and `.png`.
fn fields_at(
    cfg: &Config,
    scene: &dyn Scene,
    model: &dyn Outputs,
    q: &mut ModelParticles<f64, 2>,
    vorticity: &[f64],
    t: f64,
) -> Result<(), String> {
    let x = xy(q.x());
    let wall: Vec<bool> = q.extra().iter().map(|t| t.wall).collect();
    let tag = format!("t{t}").replace('.', "_");
    let name = scene.info().name;
    plot::snapshot(
        &cfg.out.join(format!("vorticity_{tag}.png")),
        &x,
        vorticity,
        &wall,
        bounds(&x),
        &format!("{name}: vorticity at t = {t}"),
        "ω",
    )
    .map_err(io)?;
    let m = cfg.resolution;
    let (u, v) = model.grid_velocity(q, m).map_err(io)?;
    let e = sphi_support::spectrum::energy_spectrum(&u, &v, m)?;
    let file = cfg.out.join(format!("spectrum_{tag}.csv"));
    let mut csv = Csv::create(&file, &["k", "energy"]).map_err(io)?;
    for (k, ek) in e.iter().enumerate() {
        csv.row(&[k as f64, *ek]).map_err(io)?;
    }
    // The full shells only: beyond M/2 a shell holds the square's corners alone.
    let points: Vec<(f64, f64)> = e
        .iter()
        .enumerate()
        .take(m / 2 + 1)
        .skip(1)
        .filter(|(_, ek)| **ek > 0.0)
        .map(|(k, ek)| (k as f64, *ek))
        .collect();
    let fig = Figure {
        title: format!("{name}: energy spectrum at t = {t}"),
        x: Axis::log("k (wave number, 2π/L)"),
        y: Axis::log("E(k)"),
        series: vec![Series {
            label: format!("N = {m}"),
            points: &points,
            style: Style::nth(0).plain(),
        }],
    };
    plot::lines(&file.with_extension("png"), &fig).map_err(io)
}

/// The box of the points `x`.
fn bounds(x: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    x.iter()
        .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), x| {
            (
                [lo[0].min(x[0]), lo[1].min(x[1])],
                [hi[0].max(x[0]), hi[1].max(x[1])],
            )
        })
}

fn xy<T: Real>(v: &[nalgebra::Vector2<T>]) -> Vec<[f64; 2]> {
    v.iter().map(|a| [a.x.as_f64(), a.y.as_f64()]).collect()
}

/// The table as a PNG beside its CSV: the columns of its `plot` against its x column, with the
/// reference points drawn over them.
fn table_figure(cfg: &Config, scene: &dyn Scene, t: &sphi::scene::Table) -> Result<(), String> {
    let (xc, ycs) = t.plot;
    let cols: Vec<Vec<(f64, f64)>> = ycs
        .iter()
        .map(|&c| t.rows.iter().map(|r| (r[xc], r[c])).collect())
        .collect();
    let mut series: Vec<Series<'_>> = cols
        .iter()
        .zip(ycs)
        .enumerate()
        .map(|(k, (pts, &c))| Series {
            label: t.header[c].to_string(),
            points: pts,
            style: Style::nth(k).plain(),
        })
        .collect();
    for (k, (label, points)) in t.references.iter().enumerate() {
        series.push(Series {
            label: label.to_string(),
            points,
            style: Style::nth(cols.len() + k).points(),
        });
    }
    let names: Vec<&str> = ycs.iter().map(|&c| t.header[c]).collect();
    let fig = Figure {
        title: format!("{}: {}", scene.info().name, t.file.trim_end_matches(".csv")),
        x: Axis::linear(t.header[xc]),
        y: Axis::linear(&names.join(", ")),
        series,
    };
    let png = cfg.out.join(t.file).with_extension("png");
    plot::lines(&png, &fig).map_err(io)
}

/// `snapshot.png` (the final speed of every particle, walls grey) and `diagnostics.png` (the
/// kinetic energy, beside the exact one where the scene has it).
fn figures(
    cfg: &Config,
    scene: &dyn Scene,
    o: &Outcome,
    p: &ModelParticles<f64, 2>,
) -> Result<(), String> {
    let x = xy(p.x());
    let speed: Vec<f64> = p.u().iter().map(|u| u.norm()).collect();
    let wall: Vec<bool> = p.extra().iter().map(|t| t.wall).collect();
    let (lo, hi) = bounds(&x);
    let title = format!("{} at t = {:.3}", scene.info().name, o.time);
    plot::snapshot(
        &cfg.out.join("snapshot.png"),
        &x,
        &speed,
        &wall,
        (lo, hi),
        &title,
        "speed |u|",
    )
    .map_err(io)?;
    let ke: Vec<(f64, f64)> = o
        .rows
        .iter()
        .map(|r| (r.0.time, r.0.kinetic_energy))
        .collect();
    let exact_col = scene
        .columns()
        .iter()
        .position(|c| *c == "kinetic_energy_exact");
    let exact: Vec<(f64, f64)> = exact_col.map_or_else(Vec::new, |k| {
        o.rows.iter().map(|r| (r.0.time, r.1[k])).collect()
    });
    let mut series = vec![Series {
        label: "SPH".into(),
        points: &ke,
        style: Style::nth(0),
    }];
    if exact_col.is_some() {
        series.push(Series {
            label: "exact".into(),
            points: &exact,
            style: Style::nth(1).plain(),
        });
    }
    let y = if exact_col.is_some() {
        Axis::log("kinetic energy")
    } else {
        Axis::linear("kinetic energy")
    };
    let fig = Figure {
        title: format!("{}: kinetic energy", scene.info().name),
        x: Axis::linear("time"),
        y,
        series,
    };
    plot::lines(&cfg.out.join("diagnostics.png"), &fig).map_err(io)
}
