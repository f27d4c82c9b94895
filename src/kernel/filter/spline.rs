//! Schoenberg B-splines: the cubic M4 (support 2h) and the quintic M6 (support 3h).

use super::{Profile, fixed_filter};
use crate::math::dd::Dd;
use crate::math::poly::Poly;
use crate::math::radial::{Env, Piece, Radial, Var, const_powu};
use crate::math::tables::beta_int;

fixed_filter!(
    /// Cubic B-spline M4: ¼(2 − q)₊³ − (1 − q)₊³, support 2h. Admits n ≤ 1.
    CubicSpline,
    "cubic-spline",
    2,
    Profile::Spline { e: 3, terms: &[(1.0, -1.0), (2.0, 0.25)] }
);

fixed_filter!(
    /// Quintic B-spline M6: (3 − q)₊⁵ − 6(2 − q)₊⁵ + 15(1 − q)₊⁵, support 3h. Admits n ≤ 2.
    QuinticSpline,
    "quintic-spline",
    4,
    Profile::Spline { e: 5, terms: &[(1.0, 15.0), (2.0, -6.0), (3.0, 1.0)] }
);

/// One piece per knot interval. Inner pieces are expanded around their midpoint (the origin for
/// the first), the outermost keeps its single term as the envelope (1 − q/b)^e.
pub(super) const fn radial(e: u32, terms: &[(f64, f64)]) -> Radial {
    let n = terms.len();
    let mut out = Radial::empty();
    let mut j = 0;
    while j < n {
        let start = if j == 0 { 0.0 } else { terms[j - 1].0 };
        let end = terms[j].0;
        let piece = if j + 1 == n {
            let (b, a) = terms[j];
            Piece {
                end,
                var: Var::Q {
                    center: if j == 0 { 0.0 } else { (start + end) / 2.0 },
                },
                env: Env::Edge { r: b, a: e },
                qpow: 0,
                poly: Poly::constant(a * const_powu(b, e)),
            }
        } else {
            let c = if j == 0 { 0.0 } else { (start + end) / 2.0 };
            let mut poly = Poly::ZERO;
            let mut i = j;
            while i < n {
                let (b, a) = terms[i];
                poly = poly.add(Poly::constant(a).mul_pow(Poly::linear(b - c, -1.0), e));
                i += 1;
            }
            Piece {
                end,
                var: Var::Q { center: c },
                env: Env::One,
                qpow: 0,
                poly,
            }
        };
        out = out.push(piece);
        j += 1;
    }
    out
}

/// ∫₀^{b} q^M (b − q)^e dq = b^{M+e+1} B(M, e), summed over the terms.
pub(super) const fn raw_moment(e: u32, terms: &[(f64, f64)], mm: u32) -> Dd {
    let mut sum = Dd::ZERO;
    let mut i = 0;
    while i < terms.len() {
        let (b, a) = terms[i];
        // a·b^n is exact in f64 for the knots and weights used here.
        sum = sum.add(Dd::new(a * const_powu(b, mm + e + 1)));
        i += 1;
    }
    sum.mul(beta_int(mm, e))
}
