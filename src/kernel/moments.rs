//! Moment tables of a filter in ν dimensions, computed at compile time.
//!
//! | const | definition | paper |
//! |---|---|---|
//! | [`Moments::J`] | J_k = ∫₀^R q^{2k+ν−1} w(q) dq | (5.15) |
//! | [`Moments::THETA`] | Θ_k = \|S^{ν−1}\| Γ(k+½)Γ(ν/2)/(Γ(½)Γ(k+ν/2)) | (5.15) |
//! | [`Moments::C`] | c_k = Θ_k J_k, the convolution operator C = Σ c_k h^{2k}/(2k)! Δ^k | (5.14) |
//! | [`Moments::M`] | M₀ = 1, M_k = −Σ_{j=1..k} C(2k,2j) c_j M_{k−j} (C·D = 1) | (5.17–5.19) |
//! | [`Moments::SQUARE`] | M̃_k = Σ_{j=0..k} C(2k,2j) M_j M_{k−j}, the coefficients of D² | (5.35) |
//! | [`Moments::L`] | L_k = M_k/Θ_k, the moments of the exact deconvolution filter | (5.23) |
//!
//! All tables run over k = 0..[`TABLE_LEN`] and are `f64` regardless of the run-time scalar.

use super::filter::Filter;
use crate::math::dd::Dd;
use crate::math::dim::{Dim, angular_average_dd, by_parts_factor, sphere_area_dd};
use crate::math::tables::{
    DdTable, TABLE_LEN, Table, binomial, factorial_2k, normalisation_dd, rounded,
};
use core::marker::PhantomData;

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
    pub(crate) const SQUARE_DD: DdTable = square_coefficients(&Self::M_DD);
    pub(crate) const NORMALISATION_DD: Dd = normalisation_dd(&Self::RAW_DD, D);
    const J_DD: DdTable = normalised(&Self::RAW_DD, D);

    /// Unnormalised moments ∫₀^R q^{2k+ν−1} × profile dq.
    pub const RAW: Table = rounded(&Self::RAW_DD);
    /// Normalisation α_ν: the filter is α_ν h^{−ν} × profile (one entry of
    /// [`Filter::NORMALISATION`]).
    pub const NORMALISATION: f64 = Self::NORMALISATION_DD.to_f64();
    /// J_k of the normalised filter (Θ₀J₀ = 1).
    pub const J: Table = rounded(&Self::J_DD);
    /// Θ_k.
    pub const THETA: Table = rounded(&theta_table(D));
    /// c_k = Θ_k J_k (c₀ = 1).
    pub const C: Table = rounded(&Self::C_DD);
    /// M_k, the deconvolution coefficients.
    pub const M: Table = rounded(&Self::M_DD);
    /// M̃_k, the coefficients of the square deconvolution operator D² = Σ M̃_k h^{2k}/(2k)! Δᵏ:
    /// φ_n = Σ_{k ≤ n} M̃_k h^{2k}/(2k)! Δᵏw (5.36)–(5.37).
    pub const SQUARE: Table = rounded(&Self::SQUARE_DD);
    /// L_k = M_k/Θ_k, the moments of the exact deconvolution filter.
    pub const L: Table = rounded(&exact_deconvolution_moments(&Self::M_DD, D));

    /// L_k^{(n)}, the moments of the order-`n` ADF (see [`adf_moments`]).
    pub const fn adf_moments(n: usize) -> Table {
        rounded(&adf_moments_dd(&Self::J_DD, &Self::SQUARE_DD, D, n))
    }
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

/// Θ_k for every k of the tables.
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
pub const fn adf_moments(j: &Table, square: &Table, d: usize, n: usize) -> Table {
    let mut jd = [Dd::ZERO; TABLE_LEN];
    let mut md = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        jd[k] = Dd::new(j[k]);
        md[k] = Dd::new(square[k]);
        k += 1;
    }
    rounded(&adf_moments_dd(&jd, &md, d, n))
}

const fn adf_moments_dd(j: &DdTable, square: &DdTable, d: usize, n: usize) -> DdTable {
    let mut out = [Dd::ZERO; TABLE_LEN];
    let mut k = 0;
    while k < TABLE_LEN {
        let mut s = Dd::ZERO;
        let mut i = 0;
        while i <= n && i <= k {
            let f = by_parts_factor(d, k, i);
            s = s.add(square[i].div_f(factorial_2k(i)).mul_f(f).mul(j[k - i]));
            i += 1;
        }
        out[k] = s;
        k += 1;
    }
    out
}
