//! Writes `docs/validation.md` and `docs/validation.png`: the Taylor–Green convergence study of
//! the SPH-i model against textbook SPH, with particle shifting, without it, and with shifting
//! plus the thermal diffusion of (4.7), and the other filters at their default order.
//!
//! ```text
//! cargo run --release --features rayon --example validation -- --out docs/validation.md
//! ```
//!
//! `--quick` runs the two coarse resolutions only (for a check that the study still runs).

use sphi::model::{
    Diffusion, FickianShifting, LaplacianViscosity, Model, NoBodyForce, NoDiffusion, NoShifting,
    Params, Shifting, Terms, ThermalDiffusion,
};
use sphi::scene::{TaylorGreen, TaylorGreenErrors};
use sphi::{Filter, Par};
use sphi_support::plot::{self, Axis, Figure, Series, Style};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// One configuration of the study.
#[derive(Clone, Copy)]
struct Case {
    label: &'static str,
    order: usize,
    hdx: f64,
    textbook: bool,
}

/// Outcome of one run to t = 1.
enum Run {
    Done {
        e: TaylorGreenErrors,
        ke: f64,
        steps: usize,
        seconds: f64,
    },
    /// The configuration cannot run (for example, the support does not fit the box).
    Refused(String),
    /// A step went unstable; the message names the step, time, particle and quantity.
    Unstable(String),
}

impl Run {
    fn l2(&self) -> f64 {
        match self {
            Run::Done { e, .. } => e.l2,
            Run::Refused(_) | Run::Unstable(_) => f64::NAN,
        }
    }
    fn cells(&self) -> String {
        match self {
            Run::Done {
                e,
                ke,
                steps,
                seconds,
            } => format!(
                "{:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {} | {:.1}",
                e.l2, e.linf, e.decay_amplitude, e.l1_speed, ke, steps, seconds
            ),
            Run::Refused(m) => format!("not run: {m} | | | | | |"),
            Run::Unstable(m) => format!("{m} | | | | | |"),
        }
    }
}

const T_END: f64 = 1.0;

/// Particle shifting and thermal diffusion: the regularisations compared.
#[derive(Clone, Copy, PartialEq)]
enum Reg {
    Shifting,
    None,
    ShiftingAndDiffusion,
}

/// δ of the thermal diffusion, α = δ h c₀/(γ − 1) (the driver's `--diffusion`).
const DELTA: f64 = 0.3;

impl Reg {
    fn name(self) -> &'static str {
        match self {
            Reg::Shifting => "shifting",
            Reg::None => "no shifting",
            Reg::ShiftingAndDiffusion => "shifting + diffusion",
        }
    }
}
const GAMMA: f64 = 1.4;

fn no_diffusion(_: f64, _: f64) -> NoDiffusion {
    NoDiffusion
}

fn thermal(h: f64, c0: f64) -> ThermalDiffusion<f64> {
    ThermalDiffusion::from_delta(DELTA, h, c0, GAMMA)
}

