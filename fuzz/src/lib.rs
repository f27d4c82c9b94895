//! The checks behind the fuzz targets of `sphi`: each takes the fuzzer's bytes, builds an input
//! from them and panics, with a message that names the input, when the library breaks one of
//! its documented promises. `cargo fuzz` runs them under libFuzzer; `tests/replay.rs` runs the
//! kept corpus through them on stable.
//!
//! * [`kernels`]: w and φ_n of every filter, order, dimension and scalar type, at any h and r.
//! * [`neighbours`]: the cell list (heap and fixed capacity) and the pair list against a
//!   brute-force search, on any positions in any domain.
//! * [`operators`]: every particle operator on small arbitrary particle sets.
//! * [`stability`]: short runs of the model inside the limits `docs/stability.md` claims.
//! * `driver` (feature `driver`, on by default): the 2D driver's configuration checks and run budget on arbitrary command
//!   lines.

#[cfg(feature = "driver")]
pub mod driver;
pub mod input;
pub mod kernels;
pub mod neighbours;
pub mod operators;
pub mod stability;
