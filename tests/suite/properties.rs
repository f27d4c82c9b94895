//! Property tests: positivity and compact support, continuity at knots, derivatives against
//! finite differences, gradient symmetry, f32 against f64, and rejection of bad input.

use crate::common;
use common::*;
use nalgebra::SVector;
use proptest::prelude::*;
use sphi::{Adf, Error, Filter, Kernel, Smoothing};

/// Interior piece boundaries (spline knots, and the rational filter's evaluation split).
fn boundaries<F: Filter, const D: usize, const N: usize>() -> Vec<f64> {
    let t = &Adf::<F, D, N>::TABLE.value;
    t.pieces[..t.count - 1].iter().map(|p| p.end).collect()
}

fn positive_and_compact<F: Filter, const D: usize, const N: usize>(x: f64, y: f64) {
    let r = F::SUPPORT;
    if N == 0 {
        let w = Smoothing::<F, D>::phi(x * r);
        assert!(w >= 0.0, "{} {D}D: w({}) = {w} < 0", F::NAME, x * r);
    }
    for q in [r, r + y, r * (1.0 + y), f64::MAX, f64::INFINITY] {
        assert_eq!(Adf::<F, D, N>::phi(q), 0.0, "{} n={N}: φ({q}) ≠ 0", F::NAME);
        assert_eq!(Adf::<F, D, N>::dphi(q), 0.0);
        assert_eq!(Adf::<F, D, N>::dphi_over_q(q), 0.0);
    }
    // The closed forms are evaluated past the support and cut by a select: NaN still propagates.
    assert!(Adf::<F, D, N>::phi(f64::NAN).is_nan());
    assert!(Adf::<F, D, N>::dphi_over_q(f64::NAN).is_nan());
}

fn continuous_at_knots<F: Filter, const D: usize, const N: usize>(delta: f64) {
    let f = |q: f64| Adf::<F, D, N>::phi(q);
    let df = |q: f64| Adf::<F, D, N>::dphi(q);
    let (pf, pdf) = (peak(&f, F::SUPPORT), peak(&df, F::SUPPORT));
    // φ_n = Σ M̃_k Δᵏw/(2k)! is C^{c−2n} for a C^c filter; the derivative is continuous if c−2n ≥ 1.
    let c = F::CONTINUITY.saturating_sub(2 * N as u32);
    for k in boundaries::<F, D, N>() {
        let jump = (f(k + delta) - f(k - delta)).abs();
        assert!(
            jump <= 4.0 * delta * pdf + 64.0 * f64::EPSILON * pf,
            "{} {D}D n={N}: value jumps by {jump} at q = {k}",
            F::NAME
        );
        if c >= 1 {
            // |f''| ≤ 50 max|f'| for these profiles (q-scale of order 1/10 at the narrowest).
            let jump = (df(k + delta) - df(k - delta)).abs();
            assert!(
                jump <= 100.0 * delta * pdf + 64.0 * f64::EPSILON * pdf,
                "{} {D}D n={N}: derivative jumps by {jump} at q = {k}",
                F::NAME
            );
        }
    }
}

fn derivative_matches_finite_differences<F: Filter, const D: usize, const N: usize>(x: f64) {
    let r = F::SUPPORT;
    let h = 1e-5;
    let q = h + x * (r - 2.0 * h);
    if boundaries::<F, D, N>()
        .iter()
        .any(|k| (q - k).abs() < 2.0 * h)
    {
        return; // a centred difference across a knot measures the jump, not the derivative
    }
    let f = |q: f64| Adf::<F, D, N>::phi(q);
    let fd = (f(q + h) - f(q - h)) / (2.0 * h);
    let d = Adf::<F, D, N>::dphi(q);
    let scale = peak(&f, r) + peak(&|q| Adf::<F, D, N>::dphi(q), r);
    assert!(
        (fd - d).abs() <= 1e-6 * scale,
        "{} {D}D n={N} q={q}: dφ/dq = {d}, finite difference {fd}",
        F::NAME
    );
    let over_q = Adf::<F, D, N>::dphi_over_q(q);
    assert!(
        (over_q * q - d).abs() <= 1e-13 * scale,
        "{} n={N}: (dφ/dq)/q",
        F::NAME
    );
    // The Kernel trait forwards to the same closed forms.
    assert_eq!(<Adf<F, D, N> as Kernel<D>>::df(q), d);
}

fn gradient_is_radial_and_odd<F: Filter, const D: usize, const N: usize>(v: [f64; 3], h: f64) {
    let k = Adf::<F, D, N>::scaled(h).unwrap();
    let r = SVector::<f64, D>::from_fn(|i, _| v[i] * h * F::SUPPORT);
    let g = k.gradient(&r);
    let gm = k.gradient(&(-r));
    assert_eq!(gm, -g, "{} n={N}: ∇W is not odd", F::NAME);
    assert!(g.iter().all(|x| x.is_finite()));
    let rn = r.norm();
    if rn > 0.0 {
        let radial = g.dot(&r) / rn;
        let tangential = (g - r * (radial / rn)).norm();
        assert!(
            tangential <= 1e-12 * g.norm().max(1e-300),
            "{} n={N}: not radial",
            F::NAME
        );
        let dr = k.dr(rn);
        assert!(
            (radial - dr).abs() <= 1e-12 * dr.abs().max(k.dr(0.3 * h).abs()) + 1e-300,
            "{} {D}D n={N}: ∇W·r̂ = {radial}, dW/dr = {dr}",
            F::NAME
        );
    }
    let zero = SVector::<f64, D>::zeros();
    assert_eq!(k.gradient(&zero), zero);
}

