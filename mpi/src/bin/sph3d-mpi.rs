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

use sphi_drivers::sph3d;
use std::process::ExitCode;

fn main() -> ExitCode {
    sphi_mpi::main::<sph3d::Config, 3>()
}
