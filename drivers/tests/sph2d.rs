//! The driver's configuration checks, its refusals and its run budget, through the same code
//! the `sph2d` executable runs.

use sphi_drivers::sph2d::cli::{
    DiffusionForm, FitName, IntegratorName, RemeshDensityName, RemeshWallsName, SchemeName,
    TensileName, WallsName,
};
use sphi_drivers::sph2d::{self, Config};

/// `args` with an output directory of this call's own (the tests run in parallel threads).
fn parse(args: &str) -> Result<Config, String> {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = std::env::temp_dir().join(format!("sph2d-test-{}-{k}", std::process::id()));
    let out = tmp.display().to_string();
    sph2d::parse(args.split_whitespace().chain(["--out", out.as_str()]))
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
        ("rational-9", 1, 32)
    );
    assert_eq!((c.hdx, c.cfl, c.t_end, c.shifting), (3.0, 0.25, 1.0, 0.0));
    assert_eq!(
        (c.scheme, c.integrator, c.remesh),
        (SchemeName::Adjoint, IntegratorName::Symplectic, 1)
    );
    assert!(!c.reuse_neighbours);
    assert!(
        parse("taylor-green --reuse-neighbours")
            .unwrap()
            .reuse_neighbours
    );
    let c = parse("double-shear-layer").unwrap();
    assert_eq!(
        (c.filter.as_str(), c.order, c.resolution, c.t_end, c.remesh),
        ("rational-9", 1, 64, 2.0, 1)
    );
    // The cavity: textbook SPH remeshed with the Shepard density, whether or not --baseline is
    // given; SPH-i with --order, remeshed at h/Δx 2; unremeshed, shifting comes back.
    for args in ["cavity", "cavity --baseline"] {
        let c = parse(args).unwrap();
        assert!(c.baseline, "{args}");
        assert_eq!((c.order, c.hdx, c.resolution), (0, 1.5, 40), "{args}");
        assert_eq!(
            (c.filter.as_str(), c.remesh, c.shifting),
            ("wendland-c6", 1, 0.0),
            "{args}"
        );
        assert_eq!(
            (c.remesh_density, c.remesh_walls),
            (RemeshDensityName::Shepard, RemeshWallsName::Mirror)
        );
    }
    let c = parse("cavity --order 1").unwrap();
    assert!(!c.baseline);
    assert_eq!((c.filter.as_str(), c.hdx, c.remesh), ("rational-9", 2.0, 1));
    let c = parse("cavity --remesh 0").unwrap();
    assert_eq!((c.remesh, c.shifting), (0, 0.3));
    assert_eq!(
        parse("taylor-green").unwrap().remesh_density,
        RemeshDensityName::Mass
    );
    let c = parse("taylor-green --remesh 0").unwrap();
    assert_eq!(c.shifting, 0.3);
    let c = parse("poiseuille").unwrap();
    assert_eq!((c.resolution, c.t_end, c.shifting), (20, 1.0, 0.0));
    assert_eq!((c.filter.as_str(), c.order, c.cfl), ("rational-9", 1, 0.25));
    // The dam break: textbook SPH unless an order is given, then SPH-i with the difference
    // FIT; δ = 0.1, 64 outputs, no tensile treatment, no shifting, CFL 0.2.
    let c = parse("dam-break").unwrap();
    assert!(c.baseline);
    assert_eq!(
        (c.filter.as_str(), c.order, c.resolution),
        ("wendland-c6", 0, 40)
    );
    assert_eq!((c.diffusion, c.outputs, c.shifting), (0.1, 64, 0.0));
    assert_eq!(
        (c.tensile, c.fit, c.cfl),
        (TensileName::None, FitName::Direct, 0.2)
    );
    let c = parse("dam-break --order 1").unwrap();
    assert!(!c.baseline);
    assert_eq!(
        (c.scheme, c.fit, c.walls, c.wall_cap),
        (
            SchemeName::Adjoint,
            FitName::Difference,
            WallsName::Dynamic,
            Some(2.0)
        )
    );
    // With dynamic walls the hydrostatic form of the scene's δ = 0.1 (the tank near textbook
    // SPH's, the front near the experiments: docs/dam_break.md, section 7); the other walls, a
    // variant it is not offered with, or δ = 0 keep the thermal form.
    assert_eq!(c.cfl, 0.2);
    use DiffusionForm::{Hydrostatic, Thermal};
    for (args, expected) in [
        ("dam-break --order 1", (0.1, Hydrostatic)),
        ("dam-break --order 1 --diffusion 0.3", (0.3, Hydrostatic)),
        ("dam-break --order 1 --walls adjoint", (0.1, Thermal)),
        ("dam-break --order 1 --shifting 0.1", (0.1, Thermal)),
        ("dam-break --order 1 --diffusion 0", (0.0, Thermal)),
        (
            "dam-break --order 1 --diffusion-form thermal",
            (0.1, Thermal),
        ),
        ("dam-break", (0.1, Thermal)),
    ] {
        let c = parse(args).unwrap();
        assert_eq!((c.diffusion, c.diffusion_form), expected, "{args}");
    }
    // SPH-i's walls at n ≥ 1: dynamic (capped) on the dam break, adjoint on Poiseuille, where
    // each was measured to win; mirrored elsewhere.
    assert_eq!(parse("dam-break").unwrap().walls, WallsName::Mirrored);
    assert_eq!(
        parse("dam-break --order 0").unwrap().walls,
        WallsName::Mirrored
    );
    assert_eq!(parse("poiseuille").unwrap().walls, WallsName::Adjoint);
    assert_eq!(
        parse("cavity --order 1").unwrap().walls,
        WallsName::Mirrored
    );
    assert_eq!(
        parse("dam-break --order 1 --walls mirrored").unwrap().walls,
        WallsName::Mirrored
    );
    let c = parse("dam-break --order 1 --walls dynamic").unwrap();
    assert_eq!((c.walls, c.wall_cap), (WallsName::Dynamic, Some(2.0)));
    let cap = |args: &str| parse(args).unwrap().wall_cap;
    assert_eq!(
        cap("dam-break --order 1 --walls dynamic --wall-cap 3"),
        Some(3.0)
    );
    assert_eq!(
        cap("dam-break --order 1 --walls dynamic --wall-cap 0"),
        None
    );
    assert_eq!(cap("dam-break --order 1 --walls adjoint"), None);
    assert_eq!(cap("dam-break --order 1 --wall-cap 2"), Some(2.0));
    let c = parse("dam-break --tensile floor --diffusion 0").unwrap();
    assert_eq!((c.tensile, c.diffusion), (TensileName::Floor, 0.0));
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
    refused(
        "taylor-green --filter wendland-c6 --order 4",
        "choose 0..=3",
    );
    refused(
        "taylor-green --filter wendland-c2 --order 2",
        "choose 0..=1",
    );
    refused("taylor-green --baseline --order 1", "--order 0");
    refused("taylor-green --filter nope", "wendland-c4");
    refused("taylor-green --shifting -1", "shifting");
    refused("taylor-green --diffusion -0.1", "diffusion");
    refused("taylor-green --diffusion nan", "diffusion");
    refused("taylor-green --mach 0", "mach");
    refused("taylor-green --mach 0.5", "mach");
    refused("taylor-green --scheme nope", "adjoint");
    refused("vortex", "taylor-green");
    refused("taylor-green --tensile floor", "free surface");
    refused("dam-break --viscosity stress", "dam break");
    refused("dam-break --tensile nope", "floor");
    refused("dam-break --fit nope", "difference");
    // The barotropic form needs a diffusion to act through, on a free surface.
    refused(
        "taylor-green --diffusion 0.1 --diffusion-form barotropic",
        "for the dam break",
    );
    refused(
        "dam-break --order 1 --diffusion 0 --diffusion-form barotropic",
        "--diffusion > 0",
    );
    refused("dam-break --diffusion-form nope", "barotropic");
    refused(
        "dam-break --order 1 --diffusion 0 --diffusion-form hydrostatic",
        "--diffusion > 0",
    );
    // The other forms are offered on the plain free-surface set, refused before any step.
    refused(
        "dam-break --diffusion-form hydrostatic --shifting 0.1",
        "without --shifting and --tensile",
    );
    refused(
        "dam-break --diffusion-form barotropic --tensile floor",
        "without --shifting and --tensile",
    );
    refused("dam-break --walls adjoint", "adjoint scheme");
    refused(
        "dam-break --walls dynamic",
        "--walls dynamic needs the adjoint scheme",
    );
    refused(
        "poiseuille --scheme paper --walls adjoint",
        "adjoint scheme",
    );
    refused(
        "dam-break --order 1 --walls adjoint --wall-cap 2",
        "--wall-cap 2 needs --walls dynamic",
    );
    refused("dam-break --wall-cap 2", "needs --walls dynamic");
    refused("poiseuille --wall-cap 2", "needs --walls dynamic");
    for k in ["0.5", "-1", "inf", "NaN"] {
        refused(
            &format!("dam-break --order 1 --walls dynamic --wall-cap {k}"),
            "must be 0 (none) or at least 1",
        );
    }
}

