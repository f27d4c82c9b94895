//! Does the ADM relaxation hold the double shear layer where the remeshing alone does not?
//! SPH-i n = 1 on G₉ (h/Δx 3, adjoint, symplectic), remeshed after every step with the
//! energy-bounded Λ₄,₂/M4 remeshing and the Shepard density, with the relaxation
//! −χ (I − S)² u of Stolz & Adams at several χ (`sphi::model::AdmRelaxation`). Prints a
//! markdown table (the runs of `docs/turbulence.md`'s last section):
//!
//! `cargo run --release --features studies --example shear_relaxation -- [N [t_end [χ…]]]`
//! (N = 64, t_end = 2 and χ = 0, 1, 4, 16, 64 by default). With `tgv` first, the same for the
//! 3D Taylor–Green vortex at Re 1600 (h/Δx 2, N = 16, t_end = 10 and χ = 0, 1, 4, 16 by default) against the
//! workshop's DNS: `-- tgv [N [t_end [χ…]]]`.

use sphi::Domain;
use sphi::model::{
    AdmRelaxation, AtWalls, Eos, Integrator, Lambda42, LaplacianViscosity, Lattice, M4, Model,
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

/// The physics of both flows: Laplacian viscosity only.
type Laminar<const D: usize> = Terms<LaplacianViscosity<f64>, NoDiffusion, NoBodyForce, NoShifting>;

/// One run's outcome: what `measure` gave at each output time reached, the end time, why it
/// stopped (if it did), the wall time.
struct Outcome<M> {
    at: Vec<M>,
    end: f64,
    why: Option<String>,
    wall: f64,
}

impl<M> Outcome<M> {
    fn end(&self) -> String {
        match &self.why {
            None => format!("t = {:.3}", self.end),
            Some(e) => format!("t = {:.3}: {e}", self.end),
        }
    }
}

/// SPH-i n = 1 on G₉ with the relaxation χ and Laplacian viscosity μ, remeshed after every step
/// (bounded, Shepard) onto the lattice of spacing `dx`, to `t_end`; `measure` at `times`.
#[allow(clippy::too_many_arguments)]
fn run<const D: usize, M>(
    hdx: f64,
    dx: f64,
    mu: f64,
    eos: Eos<f64>,
    domain: Domain<f64, D>,
    mut p: ModelParticles<f64, D>,
    chi: f64,
    times: &[f64],
    t_end: f64,
    measure: impl Fn(&Model<Rational<9>, D, 1, f64, Laminar<D>, Relaxed>, &ModelParticles<f64, D>) -> M,
) -> Outcome<M> {
    let terms = Terms::new(
        LaplacianViscosity { mu },
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    let params = Params {
        integrator: Integrator::Symplectic,
        ..Params::default()
    };
    let start = Instant::now();
    let scheme = Relaxed::with_relaxation(AdmRelaxation { chi });
    let mut model = Model::with_scheme(hdx * dx, eos, terms, scheme, params, domain, Par::rayon())
        .expect("the model");
    let lattice = Lattice::new(domain, dx).expect("the lattice");
    let (mut at, mut why, mut next) = (Vec::new(), None, 0);
    while model.time() < t_end * (1.0 - 1e-12) {
        let target = times.get(next).copied().unwrap_or(t_end).min(t_end);
        let step = model
            .dt(&p)
            .and_then(|dt| model.step(&mut p, dt.min(target - model.time())))
            .and_then(|()| {
                let density = NodeDensity::Shepard(eos);
                remesh_bounded::<Lambda42, M4, f64, D>(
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
            at.push(measure(&model, &p));
            next += 1;
        }
    }
    Outcome {
        at,
        end: model.time(),
        why,
        wall: start.elapsed().as_secs_f64(),
    }
}

/// The 3D vortex at `n`³ (h/Δx 2): K at t = 5, 8 and 10 against the workshop's DNS.
fn tgv(n: usize, t_end: f64, chis: &[f64]) {
    let scene = TaylorGreen3d::default();
    let domain = scene.domain().expect("the domain");
    let p = scene.particles(n).expect("the particles");
    let volume = (2.0 * std::f64::consts::PI).powi(3);
    let dx = 2.0 * std::f64::consts::PI / n as f64;
    let mu = scene.nu() * scene.rho0;
    println!("| χ | end | K(5) | K(8) | K(10) | wall s |");
    println!("|---|---|---|---|---|---|");
    let dns: Vec<String> = [1, 2, 4]
        .iter()
        .map(|&i| format!("{:.5}", TGV_RE1600[i][1]))
        .collect();
    println!("| DNS 512³ | | {} | |", dns.join(" | "));
    for &chi in chis {
        let o = run(
            2.0,
            dx,
            mu,
            scene.eos(),
            domain,
            p.clone(),
            chi,
            &[5.0, 8.0, 10.0],
            t_end,
            |m, p| m.diagnostics(p).expect("diagnostics").kinetic_energy / (scene.rho0 * volume),
        );
        let cells: Vec<String> = (0..3)
            .map(|i| o.at.get(i).map_or(String::new(), |k| format!("{k:.5}")))
            .collect();
        println!(
            "| {chi} | {} | {} | {:.0} |",
            o.end(),
            cells.join(" | "),
            o.wall
        );
    }
}

/// The shear layer at `n`² (h/Δx 3): K and Ω against the pseudo-spectral reference.
fn shear_layer(n: usize, t_end: f64, chis: &[f64]) {
    let scene = DoubleShearLayer::default();
    let p = scene.particles(n).expect("the particles");
    let mu = scene.nu() * scene.rho0;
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
    for &chi in chis {
        let o = run(
            3.0,
            1.0 / n as f64,
            mu,
            scene.eos(),
            scene.domain(),
            p.clone(),
            chi,
            &TIMES,
            t_end,
            |m, p| {
                let mut q = p.clone();
                let g = gradient::velocity_gradient(m, Par::rayon(), &mut q).expect("the gradient");
                let omega = sphi::scene::enstrophy(&q, &g).expect("the enstrophy");
                (
                    m.diagnostics(p).expect("diagnostics").kinetic_energy / scene.rho0,
                    omega,
                )
            },
        );
        println!(
            "| {chi} | {} | {} | {:.0} |",
            o.end(),
            cells(&o.at).join(" | "),
            o.wall
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let three = args.next_if(|a| a == "tgv").is_some();
    let n: usize = args
        .next()
        .map_or(if three { 16 } else { 64 }, |a| a.parse().expect("N"));
    let t_end: f64 = args.next().map_or(if three { 10.0 } else { 2.0 }, |a| {
        a.parse().expect("t_end")
    });
    let mut chis: Vec<f64> = args.map(|a| a.parse().expect("chi")).collect();
    if chis.is_empty() {
        chis = if three {
            vec![0.0, 1.0, 4.0, 16.0]
        } else {
            vec![0.0, 1.0, 4.0, 16.0, 64.0]
        };
    }
    if three {
        tgv(n, t_end, &chis);
    } else {
        shear_layer(n, t_end, &chis);
    }
}
