//! A decomposed run is the serial run: the check program (`examples/check.rs`) and the driver
//! `sph2d-mpi` under `mpirun` on 1–3 ranks against the serial model and the serial driver,
//! compared to the last bit, with walls and a free surface too; a failing rank ends every rank
//! (within a bound) with the serial run's error; the rank count a run's cells cannot carry, and
//! a remeshing that sums over the whole lattice, are refused before the run.
//!
//! Needs OpenMPI's `mpirun` on the PATH (`.ci/run` installs `openmpi-bin`). As root it is
//! started with OpenMPI's explicit permission (`--allow-run-as-root`), here only.

use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn driver() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_sph2d-mpi"))
}

/// The check example, built beside the binary by `cargo test`.
fn check() -> PathBuf {
    let bin = driver();
    let dir = bin.parent().expect("the binary has a directory");
    dir.join("examples").join("check")
}

/// `cmd`'s output, or a failed test if it has not ended after `limit` (a hung rank).
fn bounded(mut cmd: Command, limit: Duration) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun starts (install openmpi-bin)");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("the child can be polled").is_some() {
            return child.wait_with_output().expect("its output");
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("its output");
            panic!(
                "still running after {limit:?}: a rank hangs\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn mpirun(ranks: usize, program: &Path, args: &[&str]) -> Output {
    let mut cmd = Command::new("mpirun");
    cmd.args(["--allow-run-as-root", "--oversubscribe", "-n"])
        .arg(ranks.to_string())
        .arg(program)
        .args(args);
    bounded(cmd, Duration::from_secs(300))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn serial_check(args: &[&str]) -> String {
    let mut cmd = Command::new(check());
    cmd.arg("--serial").args(args);
    let o = bounded(cmd, Duration::from_secs(300));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    stdout(&o)
}

#[test]
fn two_and_three_ranks_step_the_2d_vortex_to_the_serial_bits() {
    let args = ["--dim", "2", "--n", "32", "--steps", "8"];
    let serial = serial_check(&args);
    assert_eq!(serial.lines().count(), 9, "{serial}");
    assert!(
        serial
            .lines()
            .last()
            .is_some_and(|l| l.starts_with("hash "))
    );
    for k in [1, 2, 3] {
        let o = mpirun(k, &check(), &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(stdout(&o), serial, "{k} ranks");
    }
}

#[test]
fn sph3d_mpi_on_two_ranks_writes_the_serial_drivers_diagnostics() {
    // 24³ at h/Δx 3: three cell rows, the fewest that two ranks with ghosts either side need.
    let dir = std::env::temp_dir().join(format!("sphi-mpi-3d-{}", std::process::id()));
    let args = |out: &Path| {
        [
            "taylor-green",
            "--resolution",
            "24",
            "--t-end",
            "0.03",
            "--outputs",
            "2",
            "--quiet",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect::<Vec<_>>()
    };
    let serial_out = dir.join("serial");
    let cfg = sphi_drivers::sph3d::parse(args(&serial_out)).expect("a valid configuration");
    let serial = sphi_drivers::sph3d::run(&cfg).expect("the serial run");
    let out = dir.join("ranks2");
    let a = args(&out);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = mpirun(2, &PathBuf::from(env!("CARGO_BIN_EXE_sph3d-mpi")), &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(untimed(stdout(&o).trim_end()), untimed(&serial.line));
    for f in ["diagnostics.csv", "dissipation.csv"] {
        let a = std::fs::read(out.join(f)).expect("the ranks' table");
        let b = std::fs::read(serial_out.join(f)).expect("the serial table");
        assert_eq!(a, b, "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_rank_stops_every_rank_with_the_serial_error() {
    // Particle 700 of the initial set lies in the last third of the rows: rank 2 of 3 owns it
    // and fails in the step's last check; ranks 0 and 1 learn it in the agreement.
    for poison in ["5", "700"] {
        let args = [
            "--dim", "2", "--n", "32", "--steps", "3", "--poison", poison,
        ];
        let serial = serial_check(&args);
        assert!(
            serial.starts_with("error unstable at step 0"),
            "the serial run fails: {serial}"
        );
        let o = mpirun(3, &check(), &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(stdout(&o), serial);
    }
    // Inside the step: the ranks that hold particle 700's neighbours leave the step in its
    // second evaluation, the others in the next exchange.
    let args = [
        "--dim",
        "2",
        "--n",
        "32",
        "--steps",
        "3",
        "--poison-pressure",
        "700",
    ];
    let serial = serial_check(&args);
    assert!(serial.starts_with("error particle "), "{serial}");
    assert!(serial.contains("moved farther than"), "{serial}");
    let o = mpirun(3, &check(), &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(stdout(&o), serial);
}

/// The driver's summary line without its timings (the last field).
fn untimed(line: &str) -> &str {
    line.rsplit_once(" | ").map_or(line, |(a, _)| a)
}

#[test]
fn sph2d_mpi_writes_the_serial_drivers_diagnostics_and_summary() {
    let dir = std::env::temp_dir().join(format!("sphi-mpi-{}", std::process::id()));
    let args = |out: &Path| {
        vec![
            "taylor-green".to_string(),
            "--t-end".into(),
            "0.05".into(),
            "--outputs".into(),
            "5".into(),
            "--quiet".into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let serial_out = dir.join("serial");
    let cli = sphi_drivers::sph2d::cli::Cli::try_parse_from(
        std::iter::once("sph2d".to_string()).chain(args(&serial_out)),
    )
    .expect("the command line parses");
    let cfg = sphi_drivers::sph2d::cli::config(cli).expect("a valid configuration");
    let serial = sphi_drivers::sph2d::run(&cfg).expect("the serial run");
    let reference = std::fs::read(serial_out.join("diagnostics.csv")).expect("serial CSV");
    for k in [2, 3] {
        let out = dir.join(format!("ranks{k}"));
        let a = args(&out);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = mpirun(k, &driver(), &a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let line = stdout(&o);
        assert_eq!(
            line.lines().count(),
            1,
            "one summary line, rank 0's: {line}"
        );
        assert_eq!(untimed(line.trim_end()), untimed(&serial.line), "{k} ranks");
        let csv = std::fs::read(out.join("diagnostics.csv")).expect("the ranks' CSV");
        assert_eq!(csv, reference, "diagnostics.csv on {k} ranks");
        // The series ParaView opens: the same frames as the serial run's.
        for f in ["particles.pvd", "frame_0005.vtp"] {
            let a = std::fs::read(out.join(f)).expect("a frame");
            let b = std::fs::read(serial_out.join(f)).expect("the serial frame");
            assert_eq!(a, b, "{f} on {k} ranks");
        }
        let ranks = std::fs::read_to_string(out.join("ranks.csv")).expect("ranks.csv");
        assert_eq!(ranks.lines().count(), 1 + k, "{ranks}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rank_counts_the_cells_cannot_carry_and_global_remeshings_are_refused_on_every_rank() {
    let dir = std::env::temp_dir().join(format!("sphi-mpi-refused-{}", std::process::id()));
    let out = dir.display().to_string();
    // 32² at h/Δx 3: cells of 0.206 > 1/5, so four rows along y.
    let o = mpirun(5, &driver(), &["taylor-green", "--quiet", "--out", &out]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "5 ranks leave a rank a slab thinner than the neighbour radius: this run's cells (0.25 thick) allow at most 4 ranks"
        ),
        "{err}"
    );
    // The cavity's default remeshing takes the Shepard density: refused before the run.
    let o = mpirun(2, &driver(), &["cavity", "--quiet", "--out", &out]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not supported by the decomposition: --remesh-density shepard"),
        "{err}"
    );
    assert!(!dir.join("diagnostics.csv").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn walls_and_a_free_surface_decompose_to_the_serial_bits() {
    // The dam break (free surface, walls, diffusion; textbook SPH at its defaults) and the
    // Poiseuille channel (SPH-i between walls), on 3 ranks against the serial driver.
    let dir = std::env::temp_dir().join(format!("sphi-mpi-walls-{}", std::process::id()));
    for (scene, extra) in [
        ("dam-break", ["--resolution", "10", "--t-end", "0.1"]),
        ("poiseuille", ["--resolution", "20", "--t-end", "0.02"]),
    ] {
        let args = |out: &Path| {
            let mut a = vec![scene.to_string()];
            a.extend(extra.iter().map(|s| s.to_string()));
            a.extend(["--outputs", "2", "--quiet", "--out"].map(String::from));
            a.push(out.display().to_string());
            a
        };
        let serial_out = dir.join(format!("{scene}-serial"));
        let cli = sphi_drivers::sph2d::cli::Cli::try_parse_from(
            std::iter::once("sph2d".to_string()).chain(args(&serial_out)),
        )
        .expect("the command line parses");
        let cfg = sphi_drivers::sph2d::cli::config(cli).expect("a valid configuration");
        let serial = sphi_drivers::sph2d::run(&cfg).expect("the serial run");
        let out = dir.join(format!("{scene}-ranks"));
        let a = args(&out);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = mpirun(3, &driver(), &a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            untimed(stdout(&o).trim_end()),
            untimed(&serial.line),
            "{scene}"
        );
        let csv = std::fs::read(out.join("diagnostics.csv")).expect("the ranks' CSV");
        let reference = std::fs::read(serial_out.join("diagnostics.csv")).expect("serial CSV");
        assert_eq!(csv, reference, "{scene}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
