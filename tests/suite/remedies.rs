//! The remedies of `docs/diagnosis.md` (adjoint momentum, remeshing, the symplectic integrator,
//! ADM relaxation), each checked against an independent fact: a conservation law, the
//! polynomial reproduction of a kernel, the scale selectivity of a filter, or the failure of
//! the plain variant on the same run. And the remedies off reproduce the previous results bit
//! for bit.

use nalgebra::Vector2;
use sphi::model::{
    Adjoint, AdmRelaxation, AtWalls, Diagnostics, Eos, Euler, FickianShifting, Integrator,
    Lambda42, LaplacianViscosity, Lattice, M4, M4Prime, Model, ModelParticles, NoBodyForce,
    NoDiffusion, NoShifting, NodeDensity, Operators, Paper, Params, RemeshKernel, Scheme, Terms,
    remesh, remesh_at_walls, remesh_bounded, remesh_with,
};
use sphi::scene::TaylorGreen;
use sphi::{Error, Filter, Par, Rational, WendlandC6};
use std::f64::consts::PI;

fn total(d: Diagnostics<f64, 2>) -> f64 {
    d.kinetic_energy + d.internal_energy
}

/// Steps an inviscid, unshifted Taylor–Green run to `t_end`; the largest |E − E₀|/KE₀.
fn energy_drift<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    n: usize,
    hdx: f64,
    cfl: f64,
    t_end: f64,
    integrator: Integrator,
) -> Result<f64, Error> {
    let tg = TaylorGreen::default();
    let mut p = tg.particles(n)?;
    let params = Params {
        cfl,
        integrator,
        ..Params::default()
    };
    let mut m = Model::<F, 2, N, f64, Euler, S>::new(
        hdx / n as f64,
        tg.eos(),
        Euler::default(),
        params,
        tg.domain(),
        Par::Seq,
    )?;
    let d0 = m.diagnostics(&p).unwrap();
    let mut worst = 0.0f64;
    while m.time() < t_end - 1e-12 {
        let dt = m.dt(&p).unwrap().min(t_end - m.time());
        m.step(&mut p, dt)?;
        worst =
            worst.max((total(m.diagnostics(&p).unwrap()) - total(d0)).abs() / d0.kinetic_energy);
    }
    Ok(worst)
}

/// (3.24) with (3.25) is not adjoint: an inviscid run creates energy at a rate that does not
/// fall with the time step. The adjoint pair conserves the semi-discrete energy, so its drift is
/// the integrator's and falls at least like Δt² (measured: 3.3e-3 → 5.5e-4 at N = 32).
#[test]
fn the_adjoint_momentum_conserves_energy_and_the_paper_form_does_not() {
    let (n, hdx, t) = (20, 3.0, 0.25);
    let mid = Integrator::Midpoint;
    let adj = |cfl| energy_drift::<WendlandC6, 0, Adjoint>(n, hdx, cfl, t, mid).unwrap();
    let paper = |cfl| energy_drift::<WendlandC6, 0, Paper>(n, hdx, cfl, t, mid).unwrap();
    let (a1, a2) = (adj(0.25), adj(0.125));
    let (p1, p2) = (paper(0.25), paper(0.125));
    eprintln!("energy drift: adjoint {a1:.2e} -> {a2:.2e}, paper {p1:.2e} -> {p2:.2e}");
    assert!(
        a1 / a2 > 3.0,
        "adjoint drift does not fall with dt: {a1:e} -> {a2:e}"
    );
    assert!(p1 / p2 < 1.5, "paper drift falls with dt: {p1:e} -> {p2:e}");
    assert!(p2 > 20.0 * a2, "paper {p2:e} vs adjoint {a2:e}");
}

/// The adjoint of an operator that annihilates constant velocities sums to zero over the
/// particles: momentum is conserved to round-off, on disordered particles, with shifting.
#[test]
fn the_adjoint_momentum_conserves_momentum() {
    let tg = TaylorGreen::default();
    let n = 20;
    let mut p = tg.particles(n).unwrap();
    let physics = Terms::new(
        LaplacianViscosity { mu: tg.nu() },
        NoDiffusion,
        NoBodyForce,
        FickianShifting { coefficient: 0.3 },
    );
    let mut m = Model::<Rational<9>, 2, 1, f64, _, Adjoint>::new(
        3.0 / n as f64,
        tg.eos(),
        physics,
        Params::default(),
        tg.domain(),
        Par::Seq,
    )
    .unwrap();
    let scale: f64 = p.m().iter().zip(p.u()).map(|(m, u)| m * u.norm()).sum();
    let d0 = m.diagnostics(&p).unwrap();
    for _ in 0..30 {
        let dt = m.dt(&p).unwrap();
        m.step(&mut p, dt).unwrap();
    }
    let drift = (m.diagnostics(&p).unwrap().momentum - d0.momentum).norm() / scale;
    assert!(drift < 1e-13, "momentum drift {drift:e}");
}

