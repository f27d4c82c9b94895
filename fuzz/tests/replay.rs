//! Replays every kept input through its check: `seeds/<target>/` (a sample of the fuzzers'
//! corpora across input sizes, committed), `regressions/<target>/` (every input that once failed, committed) and
//! `corpus/<target>/` (a local working set, if there is one).

use std::path::Path;

fn replay(target: &str, check: fn(&[u8])) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut count = 0;
    for dir in ["corpus", "seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            let data = std::fs::read(&path).unwrap();
            let ok = std::panic::catch_unwind(|| check(&data));
            assert!(ok.is_ok(), "{} fails its check", path.display());
            count += 1;
        }
    }
    // The empty input is a case too (every draw is zero).
    check(&[]);
    eprintln!("{target}: {count} kept inputs");
}

#[test]
fn kernels() {
    replay("kernels", sphi_fuzz::kernels::check);
}

#[test]
fn neighbours() {
    replay("neighbours", sphi_fuzz::neighbours::check);
}

#[test]
fn operators() {
    replay("operators", sphi_fuzz::operators::check);
}

#[test]
fn stability() {
    replay("stability", sphi_fuzz::stability::check);
}

#[cfg(feature = "driver")]
#[test]
fn driver() {
    replay("driver", sphi_fuzz::driver::check);
}