#[test]
fn an_output_directory_that_cannot_be_written_is_refused() {
    let file = std::env::temp_dir().join("sph2d-not-a-directory");
    std::fs::write(&file, b"").unwrap();
    let e = sph2d::parse(["poiseuille", "--out", file.join("sub").to_str().unwrap()]).unwrap_err();
    assert!(e.contains("cannot write to output directory"), "{e}");
}

#[test]
fn every_offered_filter_is_in_the_catalogue_with_its_orders() {
    use sphi_drivers::sph2d::dispatch::{FILTER_NAMES, max_order};
    for name in FILTER_NAMES {
        assert!(max_order(name).is_some(), "{name}");
    }
    // Independent of the catalogue: the smoothness argument of the README's filter table.
    assert_eq!(max_order("wendland-c6"), Some(3));
    assert_eq!(max_order("rational-9"), Some(4));
    assert_eq!(max_order("cubic-spline"), Some(1));
    assert_eq!(max_order("nope"), None);
}

/// A configuration this build leaves out is refused with the feature that adds it, before any
/// particle is set up.
#[test]
#[cfg(not(feature = "all-filters"))]
fn a_filter_that_is_not_compiled_in_names_its_feature() {
    let cfg = parse("taylor-green --filter gaussian --order 2").unwrap();
    let e = sph2d::run(&cfg).unwrap_err();
    assert!(
        e.contains("gaussian") && e.contains("--features all-filters"),
        "{e}"
    );
}

