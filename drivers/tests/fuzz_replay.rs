//! The driver's fuzz check (`fuzz/src/driver.rs`) on its kept inputs (`fuzz/seeds/driver/` and
//! `fuzz/regressions/driver/`). It lives here, compiled from the fuzz crate's own files, so that
//! the test build that already has the driver's models replays them: CI's fuzz build leaves the
//! driver out (its models would compile a second time, instrumented).

#[allow(dead_code)] // the driver's check draws with only some of the reader's methods
#[path = "../../fuzz/src/input.rs"]
mod input;

#[path = "../../fuzz/src/driver.rs"]
mod driver;

use std::path::Path;

#[test]
fn the_driver_fuzz_inputs_pass_their_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut count = 0;
    for dir in ["seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join("driver")) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            let data = std::fs::read(&path).unwrap();
            let ok = std::panic::catch_unwind(|| driver::check(&data));
            assert!(ok.is_ok(), "{} fails its check", path.display());
            count += 1;
        }
    }
    driver::check(&[]);
    assert!(count > 0, "no kept inputs found under {}", root.display());
}
