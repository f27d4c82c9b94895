//! Runs the firmware under QEMU (mps2-an386, Cortex-M4F) and compares every result with the same
//! computation on the host, in f32, bit for bit.
//!
//! Bit-identical is the expected outcome, not a hope: both sides run the same code with `sphi`'s
//! `libm` maths (no std maths on either side), Rust does not contract a·b + c into an FMA on
//! its own and `sphi` never asks for one, and both FPUs round IEEE single precision to nearest
//! with subnormals (the M4F's FPSCR resets to FZ = 0). A difference means one of these no longer
//! holds, so the test fails on the first differing bit.
//!
//! `SPHI_FIRMWARE` (default: the release build of `src/main.rs`) names the ELF file; `.ci/run`
//! builds it first. The panic test runs the same file with the semihosting argument
//! `provoke-panic`.

use sphi_firmware::compute::{self, Clock, Sink};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[derive(Default)]
struct Host {
    values: BTreeMap<(String, usize), u32>,
    notes: Vec<(String, String)>,
}

impl Sink for Host {
    fn value(&mut self, label: &str, i: usize, v: f32) {
        self.values.insert((label.to_string(), i), v.to_bits());
    }
    fn note(&mut self, key: &str, text: core::fmt::Arguments<'_>) {
        self.notes.push((key.to_string(), text.to_string()));
    }
}

struct NoClock;
impl Clock for NoClock {
    fn now(&mut self) -> u64 {
        0
    }
}

fn elf() -> PathBuf {
    std::env::var_os("SPHI_FIRMWARE")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("target/thumbv7em-none-eabihf/release/firmware")
        })
}

/// QEMU's stdout and exit status for the firmware started with the semihosting arguments
/// `args`, or a panic after 120 s.
fn qemu(elf: &PathBuf, args: &[&str]) -> (String, Option<i32>) {
    assert!(
        elf.exists(),
        "{} does not exist: build the firmware first (see Cargo.toml)",
        elf.display()
    );
    let mut child = Command::new("qemu-system-arm")
        .args(["-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args([
            "-semihosting-config",
            &std::iter::once("enable=on,target=native,arg=firmware".to_string())
                .chain(args.iter().map(|a| format!("arg={a}")))
                .collect::<Vec<_>>()
                .join(","),
            "-icount",
            "shift=0",
            "-kernel",
        ])
        .arg(elf)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("qemu-system-arm (Debian package qemu-system-arm) is not installed");
    // Read while it runs: the model's results overflow a pipe's buffer, which would stall it.
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut out = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut out).unwrap();
        out
    });
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (reader.join().unwrap(), status.code());
        }
        if start.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("the firmware did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_device_computes_what_the_host_computes_to_the_last_bit() {
    let (out, status) = qemu(&elf(), &[]);
    assert_eq!(status, Some(0), "firmware failed:\n{out}");
    assert!(!out.contains("panicked"), "{out}");
    // The models' fixed stores live on the stack, as on the device: a thread with room.
    let host = std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(|| {
            let mut host = Host::default();
            compute::run(&mut host, &mut NoClock).map(|()| host)
        })
        .unwrap()
        .join()
        .unwrap()
        .unwrap();
    let mut device = BTreeMap::new();
    let mut notes = BTreeMap::<String, Vec<String>>::new();
    for line in out.lines() {
        let f: Vec<&str> = line.splitn(4, ' ').collect();
        match f.as_slice() {
            ["value", label, i, bits] => {
                let v = u32::from_str_radix(bits, 16).unwrap();
                device.insert((label.to_string(), i.parse::<usize>().unwrap()), v);
            }
            ["note", key, rest @ ..] => notes
                .entry(key.to_string())
                .or_default()
                .push(rest.join(" ")),
            _ => {}
        }
    }
    assert!(out.lines().any(|l| l == "done"), "no 'done' line:\n{out}");
    assert_eq!(
        device.len(),
        host.values.len(),
        "the two sides produced different result sets"
    );
    let mut differ = Vec::new();
    for (key, bits) in &host.values {
        let d = device.get(key).copied();
        if d != Some(*bits) {
            differ.push((key.clone(), *bits, d));
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {} results differ, first: {:?}",
        differ.len(),
        host.values.len(),
        &differ[..differ.len().min(5)]
    );
    // The same refusals, with the same messages, on both sides.
    let host_refused: Vec<String> = host
        .notes
        .iter()
        .filter(|(k, _)| k == "refused")
        .map(|(_, v)| v.clone())
        .collect();
    assert_eq!(notes.get("refused"), Some(&host_refused));
    assert!(
        host_refused
            .iter()
            .any(|m| m.contains("smoothing length h = -1"))
    );
    assert!(
        host_refused
            .iter()
            .any(|m| m.contains("capacity 256, 257 required"))
    );
    // The model's refusal of a Verlet list that does not fit its slots.
    assert!(
        host_refused
            .iter()
            .any(|m| m.contains("pair storage full: capacity 40960,")),
        "{host_refused:?}"
    );
    // A step above MAX_CFL and a non-finite velocity: refused, not run.
    assert!(
        host_refused
            .iter()
            .any(|m| m.starts_with("parameter dt = ") && m.contains("MAX_CFL")),
        "{host_refused:?}"
    );
    assert!(
        host_refused
            .iter()
            .any(|m| m.starts_with("unstable at step 0 ")),
        "{host_refused:?}"
    );
    // Both model runs stored every particle's state after every step.
    for name in ["model_sphi", "model_textbook"] {
        let n = host.values.keys().filter(|(l, _)| l == name).count();
        assert_eq!(n, 6 * compute::STEPS * compute::COUNT, "{name}");
    }
    // The measurements the README reports, printed for the record.
    for key in [
        "pairs",
        "ticks_fit",
        "ticks_gradient",
        "stack_bytes",
        "ticks_per_million_instructions",
        "model_sphi",
        "model_textbook",
    ] {
        eprintln!("{key}: {:?}", notes.get(key));
    }
}

#[test]
fn the_panic_handler_reports_and_fails() {
    let (out, status) = qemu(&elf(), &["provoke-panic"]);
    assert_eq!(status, Some(1), "{out}");
    assert!(
        out.contains("panicked:") && out.contains("index out of bounds"),
        "{out}"
    );
}
