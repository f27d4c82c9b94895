//! `sph2d`: the bundled 2D driver for the SPH-i model (see `sphi_drivers::sph2d`).

fn main() -> std::process::ExitCode {
    sphi_drivers::sph2d::main()
}
