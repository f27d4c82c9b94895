//! `sph2d`: the bundled 2D driver for the SPH-i model.
//!
//! ```text
//! cargo run --release --features rayon --example sph2d -- taylor-green
//! cargo run --release --features rayon --example sph2d -- poiseuille --filter wendland-c4 --order 1
//! cargo run --release --features rayon --example sph2d -- cavity --resolution 40
//! cargo run --release --features rayon --example sph2d -- taylor-green --order 0 --baseline
//! ```
//!
//! Writes to `--out` (default `out/<scene>`): `particles.pvd` + `frame_*.vtp` (ParaView),
//! `diagnostics.csv`, `snapshot.png` (final speed field with a colour bar), `diagnostics.png`,
//! and the scene's tables (`profile.csv` for Poiseuille, `centerline_u.csv`/`centerline_v.csv`
//! for the cavity). Three parts: [`cli`] checks the command line, [`dispatch`] turns it into a
//! monomorphised model, [`report`] runs it and writes every output.

mod cli;
#[path = "../../../examples/shared/defaults.rs"]
mod defaults;
mod dispatch;
mod report;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let parsed = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!(
                "sph2d: {} (scenes: taylor-green, poiseuille, cavity, dam-break; --help for options)",
                cli::one_line(&e)
            );
            return ExitCode::FAILURE;
        }
    };
    let result = cli::config(parsed).and_then(|cfg| dispatch::dispatch(&cfg));
    match result {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sph2d: {e}");
            ExitCode::FAILURE
        }
    }
}
