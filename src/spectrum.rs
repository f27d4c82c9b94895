//! Fourier transfer functions of the filters and of their deconvolution filters, and the
//! paper's dissipation and instability coefficients (5.45)–(5.46).
//!
//! For a radial filter in ν dimensions the Fourier transform is the Hankel transform
//! ŵ(κ) = |S^{ν−1}| ∫₀^R w(q) Ω_ν(κq) q^{ν−1} dq with κ = |k|h and Ω_ν the angular average of
//! e^{ik·r}: cos x (ν = 1), J₀(x) (ν = 2), sin x/x (ν = 3). The transform of Δʲw is (−κ²)ʲ ŵ,
//! so the order-n deconvolution filter has φ̂_n = ŵ Σ_{j≤n} M̃_j (−κ²)ʲ/(2j)! exactly, and the
//! resolution of identity of the ADM is φ̂_n ŵ, which tends to 1 as n grows.
//!
//! The Gaussian's transform is closed (e^{−κ²/4}, the untruncated Gaussian of the tables). The
//! others are computed by composite Gauss–Legendre quadrature on 64 panels per unit of q (24
//! nodes each, knots on panel edges): its error is below 1e-13 of ŵ(0) = 1 for κ ≤ 20 (tested
//! against the closed form of the Gaussian on the same rule and against a rule twice as fine).
//! Everything here is `f64`, allocation-free and `no_std`.

use crate::kernel::{Filter, Moments};
use crate::math::dim::sphere_area;
use crate::math::quad::RULE;
use crate::math::tables::factorial_2k;
use core::marker::PhantomData;
use num_traits::Float;

/// The cut-off κ_c = k_c h of (5.45)–(5.46): the largest wave number a grid with h ≈ Δx holds.
pub const KAPPA_CUTOFF: f64 = core::f64::consts::PI;

/// Panels of the q-quadrature per unit of q.
const PANELS_PER_UNIT: f64 = 64.0;
/// Panels of the κ-quadrature of the coefficients on [0, κ_c].
const KAPPA_PANELS: usize = 48;

/// Ω_ν(x), the angular average of e^{ik·r} over the unit sphere.
pub fn omega(d: usize, x: f64) -> f64 {
    match d {
        1 => Float::cos(x),
        2 => libm::j0(x),
        _ => {
            if x.abs() < 1e-4 {
                1.0 - x * x / 6.0 + x * x * x * x / 120.0
            } else {
                Float::sin(x) / x
            }
        }
    }
}

/// ∫_a^b f by the crate's Gauss–Legendre rule on `panels` panels.
pub(crate) fn gauss_legendre(f: &dyn Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let (x, w) = RULE;
    let half = (b - a) / panels as f64 / 2.0;
    let mut s = 0.0;
    for p in 0..panels {
        let mid = a + (2 * p + 1) as f64 * half;
        for (xi, wi) in x.iter().zip(&w) {
            s += half * wi * f(mid + half * xi);
        }
    }
    s
}

/// The spectra of filter `F` in `D` dimensions.
///
/// ```
/// use sphi::spectrum::Spectrum;
/// type S = Spectrum<sphi::WendlandC6, 2>;
/// // The resolution of identity φ̂_n ŵ → 1 at small κ, faster with n.
/// let (e0, e3) = ((S::identity(0, 0.5) - 1.0).abs(), (S::identity(3, 0.5) - 1.0).abs());
/// assert!(e3 < 1e-3 * e0);
/// // Deconvolution removes dissipation and adds instability (Propositions 5.2 and 5.3).
/// assert!(S::c_dissip(3) < S::c_dissip(0) && S::c_instab(3) > S::c_instab(0));
/// ```
pub struct Spectrum<F, const D: usize>(PhantomData<fn() -> F>);

impl<F: Filter, const D: usize> Spectrum<F, D> {
    /// ŵ(κ), κ = |k|h (ŵ(0) = 1).
    pub fn w_hat(kappa: f64) -> f64 {
        let () = crate::math::Dim::<D>::CHECK;
        if let crate::kernel::Profile::Gaussian { .. } = F::PROFILE {
            return Float::exp(-kappa * kappa / 4.0);
        }
        let r = F::PROFILE.support();
        let radial = F::PROFILE.radial();
        let norm = F::NORMALISATION[D - 1];
        let panels = (PANELS_PER_UNIT * r).round() as usize;
        let f = |q: f64| {
            // Left limits at the knots, so that a node on a knot is exact.
            norm * radial.value(q.min(r * (1.0 - 1e-16)))
                * omega(D, kappa * q)
                * Float::powi(q, D as i32 - 1)
        };
        sphere_area(D) * gauss_legendre(&f, 0.0, r, panels)
    }

    /// Σ_{j≤n} M̃_j (−κ²)ʲ/(2j)!, the transfer of φ_n relative to that of w.
    pub fn deconvolution(n: usize, kappa: f64) -> f64 {
        let sq = Moments::<F, D>::SQUARE;
        let mut s = 0.0;
        let mut pow = 1.0;
        for (j, m) in sq.iter().enumerate().take(n + 1) {
            s += m * pow / factorial_2k(j);
            pow *= -kappa * kappa;
        }
        s
    }

    /// φ̂_n(κ).
    pub fn phi_hat(n: usize, kappa: f64) -> f64 {
        Self::w_hat(kappa) * Self::deconvolution(n, kappa)
    }

    /// φ̂_n(κ) ŵ(κ), the resolution of identity of the order-n ADF (exactly 1 for exact
    /// deconvolution).
    pub fn identity(n: usize, kappa: f64) -> f64 {
        let w = Self::w_hat(kappa);
        w * w * Self::deconvolution(n, kappa)
    }

    /// ∫₀^{κ_c} κ² E(κ) g(κ) dκ on the coefficients' rule.
    fn weighted(spectrum: fn(f64) -> f64, g: &dyn Fn(f64) -> f64) -> f64 {
        gauss_legendre(
            &|k| k * k * spectrum(k) * g(k),
            0.0,
            KAPPA_CUTOFF,
            KAPPA_PANELS,
        )
    }

    /// c_{n,dissip} (5.45): the fraction of the dissipation k²E(k) of a Kolmogorov spectrum
    /// E ∝ k^{−5/3} on 0 ≤ κ ≤ π that the order-n ADM does not restore.
    pub fn c_dissip(n: usize) -> f64 {
        let kolmogorov = |k: f64| Float::powf(k, -5.0 / 3.0);
        let exact = Self::weighted(kolmogorov, &|_| 1.0);
        let restored = Self::weighted(kolmogorov, &|k| {
            let t = Self::identity(n, k);
            t * t
        });
        (exact - restored) / exact
    }

    /// c_{n,instab} (5.46): the energy of a truncation error E_e ∝ k² on 0 ≤ κ ≤ π that the
    /// order-n ADM passes, relative to the error's own.
    pub fn c_instab(n: usize) -> f64 {
        let truncation = |k: f64| k * k;
        let passed = Self::weighted(truncation, &|k| {
            let t = Self::identity(n, k);
            t * t
        });
        passed / Self::weighted(truncation, &|_| 1.0)
    }
}
