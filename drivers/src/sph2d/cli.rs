//! The command line: what a run can be asked for, and the checks that refuse, before the run
//! starts, every configuration that cannot run.

use super::dispatch::{FILTER_NAMES, max_order};
use clap::{Parser, ValueEnum};
use sphi::Par;
use sphi::model::Walls;
use sphi::scene::{Cavity, DamBreak, DoubleShearLayer, Poiseuille, Scene, TaylorGreen};
use std::path::PathBuf;

/// The viscous term's form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ViscousForm {
    /// μΔu by the Morris (Laplacian) sum: damps particle noise.
    Laplacian,
    /// D(σ|φ) of the de-filtered velocity gradient, as (4.8) writes it.
    Stress,
}

/// The momentum operators (see `sphi::model::scheme`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SchemeName {
    /// The paper's (3.24) and (3.26).
    Paper,
    /// The negative adjoint of D(u|φ): energy-conserving, order 2n + 2.
    Adjoint,
}

/// The form of the FIT (see `sphi::FitForm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FitName {
    /// ⟨f⟩_i = Σ_j f_j w_ij V_j, as the paper writes it.
    Direct,
    /// ⟨f⟩_i = f_i − Σ_j (f_i − f_j) w_ij V_j: exact for constants where the support is
    /// truncated (free surfaces).
    Difference,
}

/// How the walls enter the pressure terms (see `sphi::model::Walls`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WallsName {
    /// Adami's mirrored velocity and the walls' own pressure term: the walls do work that no
    /// energy accounts for.
    Mirrored,
    /// The walls' own velocity and no pressure term of theirs: the exact adjoint of the
    /// continuity equation, energy-conserving with walls (adjoint scheme only).
    Adjoint,
    /// Dynamic boundary particles: each wall a fluid particle with a prescribed velocity, its
    /// density and pressure its own by its own continuity equation, extrapolated from the fluid
    /// at the start (adjoint scheme only).
    Dynamic,
}

impl From<WallsName> for Walls {
    fn from(w: WallsName) -> Walls {
        match w {
            WallsName::Mirrored => Walls::Mirrored,
            WallsName::Adjoint => Walls::Adjoint,
            WallsName::Dynamic => Walls::Dynamic,
        }
    }
}

impl From<Walls> for WallsName {
    fn from(w: Walls) -> WallsName {
        match w {
            Walls::Mirrored => WallsName::Mirrored,
            Walls::Adjoint => WallsName::Adjoint,
            Walls::Dynamic => WallsName::Dynamic,
        }
    }
}

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorName {
    /// Position Verlet with a midpoint evaluation (two evaluations per step).
    Midpoint,
    /// Störmer–Verlet for the acoustic pair too (three evaluations per step).
    Symplectic,
}

/// The remeshing kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RemeshKernelName {
    /// Λ₄,₂ of Cottet et al. (2014): reproduces quartics.
    Lambda42,
    /// Monaghan's M4′: reproduces quadratics.
    M4prime,
    /// The cubic B-spline M4: non-negative, reproduces linear functions (smooths by Δx²/3 per
    /// remeshing; cannot raise the kinetic energy).
    M4,
    /// Λ₄,₂ blended towards M4 just enough that a remeshing does not raise the kinetic energy
    /// (`sphi::model::remesh_bounded`).
    Lambda42Bounded,
}

/// What a remeshed node's density is (`sphi::model::NodeDensity`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RemeshDensityName {
    /// Its remeshed mass over the cell volume: mass and momentum exact, ρ and p drift apart.
    Mass,
    /// ρ(p) of its remeshed pressure, the mass that density times the cell volume: ρ and p agree,
    /// total mass is no longer exact.
    Pressure,
    /// ρ(p) of its pressure interpolated with volume-normalised weights, total mass restored by
    /// a uniform offset.
    Shepard,
}

/// What the remeshing does next to walls (`sphi::model::AtWalls`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RemeshWallsName {
    /// Image nodes: the stencil folded back across the wall (mass evenly, the velocity oddly
    /// about the wall's).
    Mirror,
    /// The weights renormalised over the nodes inside (the kernel's order lost there).
    Renormalise,
}

