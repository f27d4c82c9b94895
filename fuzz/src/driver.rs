//! The 2D driver's configuration checks and run budget (`sphi_drivers::sph2d`), on command
//! lines the fuzzer spells: every option with ordinary, extreme and malformed values, in any
//! combination. The promises: nothing panics; a refusal is one line; an accepted configuration
//! gets an estimate, and when that estimate is small (a few hundred particles, a few hundred
//! steps) the run itself is made and takes no more steps than the estimate said.

use crate::input::Input;
use sphi_drivers::sph2d;

const SCENES: [&str; 5] = [
    "taylor-green",
    "poiseuille",
    "cavity",
    "dam-break",
    "vortex",
];

/// Options that take a number, with a typical value.
const NUMERIC: [(&str, f64); 10] = [
    ("--resolution", 8.0),
    ("--t-end", 0.02),
    ("--cfl", 0.25),
    ("--hdx", 2.0),
    ("--shifting", 0.3),
    ("--diffusion", 0.1),
    ("--mach", 0.1),
    ("--outputs", 2.0),
    ("--order", 1.0),
    ("--remesh", 1.0),
];

/// Options that take a word, with the words they accept (and one they do not).
const WORDS: [(&str, &[&str]); 8] = [
    (
        "--filter",
        &[
            "rational-9",
            "wendland-c6",
            "gaussian",
            "rational-2",
            "nope",
        ],
    ),
    ("--scheme", &["paper", "adjoint", "none"]),
    ("--integrator", &["midpoint", "symplectic", "rk4"]),
    ("--viscosity", &["laplacian", "stress", "x"]),
    ("--tensile", &["none", "floor", "x"]),
    ("--fit", &["direct", "difference", "x"]),
    ("--remesh-kernel", &["lambda42", "m4prime", "x"]),
    ("--baseline", &[]),
];

/// Largest run the check makes for real.
const RUN_PARTICLES: usize = 600;
const RUN_STEPS: u64 = 400;

/// Checks one command line drawn from `data` (panics on a broken promise).
pub fn check(data: &[u8]) {
    let mut u = Input::new(data);
    let mut args = vec![SCENES[u.below(SCENES.len())].to_string()];
    for _ in 0..u.below(7) {
        if u.flag() {
            let (name, typical) = NUMERIC[u.below(NUMERIC.len())];
            let v = match u.byte() % 4 {
                0 => format!("{}", u.value(typical)),
                1 => format!("{}", u.below(1 << 20)),
                2 => ["nan", "inf", "-0", "1e400", "18446744073709551616", ""][u.below(6)].into(),
                _ => format!(
                    "{}",
                    (typical * 10f64.powf(u.unit() - 0.5)).round().max(1.0)
                ),
            };
            args.extend([name.to_string(), v]);
        } else {
            let (name, words) = WORDS[u.below(WORDS.len())];
            args.push(name.to_string());
            if !words.is_empty() {
                args.push(words[u.below(words.len())].to_string());
            }
        }
    }
    if u.flag() {
        args.push("--serial".into());
    }
    args.push("--quiet".into());
    let out = std::env::temp_dir().join(format!("sphi-fuzz-driver-{}", std::process::id()));
    args.extend(["--out".into(), out.display().to_string()]);
    let Ok(mut cfg) = sph2d::parse(&args) else {
        return; // refused: the one-line message is the driver's promise, checked in its tests
    };
    // The estimate, from the same model and margins as a run, with nothing run.
    cfg.dry_run = true;
    let estimate = match sph2d::run(&cfg) {
        Ok(s) => s.estimate,
        Err(e) => {
            assert!(
                !e.contains('\n'),
                "{args:?}: a refusal of several lines: {e}"
            );
            return;
        }
    };
    assert!(
        estimate.steps >= 1 && estimate.dt_min > 0.0,
        "{args:?}: estimate {estimate:?}"
    );
    if estimate.particles > RUN_PARTICLES || estimate.steps > RUN_STEPS || cfg.outputs > 8 {
        return;
    }
    cfg.dry_run = false;
    match sph2d::run(&cfg) {
        Ok(s) => assert!(
            s.steps as u64 <= estimate.steps,
            "{args:?}: {} steps against an estimate of {}",
            s.steps,
            estimate.steps
        ),
        // A run may go unstable (it says so, with the output so far); it still stopped in time.
        Err(e) => assert!(e.contains("STOPPED") || !e.contains('\n'), "{args:?}: {e}"),
    }
}
