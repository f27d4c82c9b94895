//! Moment-table types and the exact combinatorics they are computed from.
//!
//! Every moment table of the crate runs over k = 0..[`TABLE_LEN`] and is computed in
//! double-double precision before it is rounded once to `f64` ([`Table`]).

use super::dd::Dd;
use super::dim::sphere_area_dd;

/// Length of every moment table: moments k = 0..=12.
pub const TABLE_LEN: usize = 13;

/// A moment table indexed by k.
pub type Table = [f64; TABLE_LEN];

/// A moment table in double-double precision (the tables are computed this way, then rounded).
pub(crate) type DdTable = [Dd; TABLE_LEN];

/// Rounds a double-double table to `f64`.
pub(crate) const fn rounded(t: &DdTable) -> Table {
    let mut out = [0.0; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        out[k] = t[k].to_f64();
        k += 1;
    }
    out
}

/// α_ν = 1/(|S^{ν−1}| RAW₀): the normalisation of a profile from its zeroth raw moment.
pub(crate) const fn normalisation_dd(raw: &DdTable, d: usize) -> Dd {
    Dd::ONE.div(sphere_area_dd(d).mul(raw[0]))
}

/// Binomial coefficient C(n, k) (exact in `f64` for the sizes used here).
pub const fn binomial(n: usize, k: usize) -> f64 {
    let mut r = 1.0;
    let mut i = 0;
    while i < k {
        r = r * (n - i) as f64 / (i + 1) as f64;
        i += 1;
    }
    r
}

/// (2k)! (exact in `f64` up to k = 11, correctly rounded beyond).
pub const fn factorial_2k(k: usize) -> f64 {
    let mut r = 1.0;
    let mut i = 2;
    while i <= 2 * k {
        r *= i as f64;
        i += 1;
    }
    r
}

/// ∫₀¹ x^a (1 − x)^b dx = a! b! / (a + b + 1)!, as a product (no factorial overflow).
pub(crate) const fn beta_int(a: u32, b: u32) -> Dd {
    // 1 / ((a + b + 1) · C(a + b, b)),  C(a + b, b) = Π_{i=1..b} (a + i)/i
    let mut binom = Dd::ONE;
    let mut i = 1;
    while i <= b {
        binom = binom.mul_f((a + i) as f64).div_f(i as f64);
        i += 1;
    }
    Dd::ONE.div(binom.mul_f((a + b + 1) as f64))
}
