//! The approximate deconvolution filters φ_n against independent quadrature:
//! the moment identity (5.40), the first inconsistent moment, and the Fourier transfer function.

use crate::common;
use common::*;
use sphi::{Adf, Filter, Moments, Smoothing};

fn radial_moment(f: &dyn Fn(f64) -> f64, d: usize, k: usize, end: f64) -> (f64, f64) {
    let m = (2 * k + d - 1) as i32;
    let v = integrate(&|q| q.powi(m) * f(q), end);
    let scale = integrate(&|q| (q.powi(m) * f(q)).abs(), end);
    (v, scale)
}

/// (5.40): L_k^{(n)} = L_k = M_k/Θ_k for k ≤ n, by quadrature of φ_n; and L_{n+1}^{(n)} equals the
/// by-parts prediction built from quadrature moments of w.
#[test]
fn adf_reproduces_exact_moments_up_to_its_order() {
    fn check<F: Filter, const D: usize, const N: usize>() {
        let end = extent(F::NAME, F::SUPPORT);
        let phi = |q: f64| phi_full::<F, D, N>(q);
        for k in 0..=N {
            let (v, scale) = radial_moment(&phi, D, k, end);
            let exact = Moments::<F, D>::L[k];
            assert!(
                (v - exact).abs() <= 1e-11 * scale,
                "{} {D}D n={N}: L_{k} = {v} vs exact {exact} (scale {scale})",
                F::NAME
            );
            let tabled = Adf::<F, D, N>::MOMENTS[k];
            assert!((tabled - exact).abs() <= 1e-13 * scale);
        }
        // First inconsistent moment: Σ_j M̃_j/(2j)! Π_{i<j}(2k−2i)(2k−2i+ν−2) J_{k−j}, k = n + 1,
        // with the J from quadrature of w (not the tables).
        let k = N + 1;
        let w = |q: f64| phi_full::<F, D, 0>(q);
        let mut predicted = 0.0;
        let mut fact = 1.0;
        for j in 0..=N {
            if j > 0 {
                fact *= ((2 * j - 1) * 2 * j) as f64;
            }
            let mut by_parts = 1.0;
            for i in 0..j {
                let a = (2 * k - 2 * i) as f64;
                by_parts *= a * (a + D as f64 - 2.0);
            }
            let (jm, _) = radial_moment(&w, D, k - j, end);
            predicted += Moments::<F, D>::SQUARE[j] / fact * by_parts * jm;
        }
        let (v, scale) = radial_moment(&phi, D, k, end);
        assert!(
            (v - predicted).abs() <= 1e-11 * scale,
            "{} {D}D n={N}: L_{k}^(n) = {v} vs by parts {predicted}",
            F::NAME
        );
        assert!((Adf::<F, D, N>::MOMENTS[k] - predicted).abs() <= 1e-11 * scale);
        // ... and it really is inconsistent (the ADF is approximate).
        let exact = Moments::<F, D>::L[k];
        assert!(
            (v - exact).abs() > 1e-6 * scale,
            "{} n={N}: L_{k} is exact",
            F::NAME
        );
    }
    macro_rules! run {
        ($f:ty, [$($n:literal)*]) => { each_dim_order!(check, $f, [$($n)*]); };
    }
    for_all_filters!(run);
}

/// ν-dimensional Fourier transform of a radial function at κ = |k|h, by Romberg.
fn hankel(f: &dyn Fn(f64) -> f64, d: usize, kappa: f64, end: f64) -> f64 {
    sphere(d) * integrate(&|q| q.powi(d as i32 - 1) * f(q) * omega(d, kappa * q), end)
}

