//! Output shared by the `sphi` examples: PNG figures ([`plot`]), the VTK time series and CSV
//! files ([`files`]), command-line values ([`args`]), and timing and lattice jitter
//! ([`measure`]). It takes plain slices, so it does not
//! depend on `sphi`.

pub mod args;
pub mod files;
pub mod measure;
pub mod plot;
