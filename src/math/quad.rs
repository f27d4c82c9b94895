//! Gauss–Legendre quadrature in `const fn`, for moments without a finite closed form.
//!
//! Only the rational filter needs it: its moments involve ln 2 and π through long partial
//! fractions that cancel badly, while the integrand q^{2k+ν−1} ((4 − q²)/(4 + q²))^p is analytic
//! on a neighbourhood of [0, 2] (poles at ±2i), so Gauss–Legendre converges geometrically.
//! [`PANELS`] × [`NODES`] points give the moments to about 1e-15 relative (the test suite
//! checks them against an independent Romberg quadrature).

/// Gauss–Legendre points per panel.
pub const NODES: usize = 24;
/// Equal panels on the integration interval.
pub const PANELS: usize = 8;

/// Nodes and weights on [−1, 1], computed once at compile time.
pub const RULE: ([f64; NODES], [f64; NODES]) = gauss_legendre();

/// cos x for 0 ≤ x ≤ π by its Taylor series (no transcendental functions in const context).
const fn cos(x: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 1;
    while k < 40 {
        term *= -x * x / ((2 * k - 1) * (2 * k)) as f64;
        sum += term;
        k += 1;
    }
    sum
}

/// (P_n(x), P_n'(x)) by the three-term recurrence.
const fn legendre(n: usize, x: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = x;
    let mut k = 1;
    while k < n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
        k += 1;
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

const fn gauss_legendre() -> ([f64; NODES], [f64; NODES]) {
    let mut x = [0.0; NODES];
    let mut w = [0.0; NODES];
    let n = NODES as f64;
    let mut i = 0;
    while i < NODES {
        // Tricomi's initial guess, then Newton to convergence.
        let mut z = cos(core::f64::consts::PI * (i as f64 + 0.75) / (n + 0.5));
        let mut it = 0;
        while it < 100 {
            let (p, dp) = legendre(NODES, z);
            let dz = p / dp;
            z -= dz;
            if dz.abs() < 1e-17 {
                break;
            }
            it += 1;
        }
        let (_, dp) = legendre(NODES, z);
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        i += 1;
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_integrates_polynomials_exactly() {
        let (x, w) = RULE;
        // ∫_{−1}^{1} x^{2m} dx = 2/(2m + 1), exact up to degree 2·NODES − 1.
        for m in 0..NODES {
            let s: f64 = x
                .iter()
                .zip(&w)
                .map(|(x, w)| w * x.powi(2 * m as i32))
                .sum();
            let want = 2.0 / (2 * m + 1) as f64;
            assert!((s - want).abs() < 4e-16 * 8.0, "m={m}: {s} vs {want}");
        }
    }
}