/// The error of −G(p)/ρ of the exact Taylor–Green pressure on the lattice at resolution `n`.
fn gradient_error<S: Scheme<f64> + Default>(n: usize) -> f64 {
    let tg = TaylorGreen::default();
    let mut p = tg.particles(n).unwrap();
    let mut m = Model::<Rational<9>, 2, 1, f64, Euler, S>::new(
        3.0 / n as f64,
        tg.eos(),
        Euler::default(),
        Params::default(),
        tg.domain(),
        Par::Seq,
    )
    .unwrap();
    let r = m.rates(&mut p).unwrap();
    let (mut e, mut s) = (0.0, 0.0);
    let k = 4.0 * PI;
    for ((x, rho), du) in p.x().iter().zip(p.rho()).zip(r.velocity) {
        let exact = Vector2::new((k * x.x).sin(), (k * x.y).sin()) * (k / 4.0 / rho);
        e += (du - exact).norm_squared();
        s += exact.norm_squared();
    }
    (e / s).sqrt()
}

/// (3.24) is O(h²) for every n; the adjoint gradient is O(h^{2n+2}) until the lattice floor:
/// G₉, n = 1, h/Δx = 3, N = 32 → 64 (`docs/diagnosis.md` section 3).
#[test]
fn the_adjoint_pressure_gradient_gains_order() {
    let paper = gradient_error::<Paper>(32) / gradient_error::<Paper>(64);
    let adjoint = gradient_error::<Adjoint>(32) / gradient_error::<Adjoint>(64);
    eprintln!("error ratio N = 32 -> 64: paper {paper:.2}, adjoint {adjoint:.2}");
    assert!((3.0..5.0).contains(&paper), "paper ratio {paper}");
    assert!(adjoint > 8.0, "adjoint ratio {adjoint}");
}

/// Σ_j (x − j)^m K(x − j) = δ_{m0} for every m up to the kernel's degree, at any x; the kernel
/// interpolates (K(0) = 1, K(±k) = 0) and is continuous at its knots.
fn reproduces<K: RemeshKernel>() {
    let s = K::SUPPORT as i64;
    for t in 0..50 {
        let x = t as f64 / 50.0 - 0.37;
        for m in 0..=K::DEGREE + 1 {
            let sum: f64 = (-s - 1..=s + 1)
                .map(|j| (x - j as f64).powi(m as i32) * K::weight(x - j as f64))
                .sum();
            let want = if m == 0 { 1.0 } else { 0.0 };
            // Round-off of a sum of terms up to (s + 1)^m.
            let tol = 1e-13 * ((s + 1) as f64).powi(m as i32);
            if m <= K::DEGREE {
                assert!(
                    (sum - want).abs() < tol,
                    "{} moment {m} at {x}: {sum}",
                    K::NAME
                );
            } else if t == 13 {
                // One degree more is not reproduced (the kernel's order is what it claims).
                assert!((sum - want).abs() > 1e-6, "{} moment {m} vanishes", K::NAME);
            }
        }
    }
    assert_eq!(K::weight(0.0), 1.0);
    for k in 1..=s {
        assert!(K::weight(k as f64).abs() < 1e-14);
        let e = 1e-9;
        assert!((K::weight(k as f64 - e) - K::weight(k as f64 + e)).abs() < 1e-7);
    }
    assert_eq!(K::weight(s as f64 + 0.01), 0.0);
}

#[test]
fn remeshing_kernels_reproduce_their_degree() {
    reproduces::<M4Prime>();
    reproduces::<Lambda42>();
}

/// The cubic B-spline M4: non-negative, a partition of unity with zero first moment and second
/// moment 1/3 (the variance of four unit boxes convolved, 4 × 1/12), so it reproduces linear
/// functions and smooths quadratics.
#[test]
fn the_b_spline_is_positive_and_smooths_by_its_variance() {
    for t in 0..50 {
        let x = t as f64 / 50.0 - 0.37;
        let moment = |m: i32| -> f64 {
            (-3..=3)
                .map(|j| (x - j as f64).powi(m) * M4::weight(x - j as f64))
                .sum()
        };
        assert!((moment(0) - 1.0).abs() < 1e-15, "{x}");
        assert!(moment(1).abs() < 1e-15, "{x}");
        assert!((moment(2) - 1.0 / 3.0).abs() < 1e-14, "{x}");
        assert!((-3..=3).all(|j| M4::weight(x - j as f64) >= 0.0));
    }
    assert_eq!(M4::weight(2.0), 0.0);
}

/// Jensen's inequality on the remeshing: with non-negative weights (M4) and the mass-conserving
/// density, a node's velocity is a mass-weighted mean, so K cannot grow, for any field; the
/// interpolating Λ₄,₂, with negative lobes, raises it for a field with a jump (its overshoot on
/// either side; measured +0.1 %; M4′ happens to lower it for this field, −0.1 %).
#[test]
fn a_positive_remeshing_kernel_cannot_raise_the_kinetic_energy() {
    let tg = TaylorGreen::default();
    let n = 16;
    let lattice = Lattice::new(tg.domain(), 1.0 / n as f64).unwrap();
    let mut q = tg.particles(n).unwrap();
    {
        let c = q.columns_mut();
        for (k, (x, u)) in c.x.iter_mut().zip(c.u.iter_mut()).enumerate() {
            let s = (k as f64 * 0.618).fract() - 0.5;
            *x += Vector2::new(s, -0.7 * s) * (0.3 / n as f64);
            // A velocity jump across y = 1/2 (a vortex sheet thinner than the lattice).
            *u = Vector2::new(if x.y < 0.5 { -1.0 } else { 1.0 }, 0.0);
        }
    }
    let k0 = kinetic(&q);
    let after = |f: fn(&mut ModelParticles<f64, 2>, &Lattice<f64, 2>)| {
        let mut p = q.clone();
        f(&mut p, &lattice);
        kinetic(&p)
    };
    let by_m4 = after(|p, l| remesh::<M4, f64, 2>(p, l).unwrap());
    let by_lambda = after(|p, l| remesh::<Lambda42, f64, 2>(p, l).unwrap());
    assert!(by_m4 < k0, "M4: {k0} -> {by_m4}");
    assert!(by_lambda > k0, "the control: {k0} -> {by_lambda} (Λ₄,₂)");
}

