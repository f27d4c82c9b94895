//! The computation the device runs and the host repeats: every result goes to a [`Sink`] under
//! a label, as the bits of an `f32`.

use nalgebra::Vector2;
use sphi::model::{
    Adjoint, Eos, FickianShifting, Integrator, Lambda42, LaplacianViscosity, Lattice, Model,
    ModelParticles, Paper, Params, Physics, Scheme, ShiftedViscous, Terms, Viscous, remesh,
};
use sphi::ops::{FluidOutputs, LaplacianInputs};
use sphi::particles::{Capacity, Fixed, ModelStore};
use sphi::{
    Adf, CellList, Domain, Error, Filter, FitForm, Neighbours, Par, Particles, Rational, Sph,
    WendlandC6,
};

/// Lattice points per axis: 16 × 16 = 256 particles.
pub const SIDE: usize = 16;
/// Particles.
pub const COUNT: usize = SIDE * SIDE;
/// Time steps of each model run.
pub const STEPS: usize = 4;

/// The stores of the model runs: per-particle columns of one entry more than particles (the
/// Verlet list's row offsets), the cell grid, and the Verlet list's candidates (G₉ at h/Δx 3
/// has about 137 per particle; Wendland C6 at 1.5, 35).
pub type SphIStore = Capacity<{ COUNT + 1 }, 64, { 40 * 1024 }>;
/// The textbook baseline's stores.
pub type TextbookStore = Capacity<{ COUNT + 1 }, 64, { 12 * 1024 }>;

/// A model's particle set and equation of state.
type Vortex<M> = (
    ModelParticles<f32, 2, <M as ModelStore>::Particles>,
    Eos<f32>,
);

/// The driver's Taylor–Green vortex (Re 100, U = 1, Ma 0.1) on the 16 × 16 lattice, in f32.
fn vortex<M: ModelStore>() -> Result<Vortex<M>, Error> {
    let eos = Eos::new(1.0f32, 10.0, 0.0)?;
    let mut p = ModelParticles::<f32, 2, M::Particles>::default();
    let dx = 1.0 / SIDE as f32;
    let tau = 2.0 * core::f32::consts::PI;
    for k in 0..COUNT {
        let x = Vector2::new((k % SIDE) as f32 + 0.5, (k / SIDE) as f32 + 0.5) * dx;
        let (s, c) = (libm::sinf(tau * x.x), libm::cosf(tau * x.x));
        let (sy, cy) = (libm::sinf(tau * x.y), libm::cosf(tau * x.y));
        let u = Vector2::new(s * cy, -c * sy);
        let pr = 0.25 * (libm::cosf(2.0 * tau * x.x) + libm::cosf(2.0 * tau * x.y));
        let rho = eos.density(pr);
        p.push(x, u, rho * dx * dx, rho, pr)?;
    }
    Ok((p, eos))
}

/// A model run's configuration: h/Δx, physics, parameters, remeshed every step or not.
struct Run<P> {
    hdx: f32,
    physics: P,
    params: Params<f32>,
    remeshed: bool,
}

/// `STEPS` steps of the vortex with the model's own time step; every particle's x, u, ρ, p
/// after each step under `name`, the ticks of the steps (remeshing included) as a note. Not
/// inlined: each run's model and stores then live in a frame of their own, one at a time.
#[inline(never)]
fn steps<F, const N: usize, P, S, M>(
    sink: &mut impl Sink,
    clock: &mut impl Clock,
    name: &str,
    cfg: Run<P>,
) -> Result<(), Error>
where
    F: Filter,
    P: Physics<f32, 2>,
    S: Scheme<f32> + Default,
    M: ModelStore,
{
    let dx = 1.0 / SIDE as f32;
    let (mut p, eos) = vortex::<M>()?;
    let domain = Domain::unit_periodic();
    let mut model = Model::<F, 2, N, f32, P, S, M>::new(
        cfg.hdx * dx,
        eos,
        cfg.physics,
        cfg.params,
        domain,
        Par::Seq,
    )?;
    let lattice = Lattice::new(domain, dx)?;
    let mut ticks = 0;
    for step in 0..STEPS {
        let t0 = clock.now();
        let dt = model.dt(&p)?;
        model.step(&mut p, dt)?;
        if cfg.remeshed {
            remesh::<Lambda42, f32, 2>(&mut p, &lattice)?;
        }
        ticks += clock.now() - t0;
        for i in 0..p.len() {
            let k = 6 * (step * COUNT + i);
            let (x, u) = (p.x()[i], p.u()[i]);
            for (o, v) in [x.x, x.y, u.x, u.y, p.rho()[i], p.p()[i]]
                .into_iter()
                .enumerate()
            {
                sink.value(name, k + o, v);
            }
        }
    }
    sink.note(
        name,
        format_args!("ticks {ticks} slots {}", model.neighbour_slots()),
    );
    Ok(())
}

