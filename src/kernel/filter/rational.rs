//! The rational filter G_p of (5.41): ((1 − q²/4)/(1 + q²/4))^p on [0, 2).

use super::{Filter, Profile, sealed};
use crate::math::dd::{Dd, DdPoly};
use crate::math::poly::{CAP, Poly};
use crate::math::quad::{NODES, PANELS, RULE};
use crate::math::radial::{ClosedForm, Env, Piece, Radial, U_CENTRE, Var, const_powu};
use crate::math::tables::{DdTable, TABLE_LEN, factorial_2k};

/// Largest exponent p offered (it admits orders up to p/2 = 8, the table limit).
pub const RATIONAL_MAX_P: u32 = 16;

/// The rational filter G_p = α_p h^{−ν} ((1 − q²/4)/(1 + q²/4))^p, support 2h, for
/// 1 ≤ P ≤ [`RATIONAL_MAX_P`]. C^∞ inside its support and C^{P−1} at the edge; admits n ≤ ⌊P/2⌋.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Rational<const P: u32>;

const NAMES: [&str; RATIONAL_MAX_P as usize + 1] = [
    "",
    "rational-1",
    "rational-2",
    "rational-3",
    "rational-4",
    "rational-5",
    "rational-6",
    "rational-7",
    "rational-8",
    "rational-9",
    "rational-10",
    "rational-11",
    "rational-12",
    "rational-13",
    "rational-14",
    "rational-15",
    "rational-16",
];

impl<const P: u32> sealed::Sealed for Rational<P> {}

impl<const P: u32> Filter for Rational<P> {
    const NAME: &'static str = {
        assert!(
            P >= 1 && P <= RATIONAL_MAX_P,
            "the rational filter needs 1 <= P <= 16"
        );
        NAMES[P as usize]
    };
    const PROFILE: Profile = {
        assert!(
            P >= 1 && P <= RATIONAL_MAX_P,
            "the rational filter needs 1 <= P <= 16"
        );
        Profile::Rational { p: P }
    };
    const CONTINUITY: u32 = P - 1;
}

/// Δᵏ G_p, computed exactly: with u = (4 − q²)/(4 + q²), G_p = u^p and 4Δ maps integer
/// polynomials in u to integer polynomials, so the chain runs in `i128` and is rounded to `f64`
/// once. Same formula as the `f64` Laplacian of [`crate::math::radial`], whose coefficients would
/// pass 2⁵³ from k = 6 on for p = 16. Overflow is a const panic, never a wrong table.
pub(super) const fn laplacian_power(p: u32, d: usize, k: usize) -> Radial {
    let (a, r, singular) = laplacian_chain(p, d, k);
    let mut out = Radial::single(Piece {
        end: 2.0,
        var: Var::U,
        env: Env::UPow { a },
        qpow: 0,
        poly: r.to_f64(const_powu(0.25, k as u32)),
    });
    out.singular = singular;
    out
}

/// (4Δ)ᵏ G_p = u^a R(u): returns (a, R, singular).
const fn laplacian_chain(p: u32, d: usize, k: usize) -> (u32, IPoly, bool) {
    let mut a = p as i128;
    let mut r = IPoly::ONE;
    let u = IPoly::from3(0, 1, 0);
    let one_plus_u2 = IPoly::from3(1, 2, 1);
    let one_minus_u2 = IPoly::from3(1, 0, -1);
    let mut singular = false;
    let mut i = 0;
    while i < k {
        let r1 = r.deriv();
        let r2 = r1.deriv();
        let second = r
            .scale(a * (a - 1))
            .add(&u.mul(&r1).scale(2 * a))
            .add(&u.mul(&u).mul(&r2));
        let first = r.scale(a).add(&u.mul(&r1));
        let mut b = one_minus_u2
            .mul(&second)
            .add(&u.mul(&IPoly::from3(2 - d as i128, -2, 0)).mul(&first));
        while a < 2 {
            singular = true;
            b = b.div_u();
            a += 1;
        }
        r = one_plus_u2.mul(&b);
        a -= 2;
        i += 1;
    }
    (a as u32, r, singular)
}

/// φ_n = α Σ_k M̃_k/(2k)! Δᵏ G_p assembled in double-double from the exact chain and rounded
/// once, after all cancellation: as one polynomial centred at u = ¾ where Horner's rule is well
/// conditioned ([`Var::UCentred`]), as Chebyshev series otherwise ([`Var::UChebCore`]).
pub(super) const fn adf(p: u32, d: usize, n: usize, mt: &DdTable, norm: Dd) -> ClosedForm {
    if n == 0 {
        // w = α u^p: no series needed.
        return ClosedForm::of(radial(p).scale(norm.to_f64()));
    }
    let s = series(p, d, n, mt, norm);
    let deriv = pieces(s.deriv, s.da, 1);
    ClosedForm {
        value: pieces(s.value, s.a, 0),
        deriv,
        // The same polynomial with q⁰: one shift, one condition bound.
        deriv_over_q: deriv.div_q(),
    }
}

