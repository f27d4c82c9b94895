use sphi::model::*;
use sphi::scene::TaylorGreen;
use std::time::Instant;
fn run<S: Scheme<f64>, const N: usize>(
    label: &str,
    textbook: bool,
    n: usize,
    hdx: f64,
    shift: f64,
    scheme: S,
) {
    runr::<S, N, Lambda42>(label, textbook, n, hdx, shift, scheme, 0)
}
fn runr<S: Scheme<f64>, const N: usize, K: RemeshKernel>(
    label: &str,
    textbook: bool,
    n: usize,
    hdx: f64,
    shift: f64,
    scheme: S,
    every: usize,
) {
    runf::<sphi::WendlandC6, S, N, K>(label, textbook, n, hdx, shift, scheme, every)
}
fn runf<F: sphi::Filter, S: Scheme<f64>, const N: usize, K: RemeshKernel>(
    label: &str,
    textbook: bool,
    n: usize,
    hdx: f64,
    shift: f64,
    scheme: S,
    every: usize,
) {
    let lat = Lattice::new(TaylorGreen::default().domain(), 1.0 / n as f64).unwrap();
    let tg = TaylorGreen {
        mach: std::env::var("MACH").map_or(0.1, |s| s.parse().unwrap()),
        ..TaylorGreen::default()
    };
    let pb: f64 = std::env::var("PB").map_or(0.0, |s| s.parse().unwrap());
    let mut p = tg.particles(n).unwrap();
    for q in p.columns_mut().p.iter_mut() {
        *q += pb;
    }
    let eos = Eos {
        p_background: pb,
        ..tg.eos()
    };
    let cfl: f64 = std::env::var("CFL").map_or(0.25, |s| s.parse().unwrap());
    let integrator = if std::env::var("INTEG").is_ok() {
        Integrator::Symplectic
    } else {
        Integrator::Midpoint
    };
    let params = Params {
        textbook,
        cfl,
        integrator,
        ..Params::default()
    };
    let phys = Terms::new(
        LaplacianViscosity {
            mu: tg.nu() * tg.rho0,
        },
        NoDiffusion,
        NoBodyForce,
        FickianShifting { coefficient: shift },
    );
    let mut m = Model::<F, 2, N, f64, _, S>::with_scheme(
        hdx / n as f64,
        eos,
        phys,
        scheme,
        params,
        tg.domain(),
        sphi::Par::rayon(),
    )
    .unwrap();
    let ke0 = m.diagnostics(&p).kinetic_energy;
    let t0 = Instant::now();
    let mut res = String::new();
    while m.time() < 1.0 - 1e-12 {
        let dt = m.dt(&p).min(1.0 - m.time());
        if let Err(e) = m.step(&mut p, dt) {
            res = format!("{e}");
            break;
        }
        if every > 0 && m.steps() % every == 0 {
            remesh::<K, f64, 2>(&mut p, &lat).unwrap();
        }
    }
    let e = tg.errors(m.time(), &p);
    let d = m.diagnostics(&p);
    println!("{} {label:28}", F::NAME);
    println!(
        "     N {n:3}: L2 {:.3e} Linf {:.3e} KE/exact {:.4} Eint/KE0 {:.1e} steps {} {:.1}s {res}",
        e.l2,
        e.linf,
        d.kinetic_energy / ke0 / tg.energy_ratio(m.time()),
        d.internal_energy / ke0,
        m.steps(),
        t0.elapsed().as_secs_f64()
    );
}
fn runs<S: Scheme<f64>, const N: usize, K: RemeshKernel>(
    label: &str,
    textbook: bool,
    n: usize,
    hdx: f64,
    shift: f64,
    scheme: S,
    every: usize,
) {
    let lat = Lattice::new(TaylorGreen::default().domain(), 1.0 / n as f64).unwrap();
    let tg = TaylorGreen {
        mach: std::env::var("MACH").map_or(0.1, |s| s.parse().unwrap()),
        ..TaylorGreen::default()
    };
    let mut p = tg.particles(n).unwrap();
    let cfl: f64 = std::env::var("CFL").map_or(0.25, |s| s.parse().unwrap());
    let integrator = if std::env::var("INTEG").is_ok() {
        Integrator::Symplectic
    } else {
        Integrator::Midpoint
    };
    let params = Params {
        textbook,
        cfl,
        integrator,
        ..Params::default()
    };
    let phys = Terms::new(
        Newtonian {
            mu: tg.nu() * tg.rho0,
        },
        NoDiffusion,
        NoBodyForce,
        FickianShifting { coefficient: shift },
    );
    let mut m = Model::<sphi::WendlandC6, 2, N, f64, _, S>::with_scheme(
        hdx / n as f64,
        tg.eos(),
        phys,
        scheme,
        params,
        tg.domain(),
        sphi::Par::rayon(),
    )
    .unwrap();
    let ke0 = m.diagnostics(&p).kinetic_energy;
    let t0 = Instant::now();
    let mut res = String::new();
    while m.time() < 1.0 - 1e-12 {
        let dt = m.dt(&p).min(1.0 - m.time());
        if let Err(e) = m.step(&mut p, dt) {
            res = format!("{e}");
            break;
        }
        if every > 0 && m.steps() % every == 0 {
            remesh::<K, f64, 2>(&mut p, &lat).unwrap();
        }
    }
    let e = tg.errors(m.time(), &p);
    let d = m.diagnostics(&p);
    println!(
        "{label:28} N {n:3}: L2 {:.3e} Linf {:.3e} KE/exact {:.4} Eint/KE0 {:.1e} steps {} {:.1}s {res}",
        e.l2,
        e.linf,
        d.kinetic_energy / ke0 / tg.energy_ratio(m.time()),
        d.internal_energy / ke0,
        m.steps(),
        t0.elapsed().as_secs_f64()
    );
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(32, |s| s.parse().unwrap());
    let which = a.get(2).map_or("all".to_string(), |s| s.clone());
    let chi: f64 = a.get(3).map_or(10.0, |s| s.parse().unwrap());
    if which == "all" || which == "base" {
        run::<Paper, 0>("textbook h3", true, n, 3.0, 0.3, Paper::default());
        run::<Paper, 1>("n1 paper", false, n, 3.0, 0.3, Paper::default());
        run::<Adjoint, 0>("n0 adjoint h3", false, n, 3.0, 0.3, Adjoint::default());
        run::<Adjoint, 1>("n1 adjoint", false, n, 3.0, 0.3, Adjoint::default());
        run::<AdjointOnW, 1>("n1 adjoint+onW", false, n, 3.0, 0.3, AdjointOnW::default());
        run::<DissipationOnW, 1>("n1 onW", false, n, 3.0, 0.3, DissipationOnW::default());
        run::<AdjointOnW, 2>("n2 adjoint+onW", false, n, 3.0, 0.3, AdjointOnW::default());
        run::<AdjointOnW, 3>(
            "n3 adjoint+onW h4",
            false,
            n,
            4.0,
            0.3,
            AdjointOnW::default(),
        );
    }
    if which == "all" || which == "remesh" {
        let k: usize = a.get(4).map_or(1, |s| s.parse().unwrap());
        runr::<Paper, 0, Lambda42>("textbook h3 remesh", true, n, 3.0, 0.0, Paper::default(), k);
        runr::<Paper, 0, Lambda42>(
            "textbook h1.5 remesh",
            true,
            n,
            1.5,
            0.0,
            Paper::default(),
            k,
        );
        runr::<Paper, 1, Lambda42>("n1 paper remesh", false, n, 3.0, 0.0, Paper::default(), k);
        runr::<Adjoint, 1, Lambda42>(
            "n1 adjoint remesh",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runr::<AdjointOnW, 1, Lambda42>(
            "n1 adjoint+onW remesh",
            false,
            n,
            3.0,
            0.0,
            AdjointOnW::default(),
            k,
        );
        runr::<Adjoint, 2, Lambda42>(
            "n2 adjoint remesh",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runr::<Adjoint, 3, Lambda42>(
            "n3 adjoint remesh h4",
            false,
            n,
            4.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runr::<AdjointOnW, 3, Lambda42>(
            "n3 adjoint+onW remesh h4",
            false,
            n,
            4.0,
            0.0,
            AdjointOnW::default(),
            k,
        );
    }
    if which == "second" {
        runf::<sphi::Rational<9>, Paper, 1, Lambda42>(
            "R9 n1 paper remesh L42",
            false,
            n,
            3.0,
            0.0,
            Paper::default(),
            1,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, M4Prime>(
            "R9 n1 adjoint remesh M4'",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            1,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "R9 n1 adjoint remesh/4 L42",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            4,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "R9 n1 adjoint remesh/4 +shift",
            false,
            n,
            3.0,
            0.1,
            Adjoint::default(),
            4,
        );
        runf::<sphi::Rational<9>, Paper, 0, Lambda42>(
            "R9 n0 paper remesh h3",
            false,
            n,
            3.0,
            0.0,
            Paper::default(),
            1,
        );
        runf::<sphi::Rational<9>, Adjoint, 0, Lambda42>(
            "R9 n0 adjoint remesh h3",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            1,
        );
        runf::<sphi::Rational<9>, Adjoint, 3, Lambda42>(
            "R9 n3 adjoint remesh h4",
            false,
            n,
            4.0,
            0.0,
            Adjoint::default(),
            1,
        );
        runf::<sphi::Rational<9>, Adjoint, 4, Lambda42>(
            "R9 n4 adjoint remesh h5",
            false,
            n,
            5.0,
            0.0,
            Adjoint::default(),
            1,
        );
    }
    if which == "pb" {
        runf::<sphi::WendlandC6, Paper, 0, Lambda42>(
            "textbook h3 shift",
            true,
            n,
            3.0,
            0.3,
            Paper::default(),
            0,
        );
        runf::<sphi::WendlandC6, Paper, 1, Lambda42>(
            "W6 n1 paper shift",
            false,
            n,
            3.0,
            0.3,
            Paper::default(),
            0,
        );
        runf::<sphi::WendlandC6, Adjoint, 1, Lambda42>(
            "W6 n1 adjoint shift",
            false,
            n,
            3.0,
            0.3,
            Adjoint::default(),
            0,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "R9 n1 adjoint shift",
            false,
            n,
            3.0,
            0.3,
            Adjoint::default(),
            0,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "R9 n1 adjoint noshift",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            0,
        );
    }
    if which == "r9one" {
        let k: usize = a.get(4).map_or(1, |s| s.parse().unwrap());
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "n1 adjoint remesh h3",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
    }
    if which == "r9" {
        let k: usize = a.get(4).map_or(1, |s| s.parse().unwrap());
        runf::<sphi::Rational<9>, Paper, 0, Lambda42>(
            "textbook h3 remesh",
            true,
            n,
            3.0,
            0.0,
            Paper::default(),
            k,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "n1 adjoint remesh h3",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runf::<sphi::Rational<9>, Adjoint, 1, Lambda42>(
            "n1 adjoint remesh h4",
            false,
            n,
            4.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runf::<sphi::Rational<9>, Adjoint, 2, Lambda42>(
            "n2 adjoint remesh h4",
            false,
            n,
            4.0,
            0.0,
            Adjoint::default(),
            k,
        );
    }
    if which == "stress" {
        let k: usize = a.get(4).map_or(1, |s| s.parse().unwrap());
        runs::<Paper, 0, Lambda42>(
            "S textbook h3 remesh",
            true,
            n,
            3.0,
            0.0,
            Paper::default(),
            k,
        );
        runs::<Adjoint, 0, Lambda42>(
            "S n0 adjoint remesh",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runs::<Adjoint, 1, Lambda42>(
            "S n1 adjoint remesh",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runs::<Adjoint, 2, Lambda42>(
            "S n2 adjoint remesh",
            false,
            n,
            3.0,
            0.0,
            Adjoint::default(),
            k,
        );
        runs::<Adjoint, 3, Lambda42>(
            "S n3 adjoint remesh h4",
            false,
            n,
            4.0,
            0.0,
            Adjoint::default(),
            k,
        );
    }
    if which == "all" || which == "relax" {
        let r = Operators::<true, true, AdmRelaxation<f64>> {
            relaxation: AdmRelaxation { chi },
        };
        run::<Operators<true, true, AdmRelaxation<f64>>, 1>(
            "n1 adj+onW+relax",
            false,
            n,
            3.0,
            0.3,
            r,
        );
        run::<Operators<true, true, AdmRelaxation<f64>>, 3>(
            "n3 adj+onW+relax h4",
            false,
            n,
            4.0,
            0.3,
            r,
        );
    }
}