/// The model on the device: the driver's default SPH-i (G₉ n = 1 at h/Δx 3, adjoint,
/// symplectic, remeshed with Λ₄,₂ every step) and its textbook baseline (Wendland C6 at h/Δx
/// 1.5, midpoint, Fickian shifting 0.3), then a capacity too small for the run, refused.
pub fn models(sink: &mut impl Sink, clock: &mut impl Clock) -> Result<(), Error> {
    let nu = 0.01f32;
    let viscous: Viscous<f32> = Terms::new(
        LaplacianViscosity { mu: nu },
        Default::default(),
        Default::default(),
        Default::default(),
    );
    let sph_i = Run {
        hdx: 3.0,
        physics: viscous,
        params: Params {
            integrator: Integrator::Symplectic,
            ..Params::default()
        },
        remeshed: true,
    };
    steps::<Rational<9>, 1, _, Adjoint, SphIStore>(sink, clock, "model_sphi", sph_i)?;
    let shifted: ShiftedViscous<f32> = Terms::new(
        LaplacianViscosity { mu: nu },
        Default::default(),
        Default::default(),
        FickianShifting { coefficient: 0.3 },
    );
    let textbook = Run {
        hdx: 1.5,
        physics: shifted,
        params: Params::textbook(),
        remeshed: false,
    };
    steps::<WendlandC6, 0, _, Paper, TextbookStore>(sink, clock, "model_textbook", textbook)?;
    // A wider support than its slots were sized for (h/Δx 3.5: about 186 candidates per
    // particle): a typed refusal, not a panic. The same model type as the run above, so that
    // it costs no build time.
    let refused = Run {
        hdx: 3.5,
        physics: viscous,
        params: Params::default(),
        remeshed: false,
    };
    match steps::<Rational<9>, 1, _, Adjoint, SphIStore>(sink, clock, "unused", refused) {
        Err(e) => sink.note("refused", format_args!("{e}")),
        Ok(()) => sink.note(
            "refused",
            format_args!("nothing (a bug: the slots were too few)"),
        ),
    }
    refusals(sink, shifted)
}

/// A step far above the stable limit, and a state with a non-finite velocity: refused.
#[inline(never)]
fn refusals(sink: &mut impl Sink, shifted: ShiftedViscous<f32>) -> Result<(), Error> {
    let (mut p, eos) = vortex::<TextbookStore>()?;
    let mut model = Model::<WendlandC6, 2, 0, f32, _, Paper, TextbookStore>::new(
        1.5 / SIDE as f32,
        eos,
        shifted,
        Params::textbook(),
        Domain::unit_periodic(),
        Par::Seq,
    )?;
    let dt = model.dt(&p)?;
    let too_long = model.step(&mut p, 100.0 * dt);
    p.columns_mut().u[3].x = f32::NAN;
    let non_finite = model.step(&mut p, dt);
    for outcome in [too_long, non_finite] {
        match outcome {
            Err(e) => sink.note("refused", format_args!("{e}")),
            Ok(()) => sink.note("refused", format_args!("nothing (a bug: a step ran)")),
        }
    }
    Ok(())
}

