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

use sphi_drivers::sph2d;
use std::process::ExitCode;

fn main() -> ExitCode {
    sphi_mpi::main::<sph2d::Config, 2>()
}
