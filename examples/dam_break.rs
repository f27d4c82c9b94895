//! Writes `docs/dam_break.md` and `docs/dam_break.png`: the operators at the free surface's
//! truncated support (the hydrostatic balance of the resting column, per depth), and the dam
//! break's surge front against Martin & Moyce (1952) and Koshizuka & Oka (1996) at three
//! resolutions, for textbook SPH and the SPH-i variants, with the cost; why the front runs ahead
//! of the experiments; where SPH-i's energy comes from (the walls), with the adjoint walls; the
//! dynamic walls; and the resting tank at three resolutions.
//!
//! ```text
//! cargo run --release --features rayon --example dam_break -- --out docs/dam_break.md
//! ```
//!
//! `--quick` runs N = 10 to T = 1 only (a check that the study still runs). `--balance`,
//! `--front`, `--energy`, `--dynamic` and `--tank` print section 1, 5, 6, 7 or 8 alone.

#[path = "shared/dam.rs"]
mod dam;
#[path = "shared/defaults.rs"]
mod defaults;
#[path = "shared/energy.rs"]
mod energy;

use dam::{Run, Variant};
use sphi::model::{
    Adjoint, AdjointSurfaceCorrected, AdjointSurfaceOnW, ConsistentSurface, CorrectedSurface,
    NoRelaxation, NoShifting, NoTensileTreatment, Operators, Paper, PressureFloor, Scheme,
    Shifting, SurfaceShifting, Tensile, Walls,
};
use sphi::scene::{DamBreak, FrontRule, KOSHIZUKA_OKA, MARTIN_MOYCE_225, MARTIN_MOYCE_1125};
use sphi::{FitForm, Par, WendlandC6};
use sphi_support::args::Study;
use sphi_support::plot::{self, Axis, Figure, Series, Style};
use std::fmt::Write as _;
use std::process::ExitCode;

type W6 = WendlandC6;
type Th = dam::Thermal;
type Hb = sphi::model::BarotropicDiffusion<f64>;
type Hh = sphi::model::HydrostaticDiffusion<f64>;

fn par() -> Par {
    #[cfg(feature = "rayon")]
    return Par::rayon();
    #[cfg(not(feature = "rayon"))]
    Par::Seq
}

/// One configuration of the study.
#[derive(Clone, Copy)]
struct Case {
    label: &'static str,
    /// Which monomorphised run.
    kind: Kind,
    variant: Variant,
}

