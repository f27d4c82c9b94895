//! The Gaussian e^{−q²}, with a run-time cut-off.

use super::{Filter, Profile, sealed};
use crate::dd::Dd;
use crate::poly::Poly;
use crate::radial::{Env, Piece, Radial, Var};

/// Orders offered for the Gaussian. Every n is admissible in theory; beyond this cap the
/// polynomial of φ_n (coefficients ~ 4ⁿ n!) loses more digits to cancellation than the
/// deconvolution gains (see the crate docs for the measurement).
pub const GAUSSIAN_ORDER_CAP: usize = 6;

/// The Gaussian w = π^{−ν/2} h^{−ν} e^{−q²}, evaluated as exactly zero from q = `CUTOFF` on.
///
/// The moment tables are those of the untruncated Gaussian (the closed forms of (5.25)). The
/// cut-off drops the mass fraction Γ(ν/2, CUTOFF²)/Γ(ν/2) of w: 2.2e-5 (ν = 1), 1.2e-4 (ν = 2),
/// 4.7e-4 (ν = 3) at the default `CUTOFF = 3`, and about 1e-7 at `CUTOFF = 4`; higher-order φ_n
/// carry a polynomial factor and lose more. Choose the cut-off with the accuracy you need.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Gaussian<const CUTOFF: u32 = 3>;

impl<const CUTOFF: u32> sealed::Sealed for Gaussian<CUTOFF> {}

impl<const CUTOFF: u32> Filter for Gaussian<CUTOFF> {
    const NAME: &'static str = "gaussian";
    const PROFILE: Profile = {
        assert!(
            CUTOFF >= 2 && CUTOFF <= 8,
            "the Gaussian cut-off must be between 2 and 8 smoothing lengths"
        );
        Profile::Gaussian {
            cutoff: CUTOFF as f64,
        }
    };
    const CONTINUITY: u32 = u32::MAX;
    const ORDER_CAP: usize = GAUSSIAN_ORDER_CAP;
}

pub(super) const fn radial(cutoff: f64) -> Radial {
    Radial::single(Piece {
        end: cutoff,
        var: Var::S,
        env: Env::Gauss,
        qpow: 0,
        poly: Poly::constant(1.0),
    })
}

/// ∫₀^∞ q^{2k+ν−1} e^{−q²} dq = Γ(k + ν/2)/2.
pub(super) const fn raw_moment(d: usize, k: usize) -> Dd {
    let mut g = match d {
        1 => Dd::SQRT_PI,
        2 => Dd::ONE,
        _ => Dd::SQRT_PI.mul_f(0.5),
    };
    let mut i = 0;
    while i < k {
        g = g.mul_f(d as f64 / 2.0 + i as f64);
        i += 1;
    }
    g.mul_f(0.5)
}