fn f32_agrees_with_f64<F: Filter, const D: usize, const N: usize>(x: f64) {
    let r = F::SUPPORT;
    let q32 = (x * r) as f32;
    let q = q32 as f64;
    let pf = peak(&|q| Adf::<F, D, N>::phi(q), r);
    let pd = peak(&|q| Adf::<F, D, N>::dphi(q), r);
    let (v32, v64) = (Adf::<F, D, N>::phi(q32) as f64, Adf::<F, D, N>::phi(q));
    let (d32, d64) = (Adf::<F, D, N>::dphi(q32) as f64, Adf::<F, D, N>::dphi(q));
    let eps = f32::EPSILON as f64;
    // Measured worst case over 20 000 points of every filter, order and dimension: 28 ε of
    // the peak for values, 31 ε for derivatives (Gaussian, ν = 1, n = 8); rational-16 23 ε
    // (its u¹⁶ envelope), rational-9 14 ε and 10 ε, polynomial-7 (ν = 2, n = 1) 15 ε for the
    // derivative. polynomial-7 at n = 2 would be 59 ε and 970 ε, which is why it stops at n = 1.
    assert!(
        (v32 - v64).abs() <= 32.0 * eps * pf,
        "{} {D}D n={N} q={q}: f32 {v32} vs f64 {v64} ({:.1} ε of peak)",
        F::NAME,
        (v32 - v64).abs() / (eps * pf)
    );
    assert!(
        (d32 - d64).abs() <= 32.0 * eps * pd,
        "{} {D}D n={N} q={q}: f32 {d32} vs f64 {d64} ({:.1} ε of peak)",
        F::NAME,
        (d32 - d64).abs() / (eps * pd)
    );
}

fn never_panics_on_finite_input<F: Filter, const D: usize, const N: usize>(h: f64, r: f64) {
    match Adf::<F, D, N>::scaled(h) {
        Ok(k) => {
            let (w, dw) = k.value_dr(r);
            assert!(w.is_finite() && dw.is_finite(), "{} h={h} r={r}", F::NAME);
            let g = k.gradient(&SVector::<f64, D>::from_element(r));
            assert!(g.iter().all(|x| x.is_finite()));
        }
        Err(Error::SmoothingLengthOutOfRange { dim, .. }) => assert_eq!(dim, D),
        Err(e) => panic!("unexpected error {e} for h = {h}"),
    }
    let k32 = Adf::<F, D, N>::scaled(h as f32);
    if let Ok(k) = k32 {
        assert!(k.value(r as f32).is_finite());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn filters_are_nonnegative_and_compact(x in 0.0f64..1.0, y in 0.0f64..1e6) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(positive_and_compact, $f, [$($n)*], (x, y)); }; }
        for_all_filters!(run);
    }

    #[test]
    fn continuity_across_knots(delta in 1e-11f64..1e-7) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(continuous_at_knots, $f, [$($n)*], (delta)); }; }
        for_all_filters!(run);
    }

    #[test]
    fn derivatives_match_centred_differences(x in 0.0f64..1.0) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(derivative_matches_finite_differences, $f, [$($n)*], (x)); }; }
        for_all_filters!(run);
    }

    #[test]
    fn gradients_are_radial_and_odd(v in prop::array::uniform3(-1.2f64..1.2), h in 1e-3f64..1e3) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(gradient_is_radial_and_odd, $f, [$($n)*], (v, h)); }; }
        for_all_filters!(run);
    }

    #[test]
    fn single_precision_agrees_with_double(x in 0.0f64..1.0) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(f32_agrees_with_f64, $f, [$($n)*], (x)); }; }
        for_all_filters!(run);
    }

    #[test]
    fn finite_input_never_panics(h in prop::num::f64::POSITIVE | prop::num::f64::NORMAL, r in prop::num::f64::NORMAL) {
        macro_rules! run { ($f:ty, [$($n:literal)*]) => { each_dim_order!(never_panics_on_finite_input, $f, [$($n)*], (h, r)); }; }
        for_all_filters!(run);
    }
}

#[test]
fn invalid_smoothing_lengths_are_rejected() {
    type K = Adf<sphi::WendlandC4, 2, 2>;
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0] {
        assert!(
            matches!(K::scaled(h), Err(Error::InvalidSmoothingLength { .. })),
            "h = {h} accepted"
        );
    }
    // h⁻⁴ overflows f32 for h = 1e-12 and underflows for h = 1e12.
    for h in [1e-12f32, 1e12] {
        assert!(matches!(
            K::scaled(h),
            Err(Error::SmoothingLengthOutOfRange { dim: 2, .. })
        ));
    }
    let msg = K::scaled(-2.0).unwrap_err().to_string();
    assert!(
        msg.contains("-2") && msg.contains("smoothing length"),
        "{msg}"
    );
    assert!(K::scaled(1e-12f64).is_ok());
}