/// The scenes the driver runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SceneName {
    /// The Taylor–Green vortex (periodic, exact solution).
    TaylorGreen,
    /// Plane Poiseuille flow from rest (series solution).
    Poiseuille,
    /// The lid-driven cavity at Re = 100 (Ghia et al. 1982).
    Cavity,
    /// The 2D dam break (Martin & Moyce 1952, Koshizuka & Oka 1996): free surface, gravity.
    DamBreak,
    /// The double shear layer at Re = 10⁴ (Bell, Colella & Glaz 1989; Brown & Minion 1995).
    DoubleShearLayer,
}

/// The treatment of the tensile instability (scenes with a free surface).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TensileName {
    /// None: the momentum equation sees the pressure as it is.
    None,
    /// The pressure floor: the momentum equation sees max(p, 0).
    Floor,
}

/// What the thermal diffusion changes (`sphi::model::Diffusion::BAROTROPIC`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DiffusionForm {
    /// The pressure alone, as (4.7) writes it (`ThermalDiffusion`): ρ and p part where it acts.
    Thermal,
    /// The density as well, by the same terms over c₀² (`BarotropicDiffusion`): ρ = ρ(p) kept.
    Barotropic,
    /// Barotropic, with the resting column's part ρ₀ b·r_ij taken out of every pair's difference
    /// (`HydrostaticDiffusion`): a column at rest is not diffused where its support is cut.
    Hydrostatic,
}

impl DiffusionForm {
    /// The form's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DiffusionForm::Thermal => "thermal",
            DiffusionForm::Barotropic => "barotropic",
            DiffusionForm::Hydrostatic => "hydrostatic",
        }
    }

    /// The refusal of a form other than thermal with `--shifting` or `--tensile`.
    pub fn refused_with_variants(self) -> String {
        format!(
            "--diffusion-form {} is offered without --shifting and --tensile",
            self.name()
        )
    }
}

impl SceneName {
    /// The scene, with its default parameters and the Mach number `mach` where given (and the
    /// tensile treatment, which the dam break's energy accounting follows).
    pub fn scene(self, mach: Option<f64>, tensile: TensileName) -> Box<dyn Scene> {
        match self {
            SceneName::TaylorGreen => {
                let d = TaylorGreen::default();
                Box::new(TaylorGreen {
                    mach: mach.unwrap_or(d.mach),
                    ..d
                })
            }
            SceneName::Poiseuille => {
                let d = Poiseuille::default();
                Box::new(Poiseuille {
                    mach: mach.unwrap_or(d.mach),
                    ..d
                })
            }
            SceneName::Cavity => {
                let d = Cavity::default();
                Box::new(Cavity {
                    mach: mach.unwrap_or(d.mach),
                    ..d
                })
            }
            SceneName::DoubleShearLayer => {
                let d = DoubleShearLayer::default();
                Box::new(DoubleShearLayer {
                    mach: mach.unwrap_or(d.mach),
                    ..d
                })
            }
            SceneName::DamBreak => {
                let d = DamBreak::default();
                Box::new(DamBreak {
                    mach: mach.unwrap_or(d.mach),
                    pressure_floor: tensile == TensileName::Floor,
                    ..d
                })
            }
        }
    }
}

