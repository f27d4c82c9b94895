//! Helpers shared by the integration tests: an independent run-time quadrature, textbook filter
//! formulas, and the filters of the catalogue with their admissible orders.
#![allow(dead_code)]

use core::f64::consts::PI;
use sphi::{Adf, Filter};

/// Romberg integration of `f` on [a, b] (trapezoid refinement + Richardson extrapolation).
///
/// Deliberately a different algorithm from the crate's const Gauss–Legendre rule.
pub mod lattice;

pub fn romberg(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const LEVELS: usize = 18;
    let mut r = [[0.0f64; LEVELS]; LEVELS];
    let mut h = b - a;
    r[0][0] = 0.5 * h * (f(a) + f(b));
    let mut n = 1usize;
    for i in 1..LEVELS {
        h *= 0.5;
        let mut s = 0.0;
        for j in 0..n {
            s += f(a + (2 * j + 1) as f64 * h);
        }
        n *= 2;
        r[i][0] = 0.5 * r[i - 1][0] + h * s;
        let mut p = 1.0;
        for k in 1..=i {
            p *= 4.0;
            r[i][k] = r[i][k - 1] + (r[i][k - 1] - r[i - 1][k - 1]) / (p - 1.0);
        }
        let (new, old) = (r[i][i], r[i - 1][i - 1]);
        if i > 4 && (new - old).abs() <= 1e-15 * new.abs().max(1e-300) {
            return new;
        }
    }
    r[LEVELS - 1][LEVELS - 1]
}

/// ∫₀^end f by Romberg on panels of width 1/4 (every knot of every filter is a panel edge).
pub fn integrate(f: &dyn Fn(f64) -> f64, end: f64) -> f64 {
    let panels = (end * 4.0).round() as usize;
    (0..panels)
        .map(|i| romberg(f, i as f64 / 4.0, (i + 1) as f64 / 4.0))
        .sum()
}

/// A deterministic generator in [0, 1) (Knuth's MMIX linear congruential step, the top 53 bits).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next value in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// |S^{ν−1}|, written out independently of the crate.
pub fn sphere(d: usize) -> f64 {
    [2.0, 2.0 * PI, 4.0 * PI][d - 1]
}

/// Textbook unnormalised profiles, written independently of the crate's closed forms.
pub fn textbook(name: &str, q: f64) -> f64 {
    let x = q / 2.0;
    let pos = |v: f64| v.max(0.0);
    match name {
        "gaussian" => (-q * q).exp(),
        "wendland-c2" => pos(1.0 - x).powi(4) * (1.0 + 4.0 * x),
        "wendland-c4" => pos(1.0 - x).powi(6) * (1.0 + 6.0 * x + 35.0 / 3.0 * x * x),
        "wendland-c6" => pos(1.0 - x).powi(8) * (1.0 + 8.0 * x + 25.0 * x * x + 32.0 * x * x * x),
        "cubic-spline" => 0.25 * pos(2.0 - q).powi(3) - pos(1.0 - q).powi(3),
        "quintic-spline" => {
            pos(3.0 - q).powi(5) - 6.0 * pos(2.0 - q).powi(5) + 15.0 * pos(1.0 - q).powi(5)
        }
        "polynomial-7" => {
            // (5.44) as the paper prints it.
            let s = q * q;
            let poly = 2048.0 - 3072.0 * s + 2816.0 * s * s - 1984.0 * s.powi(3)
                + 1184.0 * s.powi(4)
                - 628.0 * s.powi(5)
                + 305.0 * s.powi(6);
            pos(1.0 - s / 4.0).powi(8) * poly
        }
        _ => {
            let p: i32 = name.strip_prefix("rational-").unwrap().parse().unwrap();
            let t = q * q / 4.0;
            if q >= 2.0 {
                0.0
            } else {
                ((1.0 - t) / (1.0 + t)).powi(p)
            }
        }
    }
}

/// Upper limit of integration for a filter's moments (the Gaussian's tail is e^{−100} at 10).
pub fn extent(name: &str, support: f64) -> f64 {
    if name == "gaussian" { 10.0 } else { support }
}

