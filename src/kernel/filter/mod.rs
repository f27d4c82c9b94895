//! Convolution filters w as zero-sized types.
//!
//! A filter is a radial profile in q = r/h, given as closed-form data ([`Profile`]) from which
//! everything else is computed at compile time: the normalisation in each dimension, the moment
//! tables ([`crate::Moments`]), the maximum admissible deconvolution order and the closed form of
//! every approximate deconvolution filter ([`crate::Adf`]).
//!
//! | type | support | continuity | max order n |
//! |---|---|---|---|
//! | [`Gaussian`] | ∞ (cut at 4h by default) | C^∞ | [`ORDER_LIMIT`] (the tables' limit) |
//! | [`WendlandC2`] | 2h | C² | 1 |
//! | [`WendlandC4`] | 2h | C⁴ | 2 |
//! | [`WendlandC6`] | 2h | C⁶ | 3 |
//! | [`CubicSpline`] (M4) | 2h | C² | 1 |
//! | [`QuinticSpline`] (M6) | 3h | C⁴ | 2 |
//! | [`Rational<P>`] (5.41) | 2h | C^{P−1} | ⌊P/2⌋ |
//! | [`Polynomial7`] (5.44) | 2h | C⁷ | 4 (offered: 1, see its docs) |
//!
//! The maximum order is not typed in: [`Filter::MAX_ORDER`] is derived from the profile by the
//! same algebra that builds φ_n (Δ^j w must be C¹ for j < n, so that Δⁿw is a function), and the
//! test suite checks it against the table above.

mod gaussian;
mod polynomial;
pub(crate) mod rational;
mod spline;
mod wendland;

pub use gaussian::Gaussian;
pub use polynomial::Polynomial7;
pub use rational::{RATIONAL_MAX_P, Rational};
pub use spline::{CubicSpline, QuinticSpline};
pub use wendland::{WendlandC2, WendlandC4, WendlandC6};

use crate::math::dd::Dd;
use crate::math::radial::{ClosedForm, Env, Radial, Var};
use crate::math::tables::{DdTable, TABLE_LEN, factorial_2k, normalisation_dd, rounded};
use core::fmt::Debug;

pub(crate) mod sealed {
    pub trait Sealed {}
}

/// Largest deconvolution order any table supports (the tables hold moments up to k = 12).
pub const ORDER_LIMIT: usize = 8;

/// Unnormalised closed-form profile of a filter, in q = r/h.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// (1 − q/2)^m P(q/2) on [0, 2), P given by its coefficients (lowest power first).
    Wendland {
        /// Exponent of (1 − x).
        m: u32,
        /// Coefficients of P(x).
        p: &'static [f64],
    },
    /// Σ a_i (b_i − q)₊^e, given as pairs (b_i, a_i) with increasing knots b_i.
    Spline {
        /// Degree.
        e: u32,
        /// Pairs (knot b_i, weight a_i).
        terms: &'static [(f64, f64)],
    },
    /// e^{−q²}; evaluation cuts it off at `cutoff` (the moments are those of the full Gaussian).
    Gaussian {
        /// Run-time cut-off radius in units of h.
        cutoff: f64,
    },
    /// u^p with u = (4 − q²)/(4 + q²) = (1 − q²/4)/(1 + q²/4) on [0, 2): the rational filter
    /// G_p of (5.41).
    Rational {
        /// Exponent p.
        p: u32,
    },
}

