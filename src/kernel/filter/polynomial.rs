//! The paper's polynomial approximation (5.44) of the rational filter G₇.

use super::{Profile, fixed_filter};

fixed_filter!(
    /// The polynomial filter (5.44), (1 − q²/4)⁸ (2048 − 3072q² + 2816q⁴ − 1984q⁶ + 1184q⁸ −
    /// 628q¹⁰ + 305q¹²) on q < 2, which the paper offers as an approximation of G₇ with a
    /// Fourier transform in closed form. Even in q, so smooth at the origin, and C⁷ at its edge:
    /// the algebra admits n ≤ 4 (one more than Wendland C6, whose |q|⁷ term at the origin stops
    /// it at 3), but the closed forms are ill-conditioned: the expanded coefficients (up to 7e7,
    /// alternating) cancel, so φ₄'s f64 moments come out 3e-10 off, and in f32 φ₂ is off by
    /// 59 ε and dφ₂/dq by 970 ε of their peaks (φ₃: 5 000 ε and 1.1e5 ε; every other filter
    /// stays within 12 ε). The filter therefore offers n ≤ 1, where f32 stays within 14 ε.
    /// `docs/polynomial.md` measures how close it is to G₇.
    ///
    /// Stored in the Wendland family's form (1 − x)⁸ P(x), x = q/2, with
    /// P(x) = (1 + x)⁸ Σ_i a_i (4x²)^i expanded exactly (integer coefficients below 2²⁷).
    Polynomial7,
    "polynomial-7",
    7,
    Profile::Wendland {
        m: 8,
        p: &[
            2048.0, 16384.0, 45056.0, 16384.0, -155648.0, -212992.0, 331776.0, 835584.0,
            -440320.0, -2260992.0, 204800.0, 5079040.0, 950272.0, -10059776.0, -1675264.0,
            36372480.0, 69746688.0, 64815104.0, 34336768.0, 9994240.0, 1249280.0,
        ],
    },
    precision = 1
);
