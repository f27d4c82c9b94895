//! Wendland functions in the forms that are positive definite up to ν = 3, support 2h.

use super::{Profile, fixed_filter};
use crate::math::dd::Dd;
use crate::math::poly::Poly;
use crate::math::radial::{Env, Piece, Radial, Var, const_powu};
use crate::math::tables::beta_int;

fixed_filter!(
    /// Wendland C2: (1 − x)⁴ (1 + 4x), x = q/2. Admits n ≤ 1.
    WendlandC2,
    "wendland-c2",
    2,
    Profile::Wendland { m: 4, p: &[1.0, 4.0] }
);

fixed_filter!(
    /// Wendland C4: (1 − x)⁶ (1 + 6x + 35x²/3), x = q/2. Admits n ≤ 2.
    WendlandC4,
    "wendland-c4",
    4,
    Profile::Wendland { m: 6, p: &[1.0, 6.0, 35.0 / 3.0] }
);

fixed_filter!(
    /// Wendland C6: (1 − x)⁸ (1 + 8x + 25x² + 32x³), x = q/2. Admits n ≤ 3.
    WendlandC6,
    "wendland-c6",
    6,
    Profile::Wendland { m: 8, p: &[1.0, 8.0, 25.0, 32.0] }
);

/// (1 − q/2)^m P(q/2) as one piece on [0, 2) with the edge envelope factored out.
pub(super) const fn radial(m: u32, p: &[f64]) -> Radial {
    let mut poly = Poly::from_slice(p);
    let mut i = 0;
    let mut s = 1.0;
    while i < poly.len {
        poly.c[i] *= s;
        s *= 0.5;
        i += 1;
    }
    Radial::single(Piece {
        end: 2.0,
        var: Var::Q { center: 0.0 },
        env: Env::Edge { r: 2.0, a: m },
        qpow: 0,
        poly,
    })
}

/// ∫₀² q^M (1 − q/2)^m P(q/2) dq = 2^{M+1} Σ_i p_i B(M + i, m): positive terms, no cancellation.
pub(super) const fn raw_moment(m: u32, p: &[f64], mm: u32) -> Dd {
    let mut sum = Dd::ZERO;
    let mut i = 0;
    while i < p.len() {
        sum = sum.add(beta_int(mm + i as u32, m).mul_f(p[i]));
        i += 1;
    }
    sum.mul_f(const_powu(2.0, mm + 1))
}
