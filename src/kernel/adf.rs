//! Approximate deconvolution filters φ_n (5.37) and the kernel interface.
//!
//! [`Adf<F, D, N>`] is the order-`N` approximate deconvolution filter of filter `F` in `D`
//! dimensions, φ_N = Σ_{k ≤ N} M̃_k h^{2k}/(2k)! Δᵏ w. It is a zero-sized type: its closed form
//! (value, d/dq and (d/dq)/q, each "envelope × qᵐ × polynomial" per piece) is an associated
//! const built at compile time, so evaluation is a Horner loop over constants. `Adf<F, D, 0>`
//! is the filter w itself ([`Smoothing`]).
//!
//! [`Scaled`] binds a kernel to a validated smoothing length h and evaluates it in physical
//! units: W(r) = h^{−ν} f(r/h), dW/dr and ∇W.

use super::filter::Filter;
use super::moments::Moments;
use crate::error::Error;
use crate::math::dim::Dim;
use crate::math::radial::ClosedForm;
use crate::math::real::{Real, powu};
use crate::math::tables::Table;
use core::marker::PhantomData;
use nalgebra::SVector;

/// A radially symmetric kernel in `D` dimensions, as a function of q = r/h.
///
/// The physical kernel is h^{−D} f(q); `f` includes the normalisation, so ∫ f dᴰq = 1 for the
/// filters of this crate (the ADFs integrate to M₀/Θ₀·Θ₀ = 1 as well).
pub trait Kernel<const D: usize>: Copy + Default + Send + Sync + 'static {
    /// Support radius in units of h: `f(q) = 0` for `q ≥ SUPPORT`.
    const SUPPORT: f64;
    /// f(q) for q ≥ 0.
    fn f<T: Real>(q: T) -> T;
    /// f'(q).
    fn df<T: Real>(q: T) -> T;
    /// f'(q)/q, evaluated without a division where the closed form allows (q > 0; the
    /// gradient is (f'(q)/q) · r/h^{D+2}).
    fn df_over_q<T: Real>(q: T) -> T;
}

/// The order-`N` approximate deconvolution filter of `F` in `D` dimensions.
///
/// Using an order the filter cannot support does not compile:
///
/// ```compile_fail,E0080
/// use sphi::{Adf, WendlandC4};
/// // Wendland C4 admits n ≤ 2: Δ³w is not a function.
/// let _ = Adf::<WendlandC4, 2, 3>::phi(0.5_f64);
/// ```
///
/// ```
/// use sphi::{Adf, WendlandC4};
/// type Phi = Adf<WendlandC4, 2, 2>;
/// // φ_n is sharper and taller than w, changes sign, and still integrates to one.
/// assert!(Phi::phi(0.0_f64) > sphi::Smoothing::<WendlandC4, 2>::phi(0.0));
/// assert!(Phi::phi(1.2_f64) < 0.0);
/// assert!((Phi::MOMENTS[0] * Phi::THETA[0] - 1.0).abs() < 1e-14);
/// ```
pub struct Adf<F, const D: usize, const N: usize>(PhantomData<fn() -> F>);

/// The filter w itself: φ₀ = w.
pub type Smoothing<F, const D: usize> = Adf<F, D, 0>;

impl<F, const D: usize, const N: usize> Clone for Adf<F, D, N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F, const D: usize, const N: usize> Copy for Adf<F, D, N> {}
impl<F, const D: usize, const N: usize> Default for Adf<F, D, N> {
    fn default() -> Self {
        Adf(PhantomData)
    }
}
impl<F: Filter, const D: usize, const N: usize> core::fmt::Debug for Adf<F, D, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Adf<{}, {}, {}>", F::NAME, D, N)
    }
}

impl<F: Filter, const D: usize, const N: usize> Adf<F, D, N> {
    /// Rejects unsupported dimensions and inadmissible orders at build time.
    const CHECK: () = {
        let () = Dim::<D>::CHECK;
        assert!(
            N <= F::MAX_ORDER,
            "deconvolution order N exceeds the filter's maximum admissible order \
             (Filter::MAX_ORDER): the N-th Laplacian of the filter is not a function"
        );
    };