/// The bounded remeshing on the sheet that Λ₄,₂ feeds: the kinetic energy does not rise, mass
/// and momentum stay exact, and the nodes are the blend (1 − s) M4 + s Λ₄,₂ of the two plain
/// remeshings (run separately) with the largest s that keeps K: one part in 10⁶ more of Λ₄,₂
/// raises it. On a smooth field, where Λ₄,₂ lowers K, it is Λ₄,₂ to the bit.
#[test]
fn the_bounded_remeshing_blends_towards_the_positive_kernel_just_enough_to_keep_the_energy() {
    let tg = TaylorGreen::default();
    let n = 16;
    let lattice = Lattice::new(tg.domain(), 1.0 / n as f64).unwrap();
    let jittered = |sheet: bool| {
        let mut q = tg.particles(n).unwrap();
        let c = q.columns_mut();
        for (k, (x, u)) in c.x.iter_mut().zip(c.u.iter_mut()).enumerate() {
            let s = (k as f64 * 0.618).fract() - 0.5;
            *x += Vector2::new(s, -0.7 * s) * (0.3 / n as f64);
            if sheet {
                *u = Vector2::new(if x.y < 0.5 { -1.0 } else { 1.0 }, 0.0);
            }
        }
        q
    };
    let bounded = |q: &ModelParticles<f64, 2>| {
        let mut b = q.clone();
        let density = NodeDensity::Mass;
        let s = remesh_bounded::<Lambda42, M4, f64, 2>(&mut b, &lattice, density, AtWalls::Mirror)
            .unwrap();
        (b, s)
    };
    let q = jittered(true);
    let k0 = kinetic(&q);
    let (m0, p0) = sums(&q);
    let plain = |f: fn(&mut ModelParticles<f64, 2>, &Lattice<f64, 2>)| {
        let mut p = q.clone();
        f(&mut p, &lattice);
        p
    };
    let by_m4 = plain(|p, l| remesh::<M4, f64, 2>(p, l).unwrap());
    let by_lambda = plain(|p, l| remesh::<Lambda42, f64, 2>(p, l).unwrap());
    assert!(kinetic(&by_lambda) > k0, "the control: Λ₄,₂ raises K here");
    let (b, s) = bounded(&q);
    assert!(s > 0.0 && s < 1.0, "blend {s}");
    assert!(
        kinetic(&b) <= k0 * (1.0 + 1e-14),
        "K {k0} -> {}",
        kinetic(&b)
    );
    // Round-off: the blend's few operations per node, summed over N² = 256 nodes.
    let (m1, p1) = sums(&b);
    assert!((m1 - m0).abs() < 1e-13 * m0, "mass {m0} -> {m1}");
    assert!((p1 - p0).norm() < 1e-14, "momentum {p0} -> {p1}");
    // The blend of the two plain remeshings, node by node (same lattice order).
    let blend = |s: f64| -> (Vec<f64>, Vec<Vector2<f64>>) {
        let m: Vec<f64> = (0..lattice.len())
            .map(|k| (1.0 - s) * by_m4.m()[k] + s * by_lambda.m()[k])
            .collect();
        let mom = (0..lattice.len())
            .map(|k| {
                by_m4.u()[k] * ((1.0 - s) * by_m4.m()[k])
                    + by_lambda.u()[k] * (s * by_lambda.m()[k])
            })
            .collect();
        (m, mom)
    };
    let (m, mom) = blend(s);
    for k in 0..lattice.len() {
        assert_eq!(b.x()[k], by_lambda.x()[k]);
        assert!((b.m()[k] - m[k]).abs() < 1e-13 * m[k], "node {k}: mass");
        let u = mom[k] / m[k];
        assert!(
            (b.u()[k] - u).norm() < 1e-12,
            "node {k}: {} against {u}",
            b.u()[k]
        );
    }
    let energy = |s: f64| {
        let (m, mom) = blend(s);
        m.iter()
            .zip(&mom)
            .map(|(m, p)| 0.5 * p.norm_squared() / m)
            .sum::<f64>()
    };
    assert!(energy(s) <= k0 * (1.0 + 1e-13));
    assert!(
        energy(s + 1e-6) > k0,
        "s = {s} is not the largest blend that keeps K"
    );
    // A smooth field: the plain Λ₄,₂ remeshing, bit for bit.
    let q = jittered(false);
    let mut by_lambda = q.clone();
    remesh::<Lambda42, f64, 2>(&mut by_lambda, &lattice).unwrap();
    assert!(
        kinetic(&by_lambda) <= kinetic(&q),
        "the precondition: Λ₄,₂ lowers K on the smooth field"
    );
    let (b, s) = bounded(&q);
    assert_eq!(s, 1.0);
    assert_eq!(b.u(), by_lambda.u());
    assert_eq!(b.m(), by_lambda.m());
    assert_eq!(b.p(), by_lambda.p());
}

