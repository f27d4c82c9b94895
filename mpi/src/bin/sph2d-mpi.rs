//! `sph2d-mpi`: the 2D driver (`sph2d`, the same command line and outputs) with its steps
//! decomposed over the MPI ranks it is started on:
//!
//! ```text
//! mpirun -n 4 target/release/sph2d-mpi taylor-green
//! ```
//!
//! Rank 0 writes `diagnostics.csv`, the VTK series and the figures from the gathered set, and
//! prints the summary line: the serial driver's, bit for bit but for the timings. Every scene
//! but the cavity at its defaults, whose remeshing's Shepard density takes a sum over the whole
//! lattice (refused before the run; `--remesh-density mass` or `--remesh 0` run).

use clap::Parser;
use mpi::traits::*;
use sphi_drivers::sph2d::cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("sph2d-mpi: MPI did not initialise");
        return ExitCode::FAILURE;
    };
    let world = universe.world();
    let root = world.rank() == 0;
    let parsed = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if root {
                let _ = e.print();
            }
            return if e.use_stderr() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = cli::config(parsed).and_then(|mut cfg| {
        // One progress bar and one estimate: rank 0's.
        cfg.quiet |= !root;
        let how = sphi_drivers::sph2d::Remeshing {
            kernel: cfg.remesh_kernel,
            density: cfg.remesh_density,
            walls: cfg.remesh_walls,
        };
        if let (true, Some(why)) = (cfg.remesh > 0, sphi_mpi::unsupported(how)) {
            return Err(format!("not supported by the decomposition: {why}"));
        }
        let mut ranks = sphi_mpi::Ranks::<2>::new(&world);
        let summary = sphi_drivers::sph2d::run_on(&cfg, &mut ranks)?;
        if let Some(rank) = ranks.rank() {
            let table = rank.gather_stats();
            if root && !cfg.dry_run {
                sphi_mpi::write_ranks(&cfg.out.join("ranks.csv"), &table)
                    .map_err(|e| format!("ranks.csv: {e}"))?;
            }
        }
        Ok(summary)
    });
    match result {
        Ok(summary) => {
            if root && !summary.line.is_empty() {
                println!("{}", summary.line);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            if root {
                eprintln!("sph2d-mpi: {e}");
            }
            ExitCode::FAILURE
        }
    }
}
