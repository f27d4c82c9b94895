//! Facts about the spatial dimension ν ∈ {1, 2, 3}.
//!
//! The dimension is a `const D: usize` everywhere; [`Dim`] carries the compile-time check and
//! the constants that depend on it. All formulas are the general-ν forms of `ARCHITECTURE.md` (the paper
//! writes them for ν = 2 only).

use super::dd::Dd;
use core::f64::consts::PI;

/// Marker for the spatial dimension `D`; using it with `D ∉ {1, 2, 3}` does not compile.
///
/// ```compile_fail,E0080
/// let _ = sphi::Dim::<4>::SPHERE_AREA;
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct Dim<const D: usize>;

impl<const D: usize> Dim<D> {
    /// Evaluated by every item that depends on `D`: rejects unsupported dimensions at build time.
    pub const CHECK: () = assert!(
        D >= 1 && D <= 3,
        "sphi supports spatial dimensions 1, 2 and 3 only"
    );

    /// |S^{ν−1}|, the area of the unit sphere: 2, 2π, 4π.
    pub const SPHERE_AREA: f64 = {
        let () = Self::CHECK;
        sphere_area(D)
    };
}

/// |S^{ν−1}| = 2π^{ν/2}/Γ(ν/2) for ν = 1, 2, 3; NaN for any other `d` (the typed route,
/// [`Dim::SPHERE_AREA`], refuses those at compile time).
pub const fn sphere_area(d: usize) -> f64 {
    match d {
        1 => 2.0,
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        _ => f64::NAN,
    }
}

/// Θ_k / |S^{ν−1}| = Γ(k+½) Γ(ν/2) / (Γ(½) Γ(k+ν/2)) = Π_{i<k} (i+½)/(i+ν/2).
///
/// This is the angular average of (r̂·x̂)^{2k}; it is rational, so c_k stays free of π.
pub const fn angular_average(d: usize, k: usize) -> f64 {
    let half_d = d as f64 / 2.0;
    let mut r = 1.0;
    let mut i = 0;
    while i < k {
        r *= (i as f64 + 0.5) / (i as f64 + half_d);
        i += 1;
    }
    r
}

/// Θ_k = |S^{ν−1}| Γ(k+½) Γ(ν/2) / (Γ(½) Γ(k+ν/2)): 2 for ν = 1, 2π(2k)!/(4^k k!²) for ν = 2,
/// 4π/(2k+1) for ν = 3; NaN for other `d`.
pub const fn theta(d: usize, k: usize) -> f64 {
    sphere_area(d) * angular_average(d, k)
}

/// |S^{ν−1}| in double-double.
pub(crate) const fn sphere_area_dd(d: usize) -> Dd {
    match d {
        1 => Dd::new(2.0),
        2 => Dd::PI.mul_f(2.0),
        _ => Dd::PI.mul_f(4.0),
    }
}

/// [`angular_average`] in double-double.
pub(crate) const fn angular_average_dd(d: usize, k: usize) -> Dd {
    let mut r = Dd::ONE;
    let mut i = 0;
    while i < k {
        r = r.mul_f(i as f64 + 0.5).div_f(i as f64 + d as f64 / 2.0);
        i += 1;
    }
    r
}

/// Radial Laplacian Δf = f'' + (ν−1) f'/q of a radial function, from f' and f'' at q > 0.
#[inline]
pub fn radial_laplacian<T: super::real::Real>(d: usize, q: T, df: T, d2f: T) -> T {
    d2f + T::of((d - 1) as f64) * df / q
}

/// Factor by which Δ^j lowers a radial moment, from the by-parts identity
/// ∫|r|^{2k} Δ^j w dr = Π_{i<j} (2k−2i)(2k−2i+ν−2) · ∫|r|^{2k−2j} w dr (zero for j > k).
pub const fn by_parts_factor(d: usize, k: usize, j: usize) -> f64 {
    if j > k {
        return 0.0;
    }
    let mut r = 1.0;
    let mut i = 0;
    while i < j {
        let a = (2 * k - 2 * i) as f64;
        r *= a * (a + d as f64 - 2.0);
        i += 1;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theta_closed_forms() {
        for k in 0..10 {
            assert_eq!(theta(1, k), 2.0);
            let f = |n: usize| (1..=n).map(|x| x as f64).product::<f64>();
            let t2 = 2.0 * PI * f(2 * k) / (4f64.powi(k as i32) * f(k) * f(k));
            assert!((theta(2, k) - t2).abs() <= 1e-14 * t2);
            let t3 = 4.0 * PI / (2 * k + 1) as f64;
            assert!((theta(3, k) - t3).abs() <= 1e-14 * t3);
        }
    }
}