/// ½ Σ m |u|².
fn kinetic(p: &ModelParticles<f64, 2>) -> f64 {
    p.m()
        .iter()
        .zip(p.u())
        .map(|(m, u)| 0.5 * m * u.norm_squared())
        .sum()
}

fn sums(p: &ModelParticles<f64, 2>) -> (f64, Vector2<f64>) {
    let mass: f64 = p.m().iter().sum();
    let mom = p.m().iter().zip(p.u()).map(|(m, u)| u * *m).sum();
    (mass, mom)
}

/// Remeshing conserves mass and momentum (partition of unity) on disordered particles, and
/// leaves particles that sit on the nodes as they were (an interpolating kernel).
#[test]
fn remeshing_conserves_mass_and_momentum_and_keeps_a_lattice() {
    let tg = TaylorGreen::default();
    let n = 16;
    let lattice = Lattice::new(tg.domain(), 1.0 / n as f64).unwrap();
    // On the nodes: unchanged (up to the order of the particles).
    let on = tg.particles(n).unwrap();
    let mut p = on.clone();
    remesh::<Lambda42, f64, 2>(&mut p, &lattice).unwrap();
    let key = |x: &Vector2<f64>| ((x.y * n as f64) as usize) * n + (x.x * n as f64) as usize;
    for i in 0..p.len() {
        let j = on
            .x()
            .iter()
            .position(|x| key(x) == key(&p.x()[i]))
            .unwrap();
        assert!((p.u()[i] - on.u()[j]).norm() < 1e-14);
        assert!((p.m()[i] - on.m()[j]).abs() < 1e-17);
        assert!((p.p()[i] - on.p()[j]).abs() < 1e-12);
    }
    // Disordered: conserved.
    let mut q = tg.particles(n).unwrap();
    {
        let c = q.columns_mut();
        for (k, x) in c.x.iter_mut().enumerate() {
            let s = (k as f64 * 0.618).fract() - 0.5;
            *x += Vector2::new(s, -0.7 * s) * (0.3 / n as f64);
        }
    }
    let (m0, p0) = sums(&q);
    for _ in 0..3 {
        remesh::<M4Prime, f64, 2>(&mut q, &lattice).unwrap();
        remesh::<Lambda42, f64, 2>(&mut q, &lattice).unwrap();
    }
    let (m1, p1) = sums(&q);
    assert!((m1 - m0).abs() < 1e-14 * m0, "mass {m0} -> {m1}");
    assert!((p1 - p0).norm() < 1e-15, "momentum {p0} -> {p1}");
    assert_eq!(q.len(), n * n);
}

/// With the nodes' density from their pressure, every node's ρ and p satisfy the equation of
/// state (checked the other way round: p(ρ) against the remeshed p), its mass is ρ times the
/// cell volume, and its velocity is what the mass-conserving remeshing gives it; total mass
/// changes by what the particles' ρ and p disagreed on. The control: the mass-conserving
/// remeshing of the same particles leaves ρ and p apart.
#[test]
fn remeshing_with_the_density_from_the_pressure_keeps_them_consistent() {
    let tg = TaylorGreen::default();
    let n = 16;
    let dx = 1.0 / n as f64;
    let lattice = Lattice::new(tg.domain(), dx).unwrap();
    let eos = Eos {
        rho0: 1.0,
        c0: 10.0,
        p_background: 5.0,
    };
    let mut q = tg.particles(n).unwrap();
    {
        let c = q.columns_mut();
        for (k, x) in c.x.iter_mut().enumerate() {
            let s = (k as f64 * 0.618).fract() - 0.5;
            *x += Vector2::new(s, -0.7 * s) * (0.3 * dx);
            // Densities that disagree with the pressures by up to 1 %.
            c.p[k] = eos.pressure(c.rho[k]) + eos.c0 * eos.c0 * 0.01 * (1.7 * k as f64).sin();
        }
    }
    let (m0, _) = sums(&q);
    let (mut by_mass, mut by_pressure) = (q.clone(), q.clone());
    remesh::<Lambda42, f64, 2>(&mut by_mass, &lattice).unwrap();
    remesh_with::<Lambda42, f64, 2>(&mut by_pressure, &lattice, NodeDensity::Pressure(eos))
        .unwrap();
    let scale = eos.c0 * eos.c0 * eos.rho0;
    let mismatch = |p: &ModelParticles<f64, 2>| {
        (0..p.len())
            .map(|i| (eos.pressure(p.rho()[i]) - p.p()[i]).abs() / scale)
            .fold(0.0, f64::max)
    };
    assert!(mismatch(&by_pressure) < 1e-14, "{}", mismatch(&by_pressure));
    assert!(
        mismatch(&by_mass) > 1e-4,
        "the control: {}",
        mismatch(&by_mass)
    );
    for i in 0..by_pressure.len() {
        assert!((by_pressure.m()[i] - by_pressure.rho()[i] * dx * dx).abs() < 1e-17);
        // The same nodes in the same order, the same remeshed velocity and pressure.
        assert_eq!(by_pressure.x()[i], by_mass.x()[i]);
        assert_eq!(by_pressure.u()[i], by_mass.u()[i]);
        assert_eq!(by_pressure.p()[i], by_mass.p()[i]);
    }
    let (m1, _) = sums(&by_pressure);
    assert!(
        (m1 - m0).abs() > 1e-8 * m0 && (m1 - m0).abs() < 1e-2 * m0,
        "{m0} -> {m1}"
    );
}