/// Where the results go.
pub trait Sink {
    /// One result: `label`, index `i` within it, value `v`.
    fn value(&mut self, label: &str, i: usize, v: f32);
    /// A message (an expected error, a measurement).
    fn note(&mut self, key: &str, text: core::fmt::Arguments<'_>);
}

/// A timer for the operator passes (the device's SysTick; nothing on the host).
pub trait Clock {
    /// A monotone tick count.
    fn now(&mut self) -> u64;
}

/// The probe radii q of the kernel values.
const Q: [f32; 6] = [0.0, 0.3, 0.7, 1.1, 1.6, 1.95];

fn kernels<F: Filter, const N: usize>(sink: &mut impl Sink, name: &str) -> Result<(), Error> {
    let k = Adf::<F, 2, N>::scaled(0.2f32)?;
    for (i, q) in Q.iter().enumerate() {
        sink.value(name, 3 * i, Adf::<F, 2, N>::phi(*q));
        let g = k.gradient(&Vector2::new(0.2 * q * 0.6, 0.2 * q * 0.8));
        sink.value(name, 3 * i + 1, g.x);
        sink.value(name, 3 * i + 2, g.y);
    }
    Ok(())
}

/// Runs everything; the labels are fixed, so the host can compare line by line.
pub fn run(sink: &mut impl Sink, clock: &mut impl Clock) -> Result<(), Error> {
    // φ_n and ∇φ_n: Wendland C6 n = 0..3, the rational filter G₉ n = 0..4.
    kernels::<WendlandC6, 0>(sink, "phi_w6_0")?;
    kernels::<WendlandC6, 1>(sink, "phi_w6_1")?;
    kernels::<WendlandC6, 2>(sink, "phi_w6_2")?;
    kernels::<WendlandC6, 3>(sink, "phi_w6_3")?;
    kernels::<Rational<9>, 0>(sink, "phi_g9_0")?;
    kernels::<Rational<9>, 2>(sink, "phi_g9_2")?;
    kernels::<Rational<9>, 4>(sink, "phi_g9_4")?;

    // A periodic 16 × 16 lattice with smooth fields, in fixed-capacity storage.
    let mut p = Particles::<f32, 2, Fixed<COUNT>>::default();
    let dx = 1.0 / SIDE as f32;
    let tau = 2.0 * core::f32::consts::PI;
    for k in 0..COUNT {
        let x = Vector2::new((k % SIDE) as f32 + 0.5, (k / SIDE) as f32 + 0.5) * dx;
        let (s, c) = (libm::sinf(tau * x.x), libm::cosf(tau * x.y));
        let u = Vector2::new(s * c, -c * s * 0.5);
        p.push(x, u, dx * dx * (1.0 + 0.05 * s), 1.0 + 0.05 * s, s * c)?;
    }
    let sph = Sph::<WendlandC6, 2, 1, f32>::new(3.0 * dx)?;
    let mut cells = CellList::<f32, 2, Fixed<COUNT>, Fixed<64>>::default();
    cells.rebuild(&mut p, &Domain::unit_periodic(), sph.radius())?;
    let mut pairs = 0usize;
    for i in 0..COUNT {
        cells.for_each(p.x(), i, |_, _, _| pairs += 1)?;
    }
    sink.note("pairs", format_args!("{pairs}"));

    // FIT, DIT, D(u|φ), G(p|φ), L(κ, p|φ).
    let (mut rf, mut pf, mut uf) = ([0.0f32; COUNT], [0.0f32; COUNT], [Vector2::zeros(); COUNT]);
    let t0 = clock.now();
    sph.fit(
        Par::Seq,
        &cells,
        FitForm::Direct,
        &p.fields(),
        FluidOutputs {
            rho: &mut rf,
            p: &mut pf,
            u: &mut uf,
        },
    )?;
    let t1 = clock.now();
    let mut back = [0.0f32; COUNT];
    sph.dit(Par::Seq, &cells, p.x(), p.vol(), &pf, &mut back)?;
    let f = sphi::Fields {
        rho_f: &rf,
        p_f: &pf,
        u_f: &uf,
        ..p.fields()
    };
    let mut div = [0.0f32; COUNT];
    sph.divergence(Par::Seq, &cells, &f, &mut div)?;
    let t2 = clock.now();
    let mut grad = [Vector2::zeros(); COUNT];
    sph.gradient(Par::Seq, &cells, &f, &mut grad)?;
    let t3 = clock.now();
    let kappa = [1.0f32; COUNT];
    let l = LaplacianInputs {
        kappa: &kappa,
        kappa_f: &kappa,
        p: p.p(),
        p_f: &pf,
    };
    let mut lap = [0.0f32; COUNT];
    sph.laplacian(Par::Seq, &cells, p.x(), p.vol(), &l, &mut lap)?;
    sink.note("ticks_fit", format_args!("{}", t1 - t0));
    sink.note("ticks_gradient", format_args!("{}", t3 - t2));
    for i in 0..COUNT {
        sink.value("fit_rho", i, rf[i]);
        sink.value("fit_p", i, pf[i]);
        sink.value("fit_u", 2 * i, uf[i].x);
        sink.value("fit_u", 2 * i + 1, uf[i].y);
        sink.value("dit_p", i, back[i]);
        sink.value("div_u", i, div[i]);
        sink.value("grad_p", 2 * i, grad[i].x);
        sink.value("grad_p", 2 * i + 1, grad[i].y);
        sink.value("lap_p", i, lap[i]);
    }

    // Refusals on the device are typed errors with their messages, not panics.
    match Sph::<WendlandC6, 2, 1, f32>::new(-1.0) {
        Err(e) => sink.note("refused", format_args!("{e}")),
        Ok(_) => sink.note(
            "refused",
            format_args!("nothing (a bug: h = -1 was accepted)"),
        ),
    }
    let full = p.push(Vector2::new(0.5, 0.5), Vector2::zeros(), 1.0, 1.0, 0.0);
    match full {
        Err(e) => sink.note("refused", format_args!("{e}")),
        Ok(_) => sink.note(
            "refused",
            format_args!("nothing (a bug: particle 257 was stored)"),
        ),
    }
    models(sink, clock)
}
