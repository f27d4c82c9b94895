//! w and φ_n at any h and r: a typed refusal of h exactly when h is not finite and positive or
//! h^{−(ν+2)} is not a normal number; otherwise finite values and gradients at finite r, and
//! exactly zero from the support radius on.

use crate::choose;
use crate::input::Input;
use nalgebra::SVector;
use sphi::{Adf, Error, Filter, Real};

/// Checks one case drawn from `data` (panics on a broken promise).
pub fn check(data: &[u8]) {
    let mut u = Input::new(data);
    let entry = u.below(usize::MAX);
    let (dim, order, single) = (u.below(3) + 1, u.byte() as usize, u.flag());
    let h = match u.byte() % 4 {
        0 => u.raw(),
        _ => u.magnitude(-40.0, 40.0).abs(),
    };
    let mut r = [0.0; 4];
    for v in &mut r {
        *v = match u.byte() % 4 {
            0 => u.raw(),
            1 => h * 2.0 * u.unit(), // inside a support of 2h
            2 => h * u.magnitude(-20.0, 2.0),
            _ => h * sphi_knot(&mut u),
        };
    }
    sphi::filters!(choose(entry, order, by_dim(dim, single, h, r);));
}

/// A knot or the support edge (q = 0, 1, 2, 3, 4), or just beside one.
fn sphi_knot(u: &mut Input) -> f64 {
    let q = u.below(5) as f64;
    match u.byte() % 3 {
        0 => q,
        1 => q * (1.0 + f64::EPSILON),
        _ => q * (1.0 - f64::EPSILON),
    }
}

fn by_dim<F: Filter, const N: usize>(dim: usize, single: bool, h: f64, r: [f64; 4]) {
    match (dim, single) {
        (1, false) => kernel::<F, 1, N, f64>(h, r),
        (2, false) => kernel::<F, 2, N, f64>(h, r),
        (3, false) => kernel::<F, 3, N, f64>(h, r),
        (1, true) => kernel::<F, 1, N, f32>(h as f32, r.map(|v| v as f32)),
        (2, true) => kernel::<F, 2, N, f32>(h as f32, r.map(|v| v as f32)),
        _ => kernel::<F, 3, N, f32>(h as f32, r.map(|v| v as f32)),
    }
}

fn kernel<F: Filter, const D: usize, const N: usize, T: Real + core::fmt::LowerExp>(
    h: T,
    r: [T; 4],
) {
    let case = || {
        format!(
            "{} ν={D} n={N} {} h={h:e} r={r:?}",
            F::NAME,
            core::any::type_name::<T>()
        )
    };
    let valid = h.is_finite() && h > T::zero();
    let k = match Adf::<F, D, N>::scaled(h) {
        Err(Error::InvalidSmoothingLength { .. }) => {
            assert!(!valid, "{}: a valid h refused", case());
            return;
        }
        Err(Error::SmoothingLengthOutOfRange { dim, .. }) => {
            assert!(valid && dim == D, "{}: wrong range refusal", case());
            // Refused only when some scale h^-1, h^-ν, h^-(ν+2) is near or past the edge of
            // the normal range (one binade of slack for the rounding of the powers).
            let lg = -h.as_f64().log2();
            let (top, bottom) = (
                T::max_value().as_f64().log2() - 1.0,
                T::min_positive_value().as_f64().log2() + 1.0,
            );
            let outside = [1.0, D as f64, D as f64 + 2.0]
                .iter()
                .any(|&p| p * lg > top || p * lg < bottom);
            assert!(outside, "{}: h in range refused", case());
            return;
        }
        Err(e) => panic!("{}: unexpected error {e}", case()),
        Ok(k) => k,
    };
    assert!(valid, "{}: an invalid h accepted", case());
    // Zero from the support radius on, up to the rounding of r/h (a few ulps).
    let edge = k.support_radius() * (T::one() + T::of(8.0) * T::epsilon());
    for &ri in &r {
        if !ri.is_finite() {
            continue;
        }
        let (w, dw) = k.value_dr(ri);
        assert!(
            w.is_finite() && dw.is_finite(),
            "{}: W({ri:e}) = {w:e}, {dw:e}",
            case()
        );
        if ri.abs() >= edge {
            assert!(
                w == T::zero() && dw == T::zero(),
                "{}: W({ri:e}) = {w:e} outside the support",
                case()
            );
        }
    }
    let v = SVector::<T, D>::from_fn(|a, _| r[a]);
    if v.iter().all(|x| x.is_finite()) {
        let g = k.gradient(&v);
        assert!(g.iter().all(|x| x.is_finite()), "{}: ∇W = {g:?}", case());
        let r2 = v.iter().fold(T::zero(), |s, &x| s + x * x);
        if r2.sqrt() >= edge {
            assert!(
                g.iter().all(|x| *x == T::zero()),
                "{}: ∇W = {g:?} outside the support",
                case()
            );
        }
        if r2 == T::zero() {
            assert!(
                g.iter().all(|x| *x == T::zero()),
                "{}: ∇W(0) = {g:?}",
                case()
            );
        }
    }
}