/// SPH-i G₉ n = 1 on the Taylor–Green vortex without remeshing loses its particle order and
/// most of its energy by t = 0.5 (`docs/validation.md`); remeshed every step it stays accurate.
#[test]
fn remeshing_rescues_the_run_that_disorder_ruins() {
    let tg = TaylorGreen::default();
    let n = 24;
    let lattice = Lattice::new(tg.domain(), 1.0 / n as f64).unwrap();
    let run = |every: usize| {
        let mut p = tg.particles(n).unwrap();
        let physics = Terms::new(
            LaplacianViscosity { mu: tg.nu() },
            NoDiffusion,
            NoBodyForce,
            NoShifting,
        );
        let params = Params {
            integrator: Integrator::Symplectic,
            ..Params::default()
        };
        let mut m = Model::<Rational<9>, 2, 1, f64, _, Adjoint>::new(
            3.0 / n as f64,
            tg.eos(),
            physics,
            params,
            tg.domain(),
            Par::Seq,
        )
        .unwrap();
        while m.time() < 0.5 - 1e-12 {
            let dt = m.dt(&p).unwrap().min(0.5 - m.time());
            m.step(&mut p, dt).unwrap();
            if every > 0 && m.steps() % every == 0 {
                remesh::<Lambda42, f64, 2>(&mut p, &lattice).unwrap();
            }
        }
        tg.errors(0.5, &p).unwrap().l2
    };
    let (plain, remeshed) = (run(0), run(1));
    eprintln!("L2 at t = 0.5: without remeshing {plain:.2e}, remeshed {remeshed:.2e}");
    assert!(plain > 0.1, "{plain}");
    assert!(remeshed < 1e-2, "{remeshed}");
}

/// An undamped acoustic wave (inviscid textbook SPH, a resting lattice with a pressure wave):
/// the midpoint rule amplifies it by √(1 + (ωΔt)⁴/4) per step, the symplectic integrator does
/// not, so its energy stays at its initial value to the integrator's O(Δt²) error.
#[test]
fn the_symplectic_integrator_does_not_amplify_sound() {
    let n = 16;
    let eos = Eos::new(1.0, 10.0, 0.0).unwrap();
    let run = |integrator| {
        let mut p = ModelParticles::<f64, 2>::default();
        let dx = 1.0 / n as f64;
        for k in 0..n * n {
            let x = Vector2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx;
            let pr = 0.5 * (2.0 * PI * x.x).sin();
            let rho = eos.density(pr);
            p.push(x, Vector2::zeros(), rho * dx * dx, rho, pr).unwrap();
        }
        let params = Params {
            cfl: 0.5,
            integrator,
            ..Params::textbook()
        };
        let domain = sphi::Domain::unit_periodic();
        let mut m = Model::<WendlandC6, 2, 0, f64, Euler, Paper>::new(
            1.5 * dx,
            eos,
            Euler::default(),
            params,
            domain,
            Par::Seq,
        )
        .unwrap();
        let e0 = total(m.diagnostics(&p).unwrap());
        for _ in 0..600 {
            let dt = m.dt(&p).unwrap();
            m.step(&mut p, dt).unwrap();
        }
        total(m.diagnostics(&p).unwrap()) / e0
    };
    let (mid, sym) = (run(Integrator::Midpoint), run(Integrator::Symplectic));
    eprintln!("acoustic energy after 600 steps: midpoint {mid:.4}, symplectic {sym:.4}");
    assert!((sym - 1.0).abs() < 1e-2, "symplectic {sym}");
    assert!(
        mid > 1.0 + 10.0 * (sym - 1.0).abs(),
        "midpoint {mid} vs symplectic {sym}"
    );
}

/// ADM relaxation −χ(I − S)^{n+1}u removes the particle-scale (checkerboard) mode at the rate χ
/// and leaves a resolved mode nearly alone.
#[test]
fn relaxation_is_scale_selective() {
    let n = 32;
    let tg = TaylorGreen::default();
    let chi = 10.0;
    let rates = |mode: &dyn Fn(usize, usize) -> f64| {
        let mut p = ModelParticles::<f64, 2>::default();
        let dx = 1.0 / n as f64;
        for k in 0..n * n {
            let (i, j) = (k % n, k / n);
            let x = Vector2::new(i as f64 + 0.5, j as f64 + 0.5) * dx;
            p.push(x, Vector2::new(mode(i, j), 0.0), dx * dx, 1.0, 0.0)
                .unwrap();
        }
        let scheme =
            Operators::<false, false, AdmRelaxation<f64>>::with_relaxation(AdmRelaxation { chi });
        let mut m = Model::<WendlandC6, 2, 1, f64, Euler, _>::with_scheme(
            3.0 * dx,
            tg.eos(),
            Euler::default(),
            scheme,
            Params::default(),
            tg.domain(),
            Par::Seq,
        )
        .unwrap();
        // Inviscid with p uniform: du/dt is the relaxation alone.
        let r = m.rates(&mut p).unwrap();
        let (mut proj, mut norm) = (0.0, 0.0);
        for (k, du) in r.velocity.iter().enumerate() {
            let u = p.u()[k].x;
            proj += du.x * u;
            norm += u * u;
        }
        proj / norm / chi
    };
    let checker = rates(&|i, j| if (i + j) % 2 == 0 { 1.0 } else { -1.0 });
    let smooth = rates(&|i, _| (2.0 * PI * (i as f64 + 0.5) / n as f64).sin());
    eprintln!("relaxation rate / chi: checkerboard {checker:.4}, resolved {smooth:.2e}");
    assert!((checker + 1.0).abs() < 0.05, "{checker}");
    assert!(smooth.abs() < 1e-3, "{smooth}");
}