/// A convolution filter: a zero-sized marker carrying its closed form as associated consts.
///
/// The trait is sealed: the closed-form algebra behind [`crate::Adf`] supports exactly the
/// profile families above.
pub trait Filter: sealed::Sealed + Copy + Default + Debug + Send + Sync + 'static {
    /// Name used on command lines (`wendland-c4`, `rational-7`, ...).
    const NAME: &'static str;
    /// Closed-form profile.
    const PROFILE: Profile;
    /// Global continuity class k of the radial function on ℝ^ν (C^k); `u32::MAX` for C^∞.
    const CONTINUITY: u32;
    /// Support radius in units of h (the run-time cut-off for the Gaussian).
    const SUPPORT: f64 = Self::PROFILE.support();
    /// Largest order whose closed forms keep the crate's accuracy (f64 moments within 1e-11 of
    /// the exact ones, f32 within about 14 ε of the peak); [`ORDER_LIMIT`] unless a
    /// filter's coefficients cancel before its admissible order (see [`Polynomial7`]).
    const PRECISION_LIMIT: usize = ORDER_LIMIT;
    /// Largest deconvolution order n offered: Δⁿw is a function in ν = 1, 2 and 3 (derived from
    /// the profile by [`Profile::max_order`]), at most [`Filter::PRECISION_LIMIT`].
    const MAX_ORDER: usize = {
        let n = Self::PROFILE.max_order();
        if n < Self::PRECISION_LIMIT {
            n
        } else {
            Self::PRECISION_LIMIT
        }
    };
    /// Normalisation constant α_ν (w = α_ν h^{−ν} × profile) for ν = 1, 2, 3.
    const NORMALISATION: [f64; 3] = [
        Self::PROFILE.normalisation(1),
        Self::PROFILE.normalisation(2),
        Self::PROFILE.normalisation(3),
    ];
}

impl Profile {
    /// Support radius in units of h.
    pub const fn support(&self) -> f64 {
        match *self {
            Profile::Wendland { .. } | Profile::Rational { .. } => 2.0,
            Profile::Spline { terms, .. } => terms[terms.len() - 1].0,
            Profile::Gaussian { cutoff } => cutoff,
        }
    }

    /// The unnormalised profile as a closed-form radial function.
    pub const fn radial(&self) -> Radial {
        match *self {
            Profile::Wendland { m, p } => wendland::radial(m, p),
            Profile::Spline { e, terms } => spline::radial(e, terms),
            Profile::Gaussian { cutoff } => gaussian::radial(cutoff),
            Profile::Rational { p } => rational::radial(p),
        }
    }

    /// Δᵏ of the unnormalised profile in `d` dimensions (exact; see [`Radial::singular`]).
    pub const fn laplacian_power(&self, d: usize, k: usize) -> Radial {
        if let Profile::Rational { p } = *self {
            return rational::laplacian_power(p, d, k);
        }
        let mut f = self.radial();
        let mut i = 0;
        while i < k {
            f = f.laplacian(d);
            i += 1;
        }
        f
    }

    /// Unnormalised moments ∫₀^R q^{2k+ν−1} profile(q) dq, k = 0..=K (R = ∞ for the Gaussian).
    pub const fn raw_moments(&self, d: usize) -> [f64; TABLE_LEN] {
        rounded(&self.raw_moments_dd(d))
    }

    /// [`Profile::raw_moments`] in double-double precision.
    pub(crate) const fn raw_moments_dd(&self, d: usize) -> DdTable {
        match *self {
            Profile::Rational { p } => rational::raw_moments(p, d),
            _ => {
                let mut out = [Dd::ZERO; TABLE_LEN];
                let mut k = 0;
                while k < TABLE_LEN {
                    let mm = (2 * k + d - 1) as u32;
                    out[k] = match *self {
                        Profile::Wendland { m, p } => wendland::raw_moment(m, p, mm),
                        Profile::Spline { e, terms } => spline::raw_moment(e, terms, mm),
                        Profile::Gaussian { .. } => gaussian::raw_moment(d, k),
                        Profile::Rational { .. } => unreachable!(),
                    };
                    k += 1;
                }
                out
            }
        }
    }

    /// α_ν = 1 / (|S^{ν−1}| ∫₀^R q^{ν−1} profile dq).
    pub const fn normalisation(&self, d: usize) -> f64 {
        normalisation_dd(&self.raw_moments_dd(d), d).to_f64()
    }

    /// Whether φ_n is admissible in every dimension: Δ^j w is C¹ for all j < n.
    pub const fn admissible(&self, n: usize) -> bool {
        let mut d = 1;
        while d <= 3 {
            let mut j = 0;
            while j < n {
                let f = self.laplacian_power(d, j);
                if f.singular || !is_c1(&f) {
                    return false;
                }
                j += 1;
            }
            if self.laplacian_power(d, n).singular {
                return false;
            }
            d += 1;
        }
        true
    }