#[test]
#[cfg(not(feature = "all-terms"))]
fn a_term_that_is_not_compiled_in_names_its_feature() {
    for args in [
        "taylor-green --viscosity stress",
        "dam-break --tensile floor",
        "dam-break --shifting 0.1",
        "dam-break --order 1 --diffusion 0.1 --diffusion-form barotropic",
    ] {
        let cfg = parse(args).unwrap();
        let e = sph2d::run(&cfg).unwrap_err();
        assert!(e.contains("--features all-terms"), "{args}: {e}");
    }
}

/// For a sample of accepted configurations, one per limit that can set the time step, the
/// steps a run takes stay within the estimate printed before it.
#[test]
fn runs_stay_within_their_estimate() {
    // The limits at the smallest step (Ma 0.5), from the scenes' parameters: Taylor–Green and
    // the cavity at N = 16 and 8 are acoustic (C h/(1.5 c₀) = 3.1e-3 and 6.3e-3, the viscous
    // limits 2/(Λν) 50 times that and more); Poiseuille at N = 8 is viscous (6.3e-3 against
    // 0.25); the dam break at N = 6 acoustic; δ = 10 makes Taylor–Green's diffusion limit the
    // smallest.
    for (args, binding) in [
        ("taylor-green --resolution 16 --t-end 0.05", "acoustic"),
        (
            "taylor-green --resolution 16 --t-end 0.05 --baseline",
            "acoustic",
        ),
        (
            "poiseuille --resolution 8 --t-end 0.1 --outputs 3",
            "viscous",
        ),
        ("cavity --resolution 8 --t-end 0.02 --outputs 1", "acoustic"),
        (
            "dam-break --resolution 6 --t-end 0.01 --outputs 2",
            "acoustic",
        ),
        (
            "taylor-green --resolution 16 --t-end 0.005 --diffusion 10 --remesh 0",
            "diffusion",
        ),
    ] {
        let cfg = parse(&format!("{args} --serial")).unwrap();
        let s = sph2d::run(&cfg).unwrap_or_else(|e| panic!("{args}: {e}"));
        assert_eq!(s.estimate.binding, binding, "{args}: {:?}", s.estimate);
        assert!(
            s.steps as u64 <= s.estimate.steps && s.steps > 0,
            "{args}: {} steps, estimate {}",
            s.steps,
            s.estimate.steps
        );
    }
}