/// The state of the driver's previous default Taylor–Green run after 12 steps (Wendland C6,
/// n = 1, h/Δx = 3, Laplacian viscosity, shifting 0.3, the paper's operators, the midpoint
/// integrator), as a hash of every bit: the value was produced by the tree before the remedies
/// existed, so the remedies off must reproduce it exactly.
#[test]
fn the_remedies_off_reproduce_the_previous_results_bit_for_bit() {
    let tg = TaylorGreen::default();
    let n = 16;
    let mut p = tg.particles(n).unwrap();
    let physics = Terms::new(
        LaplacianViscosity {
            mu: tg.nu() * tg.rho0,
        },
        NoDiffusion,
        NoBodyForce,
        FickianShifting { coefficient: 0.3 },
    );
    let mut m = Model::<WendlandC6, 2, 1, f64, _, Paper>::new(
        3.0 / n as f64,
        tg.eos(),
        physics,
        Params::default(),
        tg.domain(),
        Par::Seq,
    )
    .unwrap();
    for _ in 0..12 {
        let dt = m.dt(&p).unwrap();
        m.step(&mut p, dt).unwrap();
    }
    assert_eq!(state_hash(&p), PREVIOUS_HASH);
}

/// FNV-1a over the bits of x, u, ρ, p in particle order.
fn state_hash(p: &ModelParticles<f64, 2>) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    for i in 0..p.len() {
        eat(p.x()[i].x);
        eat(p.x()[i].y);
        eat(p.u()[i].x);
        eat(p.u()[i].y);
        eat(p.rho()[i]);
        eat(p.p()[i]);
    }
    h
}

const PREVIOUS_HASH: u64 = 15377317447173902146;

/// A jittered n × n lattice in the unit box with a smooth velocity, pressure and mass, and, if
/// `walls`, three layers of wall particles around it on the axes marked walled: the lower
/// wall of axis a moving at `lo_u[a]`, the upper at `hi_u[a]`, all free-slip or all no-slip.
struct Walled {
    n: usize,
    walled: [bool; 2],
    slip: bool,
    lo_u: [Vector2<f64>; 2],
    hi_u: [Vector2<f64>; 2],
    at_rest: bool,
}

impl Walled {
    fn dx(&self) -> f64 {
        1.0 / self.n as f64
    }

    fn domain(&self) -> sphi::Domain<f64, 2> {
        let t = 3.0 * self.dx();
        let lo = self.walled.map(|w| if w { -t } else { 0.0 });
        let hi = self.walled.map(|w| if w { 1.0 + t } else { 1.0 });
        sphi::Domain::new(lo, hi, self.walled.map(|w| !w)).unwrap()
    }

    fn fluid(&self) -> Vec<(Vector2<f64>, Vector2<f64>, f64, f64)> {
        let (n, dx) = (self.n, self.dx());
        let mut out = Vec::new();
        for k in 0..n * n {
            let (i, j) = ((k % n) as f64, (k / n) as f64);
            let s = (k as f64 * 0.618).fract() - 0.5;
            let c = (k as f64 * 0.414).fract() - 0.5;
            let x = Vector2::new((i + 0.5 + 0.6 * s) * dx, (j + 0.5 + 0.6 * c) * dx);
            let u = if self.at_rest {
                Vector2::zeros()
            } else {
                Vector2::new((3.0 * x.x + x.y).sin(), (x.x - 2.0 * x.y).cos())
            };
            let m = dx * dx * (1.0 + 0.1 * (5.0 * x.x - x.y).sin());
            out.push((x, u, m, 2.0 + (x.x * x.y).cos()));
        }
        out
    }

    fn particles(&self) -> ModelParticles<f64, 2> {
        let dx = self.dx();
        let mut p = ModelParticles::<f64, 2>::default();
        for (x, u, m, pr) in self.fluid() {
            p.push_with(x, u, m, m / (dx * dx), pr, sphi::model::Tag::default())
                .unwrap();
        }
        let n = self.n as isize;
        for j in -3..n + 3 {
            for i in -3..n + 3 {
                let x = Vector2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                let beyond = [i < 0 || i >= n, j < 0 || j >= n];
                let wall = (0..2).any(|a| beyond[a] && self.walled[a]);
                let nowhere = (0..2).any(|a| beyond[a] && !self.walled[a]);
                if !wall || nowhere {
                    continue;
                }
                // A side wall's velocity; the corners take the first walled axis's.
                let a = (0..2).find(|&a| beyond[a] && self.walled[a]).unwrap();
                let lower = if a == 0 { i < 0 } else { j < 0 };
                let tag = sphi::model::Tag {
                    wall: true,
                    wall_velocity: if lower { self.lo_u[a] } else { self.hi_u[a] },
                    slip: self.slip,
                };
                p.push_with(x, Vector2::zeros(), dx * dx, 1.0, 0.0, tag)
                    .unwrap();
            }
        }
        p
    }