    /// Deconvolution order n.
    pub const ORDER: usize = N;
    /// Support radius in units of h.
    pub const SUPPORT: f64 = F::SUPPORT;
    /// Θ_k (shared with [`Moments`]).
    pub const THETA: Table = Moments::<F, D>::THETA;

    /// The closed forms of φ_n, dφ_n/dq and (dφ_n/dq)/q, built at compile time by the
    /// filter's family (see [`Profile`](super::Profile)).
    pub const TABLE: ClosedForm = {
        let () = Self::CHECK;
        F::PROFILE.adf(
            D,
            N,
            &Moments::<F, D>::SQUARE_DD,
            Moments::<F, D>::NORMALISATION_DD,
        )
    };

    /// Moments L_k^{(n)} = ∫₀^R q^{2k+ν−1} φ_n dq (by parts; equal to [`Moments::L`] for k ≤ n).
    pub const MOMENTS: Table = {
        let () = Self::CHECK;
        Moments::<F, D>::adf_moments(N)
    };

    /// φ_n(q), q = r/h (dimensionless: the physical value is h^{−D} φ_n(q)); a negative q is
    /// read as the distance |q| (see [`Radial::value`](crate::math::radial::Radial::value)).
    #[inline]
    pub fn phi<T: Real>(q: T) -> T {
        Self::TABLE.value.value(q)
    }

    /// dφ_n/dq at the distance |q|.
    #[inline]
    pub fn dphi<T: Real>(q: T) -> T {
        Self::TABLE.deriv.value(q)
    }

    /// (dφ_n/dq)/q at the distance |q| > 0.
    #[inline]
    pub fn dphi_over_q<T: Real>(q: T) -> T {
        Self::TABLE.deriv_over_q.value(q)
    }

    /// Γ_n = ∫ |∇φ_n(r)|/r dV in units of h⁻² (S_ν ∫₀^R |dφ_n/dq| q^{ν−2} dq), by the midpoint
    /// rule on 4096 intervals per piece of the closed form (φ_n' may jump at the knots; the
    /// integrand's kinks where φ_n' changes sign cost O(Δq²)).
    ///
    /// A Laplacian pair sum Σ_j (f_i − f_j) g_ij V_j with ∇φ_ij = g_ij r_ij has Gershgorin
    /// radius 2Γ_n/h² wherever the neighbours integrate |g| as the continuum does, whatever the
    /// sign of φ_n's lobes, and a spectral radius near Γ_n/h²; the explicit viscous and
    /// diffusive time-step limits are built on it (`Model::time_step_limits`). For a monotone
    /// kernel (φ₀ = w) it is 2π w(0) in 2D and 4π ∫₀^R w dq in 3D. In 1D the integral diverges
    /// where φ_n'(0) ≠ 0 (a cusp of ∇²w at the origin); the rule then returns a large finite
    /// value, set by its first interval, which errs on the side of a short step.
    pub fn abs_gradient_integral() -> f64 {
        let () = Self::CHECK;
        const M: usize = 4096;
        let t = &Self::TABLE.deriv_over_q;
        let mut total = 0.0;
        for i in 0..t.count {
            let (a, b) = (t.start(i), t.pieces[i].end);
            let dq = (b - a) / M as f64;
            let mut sum = 0.0;
            for k in 0..M {
                let q = a + (k as f64 + 0.5) * dq;
                let g = Self::dphi_over_q::<f64>(q);
                let mut g = if g < 0.0 { -g } else { g };
                for _ in 1..D {
                    g *= q;
                }
                sum += g;
            }
            total += sum * dq;
        }
        Dim::<D>::SPHERE_AREA * total
    }

    /// Binds the kernel to a smoothing length `h`, rejecting invalid values.
    pub fn scaled<T: Real>(h: T) -> Result<Scaled<Self, T>, Error> {
        Scaled::new(h)
    }
}

