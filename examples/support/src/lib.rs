//! Output shared by the `sphi` examples: PNG figures ([`plot`]), the VTK time series and CSV
//! files ([`files`]), and command-line values ([`args`]). It takes plain slices, so it does not
//! depend on `sphi`.

pub mod args;
pub mod files;
pub mod plot;