    /// The same fluid with its explicit images across the walls (about 0 on each walled axis),
    /// in the periodic box [−1, 1] on the walled axes, the image velocities `image(u, mask)`.
    fn with_images(
        &self,
        image: impl Fn(Vector2<f64>, [bool; 2]) -> Vector2<f64>,
    ) -> (ModelParticles<f64, 2>, sphi::Domain<f64, 2>) {
        let dx = self.dx();
        let lo = self.walled.map(|w| if w { -1.0 } else { 0.0 });
        let domain = sphi::Domain::new(lo, [1.0, 1.0], [true, true]).unwrap();
        let mut p = ModelParticles::<f64, 2>::default();
        for mask in [[false, false], [true, false], [false, true], [true, true]] {
            if (0..2).any(|a| mask[a] && !self.walled[a]) {
                continue;
            }
            for (x, u, m, pr) in self.fluid() {
                let x = Vector2::new(
                    if mask[0] { -x.x } else { x.x },
                    if mask[1] { -x.y } else { x.y },
                );
                p.push_with(
                    x,
                    image(u, mask),
                    m,
                    m / (dx * dx),
                    pr,
                    sphi::model::Tag::default(),
                )
                .unwrap();
            }
        }
        (p, domain)
    }
}

/// The node of `q` at `x` (to round-off), or none.
fn node_at(q: &ModelParticles<f64, 2>, x: Vector2<f64>) -> Option<usize> {
    (0..q.len()).find(|&i| !q.extra()[i].wall && (q.x()[i] - x).norm() < 1e-9)
}

/// The mirror remeshing at walls is, node for node, the periodic remeshing of the particles
/// together with their explicit mirror images (an independent construction: the images are
/// particles, reflected by hand, in a box twice as large), for no-slip and free-slip walls at
/// rest on both axes (the corners take the double reflection). It conserves mass. The control:
/// the renormalised remeshing differs near the walls.
#[test]
fn mirror_remeshing_at_walls_is_the_remeshing_of_the_particles_and_their_images() {
    for slip in [false, true] {
        let case = Walled {
            n: 12,
            walled: [true, true],
            slip,
            lo_u: [Vector2::zeros(); 2],
            hi_u: [Vector2::zeros(); 2],
            at_rest: false,
        };
        let dx = case.dx();
        let lattice = Lattice::in_box(case.domain(), [0.0, 0.0], [1.0, 1.0], dx).unwrap();
        let mut mirrored = case.particles();
        let (m0, _) = sums(&mirrored);
        remesh_at_walls::<Lambda42, f64, 2>(
            &mut mirrored,
            &lattice,
            NodeDensity::Mass,
            AtWalls::Mirror,
        )
        .unwrap();
        let mut renormalised = case.particles();
        remesh::<Lambda42, f64, 2>(&mut renormalised, &lattice).unwrap();
        let (mut images, domain) = case.with_images(|u, mask| {
            if slip {
                Vector2::new(
                    if mask[0] { -u.x } else { u.x },
                    if mask[1] { -u.y } else { u.y },
                )
            } else if mask[0] != mask[1] {
                -u
            } else {
                u
            }
        });
        remesh::<Lambda42, f64, 2>(&mut images, &Lattice::new(domain, dx).unwrap()).unwrap();
        let (mut worst, mut control) = (0.0_f64, 0.0_f64);
        for k in 0..case.n * case.n {
            let x = Vector2::new(
                ((k % case.n) as f64 + 0.5) * dx,
                ((k / case.n) as f64 + 0.5) * dx,
            );
            let (i, j, r) = (
                node_at(&mirrored, x).unwrap(),
                node_at(&images, x).unwrap(),
                node_at(&renormalised, x).unwrap(),
            );
            let du = (mirrored.u()[i] - images.u()[j]).norm();
            let dm = (mirrored.m()[i] - images.m()[j]).abs() / (dx * dx);
            let dp = (mirrored.p()[i] - images.p()[j]).abs();
            worst = worst.max(du).max(dm).max(dp);
            control = control.max((renormalised.u()[r] - images.u()[j]).norm());
        }
        let (m1, _) = sums(&mirrored);
        eprintln!("slip {slip}: mirror against images {worst:.2e}, renormalised {control:.2e}");
        assert!(worst < 1e-12, "slip {slip}: {worst:.2e}");
        assert!(control > 1e-3, "the control, slip {slip}: {control:.2e}");
        assert!(
            (m1 - m0).abs() < 1e-14 * m0,
            "slip {slip}: mass {m0} -> {m1}"
        );
    }
}