/// φ_n = u^a R(u) and dφ_n/dq = q u^{da} R₁(u), R and R₁ in double-double (n ≥ 1).
#[derive(Clone, Copy)]
pub(crate) struct Series {
    pub a: u32,
    pub value: DdPoly,
    pub da: u32,
    pub deriv: DdPoly,
}

pub(crate) const fn series(p: u32, d: usize, n: usize, mt: &DdTable, norm: Dd) -> Series {
    let (an, _, _) = laplacian_chain(p, d, n);
    let mut acc = DdPoly::ZERO;
    let mut k = 0;
    while k <= n {
        let (a, r, singular) = laplacian_chain(p, d, k);
        assert!(
            !singular,
            "the Laplacian of the filter is singular at this order"
        );
        let coef = mt[k]
            .div_f(factorial_2k(k))
            .mul_f(const_powu(0.25, k as u32))
            .mul(norm);
        let term = DdPoly::from_i128(&r.c, r.len).scale(coef);
        acc = acc.add(&term.shift((a - an) as usize));
        k += 1;
    }
    // d/dq (u^a R) = −(q/4)(1 + u)² u^{a−1}(aR + uR')   (u⁰ R' when a = 0)
    let inner = if an == 0 {
        acc.deriv()
    } else {
        acc.scale(Dd::new(an as f64)).add(&acc.deriv().shift(1))
    };
    Series {
        a: an,
        value: acc,
        da: if an == 0 { 0 } else { an - 1 },
        deriv: inner.mul_quadratic(-0.25, -0.5, -0.25),
    }
}

/// Largest Horner condition (the bound Σ|e_k||u − ¾|ᵏ uᵃ over the peak of |uᵃ Σ e_k (u − ¾)ᵏ|,
/// on 0 ≤ u ≤ 1) at which a closed form is stored as one centred piece ([`Var::UCentred`]): one
/// Horner chain and no piece select. G₉ at n ≤ 3 in 2D and 3D (conditions 1.0–3.0) and G₁₆ at
/// n = 1 are below it, within 15 and 17 ε of the peak of a double-double evaluation of the
/// unrounded series in `f64` (14 and 23 ε in `f32`), mostly the envelope's: u carries a few ε,
/// uᵃ a times that. Conditions of 4–35 (G₉ in 1D at n = 3, G₁₆ at n = 2..5) would still be
/// below 50 ε but up to twice the pair's error in `f32`; the top orders, whose u⁰–u² envelopes
/// leave the far end u → 0 unweighted, reach 10²–10⁸. Both keep the Chebyshev pair.
const CENTRED_CONDITION: f64 = 4.0;

/// The closed form u^a R(u) · q^qpow as one centred piece where Horner's rule is well
/// conditioned on all of 0 ≤ u ≤ 1, as the Chebyshev pair ([`two_pieces`]) otherwise.
const fn pieces(p: DdPoly, a: u32, qpow: i32) -> Radial {
    let centred = p.taylor_shift(U_CENTRE).to_poly();
    if centred_condition(&centred, a) > CENTRED_CONDITION {
        return two_pieces(p, a, qpow);
    }
    Radial::single(Piece {
        end: 2.0,
        var: Var::UCentred,
        env: Env::UPow { a },
        qpow,
        poly: centred,
    })
}

/// The Horner condition of [`CENTRED_CONDITION`], on a grid of 257 points in u.
const fn centred_condition(e: &Poly, a: u32) -> f64 {
    const POINTS: usize = 256;
    let (mut bound, mut peak) = (0.0_f64, 0.0_f64);
    let mut i = 0;
    while i <= POINTS {
        let u = i as f64 / POINTS as f64;
        let y = u - U_CENTRE;
        let (mut sum, mut abs, mut yk) = (0.0, 0.0, 1.0);
        let mut k = 0;
        while k < e.len {
            sum += e.c[k] * yk;
            abs += (e.c[k] * yk).abs();
            yk *= y;
            k += 1;
        }
        let env = const_powu(u, a);
        bound = bound.max(abs * env);
        peak = peak.max((sum * env).abs());
        i += 1;
    }
    bound / peak
}

/// Two pieces: the core q < 2/√3 (u > ½) as a Chebyshev series on u ∈ [0, 1], mapped into
/// x ∈ (0, 1] where Reinsch's recurrence is stable (the monomial basis in v = 1 − u has condition
/// numbers up to 1e8 there); the rest, u ≤ ½, as a plain polynomial in u, whose terms decay
/// towards the edge (condition ≤ 0.5 of the peak), so small values near the edge keep their
/// relative accuracy.
const CORE_Q: f64 = 1.154_700_538_379_251_5; // 2/√3: u = 1/2