    /// Largest admissible order, at most [`ORDER_LIMIT`].
    pub const fn max_order(&self) -> usize {
        let mut n = 0;
        while n < ORDER_LIMIT && self.admissible(n + 1) {
            n += 1;
        }
        n
    }
}

impl Profile {
    /// The normalised order-`n` deconvolution filter φ_n = α Σ_{k ≤ n} M̃_k/(2k)! Δᵏw of this
    /// profile in `d` dimensions, from the square deconvolution coefficients `sq` (M̃_k) and the
    /// normalisation `norm` (α_ν), both in double-double.
    ///
    /// The rational family assembles its series in double-double and stores it as Chebyshev
    /// series (see [`Var::UChebCore`]); the polynomial families and the Gaussian are exact dyadic
    /// (or integer) algebra in `f64` and keep their factored monomial forms.
    pub(crate) const fn adf(&self, d: usize, n: usize, sq: &DdTable, norm: Dd) -> ClosedForm {
        if let Profile::Rational { p } = *self {
            return rational::adf(p, d, n, sq, norm);
        }
        let mut phi = self.radial().scale(sq[0].to_f64());
        let mut k = 1;
        while k <= n {
            let lap = self.laplacian_power(d, k);
            assert!(
                !lap.singular,
                "the Laplacian of the filter is singular at this order"
            );
            phi = phi.add(&lap.scale(sq[k].div_f(factorial_2k(k)).to_f64()));
            k += 1;
        }
        ClosedForm::of(phi.scale(norm.to_f64()))
    }
}

/// Whether a radial function is C¹ on ℝ^ν: smooth at the origin (no q¹ term), continuous with
/// a continuous derivative across knots, and vanishing to first order at a finite support edge.
const fn is_c1(f: &Radial) -> bool {
    let df = f.deriv();
    let (p0, d0) = (&f.pieces[0], &df.pieces[0]);
    if let Var::Q { .. } = p0.var {
        // f must be bounded at 0 and f'(0) = 0 (every envelope is 1 at the origin).
        let slope = if d0.qpow > 0 || d0.poly.len == 0 {
            0.0
        } else if d0.qpow == 0 {
            d0.poly.c[0]
        } else {
            return false;
        };
        if p0.qpow < 0 || slope.abs() > 1e-12 * (d0.poly.max_abs() + p0.poly.max_abs()) {
            return false;
        }
    }
    let mut i = 0;
    while i + 1 < f.count {
        let knot = f.pieces[i].end;
        let (v0, v1) = (
            f.pieces[i].eval_const(knot),
            f.pieces[i + 1].eval_const(knot),
        );
        let (d0, d1) = (
            df.pieces[i].eval_const(knot),
            df.pieces[i + 1].eval_const(knot),
        );
        let scale = v0.abs() + v1.abs() + d0.abs() + d1.abs() + 1e-300;
        if (v0 - v1).abs() > 1e-10 * scale || (d0 - d1).abs() > 1e-10 * scale {
            return false;
        }
        i += 1;
    }
    let last = &f.pieces[f.count - 1];
    match last.env {
        Env::Edge { a, .. } | Env::UPow { a } => a >= 2,
        Env::Gauss => true,
        Env::One => {
            let end = last.end;
            let scale = last.eval_const(f.start(f.count - 1)).abs() + 1e-300;
            let v = last.eval_const(end).abs();
            let dv = df.pieces[f.count - 1].eval_const(end).abs();
            v <= 1e-10 * scale && dv <= 1e-10 * scale
        }
    }
}

/// Declares a fixed (parameter-free) filter type.
macro_rules! fixed_filter {
    ($(#[$doc:meta])* $name:ident, $cli:literal, $continuity:expr, $profile:expr $(, precision = $cap:expr)?) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct $name;
        impl crate::kernel::filter::sealed::Sealed for $name {}
        impl crate::kernel::filter::Filter for $name {
            const NAME: &'static str = $cli;
            const PROFILE: crate::kernel::filter::Profile = $profile;
            const CONTINUITY: u32 = $continuity;
            $(const PRECISION_LIMIT: usize = $cap;)?
        }
    };
}
use fixed_filter;