impl<F: Filter, const D: usize, const N: usize> Kernel<D> for Adf<F, D, N> {
    const SUPPORT: f64 = F::SUPPORT;
    #[inline]
    fn f<T: Real>(q: T) -> T {
        Self::phi(q)
    }
    #[inline]
    fn df<T: Real>(q: T) -> T {
        Self::dphi(q)
    }
    #[inline]
    fn df_over_q<T: Real>(q: T) -> T {
        Self::dphi_over_q(q)
    }
}

/// A kernel bound to a smoothing length h: values in physical units.
///
/// ```
/// use sphi::{Adf, WendlandC6};
/// use nalgebra::Vector2;
/// let k = Adf::<WendlandC6, 2, 1>::scaled(0.1_f32).unwrap();
/// let g = k.gradient(&Vector2::new(0.05, 0.0));
/// assert!(g.x < 0.0 && g.y == 0.0);           // points back towards the centre
/// assert_eq!(k.value(0.2), 0.0);               // exactly zero at the support radius 2h
/// assert!(Adf::<WendlandC6, 2, 1>::scaled(-1.0_f32).is_err());
/// ```
#[derive(Debug)]
pub struct Scaled<K, T> {
    inv_h: T,
    norm: T,
    support: T,
    _k: PhantomData<fn() -> K>,
}

impl<K, T: Copy> Clone for Scaled<K, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<K, T: Copy> Copy for Scaled<K, T> {}

impl<F: Filter, const D: usize, const N: usize, T: Real> Scaled<Adf<F, D, N>, T> {
    /// Checked constructor: `h` must be finite and positive, and h^{−(D+2)} must be a finite,
    /// non-zero `T` (otherwise values or gradients would overflow or vanish silently).
    pub fn new(h: T) -> Result<Self, Error> {
        let () = Adf::<F, D, N>::CHECK;
        if !(h.is_finite() && h > T::zero()) {
            return Err(Error::InvalidSmoothingLength { h: h.as_f64() });
        }
        let inv_h = h.recip();
        let norm = powu(inv_h, D as u32);
        // h^{−(D+2)} bounds every scale factor used (h^{−D}, h^{−D−1}) from above or below.
        let grad_norm = norm * inv_h * inv_h;
        if !(grad_norm.is_normal() && norm.is_normal() && inv_h.is_normal()) {
            return Err(Error::SmoothingLengthOutOfRange {
                h: h.as_f64(),
                dim: D,
            });
        }
        Ok(Scaled {
            inv_h,
            norm,
            support: h * T::of(F::SUPPORT),
            _k: PhantomData,
        })
    }

    /// The smoothing length h.
    pub fn h(&self) -> T {
        self.inv_h.recip()
    }

    /// Support radius in physical units.
    pub fn support_radius(&self) -> T {
        self.support
    }

    /// W(r) = h^{−D} φ_n(|r|/h).
    #[inline]
    pub fn value(&self, r: T) -> T {
        self.norm * Adf::<F, D, N>::phi(r * self.inv_h)
    }

    /// dW/dr at distance |r|.
    #[inline]
    pub fn dr(&self, r: T) -> T {
        self.norm * self.inv_h * Adf::<F, D, N>::dphi(r * self.inv_h)
    }

    /// (W, dW/dr) at distance |r|.
    #[inline]
    pub fn value_dr(&self, r: T) -> (T, T) {
        (self.value(r), self.dr(r))
    }

    /// ∇W at separation `r` (odd in `r`, radial, zero at `r = 0`).
    ///
    /// Computed as (dW/dr) r̂ rather than h^{−D−2}(φ'/q) r: at the origin cusp of a top-order
    /// φ_n, φ'/q grows like 1/q and the factored form overflows for tiny separations.
    #[inline]
    pub fn gradient(&self, r: &SVector<T, D>) -> SVector<T, D> {
        let r2 = r.iter().fold(T::zero(), |a, &x| a + x * x);
        if r2 == T::zero() {
            return SVector::from_element(T::zero());
        }
        let rn = r2.sqrt();
        // r2 > 0 means rn ≥ √(smallest subnormal), so 1/rn is finite.
        let inv_rn = rn.recip();
        let s = self.norm * self.inv_h * Adf::<F, D, N>::dphi(rn * self.inv_h);
        r.map(|x| x * inv_rn * s)
    }
}

