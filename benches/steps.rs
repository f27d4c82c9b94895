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
//! one of two states one step apart, in turn, so that every sample measures the same work,
//! neighbour rebuilds included; throughput is particles (fluid and wall), i.e. particle-steps
//! per second.
//!
//! `taylor-green-3d` is the 3D driver's step at 22³ (≈ 10⁴ particles): textbook SPH at its
//! defaults (Wendland C6, h/Δx 1.5, midpoint), textbook SPH at SPH-i's G₉ and h/Δx 3, and SPH-i
//! n = 1 (adjoint, symplectic).
//!
//! `tg-terms` isolates what a physical term costs: the Taylor–Green step inviscid without
//! shifting (nothing but pressure and continuity), with Laplacian viscosity, with the stress
//! form (velocity gradient and D(σ|φ)), with a zero body force that is switched on, with
//! shifting, and with the thermal diffusion of (4.7).

use criterion::measurement::WallTime;
use criterion::{
    BatchSize, BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use nalgebra::Vector2;
use sphi::model::Diffusion as _;
use sphi::model::{
    Adjoint, FickianShifting, Integrator, Inviscid, LaplacianViscosity, Model, Newtonian,
    NoBodyForce, NoDiffusion, NoShifting, NoTensileTreatment, Paper, Params, Physics, Scheme,
    Terms, ThermalDiffusion, UniformBody,
};
use sphi::scene::{Cavity, Poiseuille, Scene, Setup, TaylorGreen, TaylorGreen3d, wall_layers};
use sphi::{Filter, Par, Rational, WendlandC6};
use std::time::Duration;

const HDX: f64 = 3.0;

fn pars() -> Vec<(&'static str, Par)> {
    #[allow(unused_mut)]
    let mut v = vec![("seq", Par::Seq)];
    #[cfg(feature = "rayon")]
    v.push(("par", Par::rayon()));
    v
}

/// A scene's set-up at resolution `n`, with the wall layers of Wendland C6 at h/Δx = 3.
fn setup(scene: &dyn Scene, n: usize) -> Setup {
    scene
        .setup(n, wall_layers(HDX * WendlandC6::SUPPORT).unwrap())
        .unwrap()
}

/// The states after one and after two steps from `p` (cell-sorted, scratch allocated).
fn two_states<Q: Clone>(p: &mut Q, mut step: impl FnMut(&mut Q)) -> [Q; 2] {
    step(p);
    let mut q = p.clone();
    step(&mut q);
    [p.clone(), q]
}

/// Benchmarks `step` on copies of the two `states` in turn: every iteration then starts from
/// positions the model's Verlet list was not built at and rebuilds it, as a run that is not
/// remeshed does (a remeshed run, back on its lattice every step, keeps the list; the driver's
/// instruction counts in `docs/bench-steps.md` include that saving).
fn bench_alternating<Q: Clone>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    states: [Q; 2],
    mut step: impl FnMut(&mut Q),
) {
    let mut k = 0;
    g.bench_function(id, |b| {
        b.iter_batched_ref(
            || {
                k ^= 1;
                states[k].clone()
            },
            &mut step,
            BatchSize::LargeInput,
        )
    });
}

/// Benchmarks one step of `scene` with the given physics, as `group/id/par`.
fn step<const N: usize, P: Physics<f64, 2>>(
    c: &mut Criterion,
    group: &str,
    id: &str,
    scene: &Setup,
    physics: P,
) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(scene.particles.len() as u64));
    for (name, par) in pars() {
        let mut model = Model::<WendlandC6, 2, N, f64, P>::new(
            HDX * scene.dx,
            scene.eos,
            physics,
            Params::default(),
            scene.domain,
            par,
        )
        .unwrap();
        let mut p = scene.particles.clone();
        let dt = model.dt(&p).unwrap();
        let states = two_states(&mut p, |q| model.step(q, dt).unwrap());
        bench_alternating(&mut g, BenchmarkId::new(id, name), states, |q| {
            model.step(q, dt).unwrap()
        });
    }
    g.finish();
}

fn scenes(c: &mut Criterion, scene: &dyn Scene, n: usize, size: &str) {
    let g = format!("steps/{}/{size}", scene.info().name);
    let s = setup(scene, n);
    let lap = LaplacianViscosity { mu: s.mu };
    if s.body != Vector2::zeros() {
        let terms = with(lap, UniformBody { b: s.body }, NoShifting);
        step::<0, _>(c, &g, "n0", &s, terms);
        step::<3, _>(c, &g, "n3", &s, terms);
    } else {
        let terms = with(lap, NoBodyForce, FickianShifting { coefficient: 0.3 });
        step::<0, _>(c, &g, "n0", &s, terms);
        step::<3, _>(c, &g, "n3", &s, terms);
    }
}