/// Configurations that pass every range check but cannot finish or fit are refused before
/// they start, with the numbers; a dry run prints the estimate and runs nothing.
#[test]
fn runs_that_cannot_finish_or_fit_are_refused_before_they_start() {
    let refused_run = |args: &str, needles: &[&str]| {
        let cfg = parse(args).unwrap();
        let e = sph2d::run(&cfg).unwrap_err();
        for n in needles {
            assert!(e.contains(n), "'{args}': '{e}' lacks '{n}'");
        }
    };
    // A CFL of 1e-9: 1e11 acoustic steps.
    refused_run(
        "taylor-green --cfl 1e-9 --dry-run",
        &["time steps", "acoustic", "--cfl"],
    );
    // Strong diffusion at a large resolution: the diffusion limit, not the acoustic one, sets
    // the step (the acoustic estimate alone would accept it).
    refused_run(
        "taylor-green --resolution 1024 --diffusion 10 --remesh 0 --dry-run",
        &["diffusion limit", "--diffusion"],
    );
    // A periodic box too small for the support and the neighbour search's skin.
    refused_run(
        "taylor-green --resolution 8 --hdx 6 --dry-run",
        &["periodic axis 0"],
    );
    let cfg = parse("taylor-green --resolution 16 --dry-run").unwrap();
    let s = sph2d::run(&cfg).unwrap();
    assert_eq!((s.steps, s.line.as_str()), (0, ""));
    assert_eq!(s.estimate.particles, 256);
    // Taylor–Green at N = 16: h = 3/16, c₀ = U/Ma = 10, the smallest step at Ma 0.5 is
    // 0.25 h/(1.5 c₀) = 1/320, so t = 1 takes at most 320 steps plus two per output time.
    assert!((s.estimate.dt_min - 1.0 / 320.0).abs() < 1e-17);
    assert!((360..=361).contains(&s.estimate.steps), "{:?}", s.estimate);
}

/// The disk and memory bounds, on the estimate itself: a million particles fit this machine's
/// memory, ten thousand frames of them no disk here.
#[test]
fn output_that_does_not_fit_the_disk_is_refused() {
    use sphi::model::TimeStepLimits;
    let limits = TimeStepLimits {
        acoustic: 1e-2,
        viscous: None,
        diffusion: None,
        body: None,
    };
    let cfg = parse("taylor-green --outputs 10000 --t-end 1").unwrap();
    let e = sphi_drivers::budget::estimate(&cfg.budget(), 1_000_000, limits).unwrap_err();
    assert!(e.contains("free under") && e.contains("--outputs"), "{e}");
    let cfg = parse("taylor-green --outputs 1 --t-end 1").unwrap();
    let ok = sphi_drivers::budget::estimate(&cfg.budget(), 1000, limits).unwrap();
    assert_eq!(ok.steps, 100 + 2);
}

