//! Does the ADM relaxation hold the double shear layer where the remeshing alone does not?
//! SPH-i n = 1 on G₉ (h/Δx 3, adjoint, symplectic), remeshed after every step with the
//! energy-bounded Λ₄,₂/M4 remeshing and the Shepard density, with the relaxation
//! −χ (I − S)² u of Stolz & Adams at several χ (`sphi::model::AdmRelaxation`). Prints a
//! markdown table (the runs of `docs/turbulence.md`'s last section):
//!
//! `cargo run --release --features studies --example shear_relaxation -- [N [t_end [χ…]]]`
//! (N = 64, t_end = 2 and χ = 0, 1, 4, 16, 64 by default). With `tgv` first, the same for the
//! 3D Taylor–Green vortex at Re 1600 (h/Δx 2, N = 16, t_end = 10 by default) against the
//! workshop's DNS: `-- tgv [N [t_end [χ…]]]`.

use sphi::model::{
    AdmRelaxation, AtWalls, Integrator, Lambda42, LaplacianViscosity, Lattice, M4, Model,
    ModelParticles, NoBodyForce, NoDiffusion, NoShifting, NodeDensity, Operators, Params, Terms,
    remesh_bounded,
};
use sphi::scene::{DoubleShearLayer, TGV_RE1600, TaylorGreen3d};
use sphi::{Par, Rational};
use std::time::Instant;

#[path = "../drivers/src/gradient.rs"]
mod gradient;

/// The reference's kinetic energy and enstrophy (`docs/turbulence.md`, N = 256) at the output
/// times.
const TIMES: [f64; 4] = [0.5, 1.0, 1.5, 2.0];
const REFERENCE: [(f64, f64); 4] = [
    (0.43008965, 37.423203),
    (0.42649076, 34.190947),
    (0.42332242, 29.233578),
    (0.42057294, 26.100989),
];

type Relaxed = Operators<true, false, AdmRelaxation<f64>>;

