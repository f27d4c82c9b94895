//! The 3D driver through the code its executable runs: its defaults, its refusals, and a short
//! run whose outputs keep the periodic box's momentum and lose kinetic energy.

use sphi_drivers::sph2d::cli::RemeshDensityName;
use sphi_drivers::sph3d::{self, Config};

fn parse(args: &str, out: &str) -> Result<Config, String> {
    let dir = std::env::temp_dir().join(format!("sph3d-test-{}-{out}", std::process::id()));
    let dir = dir.display().to_string();
    sph3d::parse(args.split_whitespace().chain(["--out", dir.as_str()]))
}

#[test]
fn defaults_and_refusals() {
    let c = parse("taylor-green", "d").unwrap();
    assert_eq!(
        (c.filter.as_str(), c.order, c.hdx, c.remesh),
        ("rational-9", 1, 3.0, 1)
    );
    assert_eq!(
        (c.cli.resolution, c.cli.t_end, c.cli.outputs),
        (32, 20.0, 40)
    );
    assert_eq!(c.cli.remesh_density, RemeshDensityName::Mass);
    let c = parse("taylor-green --remesh-density pressure", "d").unwrap();
    assert_eq!(c.cli.remesh_density, RemeshDensityName::Pressure);
    let c = parse("taylor-green --baseline", "d").unwrap();
    assert_eq!(
        (c.filter.as_str(), c.order, c.hdx, c.remesh),
        ("wendland-c6", 0, 1.5, 0)
    );
    for (args, needle) in [
        ("cavity", "unknown scene"),
        ("taylor-green --order 3", "--order 3"),
        ("taylor-green --baseline --order 1", "--order 0"),
        ("taylor-green --filter gaussian", "--filter gaussian"),
        ("taylor-green --mach 0.5", "--mach"),
        ("taylor-green --t-end 0", "--t-end"),
        ("taylor-green --shifting 0.3", "--baseline only"),
        ("taylor-green --outputs 0", "--outputs"),
        ("taylor-green --resolution x", "resolution"),
        (
            "taylor-green --resolution 3",
            "--resolution 3 is out of range",
        ),
        (
            "taylor-green --resolution 100000",
            "--resolution 100000 is out of range",
        ),
    ] {
        match parse(args, "r") {
            Ok(c) => panic!("'{args}' was accepted: {c:?}"),
            Err(e) => assert!(e.contains(needle), "'{args}': '{e}' lacks '{needle}'"),
        }
    }
    // A lattice too coarse for the support: the library's refusal, not a panic.
    let c = parse(
        "taylor-green --resolution 4 --quiet --vtk-every 0",
        "coarse",
    )
    .unwrap();
    let e = sph3d::run(&c).unwrap_err();
    assert!(e.contains("support") || e.contains("resolution"), "{e}");
}

/// 12³ particles, SPH-i n = 1 at h/Δx 2 and textbook SPH, to t = 0.3: the momentum stays zero
/// to round-off, the kinetic energy starts at K(0) = 1/8 (per unit mass: within 1e-3, the
/// density's variation p/c₀² being 2e-3) and ends below it, and the files are written. (Not
/// monotone from output to output: weakly compressible, K trades with the acoustic energy; at
/// 12³ SPH-i's K fell by 1.4e-4 over t ≤ 0.1, then rose by 1.8e-5 by t = 0.3.)
#[test]
fn a_short_run_keeps_momentum_and_loses_energy() {
    for (args, tag) in [
        ("taylor-green --hdx 2", "i"),
        ("taylor-green --baseline", "t"),
    ] {
        let c = parse(
            &format!("{args} --resolution 12 --t-end 0.3 --outputs 3 --quiet --vtk-every 2"),
            tag,
        )
        .unwrap();
        let s = sph3d::run(&c).unwrap();
        assert!((s.samples[0][1] - 0.125).abs() < 1e-3, "{:?}", s.samples[0]);
        let last = s.samples.last().unwrap();
        assert!(
            last[0] > 0.29 && last[1] < s.samples[0][1],
            "{args}: {:?}",
            s.samples
        );
        for m in &s.momentum {
            let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            assert!(norm < 1e-12 * s.momentum_scale, "{args}: momentum {m:?}");
        }
        for f in [
            "diagnostics.csv",
            "dissipation.csv",
            "dissipation.png",
            "kinetic_energy.png",
        ] {
            assert!(
                c.out.join(f).metadata().is_ok_and(|m| m.len() > 0),
                "{args}: no {f}"
            );
        }
        // The remeshing's own share of the energies: exactly zero without remeshing, not zero
        // with it (an interpolation onto the lattice changes K), and small over t = 0.3.
        let csv = std::fs::read_to_string(c.out.join("diagnostics.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (k, e) = (
            col("kinetic_energy_by_remeshing"),
            col("internal_energy_by_remeshing"),
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!((rows[0][k], rows[0][e]), (0.0, 0.0), "{args}");
        // The default remeshing conserves mass.
        let m = col("mass_over_initial");
        assert!(rows.iter().all(|r| (r[m] - 1.0).abs() < 1e-12), "{args}");
        let end = rows.last().unwrap();
        if c.remesh == 0 {
            assert!(rows.iter().all(|r| r[k] == 0.0 && r[e] == 0.0), "{args}");
        } else {
            assert!(
                end[k] != 0.0 && end[k].abs() < 1e-3 * 0.125,
                "{args}: {end:?}"
            );
            assert!(end[e].is_finite(), "{args}: {end:?}");
        }
        assert!(
            c.out.join("frame_0001.vtp").exists(),
            "{args}: no second VTK frame"
        );
        assert!(s.line.starts_with("taylor-green-3d |"), "{}", s.line);
    }
}

/// `--dry-run` builds the model and its estimate but takes no step and writes nothing; a run
/// the machine cannot hold is refused before it starts, with the numbers. 400³ particles need
/// 64e6 × 32 KiB ≈ 2 TB by the budget's 3D margin, more than any machine this runs on.
#[test]
fn a_dry_run_only_estimates_and_a_run_too_large_is_refused() {
    let c = parse("taylor-green --resolution 16 --dry-run --quiet", "dry").unwrap();
    let s = sph3d::run(&c).unwrap();
    assert_eq!((s.steps, s.line.as_str()), (0, ""));
    assert!(!c.out.exists(), "{} was written", c.out.display());
    let e =
        sph3d::run(&parse("taylor-green --resolution 400 --dry-run", "big").unwrap()).unwrap_err();
    assert!(
        e.contains("MiB available") && e.contains("--resolution"),
        "{e}"
    );
}
