//! `sph2d`: the bundled 2D driver for the SPH-i model.
//!
//! ```text
//! cargo run --release --features rayon --example sph2d -- taylor-green
//! cargo run --release --features rayon --example sph2d -- poiseuille --filter wendland-c6 --order 1
//! cargo run --release --features rayon --example sph2d -- cavity --resolution 40
//! cargo run --release --features rayon --example sph2d -- taylor-green --order 0 --baseline
//! ```
//!
//! Writes to `--out` (default `out/<scene>`): `particles.pvd` + `frame_*.vtp` (ParaView),
//! `diagnostics.csv` (time, step, kinetic energy, enstrophy from the scheme's velocity gradient,
//! the mean sub-particle stress, then the scene's columns), `snapshot.png` (final speed field
//! with a colour bar), `diagnostics.png`,
//! and the scene's tables (`profile.csv` for Poiseuille, `centerline_u.csv`/`centerline_v.csv`
//! for the cavity). Four parts: [`cli`] checks the command line, [`dispatch`] turns it into a
//! monomorphised model, [`crate::budget`] estimates what the run will cost and refuses what it
//! cannot afford, [`report`] runs it and writes every output.

pub mod cli;
pub mod dispatch;
pub mod report;

pub use crate::backend::{Backend, Remeshing, Serial};
pub use crate::budget::Estimate;
pub use cli::{Config, parse};
pub use dispatch::{dispatch as run, dispatch_on as run_on};
pub use report::Summary;

use clap::Parser;
use std::process::ExitCode;

/// The driver's `main`: parses `std::env::args`, runs, prints the summary line (or the refusal,
/// in one line) and returns the exit code.
pub fn main() -> ExitCode {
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
                "sph2d: {} (scenes: taylor-green, poiseuille, cavity, dam-break, double-shear-layer; --help for options)",
                cli::one_line(&e)
            );
            return ExitCode::FAILURE;
        }
    };
    let result = cli::config(parsed).and_then(|cfg| dispatch::dispatch(&cfg));
    match result {
        Ok(summary) => {
            if !summary.line.is_empty() {
                println!("{}", summary.line);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sph2d: {e}");
            ExitCode::FAILURE
        }
    }
}
