//! Moment tables of a filter in ν dimensions, computed at compile time.
//!
//! | const | definition | paper |
//! |---|---|---|
//! | [`Moments::J`] | J_k = ∫₀^R q^{2k+ν−1} w(q) dq | (5.15) |
//! | [`Moments::THETA`] | Θ_k = \|S^{ν−1}\| Γ(k+½)Γ(ν/2)/(Γ(½)Γ(k+ν/2)) | (5.15) |
//! | [`Moments::C`] | c_k = Θ_k J_k, the convolution operator C = Σ c_k h^{2k}/(2k)! Δ^k | (5.14) |
//! | [`Moments::M`] | M₀ = 1, M_k = −Σ_{j=1..k} C(2k,2j) c_j M_{k−j} (C·D = 1) | (5.17–5.19) |
//! | [`Moments::MT`] | M̃_k = Σ_{j=0..k} C(2k,2j) M_j M_{k−j} (D²) | (5.35) |
//! | [`Moments::L`] | L_k = M_k/Θ_k, the moments of the exact deconvolution filter | (5.23) |
//!
//! All tables run over k = 0..=[`K`] and are `f64` regardless of the run-time scalar.

use crate::dd::Dd;
use crate::dim::{Dim, by_parts_factor};
use crate::filter::Filter;
use core::marker::PhantomData;

/// Highest moment index in the tables.
pub const K: usize = 12;
/// Length of every moment table (k = 0..=K).
pub const TABLE_LEN: usize = K + 1;

/// A moment table indexed by k.
pub type Table = [f64; TABLE_LEN];

/// A moment table in double-double precision (the tables are computed this way, then rounded).
pub(crate) type DdTable = [Dd; TABLE_LEN];

/// The moment tables of filter `F` in `D` dimensions.
///
/// Every entry is computed in double-double arithmetic from exact (or, for the rational filter,
/// quadrature) moments and rounded once, so the tables are accurate to about one ulp although
/// the inversion of the convolution series amplifies rounding by about 5ᵏ.
///
/// ```
/// use sphi::{Moments, Gaussian};
/// // The Gaussian's convolution operator is exp(h²Δ/4): c_k = (2k)!/(4^k k!), so c₂ = 3/4.
/// assert!((Moments::<Gaussian, 2>::C[2] - 0.75).abs() < 1e-15);
/// ```
pub struct Moments<F, const D: usize>(PhantomData<fn() -> F>);

impl<F: Filter, const D: usize> Moments<F, D> {
    const RAW_DD: DdTable = {
        let () = Dim::<D>::CHECK;
        F::PROFILE.raw_moments_dd(D)
    };
    const C_DD: DdTable = convolution_coefficients(&Self::RAW_DD, D);
    const M_DD: DdTable = deconvolution_coefficients(&Self::C_DD);
    pub(crate) const MT_DD: DdTable = square_coefficients(&Self::M_DD);
    pub(crate) const NORM_DD: Dd = normalisation_dd(&Self::RAW_DD, D);
    const J_DD: DdTable = normalised(&Self::RAW_DD, D);

    /// Unnormalised moments ∫₀^R q^{2k+ν−1} × profile dq.
    pub const RAW: Table = rounded(&Self::RAW_DD);
    /// Normalisation α_ν: the filter is α_ν h^{−ν} × profile.
    pub const NORM: f64 = Self::NORM_DD.to_f64();
    /// J_k of the normalised filter (Θ₀J₀ = 1).
    pub const J: Table = rounded(&Self::J_DD);
    /// Θ_k.
    pub const THETA: Table = rounded(&theta_table(D));
    /// c_k = Θ_k J_k (c₀ = 1).
    pub const C: Table = rounded(&Self::C_DD);
    /// M_k, the deconvolution coefficients.
    pub const M: Table = rounded(&Self::M_DD);
    /// M̃_k, the square deconvolution coefficients.
    pub const MT: Table = rounded(&Self::MT_DD);
    /// L_k = M_k/Θ_k, the moments of the exact deconvolution filter.
    pub const L: Table = rounded(&exact_deconvolution_moments(&Self::M_DD, D));

    /// L_k^{(n)}, the moments of the order-`n` ADF (see [`adf_moments`]).
    pub const fn adf_moments(n: usize) -> Table {
        rounded(&adf_moments_dd(&Self::J_DD, &Self::MT_DD, D, n))
    }
}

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

/// |S^{ν−1}| in double-double.
const fn sphere_area_dd(d: usize) -> Dd {
    match d {
        1 => Dd::new(2.0),
        2 => Dd::PI.mul_f(2.0),
        _ => Dd::PI.mul_f(4.0),
    }
}

