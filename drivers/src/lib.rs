//! The time-stepping drivers of `sphi`, as a library with thin executables in `examples/`, so
//! that their configuration checks and run budgets can be tested and fuzzed (`fuzz/`) through
//! the same code the executables run.
//!
//! * [`sph2d`]: the 2D driver (`cargo run --release --example sph2d -- taylor-green`).
//! * [`sph3d`]: the 3D driver, the Taylor–Green vortex at Re 1600
//!   (`cargo run --release --features rayon --example sph3d -- taylor-green`).
//! * [`backend`]: where both drivers' steps happen (this process, or MPI ranks in `sphi-mpi`).
//! * [`budget`]: what a run of either driver will cost, estimated and refused before it starts.

pub mod backend;
pub mod budget;
#[path = "../../examples/shared/defaults.rs"]
mod defaults;
mod gradient;
pub mod sph2d;
pub mod sph3d;