/// Calls `$m!(Filter, [orders...])` for every fixed filter, the Gaussian and eight rational
/// exponents (both parities, small and large), with every admissible order, from the library's
/// catalogue (`tests/suite/catalogue.rs` checks the catalogue against the smoothness argument).
#[macro_export]
macro_rules! for_all_filters {
    ($m:ident) => {
        sphi::filters!(each_entry($m;): "gaussian", "wendland-c2", "wendland-c4", "wendland-c6",
            "cubic-spline", "quintic-spline", "polynomial-7", "rational-1", "rational-2", "rational-3",
            "rational-5", "rational-7", "rational-9", "rational-12", "rational-16");
    };
}

/// The callback of [`for_all_filters`]: `$m!(Filter, [orders])` per catalogue entry.
#[macro_export]
macro_rules! each_entry {
    ($m:ident; $($name:literal => $f:ty: [$($n:literal)*];)*) => { $( $m!($f, [$($n)*]); )* };
}

/// Expands `$f::<F, D, N>(args)` over D = 1, 2, 3 and the given orders.
#[macro_export]
macro_rules! each_dim_order {
    ($f:ident, $filter:ty, [$($n:literal)*]) => {
        each_dim_order!($f, $filter, [$($n)*], ())
    };
    ($f:ident, $filter:ty, [$($n:literal)*], $args:tt) => {
        $( $f::<$filter, 1, $n> $args; $f::<$filter, 2, $n> $args; $f::<$filter, 3, $n> $args; )*
    };
}

/// Largest |f| over [0, R] on a fine grid (the scale for absolute tolerances).
pub fn peak(f: &dyn Fn(f64) -> f64, support: f64) -> f64 {
    (0..=512)
        .map(|i| f(i as f64 * support / 512.0).abs())
        .fold(0.0, f64::max)
}

/// φ_n as the theory's function: no Gaussian cut-off, and left limits at knots and at the
/// support edge (where φ_n of G_p with p = 2n jumps), so that quadrature nodes on knots are exact.
pub fn phi_full<F: Filter, const D: usize, const N: usize>(q: f64) -> f64 {
    let t = &Adf::<F, D, N>::TABLE.value;
    if F::NAME == "gaussian" {
        return t.pieces[0].value(q);
    }
    match t.pieces[..t.count].iter().find(|p| q <= p.end) {
        Some(p) => p.value(q),
        None => 0.0,
    }
}

/// Ω_ν(x), the angular average of e^{i k·r}: cos x, J₀(x), sin x / x.
pub fn omega(d: usize, x: f64) -> f64 {
    match d {
        1 => x.cos(),
        2 => libm::j0(x),
        _ => {
            if x.abs() < 1e-4 {
                1.0 - x * x / 6.0
            } else {
                x.sin() / x
            }
        }
    }
}

/// Calls `$f::<F, D>()` for D = 1, 2, 3.
#[macro_export]
macro_rules! each_dim {
    ($f:ident, $filter:ty) => {
        $f::<$filter, 1>();
        $f::<$filter, 2>();
        $f::<$filter, 3>();
    };
}

/// Steps `m` from its current time to `t_end` and returns the largest drifts seen after any
/// step: of the total energy (kinetic + internal) relative to the initial kinetic energy, and of
/// the momentum relative to Σ m|u| at the start.
pub fn conservation_drifts<F, const D: usize, const N: usize, P, S>(
    m: &mut sphi::model::Model<F, D, N, f64, P, S>,
    p: &mut sphi::model::ModelParticles<f64, D>,
    t_end: f64,
) -> (f64, f64)
where
    F: Filter,
    P: sphi::model::Physics<f64, D>,
    S: sphi::model::Scheme<f64>,
{
    let d0 = m.diagnostics(p).unwrap();
    let scale: f64 = p.m().iter().zip(p.u()).map(|(m, u)| m * u.norm()).sum();
    let (mut drift, mut dp) = (0.0f64, 0.0f64);
    while m.time() < t_end - 1e-12 {
        let dt = m.dt(p).unwrap().min(t_end - m.time());
        m.step(p, dt).unwrap();
        let d = m.diagnostics(p).unwrap();
        let e = d.kinetic_energy + d.internal_energy - d0.kinetic_energy - d0.internal_energy;
        drift = drift.max(e.abs() / d0.kinetic_energy);
        dp = dp.max((d.momentum - d0.momentum).norm() / scale);
    }
    (drift, dp)
}
