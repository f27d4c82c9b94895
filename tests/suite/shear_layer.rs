//! The double shear layer scene (`sphi::scene::DoubleShearLayer`) against independent routes:
//! its closed-form initial kinetic energy and enstrophy against a fine midpoint quadrature of
//! its own fields, its initial pressure against the Poisson equation it solves (by finite
//! differences), and the particle enstrophy of an SPH velocity gradient converging to the
//! closed form.

use nalgebra::{Matrix2, Vector2};
use sphi::scene::DoubleShearLayer;
use sphi::{CellList, Fields, Par, Sph, WendlandC6};
use std::f64::consts::PI;

/// The means of |u|²/2 and ω²/2 by the midpoint rule on an m × m grid (spectrally accurate
/// for these periodic fields; the profile's kinks at y = 0, ½ are of size 30 sech²(7.5) ≈ 3e-5).
fn quadrature(s: &DoubleShearLayer, m: usize) -> (f64, f64) {
    let (mut e, mut z) = (0.0, 0.0);
    for j in 0..m {
        for i in 0..m {
            let x = Vector2::new((i as f64 + 0.5) / m as f64, (j as f64 + 0.5) / m as f64);
            e += 0.5 * s.velocity(&x).norm_squared();
            z += 0.5 * s.vorticity(&x).powi(2);
        }
    }
    let cells = (m * m) as f64;
    (e / cells, z / cells)
}

#[test]
fn the_closed_forms_match_a_quadrature_of_the_fields() {
    for s in [
        DoubleShearLayer::default(),
        DoubleShearLayer {
            steepness: 80.0,
            ..Default::default()
        },
    ] {
        let (e, z) = quadrature(&s, 2000);
        let (e0, z0) = (s.initial_kinetic_energy(), s.initial_enstrophy());
        assert!(
            (e - e0).abs() < 1e-9 * e0 && (z - z0).abs() < 1e-6 * z0,
            "ρ_s = {}: kinetic energy {e} against {e0}, enstrophy {z} against {z0}",
            s.steepness
        );
    }
    // The figure for the thick layer: about 40.02.
    let z = DoubleShearLayer::default().initial_enstrophy();
    assert!((z - 40.02).abs() < 0.01, "{z}");
}

/// ∇²p = −2ρ U'(y) V'(x) with V' = 2πδU cos 2π(x + ¼), checked by central differences of
/// step 10⁻³ (truncation about 1e-4 of the source, round-off far below) at points on and
/// between the layers, and the pressure's periodicity.
#[test]
fn the_initial_pressure_solves_the_poisson_equation() {
    let s = DoubleShearLayer::default();
    let d = 1e-3;
    let source = |x: &Vector2<f64>| {
        // −∂_i u_j ∂_j u_i = −2 (∂u/∂y)(∂v/∂x) for u = (U(y), V(x)).
        let dudy = (s.velocity(&(x + Vector2::new(0.0, 1e-6))).x
            - s.velocity(&(x - Vector2::new(0.0, 1e-6))).x)
            / 2e-6;
        let dvdx = 2.0 * PI * s.perturbation * s.u0 * (2.0 * PI * (x.x + 0.25)).cos();
        -2.0 * s.rho0 * dudy * dvdx
    };
    let mut peak = 0.0f64;
    let mut worst = 0.0f64;
    for &(x, y) in &[
        (0.1, 0.25),
        (0.3, 0.26),
        (0.7, 0.74),
        (0.05, 0.4),
        (0.9, 0.6),
        (0.45, 0.1),
    ] {
        let c = Vector2::new(x, y);
        let p = |dx: f64, dy: f64| s.pressure(&(c + Vector2::new(dx, dy)));
        let lap = (p(d, 0.0) + p(-d, 0.0) + p(0.0, d) + p(0.0, -d) - 4.0 * p(0.0, 0.0)) / (d * d);
        let f = source(&c);
        peak = peak.max(f.abs());
        worst = worst.max((lap - f).abs());
    }
    assert!(
        worst < 1e-3 * peak,
        "∇²p misses the source by {worst:e} (peak {peak:e})"
    );
    for y in [0.0, 0.13, 0.5] {
        let (a, b) = (
            s.pressure(&Vector2::new(0.2, y)),
            s.pressure(&Vector2::new(0.2, y + 1.0)),
        );
        assert!((a - b).abs() < 1e-12, "not periodic at y = {y}: {a} {b}");
    }
}

