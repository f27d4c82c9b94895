//! The computation of the SPH-i firmware, as a `#![no_std]` library so that the host test runs
//! exactly the same code (`tests/qemu.rs`).
#![no_std]

pub mod compute;