/// The 2D SPH-i driver: Taylor–Green vortex, Poiseuille flow, lid-driven cavity, dam break,
/// double shear layer.
#[derive(Parser, Debug)]
#[command(name = "sph2d", allow_negative_numbers = true)]
pub struct Cli {
    /// Scene to run.
    #[arg(value_enum)]
    scene: SceneName,
    /// Filter: gaussian (cut at 4h), wendland-c2, wendland-c4, wendland-c6, cubic-spline,
    /// quintic-spline, polynomial-7, rational-9 (default rational-9 for SPH-i, wendland-c6 for
    /// --baseline, Poiseuille and the dam break).
    #[arg(long)]
    filter: Option<String>,
    /// Deconvolution order n (0 up to the filter's maximum; default 1; on the dam break, giving
    /// it selects SPH-i).
    #[arg(long)]
    order: Option<usize>,
    /// Textbook weakly compressible SPH (order 0, FIT skipped): the baseline for comparisons
    /// (the dam break's and the cavity's default unless --order is given).
    #[arg(long)]
    baseline: bool,
    /// Particles per unit length (across the channel for Poiseuille).
    #[arg(long)]
    resolution: Option<usize>,
    /// End time (for the cavity: the longest time to wait for a steady state).
    #[arg(long)]
    t_end: Option<f64>,
    /// CFL number of the acoustic time-step limit, in (0, 1] (default 0.25; 0.2 on the dam break).
    #[arg(long)]
    cfl: Option<f64>,
    /// Smoothing length over particle spacing h/Δx.
    #[arg(long)]
    hdx: Option<f64>,
    /// Fickian shifting coefficient A (0 turns shifting off).
    #[arg(long)]
    shifting: Option<f64>,
    /// Thermal diffusion of (4.7) as δ-SPH's δ: α = δ h c₀/(γ − 1) with γ = 1.4, so that the net
    /// density diffusion is δ h c₀ ∇²ρ (0 turns the terms off; 0.1–1 damps pressure noise, at a
    /// smaller time step). Default 0.1 for the dam break, 0 elsewhere.
    #[arg(long)]
    diffusion: Option<f64>,
    /// What the diffusion changes: thermal (p alone, as (4.7)), barotropic (ρ too, so that
    /// ρ = ρ(p) stays; with --features all-terms) or hydrostatic (barotropic, each pair's
    /// resting-column difference taken out: the tank near textbook SPH's, the front near the
    /// experiments; docs/dam_break.md, section 7). The other forms are for the dam break without
    /// --shifting and --tensile. Default hydrostatic for SPH-i with dynamic walls on the dam
    /// break, thermal elsewhere.
    #[arg(long, value_enum)]
    diffusion_form: Option<DiffusionForm>,
    /// Tensile-instability treatment of a free-surface scene (default none).
    #[arg(long, value_enum)]
    tensile: Option<TensileName>,
    /// Viscous term: laplacian (Morris form, damps particle noise) or stress (D(σ|φ) of the
    /// de-filtered velocity gradient, as (4.8) writes it).
    #[arg(long, value_enum, default_value_t = ViscousForm::Laplacian)]
    viscosity: ViscousForm,
    /// Momentum operators of SPH-i (default adjoint; textbook SPH is the same either way).
    #[arg(long, value_enum)]
    scheme: Option<SchemeName>,
    /// Form of the FIT (default difference for SPH-i on the dam break, else direct).
    #[arg(long, value_enum)]
    fit: Option<FitName>,
    /// Time integrator (default symplectic for SPH-i, midpoint for --baseline).
    #[arg(long, value_enum)]
    integrator: Option<IntegratorName>,
    /// How the walls enter the pressure terms (default for SPH-i at n ≥ 1: dynamic on the dam
    /// break, adjoint on Poiseuille, mirrored elsewhere; adjoint and dynamic need the adjoint
    /// scheme)
    #[arg(long, value_enum)]
    walls: Option<WallsName>,
    /// Dynamic walls only: keep each wall's pressure between 0 and this many times the
    /// fluid's beside it (`sphi::model::Params::wall_cap`; at least 1, or 0 for none; default
    /// 2)
    #[arg(long)]
    wall_cap: Option<f64>,
    /// Remesh the fluid onto its lattice every k steps (0: never; default 1 for SPH-i on the
    /// periodic scenes and for every scheme in the cavity, 0 for --baseline elsewhere and for the
    /// other scenes with walls).
    #[arg(long)]
    remesh: Option<usize>,
    /// The remeshing kernel.
    #[arg(long, value_enum, default_value_t = RemeshKernelName::Lambda42)]
    remesh_kernel: RemeshKernelName,
    /// The remeshed nodes' density (default shepard in the cavity, mass elsewhere).
    #[arg(long, value_enum)]
    remesh_density: Option<RemeshDensityName>,
    /// The remeshing next to walls.
    #[arg(long, value_enum, default_value_t = RemeshWallsName::Mirror)]
    remesh_walls: RemeshWallsName,
    /// Mach number U/c₀ of the scene (default 0.1).
    #[arg(long)]
    mach: Option<f64>,
    /// Number of output times (default 20; 64 for the dam break, whose front is a time series).
    #[arg(long)]
    outputs: Option<usize>,
    /// Output directory (default `out/<scene>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Keep the neighbour lists across steps while the particles move less than a quarter of
    /// their skin (faster without remeshing; the sums' order changes, so results move by
    /// round-off, which a disordered run amplifies).
    #[arg(long)]
    reuse_neighbours: bool,
    /// Run on one thread (the default uses rayon on every core; results are identical).
    #[arg(long)]
    serial: bool,
    /// Check the configuration and print its estimate (particles, steps, memory, output), but
    /// do not run.
    #[arg(long)]
    dry_run: bool,
    /// Print only the summary line: no estimate, no progress bar.
    #[arg(long)]
    quiet: bool,
}