fn run<F: Filter, const N: usize, S: Shifting<f64>, H: Diffusion<f64>>(
    n: usize,
    c: Case,
    shifting: S,
    diffusion: fn(f64, f64) -> H,
    par: Par,
) -> Run {
    let tg = TaylorGreen::default();
    let mut p = match tg.particles(n) {
        Ok(p) => p,
        Err(e) => return Run::Refused(e.to_string()),
    };
    let terms = Terms {
        viscosity: LaplacianViscosity {
            mu: tg.nu() * tg.rho0,
        },
        diffusion: diffusion(c.hdx / n as f64, tg.eos().c0),
        body: NoBodyForce,
        shifting,
    };
    let params = Params {
        textbook: c.textbook,
        ..Params::default()
    };
    let model =
        Model::<F, 2, N, f64, _>::new(c.hdx / n as f64, tg.eos(), terms, params, tg.domain(), par);
    let mut model = match model {
        Ok(m) => m,
        Err(e) => return Run::Refused(e.to_string()),
    };
    let ke0 = model.diagnostics(&p).kinetic_energy;
    let start = Instant::now();
    while model.time() < T_END * (1.0 - 1e-12) {
        let dt = model.dt(&p).min(T_END - model.time());
        if let Err(e) = model.step(&mut p, dt) {
            return Run::Unstable(format!("{e}"));
        }
    }
    let ke = model.diagnostics(&p).kinetic_energy / ke0 / tg.energy_ratio(T_END);
    Run::Done {
        e: tg.errors(T_END, &p),
        ke,
        steps: model.steps(),
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// `fn run_case(filter, n, case, reg, par)`: runs a case with the named filter, its order
/// dispatched to a monomorphised model.
macro_rules! runners {
    ($($name:literal => $f:ty: [$($k:literal)*];)*) => {
        fn run_case(filter: &str, n: usize, c: Case, reg: Reg, par: Par) -> Run {
            let shift = FickianShifting { coefficient: 0.3 };
            match (filter, c.order, reg) {
                $($(
                    ($name, $k, Reg::Shifting) => run::<$f, $k, _, _>(n, c, shift, no_diffusion, par),
                    ($name, $k, Reg::None) => run::<$f, $k, _, _>(n, c, NoShifting, no_diffusion, par),
                    ($name, $k, Reg::ShiftingAndDiffusion) => {
                        run::<$f, $k, _, _>(n, c, shift, thermal, par)
                    }
                )*)*
                (f, k, _) => Run::Refused(format!("order {k} is not built for {f}")),
            }
        }
    };
}

sphi::filters! {runners: "wendland-c6", "wendland-c4", "quintic-spline", "rational-9"}

fn main() -> ExitCode {
    let mut out = PathBuf::from("docs/validation.md");
    let mut quick = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(p) => out = PathBuf::from(p),
                None => {
                    eprintln!("validation: --out needs a file name");
                    return ExitCode::FAILURE;
                }
            },
            "--quick" => quick = true,
            _ => {
                eprintln!("validation: unknown argument '{a}': use --out <file>, --quick");
                return ExitCode::FAILURE;
            }
        }
    }
    #[cfg(feature = "rayon")]
    let par = Par::rayon();
    #[cfg(not(feature = "rayon"))]
    let par = Par::Seq;
    let resolutions: &[usize] = if quick { &[20, 24] } else { &[20, 40, 80] };
    let cases = [
        Case {
            label: "textbook SPH, h/Δx = 1.5",
            order: 0,
            hdx: 1.5,
            textbook: true,
        },
        Case {
            label: "textbook SPH, h/Δx = 3",
            order: 0,
            hdx: 3.0,
            textbook: true,
        },
        Case {
            label: "SPH-i n = 0, h/Δx = 1.5",
            order: 0,
            hdx: 1.5,
            textbook: false,
        },
        Case {
            label: "SPH-i n = 1, h/Δx = 3",
            order: 1,
            hdx: 3.0,
            textbook: false,
        },
        Case {
            label: "SPH-i n = 3 (max), h/Δx = 4",
            order: 3,
            hdx: 4.0,
            textbook: false,
        },
    ];
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Validation: the Taylor–Green vortex\n\n\
         Generated by `cargo run --release --features rayon --example validation -- --out \
         docs/validation.md` (which also writes `docs/validation.png`); the discussion below the \
         tables is written by hand from these numbers.\n\n\
         Setup: `sphi::scene::TaylorGreen` (periodic unit square, U = 1, Re = 100, c₀ = 10 U), \
         N × N particles on a regular lattice, Wendland C6, Laplacian (Morris) viscosity, \
         position-Verlet steps at CFL 0.25, to t = {T_END}. Errors at t = {T_END}: L2 = \
         ‖u − u_exact‖₂/‖u_exact‖₂, L∞ = max|u − u_exact|/(U e^{{bt}}), the decay-amplitude error \
         |max|u| − U e^{{bt}}|/(U e^{{bt}}), the L1 speed error mean(||u| − |u_exact||)/mean(|u_exact|), \
         and KE/exact the kinetic energy over E₀ e^{{−16π²νt}}. The orders n and h/Δx are the \
         driver's defaults for Wendland C6, taken from `docs/accuracy.md` (n = 1 pays from \
         h/Δx = 2.5; n = 3 never beats n = 0 on the 2D lattice, and is shown at its best h/Δx, 4). \
         Wall time (s) is for this machine (2 cores, rayon) and only indicative.\n"
    );
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for reg in [Reg::Shifting, Reg::None, Reg::ShiftingAndDiffusion] {
        let _ = writeln!(
            md,
            "## {}\n",
            match reg {
                Reg::Shifting => "With Fickian particle shifting (A = 0.3)".to_string(),
                Reg::None => "Without shifting".to_string(),
                Reg::ShiftingAndDiffusion => format!(
                    "With shifting and the thermal diffusion of (4.7) (α = δ h c₀/(γ − 1), \
                     δ = {DELTA}, γ = {GAMMA})"
                ),
            }
        );
        let _ = writeln!(
            md,
            "| case | N | L2 order | L2 | L∞ | decay amplitude | L1 speed | KE/exact | steps | wall s |\n\
             |---|---|---|---|---|---|---|---|---|---|"
        );
        for c in cases {
            let mut pts: Vec<(f64, f64)> = Vec::new();
            for &n in resolutions {
                eprintln!("validation: {} N = {n} {}", c.label, reg.name());
                let r = run_case("wendland-c6", n, c, reg, par);
                let (lx, e) = (n as f64, r.l2());
                // Observed order from the previous resolution: −Δlog e / Δlog N.
                let order = pts
                    .last()
                    .map(|&(x0, e0)| (e0.log2() - e.log2()) / (lx.log2() - x0.log2()))
                    .filter(|o| o.is_finite())
                    .map_or(String::new(), |o| format!("{o:.2}"));
                let _ = writeln!(md, "| {} | {n} | {order} | {} |", c.label, r.cells());
                pts.push((lx, e));
            }
            match reg {
                Reg::Shifting => series.push((c.label.to_string(), pts)),
                Reg::ShiftingAndDiffusion if !c.textbook => {
                    series.push((format!("{} + diffusion", c.label), pts))
                }
                _ => {}
            }
        }
        md.push('\n');
    }
    // The other filters at their driver defaults, the middle resolution, with shifting.
    let n = resolutions[resolutions.len() / 2];
    let _ = writeln!(
        md,
        "## Other filters at the driver's default order and h/Δx (N = {n}, shifting 0.3)\n\n\
         | case | N | L2 order | L2 | L∞ | decay amplitude | L1 speed | KE/exact | steps | wall s |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    let others: [(&str, Case); 6] = [
        (
            "wendland-c4",
            Case {
                label: "n = 1, h/Δx = 3",
                order: 1,
                hdx: 3.0,
                textbook: false,
            },
        ),
        (
            "wendland-c4",
            Case {
                label: "textbook, h/Δx = 3",
                order: 0,
                hdx: 3.0,
                textbook: true,
            },
        ),
        (
            "quintic-spline",
            Case {
                label: "n = 1, h/Δx = 3",
                order: 1,
                hdx: 3.0,
                textbook: false,
            },
        ),
        (
            "quintic-spline",
            Case {
                label: "textbook, h/Δx = 1.5",
                order: 0,
                hdx: 1.5,
                textbook: true,
            },
        ),
        (
            "rational-9",
            Case {
                label: "n = 1, h/Δx = 2.5",
                order: 1,
                hdx: 2.5,
                textbook: false,
            },
        ),
        (
            "rational-9",
            Case {
                label: "n = 2, h/Δx = 3",
                order: 2,
                hdx: 3.0,
                textbook: false,
            },
        ),
    ];
    for (name, c) in others {
        eprintln!("validation: {name} {} N = {n}", c.label);
        let r = run_case(name, n, c, Reg::Shifting, par);
        let _ = writeln!(md, "| {name} {} | {n} | | {} |", c.label, r.cells());
    }
    md.push('\n');
    md.push_str(include_str!("validation_notes.md"));
    let png = out.with_extension("png");
    let ns: Vec<f64> = resolutions.iter().map(|&n| n as f64).collect();
    let fig = Figure {
        title: "Taylor–Green vortex: L2 velocity error at t = 1".into(),
        x: Axis::log("particles per unit length N").ticks(&ns),
        y: Axis::log("L2 error"),
        series: series
            .iter()
            .enumerate()
            .map(|(k, (name, pts))| Series {
                label: name.clone(),
                points: pts,
                style: Style::nth(k),
            })
            .collect(),
    };
    let parent = out.parent().filter(|d| !d.as_os_str().is_empty());
    let written = parent
        .map_or(Ok(()), std::fs::create_dir_all)
        .and_then(|()| std::fs::write(&out, &md))
        .map_err(|e| e.to_string())
        .and_then(|()| plot::lines(&png, &fig).map_err(|e| e.to_string()));
    match written {
        Ok(()) => {
            println!("wrote {} and {}", out.display(), png.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("validation: cannot write {}: {e}", out.display());
            ExitCode::FAILURE
        }
    }
}
