//! One full time step of the SPH-i model per scene, at about 10⁴ and 10⁵ particles.
//!
//! ```text
//! cargo bench --features rayon --bench steps
//! cargo run --release --example bench_table -- steps
//! ```
//!
//! Wendland C6 at h/Δx = 3 (the driver's SPH-i default) for n = 0 and n = 3 (its maximum), the
//! driver's physics per scene (Laplacian viscosity; shifting 0.3 for Taylor–Green and the
//! cavity, a body force for Poiseuille), one thread and rayon. Each iteration steps a copy of
//! the same, already cell-sorted state, so every sample measures the same work; throughput is
//! particles (fluid and wall), i.e. particle-steps per second.
//!
//! `tg-terms` isolates what a physical term costs: the Taylor–Green step inviscid without
//! shifting (nothing but pressure and continuity), with Laplacian viscosity, with the stress
//! form (velocity gradient and D(σ|φ)), with a zero body force that is switched on, with
//! shifting, and with the thermal diffusion of (4.7).

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector2;
use sphi::model::{
    BodyForce, Diffusion, FickianShifting, Inviscid, LaplacianViscosity, Model, ModelParticles,
    Newtonian, NoBodyForce, NoDiffusion, NoShifting, Params, Shifting, Terms, ThermalDiffusion,
    UniformBody, Viscosity,
};
use sphi::scene::{Cavity, Poiseuille, TaylorGreen};
use sphi::{Domain, Filter, Par, WendlandC6};
use std::time::Duration;

const HDX: f64 = 3.0;

fn pars() -> Vec<(&'static str, Par)> {
    #[allow(unused_mut)]
    let mut v = vec![("seq", Par::Seq)];
    #[cfg(feature = "rayon")]
    v.push(("par", Par::rayon()));
    v
}

/// A scene's particles, domain, equation of state and spacing.
struct Scene {
    name: &'static str,
    particles: ModelParticles<f64, 2>,
    domain: Domain<f64, 2>,
    eos: sphi::model::Eos<f64>,
    mu: f64,
    force: f64,
    dx: f64,
}

fn taylor_green(n: usize) -> Scene {
    let tg = TaylorGreen::default();
    Scene {
        name: "taylor-green",
        particles: tg.particles(n).unwrap(),
        domain: tg.domain(),
        eos: tg.eos(),
        mu: tg.nu() * tg.rho0,
        force: 0.0,
        dx: 1.0 / n as f64,
    }
}

fn layers() -> usize {
    Poiseuille::layers(HDX * WendlandC6::SUPPORT)
}

fn poiseuille(n: usize) -> Scene {
    let pf = Poiseuille::default();
    Scene {
        name: "poiseuille",
        particles: pf.particles(n, layers()).unwrap(),
        domain: pf.domain(n, layers()).unwrap(),
        eos: pf.eos(),
        mu: pf.nu * pf.rho0,
        force: pf.force,
        dx: pf.width / n as f64,
    }
}

fn cavity(n: usize) -> Scene {
    let cav = Cavity::default();
    Scene {
        name: "cavity",
        particles: cav.particles(n, layers()).unwrap(),
        domain: cav.domain(n, layers()).unwrap(),
        eos: cav.eos(),
        mu: cav.nu() * cav.rho0,
        force: 0.0,
        dx: 1.0 / n as f64,
    }
}

/// Benchmarks one step of `scene` with the given terms, as `group/id/par`.
fn step<const N: usize, V, H, B, S>(
    c: &mut Criterion,
    group: &str,
    id: &str,
    scene: &Scene,
    terms: Terms<V, H, B, S>,
) where
    V: Viscosity<f64>,
    H: Diffusion<f64>,
    B: BodyForce<f64, 2>,
    S: Shifting<f64>,
{
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(scene.particles.len() as u64));
    for (name, par) in pars() {
        let mut model = Model::<WendlandC6, 2, N, f64, V, H, B, S>::new(
            HDX * scene.dx,
            scene.eos,
            terms,
            Params::default(),
            scene.domain,
            par,
        )
        .unwrap();
        // One step first: the state is cell-sorted and the scratch is allocated.
        let mut p = scene.particles.clone();
        let dt = model.dt(&p);
        model.step(&mut p, dt).unwrap();
        g.bench_function(BenchmarkId::new(id, name), |b| {
            b.iter_batched_ref(
                || p.clone(),
                |q| model.step(q, dt).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

fn scenes(c: &mut Criterion, scene: &Scene, size: &str) {
    let g = format!("steps/{}/{size}", scene.name);
    let lap = LaplacianViscosity { mu: scene.mu };
    if scene.force != 0.0 {
        let terms = with(
            lap,
            UniformBody {
                b: Vector2::new(scene.force, 0.0),
            },
            NoShifting,
        );
        step::<0, _, _, _, _>(c, &g, "n0", scene, terms);
        step::<3, _, _, _, _>(c, &g, "n3", scene, terms);
    } else {
        let terms = with(lap, NoBodyForce, FickianShifting { coefficient: 0.3 });
        step::<0, _, _, _, _>(c, &g, "n0", scene, terms);
        step::<3, _, _, _, _>(c, &g, "n3", scene, terms);
    }
}

/// Terms with the given viscosity, body force and shifting, and no thermal diffusion.
fn with<V, B, S>(viscosity: V, body: B, shifting: S) -> Terms<V, NoDiffusion, B, S> {
    Terms {
        viscosity,
        diffusion: NoDiffusion,
        body,
        shifting,
    }
}

/// The cost of each physical term, Taylor–Green at n = 1.
fn terms(c: &mut Criterion, scene: &Scene, size: &str) {
    let g = format!("steps/tg-terms/{size}");
    let lap = LaplacianViscosity { mu: scene.mu };
    let zero = UniformBody {
        b: Vector2::zeros(),
    };
    let shift = FickianShifting { coefficient: 0.3 };
    let stress = Newtonian { mu: scene.mu };
    step::<1, _, _, _, _>(
        c,
        &g,
        "inviscid",
        scene,
        with(Inviscid, NoBodyForce, NoShifting),
    );
    step::<1, _, _, _, _>(
        c,
        &g,
        "laplacian",
        scene,
        with(lap, NoBodyForce, NoShifting),
    );
    step::<1, _, _, _, _>(
        c,
        &g,
        "stress",
        scene,
        with(stress, NoBodyForce, NoShifting),
    );
    step::<1, _, _, _, _>(c, &g, "laplacian+body", scene, with(lap, zero, NoShifting));
    step::<1, _, _, _, _>(
        c,
        &g,
        "laplacian+shifting",
        scene,
        with(lap, NoBodyForce, shift),
    );
    // δ = 0.3 as in docs/validation.md. This is the cost per step; the diffusion limit also
    // makes the steps about 3.4× shorter, which a per-step benchmark does not show.
    let thermal = ThermalDiffusion::from_delta(0.3, HDX * scene.dx, scene.eos.c0, 1.4);
    let terms = Terms {
        viscosity: lap,
        diffusion: thermal,
        body: NoBodyForce,
        shifting: NoShifting,
    };
    step::<1, _, _, _, _>(c, &g, "laplacian+diffusion", scene, terms);
}

fn all(c: &mut Criterion) {
    // about 10⁴ and 10⁵ particles, walls included
    for (size, tg, pf, cav) in [("1e4", 100, 128, 86), ("1e5", 316, 448, 302)] {
        let t = taylor_green(tg);
        scenes(c, &t, size);
        terms(c, &t, size);
        scenes(c, &poiseuille(pf), size);
        scenes(c, &cavity(cav), size);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(10);
    targets = all
}
criterion_main!(benches);