/// A checked run configuration: every field within its documented range (see [`Cli`] for what
/// each means on the command line).
#[derive(Clone, Debug)]
pub struct Config {
    /// The scene.
    pub scene: SceneName,
    /// The filter's catalogue name.
    pub filter: String,
    /// Deconvolution order n.
    pub order: usize,
    /// Textbook SPH (order 0, no FIT).
    pub baseline: bool,
    /// Particles per unit length.
    pub resolution: usize,
    /// End time (the longest wait for a steady scene).
    pub t_end: f64,
    /// CFL number of the acoustic limit.
    pub cfl: f64,
    /// h/Δx.
    pub hdx: f64,
    /// Fickian shifting coefficient (0: off).
    pub shifting: f64,
    /// Thermal diffusion as δ-SPH's δ (0: off).
    pub diffusion: f64,
    /// What the diffusion changes.
    pub diffusion_form: DiffusionForm,
    /// Tensile-instability treatment.
    pub tensile: TensileName,
    /// Form of the viscous term.
    pub viscosity: ViscousForm,
    /// Momentum operators.
    pub scheme: SchemeName,
    /// Form of the FIT.
    pub fit: FitName,
    /// Time integrator.
    pub integrator: IntegratorName,
    /// How the walls enter the pressure terms.
    pub walls: WallsName,
    /// The dynamic walls' pressure cap (`Params::wall_cap`).
    pub wall_cap: Option<f64>,
    /// Keep the neighbour lists across steps (`Params::reuse_neighbours`).
    pub reuse_neighbours: bool,
    /// Remesh every this many steps (0: never).
    pub remesh: usize,
    /// Remeshing kernel.
    pub remesh_kernel: RemeshKernelName,
    /// The remeshed nodes' density.
    pub remesh_density: RemeshDensityName,
    /// The remeshing next to walls.
    pub remesh_walls: RemeshWallsName,
    /// Mach number, where given.
    pub mach: Option<f64>,
    /// Output times.
    pub outputs: usize,
    /// Output directory (checked writable).
    pub out: PathBuf,
    /// Sequential or rayon.
    pub par: Par,
    /// Estimate only (`--dry-run`).
    pub dry_run: bool,
    /// No estimate line and no progress bar (`--quiet`).
    pub quiet: bool,
}

impl Config {
    /// The run as the budget sees it ([`crate::budget::estimate`]): a frame per output time and
    /// one at the start, with the fields `report.rs` writes (seven scalars and the velocity).
    pub fn budget(&self) -> crate::budget::Run<'_> {
        crate::budget::Run {
            t_end: self.t_end,
            outputs: self.outputs,
            frames: self.outputs as u64 + 1,
            frame_fields: (7, 1),
            bytes_per_particle: crate::budget::BYTES_PER_PARTICLE_2D,
            out: &self.out,
        }
    }
}

pub use crate::defaults::default_hdx;