impl From<(&'static str, Kind, Variant)> for Case {
    fn from((label, kind, variant): (&'static str, Kind, Variant)) -> Self {
        Case {
            label,
            kind,
            variant,
        }
    }
}

#[derive(Clone, Copy)]
enum Kind {
    Textbook,
    TextbookFloor,
    TextbookShifted,
    /// SPH-i order, scheme.
    Adjoint0,
    Adjoint1,
    Adjoint2,
    Surface1,
    Corrected1,
    Consistent1,
    /// SPH-i n = 1, adjoint, the barotropic and the hydrostatic diffusion; textbook SPH with the
    /// hydrostatic one.
    Barotropic1,
    Hydrostatic1,
    TextbookHydrostatic,
}

fn run_case(c: &Case, n: usize, t_end: f64) -> Result<Run, sphi::Error> {
    run_scene(c, &DamBreak::default(), n, t_end)
}

/// [`run_case`] on the scene `s` (the dam break, or the resting tank).
fn run_scene(c: &Case, s: &DamBreak, n: usize, t_end: f64) -> Result<Run, sphi::Error> {
    let s = *s;
    let (v, out) = (c.variant, (t_end / 0.05).round() as usize);
    fn go<const N: usize, S, Sh, W, H>(
        s: &DamBreak,
        n: usize,
        v: Variant,
        t: f64,
        out: usize,
    ) -> Result<Run, sphi::Error>
    where
        S: Scheme<f64> + Default,
        Sh: Shifting<f64>,
        W: Tensile + Default,
        H: sphi::model::Diffusion<f64>,
    {
        dam::run::<W6, N, S, Sh, W, H>(s, n, v, t, out, par())
    }
    match c.kind {
        Kind::Textbook => go::<0, Paper, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out),
        Kind::TextbookFloor => {
            let s = DamBreak {
                pressure_floor: true,
                ..s
            };
            go::<0, Paper, NoShifting, PressureFloor, Th>(&s, n, v, t_end, out)
        }
        Kind::TextbookShifted => {
            go::<0, Paper, SurfaceShifting<f64>, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Adjoint0 => {
            go::<0, Adjoint, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Adjoint1 => {
            go::<1, Adjoint, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Adjoint2 => {
            go::<2, Adjoint, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Surface1 => {
            go::<1, AdjointSurfaceOnW, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Corrected1 => go::<1, AdjointSurfaceCorrected, NoShifting, NoTensileTreatment, Th>(
            &s, n, v, t_end, out,
        ),
        Kind::Consistent1 => {
            go::<1, Consistent, NoShifting, NoTensileTreatment, Th>(&s, n, v, t_end, out)
        }
        Kind::Barotropic1 => {
            go::<1, Adjoint, NoShifting, NoTensileTreatment, Hb>(&s, n, v, t_end, out)
        }
        Kind::Hydrostatic1 => {
            go::<1, Adjoint, NoShifting, NoTensileTreatment, Hh>(&s, n, v, t_end, out)
        }
        Kind::TextbookHydrostatic => {
            go::<0, Paper, NoShifting, NoTensileTreatment, Hh>(&s, n, v, t_end, out)
        }
    }
}

const TIMES: [f64; 4] = [1.0, 1.5, 2.0, 2.5];

/// The T a run reached, and why it stopped if it did.
fn reached(r: &Run) -> String {
    let t = r.rows.last().map_or(0.0, |r| r.t);
    match &r.stopped {
        Some(e) => format!("{t:.2} (stopped: {e})"),
        None => format!("{t:.2}"),
    }
}

/// One cell per time of [`TIMES`], joined: `front(T)` to three digits, – where there is none.
fn front_cells(front: impl Fn(f64) -> Option<f64>) -> String {
    let z: Vec<String> = TIMES
        .iter()
        .map(|&t| front(t).map_or("–".into(), |z| format!("{z:.3}")))
        .collect();
    z.join(" | ")
}

/// The experiments' range at each of [`TIMES`], as table cells.
fn experiment_cells() -> String {
    let r: Vec<String> = TIMES
        .iter()
        .map(|&t| {
            DamBreak::reference_front(t).map_or("–".into(), |(lo, hi)| format!("{lo:.2}–{hi:.2}"))
        })
        .collect();
    r.join(" | ")
}

/// The table cells both run tables share: the T reached (and why a run stopped), the front at
/// each of [`TIMES`], and the largest energy change over the run, the start included.
fn cells(r: &Run) -> String {
    let why = reached(r);
    let de = r
        .rows
        .iter()
        .map(|r| r.energy_change)
        .fold(f64::MIN, f64::max);
    format!("{why} | {} | {de:+.2e}", front_cells(|t| r.front_at(t)))
}

/// A row of the surge-front tables (sections 2 and 6): the run `r` of `label` at N = `n`.
fn front_row(label: &str, n: usize, r: &Run) -> String {
    format!(
        "| {label} | {n} | {} | {} | {:.1} | {:.2e} |",
        r.count,
        cells(r),
        r.seconds,
        r.rate()
    )
}

/// A row of the resting-tank tables (sections 4 and 6): the run `r` of `label` in `tank`.
fn tank_row(label: &str, tank: &DamBreak, r: &Run) -> String {
    let (mean, max) = dam::hydrostatic_error(tank, &r.particles, 0.1);
    let kinetic = r.rows.last().map_or(f64::NAN, |r| r.kinetic);
    format!(
        "| {label} | {} | {mean:.2e} | {max:.2e} | {kinetic:.2e} | {:.1} |",
        reached(r),
        r.seconds
    )
}

/// The rows of a surge-front table, the experiments' first: each case at each N of `sizes`, to
/// T = `t_end`.
fn front_rows(
    md: &mut String,
    cases: &[Case],
    sizes: &[usize],
    t_end: f64,
) -> Result<(), sphi::Error> {
    let _ = writeln!(md, "| experiments | | | | {} | | | |", experiment_cells());
    for c in cases {
        for &n in sizes {
            let line = front_row(c.label, n, &run_case(c, n, t_end)?);
            eprintln!("{line}");
            let _ = writeln!(md, "{line}");
        }
    }
    Ok(())
}

/// The rows of a resting-tank table: each case at N = 10, to T = `t_end`.
fn tank_rows(md: &mut String, cases: &[Case], t_end: f64) -> Result<(), sphi::Error> {
    let tank = DamBreak::hydrostatic();
    for c in cases {
        let line = tank_row(c.label, &tank, &run_scene(c, &tank, 10, t_end)?);
        eprintln!("{line}");
        let _ = writeln!(md, "{line}");
    }
    Ok(())
}

/// The whole dam break of sections 6 and 7: N and the end T.
fn full_runs(quick: bool) -> (&'static [usize], f64) {
    if quick {
        (&[10], 0.5)
    } else {
        (&[10, 20, 40], 3.2)
    }
}

fn main() -> ExitCode {
    // `--balance`: section 1 alone, to standard output (seconds).
    // `--front`: section 5 alone, to standard output (minutes).
    // `--energy`: section 6 alone, to standard output (a minute).
    // `--dynamic`: section 7 alone, to standard output (minutes).
    // `--tank`: section 8 alone, to standard output (minutes).
    Study::main(
        "dam_break",
        "docs/dam_break.md",
        &["--balance", "--front", "--energy", "--dynamic", "--tank"],
        |a| {
            for (flag, section) in [
                ("--front", why_ahead as Section),
                ("--energy", energy_sources),
                ("--dynamic", dynamic_walls),
                ("--tank", tank_resolutions),
            ] {
                if a.has(flag) {
                    print!("{}", section(a.quick).map_err(|e| e.to_string())?);
                    return Ok(());
                }
            }
            study(&a.out, a.quick, a.has("--balance"))
        },
    )
}

/// The adjoint scheme with corrected rows of degree M at the surface.
type Corrected<const M: usize> = Operators<true, false, NoRelaxation, CorrectedSurface<M>>;

/// The adjoint scheme with consistent rows of degree 1 at the surface (a measured negative).
type Consistent = Operators<true, false, NoRelaxation, ConsistentSurface<1>>;

fn study(out: &std::path::Path, quick: bool, balance_only: bool) -> Result<(), String> {
    let io = |e: std::io::Error| e.to_string();
    let mut md = String::new();
    let cmd = if quick {
        "cargo run --release --features rayon --example dam_break -- --quick"
    } else {
        "cargo run --release --features rayon --example dam_break -- --out docs/dam_break.md"
    };
    let _ = writeln!(
        md,
        "# The dam break: a free surface\n\nGenerated by `{cmd}` ({} logical cores). The scene is \
         `sphi::scene::DamBreak` (README, \"The dam break: a free surface\"): a water column L × 2L against the left wall \
         of a 4L tank, gravity, free-slip Adami walls, ρ₀ = 1000, c₀ = 10√(2gH), zero background \
         pressure, artificial viscosity ν = α c₀ Δx/4 with α = 0.02, thermal diffusion as δ-SPH's \
         δ = 0.1; Wendland C6 for every variant. N is the number of particles across the column \
         (Δx = L/N). The notes at the end say what the numbers mean.\n",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );

    // 1. The operators at the truncated support.
    let _ = writeln!(
        md,
        "## 1. The operators where the support is truncated\n\nThe resting hydrostatic column \
         (p = ρ₀ g d, the column filling a closed tank, N = 20) must give du/dt = 0. The table is \
         the mean |du/dt|/g of the model's own rates (`Model::rates`) by depth d below the free \
         surface in units of the support radius 2h: the first band is the surface layer, the last \
         has full supports. The FIT of a constant, Σ_j w_ij V_j, is 1 in a full support and about \
         ½ at the surface; the difference form ⟨f⟩_i = f_i − Σ_j (f_i − f_j) w_ij V_j reproduces \
         constants exactly there.\n\n| variant | h/Δx | d < ¼·2h | ¼–½·2h | ½–1·2h | ≥ 2h |\n|---|---|---|---|---|---|"
    );
    type B = fn() -> Result<[f64; 4], sphi::Error>;
    let rows: [(&str, f64, B); 11] = [
        ("textbook", 1.5, || {
            dam::balance::<W6, 0, Paper>(20, true, FitForm::Direct, 1.5)
        }),
        ("SPH-i n = 0, adjoint, direct FIT", 1.5, || {
            dam::balance::<W6, 0, Adjoint>(20, false, FitForm::Direct, 1.5)
        }),
        ("SPH-i n = 0, adjoint, difference FIT", 1.5, || {
            dam::balance::<W6, 0, Adjoint>(20, false, FitForm::Difference, 1.5)
        }),
        ("SPH-i n = 1, adjoint, direct FIT", 3.0, || {
            dam::balance::<W6, 1, Adjoint>(20, false, FitForm::Direct, 3.0)
        }),
        ("SPH-i n = 1, adjoint, difference FIT", 3.0, || {
            dam::balance::<W6, 1, Adjoint>(20, false, FitForm::Difference, 3.0)
        }),
        ("SPH-i n = 2, adjoint, difference FIT", 3.0, || {
            dam::balance::<W6, 2, Adjoint>(20, false, FitForm::Difference, 3.0)
        }),
        ("SPH-i n = 3, adjoint, difference FIT", 4.0, || {
            dam::balance::<W6, 3, Adjoint>(20, false, FitForm::Difference, 4.0)
        }),
        ("SPH-i n = 1, surface on w, difference FIT", 3.0, || {
            dam::balance::<W6, 1, AdjointSurfaceOnW>(20, false, FitForm::Difference, 3.0)
        }),
        (
            "SPH-i n = 1, corrected surface (m = 1), difference FIT",
            3.0,
            || dam::balance::<W6, 1, AdjointSurfaceCorrected>(20, false, FitForm::Difference, 3.0),
        ),
        (
            "SPH-i n = 1, corrected surface (m = 3), difference FIT",
            3.0,
            || dam::balance::<W6, 1, Corrected<3>>(20, false, FitForm::Difference, 3.0),
        ),
        (
            "SPH-i n = 1, consistent surface rows (m = 1), difference FIT",
            3.0,
            || dam::balance::<W6, 1, Consistent>(20, false, FitForm::Difference, 3.0),
        ),
    ];
    for (label, hdx, f) in rows {
        let b = f().map_err(|e| e.to_string())?;
        let _ = writeln!(
            md,
            "| {label} | {hdx} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            b[0], b[1], b[2], b[3]
        );
        eprintln!("balance {label}: {b:?}");
    }
    if balance_only {
        print!("{md}");
        return Ok(());
    }

    // 2. The dam break.
    let t_end = if quick { 1.0 } else { 3.2 };
    let sizes: &[usize] = if quick { &[10] } else { &[10, 20, 40] };
    let tb = Variant::textbook(1.5);
    let i0 = Variant::sph_i(1.5, FitForm::Difference);
    let i1 = Variant::sph_i(3.0, FitForm::Difference);
    let shifted = Variant {
        shifting: 0.3,
        ..tb
    };
    let mut cases = vec![
        Case {
            label: "textbook, h/Δx 1.5",
            kind: Kind::Textbook,
            variant: tb,
        },
        Case {
            label: "textbook, h/Δx 2",
            kind: Kind::Textbook,
            variant: Variant::textbook(2.0),
        },
        Case {
            label: "SPH-i n = 0, adjoint, difference FIT",
            kind: Kind::Adjoint0,
            variant: i0,
        },
        Case {
            label: "SPH-i n = 1, adjoint, difference FIT",
            kind: Kind::Adjoint1,
            variant: i1,
        },
        Case {
            label: "SPH-i n = 1, surface on w",
            kind: Kind::Surface1,
            variant: i1,
        },
        Case {
            label: "SPH-i n = 1, corrected surface",
            kind: Kind::Corrected1,
            variant: i1,
        },
        Case {
            label: "SPH-i n = 2, adjoint, difference FIT",
            kind: Kind::Adjoint2,
            variant: i1,
        },
    ];
    if quick {
        cases.truncate(3);
    }
    let _ = writeln!(
        md,
        "\n## 2. The surge front\n\nz/L at T = t√(2g/L) = 1, 1.5, 2, 2.5 (the front: the largest \
         x + Δx/2 of a fluid particle within 1.5Δx of the floor), the experiments' range at the \
         same T (the three series, linearly interpolated), the largest total-energy change \
         (kinetic + potential + internal, in M g L) over the run, and the cost: textbook SPH with \
         the midpoint rule, SPH-i with the symplectic integrator, CFL 0.2 throughout (the \
         notes say why); particle-steps/s with every particle (walls too) counted. A run that stopped names the \
         step's failure.\n\n| variant | N | particles | T reached | z/L at 1 | 1.5 | 2 | 2.5 | max ΔE | s | particle-steps/s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(md, "| experiments | | | | {} | | | |", experiment_cells());
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for c in &cases {
        for &n in sizes {
            let r = run_case(c, n, t_end).map_err(|e| e.to_string())?;
            let line = front_row(c.label, n, &r);
            eprintln!("{line}");
            let _ = writeln!(md, "{line}");
            if n == *sizes.last().unwrap_or(&n) || c.label.starts_with("textbook, h/Δx 1.5") {
                curves.push((
                    format!("{} N={n}", c.label),
                    r.rows.iter().map(|r| (r.t, r.front)).collect(),
                ));
            }
        }
    }
    if !quick {
        // The optional free-surface terms, on textbook SPH at N = 20.
        let _ = writeln!(
            md,
            "\n## 3. The optional free-surface terms (textbook SPH, N = 20)\n\n| terms | T reached | z/L at 1 | 1.5 | 2 | 2.5 | max ΔE | s |\n|---|---|---|---|---|---|---|---|"
        );
        let terms = [
            ("δ = 0.1 (the default)", Kind::Textbook, tb),
            (
                "no diffusion (δ = 0)",
                Kind::Textbook,
                Variant { delta: 0.0, ..tb },
            ),
            ("pressure floor", Kind::TextbookFloor, tb),
            (
                "shifting 0.3, projected at ∇·r < 1.5",
                Kind::TextbookShifted,
                shifted,
            ),
        ];
        for (label, kind, variant) in terms {
            let c = Case {
                label,
                kind,
                variant,
            };
            let r = run_case(&c, 20, t_end).map_err(|e| e.to_string())?;
            let line = format!("| {label} | {} | {:.1} |", cells(&r), r.seconds);
            eprintln!("{line}");
            let _ = writeln!(md, "{line}");
        }
    }
    // 4. The resting tank.
    let _ = writeln!(
        md,
        "\n## 4. The resting tank\n\nThe hydrostatic column of section 1 at N = 10, run to T = 3 \
         (the integrators and CFL of section 2): the pressure error |p − ρ₀ g d| of the fluid \
         particles, mean and largest, in units of ρ₀ g H (the particles within 0.1 H of the \
         walls left out, as in `tests/suite/dam_break.rs`), and the kinetic energy at the end in \
         M g L.\n\n| variant | T reached | mean | max | kinetic | s |\n|---|---|---|---|---|---|"
    );
    let tanks = [
        ("textbook, h/Δx 1.5", Kind::Textbook, tb),
        ("SPH-i n = 0, adjoint, difference FIT", Kind::Adjoint0, i0),
        ("SPH-i n = 1, adjoint, difference FIT", Kind::Adjoint1, i1),
        ("SPH-i n = 1, corrected surface", Kind::Corrected1, i1),
        (
            "SPH-i n = 1, consistent surface rows",
            Kind::Consistent1,
            i1,
        ),
    ]
    .map(Case::from);
    let tanks = if quick { &tanks[..1] } else { &tanks[..] };
    tank_rows(&mut md, tanks, 3.0).map_err(|e| e.to_string())?;
    if !quick {
        md.push_str(&why_ahead(false).map_err(|e| e.to_string())?);
    }
    md.push_str(&energy_sources(quick).map_err(|e| e.to_string())?);
    md.push_str(&dynamic_walls(quick).map_err(|e| e.to_string())?);
    md.push_str(&tank_resolutions(quick).map_err(|e| e.to_string())?);
    let notes = include_str!("dam_break_notes.md");
    let _ = write!(md, "\n{notes}");
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    std::fs::write(out, md).map_err(io)?;

    let mut series: Vec<Series<'_>> = curves
        .iter()
        .enumerate()
        .map(|(k, (label, pts))| Series {
            label: label.clone(),
            points: pts,
            style: Style::nth(k).plain(),
        })
        .collect();
    let k0 = series.len();
    for (k, (label, pts, _)) in EXPERIMENTS.iter().enumerate() {
        series.push(Series {
            label: label.to_string(),
            points: pts,
            style: Style::nth(k0 + k).points(),
        });
    }
    let fig = Figure {
        title: "dam break: surge front".into(),
        x: Axis::linear("T = t sqrt(2g/L)"),
        y: Axis::linear("z/L"),
        series,
    };
    plot::lines(&out.with_extension("png"), &fig).map_err(|e| e.to_string())?;
    Ok(())
}

/// An experimental series: label, data (T, z/L), and the column width L in metres (the time
/// unit √(L/2g) in seconds follows).
type Experiment = (&'static str, &'static [(f64, f64)], f64);

/// The experiments' fronts.
const EXPERIMENTS: [Experiment; 3] = [
    ("Martin & Moyce, a = 2.25 in", &MARTIN_MOYCE_225, 0.05715),
    ("Martin & Moyce, a = 1.125 in", &MARTIN_MOYCE_1125, 0.028575),
    ("Koshizuka & Oka", &KOSHIZUKA_OKA, 0.146),
];

/// A section of the page that can also run alone.
type Section = fn(bool) -> Result<String, sphi::Error>;

/// Section 7: dynamic walls (`Walls::Dynamic`), the walls' own density by their own continuity
/// equation: the resting tank and the whole dam break, beside section 6's adjoint walls and
/// textbook SPH in the same run.
fn dynamic_walls(quick: bool) -> Result<String, sphi::Error> {
    let mut md = String::new();
    let tb = Variant::textbook(1.5);
    let i1 = Variant::sph_i(3.0, FitForm::Difference);
    let capped = Variant::capped_sph_i();
    let rows = [
        ("textbook, h/Δx 1.5", Kind::Textbook, tb),
        (
            "SPH-i n = 1, adjoint walls",
            Kind::Adjoint1,
            Variant {
                walls: Walls::Adjoint,
                ..i1
            },
        ),
        (
            "SPH-i n = 1, dynamic walls",
            Kind::Adjoint1,
            Variant {
                walls: Walls::Dynamic,
                ..i1
            },
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 1.5",
            Kind::Adjoint1,
            Variant {
                walls: Walls::Dynamic,
                wall_cap: Some(1.5),
                ..i1
            },
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, δ = 0.1 thermal",
            Kind::Adjoint1,
            capped,
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, h/Δx 2",
            Kind::Adjoint1,
            Variant { hdx: 2.0, ..capped },
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, δ = 0 (the driver's default before)",
            Kind::Adjoint1,
            Variant {
                delta: 0.0,
                ..capped
            },
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, δ = 0, CFL 0.3",
            Kind::Adjoint1,
            Variant {
                delta: 0.0,
                cfl: 0.3,
                ..capped
            },
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, δ = 0.1 barotropic",
            Kind::Barotropic1,
            capped,
        ),
        (
            "SPH-i n = 1, dynamic walls, cap 2, δ = 0.1 hydrostatic (the driver's default)",
            Kind::Hydrostatic1,
            capped,
        ),
        (
            "textbook, h/Δx 1.5, δ = 0.1 hydrostatic",
            Kind::TextbookHydrostatic,
            tb,
        ),
    ]
    .map(Case::from);
    let t_tank = if quick { 0.5 } else { 3.0 };
    let _ = writeln!(
        md,
        "\n## 7. Dynamic walls\n\n`sphi::model::Walls::Dynamic` (Crespo et al. 2007's dynamic \
         boundary particles in the adjoint pairing): each wall particle is a fluid particle whose \
         velocity is prescribed, its own velocity in the continuity equation and the FIT (its ũ \
         the FIT over its neighbours), its density and pressure its own, extrapolated from the \
         fluid at the start and then evolved by its own continuity equation, its p/ρ and Q \
         pushing the fluid as a fluid particle's do; the walls' e(ρ) is part of the energy \
         balance, and a wall's own rates carry no diffusion. With a cap κ (`Params::wall_cap`, the driver's `--wall-cap`, default 2) each \
         wall's density is kept after every update between that of zero pressure and κ times \
         what Adami's extrapolation from the fluid beside it gives, which only removes energy. \
         The resting tank of \
         section 4 (N = 10, to T = {t_tank}):\n\n| variant | T reached | mean | max | kinetic | \
         s |\n|---|---|---|---|---|---|"
    );
    tank_rows(&mut md, &rows, t_tank)?;
    let (sizes, t_full) = full_runs(quick);
    let _ = writeln!(
        md,
        "\nThe dam break to T = {t_full}, the columns of section 2 (max ΔE with the walls' e(ρ) \
         for the dynamic walls).\n\n| variant | N | particles | T reached | z/L at 1 | 1.5 | 2 | \
         2.5 | max ΔE | s | particle-steps/s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    front_rows(&mut md, &rows, sizes, t_full)?;
    Ok(md)
}

/// Section 8: the resting tank of section 4 at N = 10, 20 and 40, textbook SPH with either
/// diffusion against SPH-i n = 1's default (the capped dynamic walls, the hydrostatic form) at
/// three δ.
fn tank_resolutions(quick: bool) -> Result<String, sphi::Error> {
    let mut md = String::new();
    let (sizes, t_end): (&[usize], f64) = if quick {
        (&[10], 0.5)
    } else {
        (&[10, 20, 40], 3.0)
    };
    let _ = writeln!(
        md,
        "\n## 8. The resting tank at three resolutions\n\nThe tank of section 4 to T = {t_end}, the \
         columns of its table (|p − ρ₀ g d| over ρ₀ g H below the top tenth of the column), at \
         N = 10, 20 and 40; SPH-i n = 1 with the capped dynamic walls and the hydrostatic \
         diffusion (the driver's SPH-i default at δ = 0.1) at three δ.\n\n| variant | N | T \
         reached | mean | max | kinetic | s |\n|---|---|---|---|---|---|---|"
    );
    let tb = Variant::textbook(1.5);
    let capped = Variant::capped_sph_i();
    let rows = [
        (
            "textbook, h/Δx 1.5 (the driver's default)",
            Kind::Textbook,
            tb,
        ),
        (
            "textbook, h/Δx 1.5, δ = 0.1 hydrostatic",
            Kind::TextbookHydrostatic,
            tb,
        ),
        (
            "SPH-i n = 1, hydrostatic, δ = 0.05",
            Kind::Hydrostatic1,
            Variant {
                delta: 0.05,
                ..capped
            },
        ),
        (
            "SPH-i n = 1, hydrostatic, δ = 0.1 (the driver's default)",
            Kind::Hydrostatic1,
            capped,
        ),
        (
            "SPH-i n = 1, hydrostatic, δ = 0.2",
            Kind::Hydrostatic1,
            Variant {
                delta: 0.2,
                ..capped
            },
        ),
    ]
    .map(Case::from);
    let tank = DamBreak::hydrostatic();
    for c in &rows {
        for &n in sizes {
            let label = format!("{} | {n}", c.label);
            let line = tank_row(&label, &tank, &run_scene(c, &tank, n, t_end)?);
            eprintln!("{line}");
            let _ = writeln!(md, "{line}");
        }
    }
    Ok(md)
}

/// Section 6: where SPH-i's energy comes from. The dam break before the surge meets the far wall,
/// its energy measured with e(ρ) and with e(ρ(p)); then the two boundaries apart, in the vessels
/// of `shared/energy.rs`.
fn energy_sources(quick: bool) -> Result<String, sphi::Error> {
    use energy::Vessel;
    let mut md = String::new();
    let (n, t_end) = if quick { (10, 0.2) } else { (10, 1.2) };
    let _ = writeln!(
        md,
        "\n## 6. Where SPH-i's energy comes from\n\nThe dam break at N = {n} to T = {t_end} \
         (before the surge meets the far wall): the total-energy change in M g L with the internal \
         energy of each particle's density, e(ρ), as section 2 measures it, and with that of \
         its pressure, e(ρ(p)); the thermal diffusion acts on p alone, so the two part where ρ and \
         p do (their largest difference in the last column).\n\n| variant | δ | CFL | ΔE by \
         e(ρ) | ΔE by e(ρ(p)) | max \\|ρ − ρ(p)\\|/ρ₀ |\n|---|---|---|---|---|---|"
    );
    let tb = Variant::textbook(1.5);
    let i1 = Variant::sph_i(3.0, FitForm::Difference);
    let adjoint = Variant {
        walls: Walls::Adjoint,
        ..i1
    };
    let (sph_i, adjoint_walls) = (
        "SPH-i n = 1, adjoint, difference FIT",
        "SPH-i n = 1, adjoint walls",
    );
    let rows = [
        ("textbook, h/Δx 1.5", Kind::Textbook, tb),
        (
            "textbook, h/Δx 1.5",
            Kind::Textbook,
            Variant { delta: 0.0, ..tb },
        ),
        (sph_i, Kind::Adjoint1, i1),
        (sph_i, Kind::Adjoint1, Variant { cfl: 0.1, ..i1 }),
        (sph_i, Kind::Adjoint1, Variant { delta: 0.0, ..i1 }),
        (adjoint_walls, Kind::Adjoint1, adjoint),
        (
            adjoint_walls,
            Kind::Adjoint1,
            Variant {
                delta: 0.0,
                ..adjoint
            },
        ),
    ];
    let scene = DamBreak::default();
    let eos = scene.eos();
    for (label, kind, variant) in rows {
        let r = run_case(
            &Case {
                label,
                kind,
                variant,
            },
            n,
            t_end,
        )?;
        let p = &r.particles;
        let (mut shift, mut mass, mut apart) = (0.0, 0.0, 0.0_f64);
        for i in (0..p.len()).filter(|&i| !p.extra()[i].wall) {
            let (m, rho_p) = (p.m()[i], eos.density(p.p()[i]));
            shift += m * (eos.internal_energy(rho_p) - eos.internal_energy(p.rho()[i]));
            mass += m;
            apart = apart.max((p.rho()[i] - rho_p).abs() / scene.rho0);
        }
        let de = r.rows.last().map_or(f64::NAN, |r| r.energy_change);
        let by_p = de + shift / (mass * scene.g * scene.column);
        let line = format!(
            "| {label} | {} | {} | {de:+.2e} | {by_p:+.2e} | {apart:.1e} |",
            variant.delta, variant.cfl
        );
        eprintln!("{line}");
        let _ = writeln!(md, "{line}");
    }
    // The whole run with the adjoint walls, as section 2 (the same columns).
    let (sizes, t_full) = full_runs(quick);
    let _ = writeln!(
        md,
        "\nThe dam break to T = {t_full} with the adjoint walls (`sphi::model::Walls::Adjoint`, \
         the driver's SPH-i default here before section 7's dynamic walls), the columns of \
         section 2, and textbook SPH's rows of section 2 again for the cost in the same \
         run.\n\n| variant | N | \
         particles | T reached | z/L at 1 | 1.5 | 2 | 2.5 | max ΔE | s | particle-steps/s \
         |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let full = [
        ("textbook, h/Δx 1.5", Kind::Textbook, tb),
        (adjoint_walls, Kind::Adjoint1, adjoint),
    ];
    front_rows(&mut md, &full.map(Case::from), sizes, t_full)?;
    // The resting tank of section 4 with the adjoint walls.
    let t_tank = if quick { 0.5 } else { 3.0 };
    let _ = writeln!(
        md,
        "\nThe resting tank of section 4 (N = 10, to T = {t_tank}) with the adjoint walls, and \
         section 4's rows for textbook SPH and SPH-i n = 1 again.\n\n| variant | T reached | \
         mean | max | kinetic | s |\n|---|---|---|---|---|---|"
    );
    let tanks = [full[0], (sph_i, Kind::Adjoint1, i1), full[1]].map(Case::from);
    tank_rows(&mut md, &tanks, t_tank)?;
    let (nx, t_drop, t_box) = if quick {
        (16, 0.05, 0.05)
    } else {
        (40, 0.5, 0.25)
    };
    let _ = writeln!(
        md,
        "\nThe two boundaries apart (`examples/shared/energy.rs`): no gravity, viscosity or \
         diffusion, so K + Σ m e(ρ) is what the equations conserve. The *drop*, a disc with \
         u = (x, −y) stretching into an ellipse: a free surface and no walls, to t = {t_drop}. The \
         *box*, the square filled, a vortex whose flow does not cross its free-slip Adami walls: \
         walls and no free surface, to t = {t_box}. {nx} particles across, c₀ = 10 U, CFL 0.25; \
         the change and the internal energy at the end over the initial kinetic energy K(0).\n\n\
         | vessel | variant | h/Δx | t reached | ΔE / K(0) | Σ m e / K(0) |\n|---|---|---|---|---|---|"
    );
    type V = fn(Vessel, Walls, usize, f64) -> Result<energy::Budget, sphi::Error>;
    let variants: [(&str, f64, V); 5] = [
        ("textbook", 1.5, |v, w, nx, t| {
            energy::run::<W6, 0, Paper>(v, w, true, 1.5, nx, t, 0.25, par())
        }),
        ("textbook", 3.0, |v, w, nx, t| {
            energy::run::<W6, 0, Paper>(v, w, true, 3.0, nx, t, 0.25, par())
        }),
        ("SPH-i n = 0", 1.5, |v, w, nx, t| {
            energy::run::<W6, 0, Adjoint>(v, w, false, 1.5, nx, t, 0.25, par())
        }),
        ("SPH-i n = 1", 1.5, |v, w, nx, t| {
            energy::run::<W6, 1, Adjoint>(v, w, false, 1.5, nx, t, 0.25, par())
        }),
        ("SPH-i n = 1", 3.0, |v, w, nx, t| {
            energy::run::<W6, 1, Adjoint>(v, w, false, 3.0, nx, t, 0.25, par())
        }),
    ];
    let vessels = [
        ("drop", Vessel::Drop, Walls::Mirrored, t_drop),
        ("box", Vessel::Box, Walls::Mirrored, t_box),
        ("box, adjoint walls", Vessel::Box, Walls::Adjoint, t_box),
    ];
    for (name, vessel, walls, t) in vessels {
        for (label, hdx, f) in variants {
            if walls == Walls::Adjoint && label.starts_with("textbook") {
                continue; // the textbook (paper) scheme is not adjoint
            }
            let b = f(vessel, walls, nx, t)?;
            let reached = match &b.stopped {
                Some(e) => format!("{:.3} (stopped: {e})", b.t),
                None => format!("{:.3}", b.t),
            };
            let line = format!(
                "| {name} | {label} | {hdx} | {reached} | {:+.2e} | {:.2e} |",
                b.change, b.internal
            );
            eprintln!("{line}");
            let _ = writeln!(md, "{line}");
        }
    }
    Ok(md)
}

/// Section 5: what moves textbook SPH's front, and by how much (the front rule, the artificial
/// viscosity, no-slip walls), and the time shift that would put each experiment on the run.
fn why_ahead(quick: bool) -> Result<String, sphi::Error> {
    let mut md = String::new();
    let (t_end, sizes): (f64, &[usize]) = if quick {
        (1.0, &[10])
    } else {
        (3.2, &[20, 40])
    };
    let tb = Case {
        label: "textbook, h/Δx 1.5",
        kind: Kind::Textbook,
        variant: Variant::textbook(1.5),
    };
    let d = DamBreak::default();
    let scenes = [
        ("free-slip walls, α = 0.02 (the scene's default)", d),
        ("free-slip walls, α = 0.1", DamBreak { alpha: 0.1, ..d }),
        ("no-slip walls, α = 0.02", DamBreak { no_slip: true, ..d }),
        (
            "no-slip walls, α = 0.1",
            DamBreak {
                no_slip: true,
                alpha: 0.1,
                ..d
            },
        ),
    ];
    let _ = writeln!(
        md,
        "\n## 5. Why the front runs ahead of the experiments\n\nTextbook SPH (h/Δx 1.5, the \
         runs of section 2) with the walls and the artificial viscosity changed one at a time, \
         and the front read three ways (`sphi::scene::FrontRule`): *floor* (section 2's rule), \
         *leading particle* (the largest x + Δx/2 of any fluid particle) and *connected* (the \
         floor rule for the particles joined to the column: the floor layer walked from the wall, \
         ending at the first gap wider than 2Δx). z/L at T = 1, 1.5, 2, 2.5.\n\n| walls, \
         viscosity | N | front rule | z/L at 1 | 1.5 | 2 | 2.5 | max ΔE |\n|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(md, "| experiments | | | {} |", experiment_cells());
    let mut default_run = None;
    for (s, (label, scene)) in scenes.iter().enumerate() {
        for &n in sizes {
            let r = run_scene(&tb, scene, n, t_end)?;
            let de = r.energy_changes().0;
            for (k, rule) in FrontRule::ALL.into_iter().enumerate() {
                // The leading particle only where the walls are the scene's own.
                let name = match rule {
                    FrontRule::Floor => "floor",
                    FrontRule::Leading if s > 0 => continue,
                    FrontRule::Leading => "leading particle",
                    FrontRule::Connected => "connected",
                };
                let z = front_cells(|t| r.front_by_at(k, t));
                let line = format!("| {label} | {n} | {name} | {z} | {de:+.1e} |");
                eprintln!("{line}");
                let _ = writeln!(md, "{line}");
            }
            if s == 0 {
                default_run = Some(r);
            }
        }
    }
    // The time shift: each experiment against the default run at the finest N.
    let Some(r) = default_run else {
        return Ok(md);
    };
    let n = sizes[sizes.len() - 1];
    let _ = writeln!(
        md,
        "\nThe experiments started late? For each series, the shift δT that minimises the RMS of \
         z_run(T − δT) − z_exp(T) over the series' points with 1 ≤ T ≤ {t_end} (the default run \
         at N = {n}, floor rule), the RMS before and after, and δT in milliseconds at the \
         experiment's own scale (t = T √(L/2g)).\n\n| series | points | RMS, no shift | δT | RMS \
         after | δt |\n|---|---|---|---|---|---|"
    );
    for (label, data, metres) in EXPERIMENTS {
        let pts: Vec<(f64, f64)> = data
            .iter()
            .copied()
            .filter(|&(t, _)| (1.0..=t_end).contains(&t))
            .collect();
        let rms = |shift: f64| -> Option<f64> {
            let mut sum = 0.0;
            for &(t, z) in &pts {
                sum += (r.front_at(t - shift)? - z).powi(2);
            }
            Some((sum / pts.len() as f64).sqrt())
        };
        let (mut best, mut at) = (f64::INFINITY, 0.0);
        for k in 0..=120 {
            let shift = 0.005 * k as f64;
            if let Some(e) = rms(shift).filter(|&e| e < best) {
                (best, at) = (e, shift);
            }
        }
        let ms = at * (metres / (2.0 * 9.81)).sqrt() * 1e3;
        let none = rms(0.0).unwrap_or(f64::NAN);
        let _ = writeln!(
            md,
            "| {label} | {} | {none:.3} | {at:.3} | {best:.3} | {ms:.0} ms |",
            pts.len()
        );
    }
    Ok(md)
}
