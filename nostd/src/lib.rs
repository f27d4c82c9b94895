//! Links `sphi` into a `#![no_std]` static library with its own panic handler and no
//! allocator, and exports C symbols so that the kernels are really monomorphised and kept.
#![no_std]

use nalgebra::Vector2;
use sphi::{Adf, Gaussian, Moments, Rational, WendlandC4, WendlandC6};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// φ₂ of Wendland C4 in 2D at q, in f32.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_phi_c4_2d(q: f32) -> f32 {
    Adf::<WendlandC4, 2, 2>::phi(q)
}

/// ∇φ₃ of Wendland C6 in 2D at separation (x, y) for h, in f64; x-component (NaN on bad h).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_grad_c6_2d(x: f64, y: f64, h: f64) -> f64 {
    match Adf::<WendlandC6, 2, 3>::scaled(h) {
        Ok(k) => k.gradient(&Vector2::new(x, y)).x,
        Err(_) => f64::NAN,
    }
}

/// dφ₄/dq of the rational filter G₉ in 3D, and the Gaussian's φ₃ in 1D (f64).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_rational_gauss(q: f64) -> f64 {
    Adf::<Rational<9>, 3, 4>::dphi(q) + Adf::<Gaussian<4>, 1, 3>::phi(q)
}

/// A moment table entry, read at run time.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_mt(k: usize) -> f64 {
    Moments::<WendlandC6, 3>::MT.get(k).copied().unwrap_or(f64::NAN)
}