/// Checks the command line; every refusal names the option and its allowed range.
pub fn config(cli: Cli) -> Result<Config, String> {
    if let Some(m) = cli.mach
        && !(m.is_finite() && m > 0.0 && m <= 0.3)
    {
        return Err(format!(
            "--mach {m} must be in (0, 0.3] (weakly compressible)"
        ));
    }
    let scene = cli.scene.scene(cli.mach, TensileName::None);
    let free_surface = scene.info().free_surface;
    // SPH-i goes unstable in the dam break (docs/dam_break.md), and in the cavity remeshed
    // textbook SPH is more accurate at less cost (docs/boundaries.md): there the default is
    // textbook SPH, and an explicit --order asks for SPH-i.
    let cavity = matches!(cli.scene, SceneName::Cavity);
    let baseline = cli.baseline || ((free_surface || cavity) && cli.order.is_none());
    let cli = Cli { baseline, ..cli };
    let filter = cli.filter.unwrap_or_else(|| {
        if cli.baseline || free_surface {
            "wendland-c6".into()
        } else {
            "rational-9".into()
        }
    });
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
    let resolution = cli.resolution.unwrap_or(scene.info().resolution);
    if !(4..=4096).contains(&resolution) {
        return Err(format!(
            "--resolution {resolution} is out of range: choose 4..=4096 particles per unit length"
        ));
    }
    let t_end = cli.t_end.unwrap_or(scene.info().t_end);
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("--t-end {t_end} must be finite and positive"));
    }
    // The cavity is remeshed whatever the scheme (with the Shepard density, below: the
    // mass-conserving one fails at its lid's corners, docs/boundaries.md).
    let remesh = cli.remesh.unwrap_or(usize::from(
        cavity || (!cli.baseline && scene.info().remeshed),
    ));
    if remesh > 1_000_000 {
        return Err(format!("--remesh {remesh} must be at most 1000000 steps"));
    }
    // Remeshed next to walls, h/Δx = 3 goes unstable by the lid's corners and 2 runs.
    let hdx = cli.hdx.unwrap_or_else(|| {
        if cavity && remesh > 0 && !cli.baseline {
            2.0
        } else {
            default_hdx(&filter, order)
        }
    });
    if !(hdx.is_finite() && (1.0..=6.0).contains(&hdx)) {
        return Err(format!("--hdx {hdx} must be in [1, 6]"));
    }
    // Remeshing keeps the particles ordered: it replaces shifting by default.
    let shifting = cli
        .shifting
        .unwrap_or(if scene.info().shifted && remesh == 0 {
            0.3
        } else {
            0.0
        });
    if !(shifting.is_finite() && shifting >= 0.0) {
        return Err(format!(
            "--shifting {shifting} must be finite and non-negative"
        ));
    }
    let tensile = match cli.tensile {
        Some(TensileName::Floor) if !free_surface => {
            return Err(format!(
                "--tensile floor is for scenes with a free surface (dam-break), not {}",
                scene.info().name
            ));
        }
        Some(t) => t,
        None => TensileName::None,
    };
    if free_surface && cli.viscosity != ViscousForm::Laplacian {
        return Err(
            "--viscosity stress is not offered for the dam break (its viscosity is the artificial one, in Laplacian form)"
                .into(),
        );
    }
    let scheme = cli.scheme.unwrap_or(if cli.baseline {
        SchemeName::Paper
    } else {
        SchemeName::Adjoint
    });
    // The truncated support of a free surface wants the FIT exact for constants.
    let fit = cli.fit.unwrap_or(if free_surface && !cli.baseline {
        FitName::Difference
    } else {
        FitName::Direct
    });
    // The walls where they were measured to win (`sph_i_walls`).
    let walls = match cli.walls {
        Some(w @ (WallsName::Adjoint | WallsName::Dynamic))
            if cli.baseline || scheme != SchemeName::Adjoint =>
        {
            let name = if w == WallsName::Adjoint {
                "adjoint"
            } else {
                "dynamic"
            };
            return Err(format!(
                "--walls {name} needs the adjoint scheme (SPH-i with --scheme adjoint, not --baseline)"
            ));
        }
        Some(w) => w,
        None if cli.baseline || scheme != SchemeName::Adjoint => WallsName::Mirrored,
        None => crate::defaults::sph_i_walls(scene.info().name, order).into(),
    };
    let wall_cap = match (cli.wall_cap, walls) {
        (None, w) => crate::defaults::wall_cap(w.into()),
        (Some(0.0), WallsName::Dynamic) => None,
        (Some(k), WallsName::Dynamic) if k >= 1.0 && k.is_finite() => Some(k),
        (Some(k), WallsName::Dynamic) => {
            return Err(format!("--wall-cap {k} must be 0 (none) or at least 1"));
        }
        (Some(k), _) => {
            return Err(format!("--wall-cap {k} needs --walls dynamic"));
        }
    };
    let diffusion = cli.diffusion.unwrap_or(scene.info().diffusion);
    if !(diffusion.is_finite() && (0.0..=10.0).contains(&diffusion)) {
        return Err(format!("--diffusion {diffusion} must be in [0, 10]"));
    }
    let form = cli.diffusion_form.unwrap_or_else(|| {
        let hydrostatic = crate::defaults::hydrostatic_diffusion(
            scene.info().name,
            walls.into(),
            diffusion,
            shifting,
            tensile != TensileName::None,
        );
        if hydrostatic {
            DiffusionForm::Hydrostatic
        } else {
            DiffusionForm::Thermal
        }
    });
    if form != DiffusionForm::Thermal && !(free_surface && diffusion > 0.0) {
        return Err(format!(
            "--diffusion-form {} is for the dam break with a diffusion (--diffusion > 0), not {} at δ = {diffusion}",
            form.name(),
            scene.info().name
        ));
    }
    if form != DiffusionForm::Thermal && (shifting > 0.0 || tensile != TensileName::None) {
        return Err(form.refused_with_variants());
    }
    let cfl = cli
        .cfl
        .unwrap_or_else(|| crate::defaults::default_cfl(scene.info().name));
    if !(cfl > 0.0 && cfl <= 1.0) {
        return Err(format!("--cfl {cfl} must be in (0, 1]"));
    }
    let outputs = cli.outputs.unwrap_or(scene.info().outputs);
    if outputs == 0 || outputs > 10_000 {
        return Err(format!("--outputs {outputs} must be in 1..=10000"));
    }
    let out = cli
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(scene.info().name));
    // A probe file of this process's own, so that concurrent runs (and tests) do not race.
    let probe = out.join(format!(".write-test-{}", std::process::id()));
    std::fs::create_dir_all(&out)
        .and_then(|()| std::fs::write(&probe, b""))
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| format!("cannot write to output directory {}: {e}", out.display()))?;
    #[allow(unused_mut)]
    let mut par = Par::Seq;
    #[cfg(feature = "rayon")]
    if !cli.serial {
        par = Par::rayon();
    }
    let _ = cli.serial;
    Ok(Config {
        scene: cli.scene,
        filter,
        order,
        baseline: cli.baseline,
        resolution,
        t_end,
        cfl,
        hdx,
        shifting,
        diffusion,
        diffusion_form: form,
        tensile,
        viscosity: cli.viscosity,
        scheme,
        fit,
        integrator: cli.integrator.unwrap_or(if cli.baseline {
            IntegratorName::Midpoint
        } else {
            IntegratorName::Symplectic
        }),
        walls,
        wall_cap,
        reuse_neighbours: cli.reuse_neighbours,
        remesh,
        remesh_kernel: cli.remesh_kernel,
        remesh_density: cli.remesh_density.unwrap_or(if cavity {
            RemeshDensityName::Shepard
        } else {
            RemeshDensityName::Mass
        }),
        remesh_walls: cli.remesh_walls,
        mach: cli.mach,
        outputs,
        out,
        par,
        dry_run: cli.dry_run,
        quiet: cli.quiet,
    })
}

/// The checked configuration of a command line `args` (without the program's name), or the
/// one-line refusal `main` prints.
pub fn parse<I, S>(args: I) -> Result<Config, String>
where
    I: IntoIterator<Item = S>,
    S: Into<std::ffi::OsString> + Clone,
{
    let argv =
        std::iter::once(std::ffi::OsString::from("sph2d")).chain(args.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(argv).map_err(|e| one_line(&e))?;
    config(cli)
}

/// A clap error as one line (no usage block).
pub fn one_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("Usage") && !l.starts_with("For more"))
        .collect::<Vec<_>>()
        .join(" ")
}