/// (K, Ω) at each output time reached, the end time, why it stopped, the wall time.
fn run(n: usize, chi: f64, t_end: f64) -> (Vec<(f64, f64)>, f64, Option<String>, f64) {
    let scene = DoubleShearLayer::default();
    let h = 3.0 / n as f64;
    let terms = Terms::new(
        LaplacianViscosity {
            mu: scene.nu() * scene.rho0,
        },
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    let params = Params {
        integrator: Integrator::Symplectic,
        ..Params::default()
    };
    let start = Instant::now();
    let eos = scene.eos();
    let par = Par::rayon();
    let scheme = Relaxed::with_relaxation(AdmRelaxation { chi });
    let mut model = Model::<Rational<9>, 2, 1, f64, _, Relaxed>::with_scheme(
        h,
        eos,
        terms,
        scheme,
        params,
        scene.domain(),
        par,
    )
    .expect("the model");
    let lattice = Lattice::new(scene.domain(), 1.0 / n as f64).expect("the lattice");
    let mut p: ModelParticles<f64, 2> = scene.particles(n).expect("the particles");
    let mut energies = Vec::new();
    let mut why = None;
    let mut next = 0;
    while model.time() < t_end * (1.0 - 1e-12) {
        let target = TIMES.get(next).copied().unwrap_or(t_end).min(t_end);
        let step = model
            .dt(&p)
            .and_then(|dt| model.step(&mut p, dt.min(target - model.time())))
            .and_then(|()| {
                remesh_bounded::<Lambda42, M4, f64, 2>(
                    &mut p,
                    &lattice,
                    NodeDensity::Shepard(eos),
                    AtWalls::Renormalise,
                )
                .map(|_| ())
            });
        if let Err(e) = step {
            why = Some(e.to_string());
            break;
        }
        if next < TIMES.len() && model.time() >= TIMES[next] * (1.0 - 1e-12) {
            let d = model.diagnostics(&p).expect("diagnostics");
            let mut q = p.clone();
            let g = gradient::velocity_gradient(&model, par, &mut q).expect("the gradient");
            let omega = sphi::scene::enstrophy(&q, &g).expect("the enstrophy");
            energies.push((d.kinetic_energy / scene.rho0, omega));
            next += 1;
        }
    }
    (energies, model.time(), why, start.elapsed().as_secs_f64())
}

/// The 3D vortex: K at t = 5, 8, 10 (of those reached), the end time, why it stopped, the wall
/// time.
fn run_tgv(n: usize, chi: f64, t_end: f64) -> (Vec<f64>, f64, Option<String>, f64) {
    let scene = TaylorGreen3d::default();
    let domain = scene.domain().expect("the domain");
    let dx = 2.0 * std::f64::consts::PI / n as f64;
    let terms = Terms::new(
        LaplacianViscosity {
            mu: scene.nu() * scene.rho0,
        },
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    let params = Params {
        integrator: Integrator::Symplectic,
        ..Params::default()
    };
    let start = Instant::now();
    let eos = scene.eos();
    let scheme = Relaxed::with_relaxation(AdmRelaxation { chi });
    let mut model = Model::<Rational<9>, 3, 1, f64, _, Relaxed>::with_scheme(
        2.0 * dx,
        eos,
        terms,
        scheme,
        params,
        domain,
        Par::rayon(),
    )
    .expect("the model");
    let lattice = Lattice::new(domain, dx).expect("the lattice");
    let mut p = scene.particles(n).expect("the particles");
    let volume = (2.0 * std::f64::consts::PI).powi(3);
    let times = [5.0, 8.0, 10.0];
    let (mut energies, mut why, mut next) = (Vec::new(), None, 0);
    while model.time() < t_end * (1.0 - 1e-12) {
        let target = times.get(next).copied().unwrap_or(t_end).min(t_end);
        let step = model
            .dt(&p)
            .and_then(|dt| model.step(&mut p, dt.min(target - model.time())))
            .and_then(|()| {
                let density = NodeDensity::Shepard(eos);
                remesh_bounded::<Lambda42, M4, f64, 3>(
                    &mut p,
                    &lattice,
                    density,
                    AtWalls::Renormalise,
                )
                .map(|_| ())
            });
        if let Err(e) = step {
            why = Some(e.to_string());
            break;
        }
        if next < times.len() && model.time() >= times[next] * (1.0 - 1e-12) {
            let d = model.diagnostics(&p).expect("diagnostics");
            energies.push(d.kinetic_energy / (scene.rho0 * volume));
            next += 1;
        }
    }
    (energies, model.time(), why, start.elapsed().as_secs_f64())
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    if args.peek().is_some_and(|a| a == "tgv") {
        args.next();
        let n: usize = args.next().map_or(16, |a| a.parse().expect("N"));
        let t_end: f64 = args.next().map_or(10.0, |a| a.parse().expect("t_end"));
        let mut chis: Vec<f64> = args.map(|a| a.parse().expect("chi")).collect();
        if chis.is_empty() {
            chis = vec![0.0, 16.0];
        }
        println!("| χ | end | K(5) | K(8) | K(10) | wall s |");
        println!("|---|---|---|---|---|---|");
        let dns: Vec<String> = [1, 2, 4]
            .iter()
            .map(|&i| format!("{:.5}", TGV_RE1600[i][1]))
            .collect();
        println!("| DNS 512³ | | {} | |", dns.join(" | "));
        for chi in chis {
            let (k, end, why, wall) = run_tgv(n, chi, t_end);
            let end = match why {
                None => format!("t = {end:.3}"),
                Some(e) => format!("t = {end:.3}: {e}"),
            };
            let cells: Vec<String> = (0..3)
                .map(|i| k.get(i).map_or(String::new(), |k| format!("{k:.5}")))
                .collect();
            println!("| {chi} | {end} | {} | {wall:.0} |", cells.join(" | "));
        }
        return;
    }
    let n: usize = args.next().map_or(64, |a| a.parse().expect("N"));
    let t_end: f64 = args.next().map_or(2.0, |a| a.parse().expect("t_end"));
    let mut chis: Vec<f64> = args.map(|a| a.parse().expect("chi")).collect();
    if chis.is_empty() {
        chis = vec![0.0, 1.0, 4.0, 16.0, 64.0];
    }
    println!("| χ | end | K(0.5) | K(1) | K(1.5) | K(2) | Ω(1) | Ω(2) | wall s |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let cells = |k: &[(f64, f64)]| -> Vec<String> {
        let mut c: Vec<String> = (0..TIMES.len())
            .map(|i| k.get(i).map_or(String::new(), |k| format!("{:.5}", k.0)))
            .collect();
        for i in [1, 3] {
            c.push(k.get(i).map_or(String::new(), |k| format!("{:.2}", k.1)));
        }
        c
    };
    println!(
        "| reference | t = 2 | {} | |",
        cells(&REFERENCE).join(" | ")
    );
    for chi in chis {
        let (k, end, why, wall) = run(n, chi, t_end);
        let end = match why {
            None => format!("t = {end:.3}"),
            Some(e) => format!("t = {end:.3}: {e}"),
        };
        println!("| {chi} | {end} | {} | {wall:.0} |", cells(&k).join(" | "));
    }
}