#[cfg(test)]
mod tests {
    // Here rather than in `filter::rational`, which sits below the moment tables.
    use crate::Rational;
    use crate::kernel::Adf;
    use crate::kernel::filter::rational::series;
    use crate::kernel::moments::Moments;
    use crate::math::dd::{Dd, DdPoly};
    use crate::math::radial::Radial;

    /// u^a R(u) (times q for the derivative) in double-double from the unrounded series.
    fn reference(r: &DdPoly, a: u32, qpow: i32, q: f64) -> f64 {
        let (q, q2) = (Dd::new(q), Dd::new(q).mul(Dd::new(q)));
        let u = Dd::new(4.0).sub(q2).div(Dd::new(4.0).add(q2));
        let mut acc = Dd::ZERO;
        let mut k = r.len;
        while k > 0 {
            k -= 1;
            acc = acc.mul(u).add(r.c[k]);
        }
        for _ in 0..a {
            acc = acc.mul(u);
        }
        if qpow == 1 {
            acc = acc.mul(q);
        }
        acc.to_f64()
    }

    /// Largest |f − reference| over the peak of |reference|, in units of ε (f64 and f32).
    fn error(f: &Radial, r: &DdPoly, a: u32, qpow: i32) -> (f64, f64) {
        let qs: std::vec::Vec<f64> = (1..4000)
            .map(|i| (i as f64 / 2000.0) as f32 as f64)
            .collect();
        let exact: std::vec::Vec<f64> = qs.iter().map(|&q| reference(r, a, qpow, q)).collect();
        let peak = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let (mut e64, mut e32) = (0.0_f64, 0.0_f64);
        for (&q, &x) in qs.iter().zip(&exact) {
            e64 = e64.max((f.value(q) - x).abs());
            e32 = e32.max((f.value(q as f32) as f64 - x).abs());
        }
        (e64 / peak / f64::EPSILON, e32 / peak / f32::EPSILON as f64)
    }

    fn check<const P: u32, const D: usize, const N: usize>(centred: bool) {
        let (mt, norm) = (
            Moments::<Rational<P>, D>::SQUARE_DD,
            Moments::<Rational<P>, D>::NORMALISATION_DD,
        );
        let s = series(P, D, N, &mt, norm);
        let t = Adf::<Rational<P>, D, N>::TABLE;
        let n = N;
        for (f, r, a, qpow) in [(&t.value, &s.value, s.a, 0), (&t.deriv, &s.deriv, s.da, 1)] {
            assert_eq!(
                f.count == 1,
                centred,
                "G{P} {D}D n = {n}: {} pieces",
                f.count
            );
            let (e64, e32) = error(f, r, a, qpow);
            assert!(
                e64 < 24.0 && e32 < 32.0,
                "G{P} {D}D n = {n}: {e64:.1} ε (f64), {e32:.1} ε (f32) of the peak"
            );
        }
    }

    #[test]
    fn low_orders_are_one_centred_piece_and_top_orders_the_chebyshev_pair_both_near_round_off() {
        check::<9, 1, 1>(true);
        check::<9, 1, 2>(true);
        check::<9, 2, 1>(true);
        check::<9, 2, 2>(true);
        check::<9, 2, 3>(true);
        check::<9, 3, 1>(true);
        check::<9, 3, 3>(true);
        check::<9, 2, 4>(false);
        check::<9, 3, 4>(false);
        check::<16, 2, 1>(true);
        check::<16, 2, 6>(false);
        check::<16, 2, 8>(false);
    }
}
