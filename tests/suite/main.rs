//! The library's integration tests, one binary: every file here used to link its own copy of the
//! library and of the operators it instantiates; one crate compiles each instantiation once and
//! links once (from a touched library the suite built in 221 s as 19 binaries, 143 s as one).
//! `cargo test --release --test suite corrected::` runs one file's tests.
//! `tests/no_alloc.rs` stays apart: its counting global allocator would see every other test.

#[macro_use]
mod common;

mod accuracy;
mod adf;
mod bad_input;
mod catalogue;
mod corrected;
mod dam_break;
mod downstream;
mod extremes;
mod halo;
mod layers;
mod model;
mod moments;
mod neighbors;
mod operators;
mod polynomial;
mod properties;
mod remedies;
mod shear_layer;
mod spectrum;
mod storage;
mod subparticle;
mod taylor_green_3d;