/// Π_{i<k} (i+½)/(i+ν/2) in double-double.
const fn angular_average_dd(d: usize, k: usize) -> Dd {
    let mut r = Dd::ONE;
    let mut i = 0;
    while i < k {
        r = r.mul_f(i as f64 + 0.5).div_f(i as f64 + d as f64 / 2.0);
        i += 1;
    }
    r
}

/// α_ν = 1/(|S^{ν−1}| RAW₀).
pub(crate) const fn normalisation_dd(raw: &DdTable, d: usize) -> Dd {
    Dd::ONE.div(sphere_area_dd(d).mul(raw[0]))
}

const fn normalised(raw: &DdTable, d: usize) -> DdTable {
    let norm = normalisation_dd(raw, d);
    let mut out = *raw;
    let mut k = 0;
    while k < TABLE_LEN {
        out[k] = out[k].mul(norm);
        k += 1;
    }
    out
}

/// Θ_k for k = 0..=K.
const fn theta_table(d: usize) -> DdTable {
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        out[k] = sphere_area_dd(d).mul(angular_average_dd(d, k));
        k += 1;
    }
    out
}

/// c_k = Θ_k J_k from unnormalised moments: (Θ_k/|S^{ν−1}|)(J_k/J₀), free of π.
const fn convolution_coefficients(raw: &DdTable, d: usize) -> DdTable {
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        out[k] = angular_average_dd(d, k).mul(raw[k].div(raw[0]));
        k += 1;
    }
    out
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

/// Solves the Cauchy product C·D = 1: M₀ = 1, M_k = −Σ_{j=1..k} C(2k,2j) c_j M_{k−j}.
///
/// This recursion is the determinant (5.18) expanded along its last row.
const fn deconvolution_coefficients(c: &DdTable) -> DdTable {
    let mut m = [Dd::ZERO; TABLE_LEN];
    m[0] = Dd::ONE.div(c[0]);
    let mut k = 1;
    while k < TABLE_LEN {
        let mut s = Dd::ZERO;
        let mut j = 1;
        while j <= k {
            s = s.add(c[j].mul(m[k - j]).mul_f(binomial(2 * k, 2 * j)));
            j += 1;
        }
        m[k] = s.neg().div(c[0]);
        k += 1;
    }
    m
}

/// M̃_k = Σ_{j=0..k} C(2k,2j) M_j M_{k−j}: the coefficients of D².
const fn square_coefficients(m: &DdTable) -> DdTable {
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        let mut s = Dd::ZERO;
        let mut j = 0;
        while j <= k {
            s = s.add(m[j].mul(m[k - j]).mul_f(binomial(2 * k, 2 * j)));
            j += 1;
        }
        out[k] = s;
        k += 1;
    }
    out
}

/// L_k = M_k / Θ_k.
const fn exact_deconvolution_moments(m: &DdTable, d: usize) -> DdTable {
    let theta = theta_table(d);
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        out[k] = m[k].div(theta[k]);
        k += 1;
    }
    out
}

/// Moments L_k^{(n)} = ∫₀^R q^{2k+ν−1} φ_n dq of the order-n ADF, from the by-parts identity
/// ∫|r|^{2k} Δ^j w = Π_{i<j}(2k−2i)(2k−2i+ν−2) ∫|r|^{2k−2j} w:
/// L_k^{(n)} = Σ_{j ≤ min(n,k)} M̃_j/(2j)! · Π(...) · J_{k−j}.
///
/// For k ≤ n this equals the exact L_k (5.40); L_{n+1}^{(n)} is the first inconsistent moment.
/// Takes the rounded tables, for callers outside the crate (the result is then good to the
/// conditioning of the sum); [`Moments::adf_moments`] uses the double-double tables.
pub const fn adf_moments(j: &Table, mt: &Table, d: usize, n: usize) -> Table {
    let mut jd = [Dd::ZERO; TABLE_LEN];
    let mut md = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        jd[k] = Dd::new(j[k]);
        md[k] = Dd::new(mt[k]);
        k += 1;
    }
    rounded(&adf_moments_dd(&jd, &md, d, n))
}

const fn adf_moments_dd(j: &DdTable, mt: &DdTable, d: usize, n: usize) -> DdTable {
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        let mut s = Dd::ZERO;
        let mut i = 0;
        while i <= n && i <= k {
            let f = by_parts_factor(d, k, i);
            s = s.add(mt[i].div_f(factorial_2k(i)).mul_f(f).mul(j[k - i]));
            i += 1;
        }
        out[k] = s;
        k += 1;
    }
    out
}