/// The double shear layer writes its vorticity and its energy spectrum at the scene's snapshot
/// times; the spectrum holds the kinetic energy of the grid-interpolated field (Parseval; the
/// Shepard interpolation with w smooths, so somewhat less than the particles' own), with most
/// of it in the k = 1 shell of the two layers' mean shear.
#[test]
fn the_shear_layer_writes_vorticity_and_spectra_at_its_snapshot_times() {
    let cfg = parse("double-shear-layer --baseline --resolution 16 --t-end 1 --outputs 2 --serial")
        .unwrap();
    let s = sph2d::run(&cfg).unwrap();
    assert!(s.line.contains("t=1.0000"), "{}", s.line);
    for f in ["vorticity_t1.png", "spectrum_t1.png", "spectrum_t1.csv"] {
        assert!(cfg.out.join(f).is_file(), "{f} missing");
    }
    assert!(
        !cfg.out.join("vorticity_t2.png").exists(),
        "a snapshot after the run's end"
    );
    let read = |f: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(cfg.out.join(f))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let spectrum = read("spectrum_t1.csv");
    let total: f64 = spectrum.iter().map(|r| r[1]).sum();
    let kinetic = read("diagnostics.csv").last().unwrap()[2];
    // Measured: Σ E = 0.347 against K = 0.390 (16², t = 1), E(1) 94 % of it.
    assert!(
        total > 0.8 * kinetic && total < 1.02 * kinetic,
        "Σ E(k) = {total}, K = {kinetic}"
    );
    let peak = spectrum
        .iter()
        .max_by(|a, b| a[1].total_cmp(&b[1]))
        .unwrap();
    assert_eq!(peak[0], 1.0, "{spectrum:?}");
}

/// Poiseuille's SPH-i default (G₉ at n = 1, the sums on ∇φ₁ at their own viscous time step)
/// follows the series solution closer than textbook SPH at t = 0.1, 20 across (RMS error over
/// u_max measured: 2.0e-3 against 3.2e-3). At the former limit, 0.125 h²/ν, it ran away within
/// ten steps; `tests/suite/model.rs` keeps that case.
#[test]
fn poiseuille_sph_i_default_beats_textbook_sph() {
    let args = "poiseuille --t-end 0.1 --outputs 1 --serial --quiet";
    let l2 = |extra: &str| -> f64 {
        let s = sph2d::run(&parse(&format!("{args} {extra}")).unwrap())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            s.line.contains("rational-9") || !extra.is_empty(),
            "{}",
            s.line
        );
        s.line
            .split("profile L2 ")
            .nth(1)
            .and_then(|t| t.split(',').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no profile error in '{}'", s.line))
    };
    let (sph_i, textbook) = (l2(""), l2("--baseline"));
    assert!(
        sph_i < textbook,
        "SPH-i {sph_i} against textbook {textbook}"
    );
}

/// The cavity's default (textbook SPH remeshed every step, image nodes at the walls, the
/// Shepard node density) at 20², t = 4: within 0.07 U of Ghia et al. at every point of both
/// centrelines (measured 0.052 / 0.055 U). The previous defaults miss that bound on the same
/// run: unremeshed textbook SPH with shifting 0.082 / 0.065 U, SPH-i n = 1 (G₉, h/Δx 3,
/// shifting) 0.106 / 0.107 U; and the mass-conserving remeshing goes unstable.
#[test]
fn the_cavity_default_gets_closer_to_ghia_than_the_previous_ones() {
    let args = "cavity --resolution 20 --t-end 4 --outputs 1 --quiet";
    let deviation = |extra: &str| -> Result<f64, String> {
        let s = sph2d::run(&parse(&format!("{args} {extra}")).unwrap())?;
        let read = |key: &str| -> f64 {
            s.line
                .split(key)
                .nth(1)
                .and_then(|t| t.split([',', ' ']).next())
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("no '{key}' in '{}'", s.line))
        };
        if s.line.contains("STOPPED") {
            return Err(s.line);
        }
        Ok(read("max |u - Ghia| ").max(read("max |v - Ghia| ")))
    };
    let new = deviation("").unwrap();
    assert!(new < 0.07, "default: {new}");
    for old in ["--remesh 0", "--order 1 --hdx 3 --remesh 0"] {
        let d = deviation(old).unwrap();
        assert!(d > 0.07, "{old}: {d}");
    }
    let e = deviation("--remesh-density mass").unwrap_err();
    assert!(e.contains("unstable"), "{e}");
}