const fn two_pieces(p: DdPoly, a: u32, qpow: i32) -> Radial {
    let core = Piece {
        end: CORE_Q,
        var: Var::UChebCore,
        env: Env::UPow { a },
        qpow,
        poly: p.to_chebyshev(0.0, 1.0),
    };
    let rest = Piece {
        end: 2.0,
        var: Var::U,
        env: Env::UPow { a },
        qpow,
        poly: p.to_poly(),
    };
    Radial::single(core).push(rest)
}

/// Integer polynomial for the exact Laplacian chain.
#[derive(Clone, Copy)]
struct IPoly {
    c: [i128; CAP],
    len: usize,
}

impl IPoly {
    const ONE: IPoly = IPoly::from3(1, 0, 0);

    const fn from3(c0: i128, c1: i128, c2: i128) -> IPoly {
        let mut c = [0; CAP];
        c[0] = c0;
        c[1] = c1;
        c[2] = c2;
        IPoly { c, len: 3 }.trim()
    }

    const fn trim(mut self) -> IPoly {
        while self.len > 0 && self.c[self.len - 1] == 0 {
            self.len -= 1;
        }
        self
    }

    const fn add(&self, o: &IPoly) -> IPoly {
        let n = if self.len > o.len { self.len } else { o.len };
        let mut c = [0; CAP];
        let mut i = 0;
        while i < n {
            c[i] = checked(self.c[i].checked_add(o.c[i]));
            i += 1;
        }
        IPoly { c, len: n }.trim()
    }

    const fn scale(&self, s: i128) -> IPoly {
        let mut out = *self;
        let mut i = 0;
        while i < out.len {
            out.c[i] = checked(out.c[i].checked_mul(s));
            i += 1;
        }
        out.trim()
    }

    const fn mul(&self, o: &IPoly) -> IPoly {
        if self.len == 0 || o.len == 0 {
            return IPoly {
                c: [0; CAP],
                len: 0,
            };
        }
        assert!(self.len + o.len - 1 <= CAP, "polynomial capacity exceeded");
        let mut c = [0i128; CAP];
        let mut i = 0;
        while i < self.len {
            let mut j = 0;
            while j < o.len {
                let t = checked(self.c[i].checked_mul(o.c[j]));
                c[i + j] = checked(c[i + j].checked_add(t));
                j += 1;
            }
            i += 1;
        }
        IPoly {
            c,
            len: self.len + o.len - 1,
        }
        .trim()
    }

    const fn deriv(&self) -> IPoly {
        let mut c = [0; CAP];
        let mut i = 1;
        while i < self.len {
            c[i - 1] = checked(self.c[i].checked_mul(i as i128));
            i += 1;
        }
        IPoly {
            c,
            len: if self.len > 0 { self.len - 1 } else { 0 },
        }
        .trim()
    }

    /// Divides by u (the constant term must vanish).
    const fn div_u(&self) -> IPoly {
        assert!(
            self.c[0] == 0,
            "division by u of a polynomial with a constant term"
        );
        let mut c = [0; CAP];
        let mut i = 1;
        while i < self.len {
            c[i - 1] = self.c[i];
            i += 1;
        }
        IPoly {
            c,
            len: if self.len > 0 { self.len - 1 } else { 0 },
        }
    }

    /// Rounds to `f64` and scales by a power of two (exact).
    const fn to_f64(self, scale: f64) -> Poly {
        let mut p = Poly::ZERO;
        let mut i = 0;
        while i < self.len {
            p.c[i] = self.c[i] as f64 * scale;
            i += 1;
        }
        p.len = self.len;
        p
    }
}

// Only evaluated in the consts of the filter: an overflow is a compile error.
#[allow(clippy::panic)]
const fn checked(x: Option<i128>) -> i128 {
    match x {
        Some(v) => v,
        None => panic!("rational filter Laplacian coefficients overflow i128"),
    }
}

pub(super) const fn radial(p: u32) -> Radial {
    Radial::single(Piece {
        end: 2.0,
        var: Var::U,
        env: Env::UPow { a: p },
        qpow: 0,
        poly: Poly::constant(1.0),
    })
}

/// ∫₀² q^{2k+ν−1} G_p(q) dq for k = 0..=K by composite Gauss–Legendre (see [`crate::math::quad`]).
pub(super) const fn raw_moments(p: u32, d: usize) -> DdTable {
    let (x, w) = RULE;
    let mut out = [Dd::ZERO; TABLE_LEN];
    let half = 1.0 / PANELS as f64; // panel half-width on [0, 2]
    let mut panel = 0;
    while panel < PANELS {
        let mid = (2 * panel + 1) as f64 * half;
        let mut i = 0;
        while i < NODES {
            let q = mid + half * x[i];
            let t = q * q / 4.0;
            let g = const_powu((1.0 - t) / (1.0 + t), p);
            let mut term = half * w[i] * g * const_powu(q, (d - 1) as u32);
            let mut k = 0;
            while k < TABLE_LEN {
                out[k] = out[k].add(Dd::new(term));
                term *= q * q;
                k += 1;
            }
            i += 1;
        }
        panel += 1;
    }
    out
}
