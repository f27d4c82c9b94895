//! The rational filter G_p of (5.41): ((1 − q²/4)/(1 + q²/4))^p on [0, 2).

use super::{Filter, Profile, sealed};
use crate::dd::Dd;
use crate::moments::TABLE_LEN;
use crate::poly::Poly;
use crate::quad::{NODES, PANELS, RULE};
use crate::radial::{Env, Piece, Radial, Var, const_powu};

/// Largest exponent p offered (it admits orders up to p/2 = 8, the table limit).
pub const RATIONAL_MAX_P: u32 = 16;

/// The rational filter G_p = α_p h^{−ν} ((1 − q²/4)/(1 + q²/4))^p, support 2h, for
/// 1 ≤ P ≤ [`RATIONAL_MAX_P`]. C^∞ inside its support and C^{P−1} at the edge; admits n ≤ ⌊P/2⌋.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Rational<const P: u32>;

const NAMES: [&str; RATIONAL_MAX_P as usize + 1] = [
    "",
    "rational-1",
    "rational-2",
    "rational-3",
    "rational-4",
    "rational-5",
    "rational-6",
    "rational-7",
    "rational-8",
    "rational-9",
    "rational-10",
    "rational-11",
    "rational-12",
    "rational-13",
    "rational-14",
    "rational-15",
    "rational-16",
];

impl<const P: u32> sealed::Sealed for Rational<P> {}

impl<const P: u32> Filter for Rational<P> {
    const NAME: &'static str = {
        assert!(
            P >= 1 && P <= RATIONAL_MAX_P,
            "the rational filter needs 1 <= P <= 16"
        );
        NAMES[P as usize]
    };
    const PROFILE: Profile = {
        assert!(
            P >= 1 && P <= RATIONAL_MAX_P,
            "the rational filter needs 1 <= P <= 16"
        );
        Profile::Rational { p: P }
    };
    const CONTINUITY: u32 = P - 1;
}

pub(super) const fn radial(p: u32) -> Radial {
    Radial::single(Piece {
        end: 2.0,
        var: Var::T,
        env: Env::Rational { a: p, b: p },
        qpow: 0,
        poly: Poly::constant(1.0),
    })
}

/// ∫₀² q^{2k+ν−1} G_p(q) dq for k = 0..=K by composite Gauss–Legendre (see [`crate::quad`]).
pub(super) const fn raw_moments(p: u32, d: usize) -> [Dd; TABLE_LEN] {
    let (x, w) = RULE;
    let mut out = [Dd::ZERO; TABLE_LEN];
    let half = 1.0 / PANELS as f64; // panel half-width on [0, 2]
    let mut panel = 0;
    while panel < PANELS {
        let mid = (2 * panel + 1) as f64 * half;
        let mut i = 0;
        while i < NODES {
            let q = mid + half * x[i];
            let t = q * q / 4.0;
            let g = const_powu((1.0 - t) / (1.0 + t), p);
            let mut term = half * w[i] * g * const_powu(q, (d - 1) as u32);
            let mut k = 0;
            while k < TABLE_LEN {
                out[k] = out[k].add(Dd::new(term));
                term *= q * q;
                k += 1;
            }
            i += 1;
        }
        panel += 1;
    }
    out
}