/// A moving wall drives the nodes by twice its velocity times the share of the node's mass that
/// comes from the particles' mirror images (measured by marking the explicit images as moving
/// at velocity 1): a lower wall at −0.3 and an upper one at 0.7 tangentially, fluid at rest,
/// the other axis periodic. Nodes out of the kernel's reach of both walls stay at rest exactly.
/// Wall particles that disagree about one side's velocity are refused by name, with the
/// particles left as they were.
#[test]
fn mirror_remeshing_moves_the_nodes_by_the_walls_own_velocity() {
    let (a, b) = (-0.3, 0.7);
    let case = Walled {
        n: 12,
        walled: [false, true],
        slip: false,
        lo_u: [Vector2::zeros(), Vector2::new(a, 0.0)],
        hi_u: [Vector2::zeros(), Vector2::new(b, 0.0)],
        at_rest: true,
    };
    let dx = case.dx();
    let lattice = Lattice::in_box(case.domain(), [0.0, 0.0], [1.0, 1.0], dx).unwrap();
    let mut q = case.particles();
    remesh_at_walls::<Lambda42, f64, 2>(&mut q, &lattice, NodeDensity::Mass, AtWalls::Mirror)
        .unwrap();
    let (mut share, domain) =
        case.with_images(|_, mask| Vector2::new(if mask[1] { 1.0 } else { 0.0 }, 0.0));
    remesh::<Lambda42, f64, 2>(&mut share, &Lattice::new(domain, dx).unwrap()).unwrap();
    let mut moved = 0;
    for k in 0..case.n * case.n {
        let j = k / case.n;
        let x = Vector2::new(((k % case.n) as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
        let (i, s) = (node_at(&q, x).unwrap(), node_at(&share, x).unwrap());
        let wall = if j < 3 { a } else { b };
        let expected = if (3..case.n - 3).contains(&j) {
            0.0
        } else {
            2.0 * wall * share.u()[s].x
        };
        let u = q.u()[i];
        assert!(
            (u.x - expected).abs() < 1e-13 && u.y.abs() < 1e-13,
            "node {k}: {u:?}, expected ({expected}, 0)"
        );
        moved += usize::from(u.x.abs() > 1e-3);
    }
    assert!(moved >= 2 * case.n, "only {moved} nodes moved");
    // One lower wall particle moving otherwise: refused, the particles untouched.
    let mut p = case.particles();
    let odd = (0..p.len())
        .find(|&i| p.extra()[i].wall && p.x()[i].y < 0.0)
        .unwrap();
    p.extra_mut()[odd].wall_velocity = Vector2::new(0.5, 0.0);
    let before = p.clone();
    let e =
        remesh_at_walls::<Lambda42, f64, 2>(&mut p, &lattice, NodeDensity::Mass, AtWalls::Mirror)
            .unwrap_err();
    assert!(
        matches!(
            e,
            Error::MixedWall {
                axis: 1,
                side: 0,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(p.x(), before.x());
    assert_eq!(p.u(), before.u());
}

/// The Shepard node density reproduces a uniform pressure on any particle set: on a disordered
/// set whose volumes do not tile the space (the jittered lattice of the walled box, image nodes
/// at the walls), every node gets the particles' pressure to round-off and ρ(p), total mass is
/// kept, while the mass-conserving remeshing spreads the volume noise into ρ and the
/// pressure-based one into p (the controls).
#[test]
fn shepard_remeshing_keeps_a_uniform_pressure_and_the_mass() {
    let eos = Eos {
        rho0: 1.0,
        c0: 10.0,
        p_background: 5.0,
    };
    let case = Walled {
        n: 12,
        walled: [true, true],
        slip: false,
        lo_u: [Vector2::zeros(); 2],
        hi_u: [Vector2::zeros(); 2],
        at_rest: false,
    };
    let dx = case.dx();
    let lattice = Lattice::in_box(case.domain(), [0.0, 0.0], [1.0, 1.0], dx).unwrap();
    let p0 = 7.5;
    let mut q = case.particles();
    {
        let c = q.columns_mut();
        for k in 0..c.p.len() {
            if !c.extra[k].wall {
                c.p[k] = p0;
                c.rho[k] = eos.density(p0);
                c.m[k] = c.rho[k] * dx * dx;
            }
        }
    }
    let fluid_mass = |p: &ModelParticles<f64, 2>| -> f64 {
        (0..p.len())
            .filter(|&i| !p.extra()[i].wall)
            .map(|i| p.m()[i])
            .sum()
    };
    let m0 = fluid_mass(&q);
    let spread = |density: NodeDensity<f64>| {
        let mut r = q.clone();
        remesh_at_walls::<Lambda42, f64, 2>(&mut r, &lattice, density, AtWalls::Mirror).unwrap();
        let fluid: Vec<usize> = (0..r.len()).filter(|&i| !r.extra()[i].wall).collect();
        let dp = fluid
            .iter()
            .map(|&i| (r.p()[i] - p0).abs())
            .fold(0.0, f64::max);
        let drho = fluid
            .iter()
            .map(|&i| (r.rho()[i] - eos.density(p0)).abs())
            .fold(0.0, f64::max);
        let eos_gap = fluid
            .iter()
            .map(|&i| (eos.pressure(r.rho()[i]) - r.p()[i]).abs())
            .fold(0.0, f64::max);
        (dp, drho, eos_gap, fluid_mass(&r))
    };
    let (dp, drho, gap, m1) = spread(NodeDensity::Shepard(eos));
    eprintln!("Shepard: |p - p0| {dp:.1e}, |rho - rho(p0)| {drho:.1e}, EOS gap {gap:.1e}");
    assert!(
        dp < 1e-12 && drho < 1e-13 && gap < 1e-12,
        "{dp:.1e} {drho:.1e} {gap:.1e}"
    );
    assert!((m1 - m0).abs() < 1e-14 * m0, "mass {m0} -> {m1}");
    let (_, drho_mass, _, _) = spread(NodeDensity::Mass);
    let (dp_pressure, _, _, _) = spread(NodeDensity::Pressure(eos));
    eprintln!(
        "controls: Mass |rho - rho(p0)| {drho_mass:.1e}, Pressure |p - p0| {dp_pressure:.1e}"
    );
    assert!(drho_mass > 1e-3 && dp_pressure > 1e-3 * p0);
}