/// φ̂_n ŵ = 1 + O(κ^{2n+2}): the leading error exponent, fitted from transforms computed by
/// quadrature of φ_n and w (not from the moment series).
#[test]
fn transfer_function_error_exponent() {
    fn check<F: Filter, const D: usize, const N: usize>() {
        let end = extent(F::NAME, F::SUPPORT);
        let w = |q: f64| phi_full::<F, D, 0>(q);
        let phi = |q: f64| phi_full::<F, D, N>(q);
        let p = 2 * N + 2;
        let lead =
            Moments::<F, D>::SQUARE[N + 1].abs() / (1..=p).map(|i| i as f64).product::<f64>();
        let kappa = |target: f64| (target / lead).powf(1.0 / p as f64);
        // (1 − φ̂ŵ)/ŵ² = Σ_{j>n} M̃_j(−κ²)^j/(2j)!: same order, without the κ² bias of ŵ².
        let err = |k: f64| {
            let wh = hankel(&w, D, k, end);
            (1.0 - hankel(&phi, D, k, end) * wh) / (wh * wh)
        };
        // The closed form's own round-off shows as E(0) ≠ 0 (its integral is not exactly 1):
        // sample at least 10³ above it, and never below 1e-10.
        let floor = (1e3 * err(0.0).abs()).max(1e-10);
        // Least squares of log|E| = a + p log κ + b κ² over four small κ: the κ² term models the
        // next term of the series E = Cκ^p (1 + βκ² + ...), which otherwise biases a two-point
        // slope by up to 0.12 at p = 18. Measured |p_fit − p| ≤ 0.03 over all cases.
        let pts: Vec<[f64; 4]> = [1e3, 1e2, 1e1, 1.0]
            .iter()
            .map(|&t| {
                let k = kappa(t * floor);
                [1.0, k.ln(), k * k, err(k).abs().ln()]
            })
            .collect();
        let fit = lstsq3(&pts);
        assert!(
            (fit[1] - p as f64).abs() < 0.1,
            "{} {D}D n={N}: fitted exponent {:.4}, expected {p}",
            F::NAME,
            fit[1]
        );
    }
    /// Least squares for three unknowns (rows: [x0, x1, x2, y]) by normal equations.
    fn lstsq3(pts: &[[f64; 4]]) -> [f64; 3] {
        let mut a = [[0.0f64; 4]; 3];
        for r in pts {
            for i in 0..3 {
                for j in 0..3 {
                    a[i][j] += r[i] * r[j];
                }
                a[i][3] += r[i] * r[3];
            }
        }
        for c in 0..3 {
            for r in (c + 1)..3 {
                let f = a[r][c] / a[c][c];
                let pivot = a[c];
                for (x, p) in a[r].iter_mut().zip(pivot).skip(c) {
                    *x -= f * p;
                }
            }
        }
        let mut x = [0.0; 3];
        for r in (0..3).rev() {
            let s: f64 = ((r + 1)..3).map(|k| a[r][k] * x[k]).sum();
            x[r] = (a[r][3] - s) / a[r][r];
        }
        x
    }
    macro_rules! run {
        ($f:ty, [$($n:literal)*]) => { each_dim_order!(check, $f, [$($n)*]); };
    }
    for_all_filters!(run);
}

/// φ₀ is the filter itself and every φ_n integrates to one.
#[test]
fn zeroth_order_is_the_filter_and_all_orders_are_normalised() {
    fn check<F: Filter, const D: usize, const N: usize>() {
        let end = extent(F::NAME, F::SUPPORT);
        let (v, scale) = radial_moment(&|q| phi_full::<F, D, N>(q), D, 0, end);
        assert!(
            (v * sphere(D) - 1.0).abs() <= 1e-11 * scale * sphere(D),
            "{} n={N}",
            F::NAME
        );
        for i in 0..50 {
            let q = i as f64 * F::SUPPORT / 50.0;
            assert_eq!(Adf::<F, D, 0>::phi(q), Smoothing::<F, D>::phi(q));
        }
    }
    macro_rules! run {
        ($f:ty, [$($n:literal)*]) => { each_dim_order!(check, $f, [$($n)*]); };
    }
    for_all_filters!(run);
}

/// Γ_n = S_ν ∫ |φ_n'| q^{ν−2} dq (`Adf::abs_gradient_integral`, the time-step limits' radius)
/// by a route that never differentiates: the Riemann–Stieltjes sum S_ν Σ_k |φ_n(q_{k+1}) −
/// φ_n(q_k)| q̄_k^{ν−2} over a fine grid of φ_n's values (in 2D, 2π times its total variation), in 2D and 3D.
#[test]
fn the_gradient_integral_is_the_weighted_variation_of_phi() {
    fn check<F: Filter, const D: usize, const N: usize>() {
        if D == 1 {
            return; // ∫ |φ_n'|/q dq diverges where φ_n'(0) ≠ 0 (a cusp of ∇²w at the origin)
        }
        let gamma = Adf::<F, D, N>::abs_gradient_integral();
        let m = 200_000;
        let r = F::SUPPORT * (1.0 - 1e-12);
        let expected = sphere(D)
            * (0..m)
                .map(|k| {
                    let (a, b) = (k as f64 * r / m as f64, (k + 1) as f64 * r / m as f64);
                    let dphi = (phi_full::<F, D, N>(b) - phi_full::<F, D, N>(a)).abs();
                    dphi * (0.5 * (a + b)).powi(D as i32 - 2)
                })
                .sum::<f64>();
        assert!(
            (gamma - expected).abs() <= 1e-5 * expected,
            "{} D={D} n={N}: {gamma} against {expected}",
            F::NAME
        );
    }
    macro_rules! run {
        ($f:ty, [$($n:literal)*]) => { each_dim_order!(check, $f, [$($n)*]); };
    }
    for_all_filters!(run);
}
