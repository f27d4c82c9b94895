//! SPH-i in the browser: the 2D model of `sphi`, compiled to WebAssembly, behind plain
//! `extern "C"` functions ([`ffi`]) that `www/app.js` calls. Each pane of the page is a
//! [`sim::Pane`]: a scene run by one model exactly as the native driver `sph2d` runs it, so
//! that the page prints the driver's numbers (`tests/page.rs` checks it in headless Chromium).
//!
//! Build: `bash web/build.sh` (adds the `wasm32-unknown-unknown` target, builds, copies the
//! module into `www/`). Serve `www/` with any static server on the loopback address.

// The driver's default h/Δx, the same file `sphi_drivers` includes.
#[path = "../../examples/shared/defaults.rs"]
mod defaults;
pub mod ffi;
pub mod sim;