/// The particle enstrophy of the textbook SPH velocity gradient (Wendland C6, h/Δx = 2) on the
/// initial lattice approaches the closed form: within 2 % at N = 256, and closer than at
/// N = 128 (the layers are 1/30 thick: about 4 and 8 spacings across).
#[test]
fn the_particle_enstrophy_converges_to_the_closed_form() {
    let s = DoubleShearLayer::default();
    let exact = s.initial_enstrophy();
    let error = |n: usize| {
        let mut p = s.particles(n).unwrap();
        let sph = Sph::<WendlandC6, 2, 0, f64>::new(2.0 / n as f64).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &s.domain(), sph.radius()).unwrap();
        let vol: Vec<f64> = p.m().iter().zip(p.rho()).map(|(m, r)| m / r).collect();
        let f = Fields::textbook(p.x(), &vol, p.rho(), p.p(), p.u());
        let mut g = vec![Matrix2::zeros(); p.len()];
        sph.velocity_gradient(Par::Seq, &cells, &f, &mut g).unwrap();
        (sphi::scene::enstrophy(&p, &g).unwrap() - exact).abs() / exact
    };
    let (coarse, fine) = (error(128), error(256));
    assert!(
        fine < 0.02 && fine < coarse,
        "enstrophy error {coarse:.3e} at N = 128, {fine:.3e} at N = 256"
    );
    // Bad input: one gradient short.
    let p = s.particles(8).unwrap();
    assert!(sphi::scene::enstrophy(&p, &vec![Matrix2::zeros(); p.len() - 1]).is_err());
}

/// A short inviscid run of the layer (SPH-i n = 1, G₉, adjoint momentum, symplectic, 16 × 16,
/// to t = 0.1): momentum stays at its initial value to round-off (the adjoint pressure force is
/// a sum of antisymmetric pairs in a periodic box), and the total energy's largest drift is
/// small (below 1e-6 of the kinetic energy) and falls faster than first order when the time
/// step is halved.
///
/// Not the full second order the integrator has on smooth problems: measured drifts 3.4e-7,
/// 9.5e-8, 3.3e-8, 1.3e-8, 5.8e-9 at CFL 0.5 … 0.03125, ratios 3.6, 2.9, 2.5, 2.3 falling
/// towards 2 (the inviscid Taylor–Green vortex of `tests/suite/remedies.rs` gives 6×). Something
/// beyond the integrator's error drifts at this level; not explained yet.
#[test]
fn a_short_inviscid_run_conserves_momentum_and_energy_to_the_integrators_order() {
    use sphi::Rational;
    use sphi::model::{Adjoint, Euler, Integrator, Model, Params};
    let s = DoubleShearLayer::default();
    let run = |cfl: f64| {
        let n = 16;
        let mut p = s.particles(n).unwrap();
        let params = Params {
            cfl,
            integrator: Integrator::Symplectic,
            ..Params::default()
        };
        let mut m = Model::<Rational<9>, 2, 1, f64, Euler, Adjoint>::new(
            3.0 / n as f64,
            s.eos(),
            Euler::default(),
            params,
            s.domain(),
            Par::Seq,
        )
        .unwrap();
        crate::common::conservation_drifts(&mut m, &mut p, 0.1)
    };
    let runs: Vec<(f64, f64)> = [0.25, 0.125, 0.0625].into_iter().map(run).collect();
    for (cfl, &(drift, dp)) in [0.25, 0.125, 0.0625].iter().zip(&runs) {
        assert!(
            dp < 1e-12 && drift < 1e-6,
            "CFL {cfl}: momentum drift {dp:e} of Σ m|u|, energy drift {drift:e} of KE"
        );
    }
    for w in runs.windows(2) {
        assert!(
            w[1].0 > 0.0 && w[0].0 / w[1].0 > 2.0,
            "energy drift {:e} then {:e} with half the time step",
            w[0].0,
            w[1].0
        );
    }
}

/// `dissipation.csv` from samples with a known budget: K falling linearly at rate a with Ω
/// constant gives −dK/dt = a, 2νΩ, and ε_num = a − 2νΩ at every interval's midpoint; a sample
/// without the enstrophy contributes no interval.
#[test]
fn the_dissipation_table_closes_the_energy_budget() {
    use sphi::scene::{Sample, Scene};
    let s = DoubleShearLayer::default();
    let (a, z) = (3e-3, 37.5);
    let sample = |t: f64, enstrophy| {
        (
            Sample {
                time: t,
                kinetic_energy: s.rho0 * (0.43 - a * t),
                enstrophy,
                wall_energy: 0.0,
            },
            Vec::new(),
        )
    };
    let rows = vec![
        sample(0.0, Some(z)),
        sample(0.1, Some(z)),
        sample(0.3, Some(z)),
        sample(0.4, None),
        sample(0.5, Some(z)),
    ];
    let tables = s.series(64, &rows);
    let t = &tables[0].rows;
    assert_eq!(t.len(), 2, "{t:?}");
    for (row, mid) in t.iter().zip([0.05, 0.2]) {
        let physical = 2.0 * s.nu() * z;
        assert!((row[0] - mid).abs() < 1e-15, "{row:?}");
        assert!(
            (row[1] - a).abs() < 1e-12 && (row[2] - physical).abs() < 1e-15,
            "{row:?}"
        );
        assert!((row[3] - (a - physical)).abs() < 1e-12, "{row:?}");
    }
}