/// Terms with the given viscosity, body force and shifting, and no thermal diffusion.
fn with<V, B, S>(viscosity: V, body: B, shifting: S) -> Terms<V, NoDiffusion, B, S> {
    Terms {
        viscosity,
        diffusion: NoDiffusion,
        body,
        shifting,
        tensile: NoTensileTreatment,
    }
}

/// The cost of each physical term, Taylor–Green at n = 1.
fn terms(c: &mut Criterion, scene: &Setup, size: &str) {
    let g = format!("steps/tg-terms/{size}");
    let lap = LaplacianViscosity { mu: scene.mu };
    let zero = UniformBody {
        b: Vector2::zeros(),
    };
    let shift = FickianShifting { coefficient: 0.3 };
    let stress = Newtonian { mu: scene.mu };
    step::<1, _>(
        c,
        &g,
        "inviscid",
        scene,
        with(Inviscid, NoBodyForce, NoShifting),
    );
    step::<1, _>(
        c,
        &g,
        "laplacian",
        scene,
        with(lap, NoBodyForce, NoShifting),
    );
    step::<1, _>(
        c,
        &g,
        "stress",
        scene,
        with(stress, NoBodyForce, NoShifting),
    );
    step::<1, _>(c, &g, "laplacian+body", scene, with(lap, zero, NoShifting));
    step::<1, _>(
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
        tensile: NoTensileTreatment,
    };
    step::<1, _>(c, &g, "laplacian+diffusion", scene, terms);
}

/// One 3D Taylor–Green step (`TaylorGreen3d`, Re 1600, `side`³ particles) of filter `F` at order
/// `N` and `hdx`, with the Laplacian viscosity and the scheme, integrator and FIT switch of
/// `params` (remeshing, which the driver adds, is not part of the step).
fn step3d<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    c: &mut Criterion,
    group: &str,
    id: &str,
    side: usize,
    hdx: f64,
    params: Params<f64>,
) {
    let scene = TaylorGreen3d::default();
    let s = scene.setup(side).unwrap();
    let physics = with(LaplacianViscosity { mu: s.mu }, NoBodyForce, NoShifting);
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(s.particles.len() as u64));
    for (name, par) in pars() {
        let mut model =
            Model::<F, 3, N, f64, _, S>::new(hdx * s.dx, s.eos, physics, params, s.domain, par)
                .unwrap();
        let mut p = s.particles.clone();
        let dt = model.dt(&p).unwrap();
        let states = two_states(&mut p, |q| model.step(q, dt).unwrap());
        bench_alternating(&mut g, BenchmarkId::new(id, name), states, |q| {
            model.step(q, dt).unwrap()
        });
    }
    g.finish();
}

/// The 3D driver's two defaults and textbook SPH at SPH-i's filter and h/Δx, at 22³ ≈ 10⁴.
fn taylor_green_3d(c: &mut Criterion) {
    let g = "steps/taylor-green-3d/1e4";
    let textbook = Params {
        textbook: true,
        integrator: Integrator::Midpoint,
        ..Params::default()
    };
    let sph_i = Params {
        integrator: Integrator::Symplectic,
        ..Params::default()
    };
    step3d::<WendlandC6, 0, Paper>(c, g, "textbook-c6-hdx1.5", 22, 1.5, textbook);
    step3d::<Rational<9>, 0, Paper>(c, g, "textbook-g9-hdx3", 22, 3.0, textbook);
    step3d::<Rational<9>, 1, Adjoint>(c, g, "sph-i-g9-n1-hdx3", 22, 3.0, sph_i);
}

fn all(c: &mut Criterion) {
    taylor_green_3d(c);
    // about 10⁴ and 10⁵ particles, walls included
    for (size, tg, pf, cav) in [("1e4", 100, 128, 86), ("1e5", 316, 448, 302)] {
        let tgv = TaylorGreen::default();
        scenes(c, &tgv, tg, size);
        terms(c, &setup(&tgv, tg), size);
        scenes(c, &Poiseuille::default(), pf, size);
        scenes(c, &Cavity::default(), cav, size);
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
