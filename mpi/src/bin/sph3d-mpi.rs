//! `sph3d-mpi`: the 3D driver (`sph3d`, the same command line and outputs) with its steps
//! decomposed over the MPI ranks it is started on:
//!
//! ```text
//! mpirun -n 4 target/release/sph3d-mpi taylor-green --resolution 48
//! ```
//!
//! Rank 0 writes `diagnostics.csv`, `dissipation.csv`, the figures and the VTK series from the
//! gathered set, prints the summary line (the serial driver's, bit for bit but for the
//! timings) and writes `ranks.csv` (what each rank measured).

use clap::Parser;
use mpi::traits::*;
use sphi_drivers::sph3d;
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("sph3d-mpi: MPI did not initialise");
        return ExitCode::FAILURE;
    };
    let world = universe.world();
    let root = world.rank() == 0;
    let parsed = match sph3d::Cli::try_parse() {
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
    let result = sph3d::config(parsed).and_then(|mut cfg| {
        // One progress bar: rank 0's.
        cfg.cli.quiet |= !root;
        let how = sphi_drivers::backend::Remeshing {
            kernel: cfg.cli.remesh_kernel,
            density: cfg.cli.remesh_density,
            walls: sphi_drivers::sph2d::cli::RemeshWallsName::Renormalise,
        };
        if let (true, Some(why)) = (cfg.remesh > 0, sphi_mpi::unsupported(how)) {
            return Err(format!("not supported by the decomposition: {why}"));
        }
        let mut ranks = sphi_mpi::Ranks::<3>::new(&world);
        let summary = sph3d::run_on(&cfg, &mut ranks)?;
        if let Some(rank) = ranks.rank() {
            let table = rank.gather_stats();
            if root {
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
                eprintln!("sph3d-mpi: {e}");
            }
            ExitCode::FAILURE
        }
    }
}
