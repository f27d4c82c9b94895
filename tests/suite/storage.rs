//! The model over fixed-capacity storage (`Capacity`, what a device without an allocator runs):
//! the same runs as over growable storage, particle for particle and bit for bit, and typed
//! refusals that leave the state alone where a capacity is too small.

use sphi::error::Storage;
use sphi::model::{
    Adjoint, FickianShifting, Integrator, Lambda42, LaplacianViscosity, Lattice, Model,
    ModelParticles, Paper, Params, Physics, Scheme, ShiftedViscous, Terms, Viscous, remesh,
};
use sphi::particles::{Capacity, Heap, ModelStore, Store};
use sphi::scene::TaylorGreen;
use sphi::{Error, Filter, Par, Rational, WendlandC6};

/// 16 × 16 particles, as on the device.
const SIDE: usize = 16;
const COUNT: usize = SIDE * SIDE;
/// Room for the SPH-i run's candidates (G₉ at h/Δx 3: 35,072), checked against the growable
/// run; not for those at h/Δx 3.5.
const SLOTS: usize = 40 * 1024;
/// One entry more than particles per column: the Verlet list's row offsets.
type Fits = Capacity<{ COUNT + 1 }, 64, SLOTS>;

/// The model's state, particle by particle in its order: x, u, ρ, p as bits.
type State = Vec<[u64; 6]>;

fn state<S: Store>(p: &ModelParticles<f64, 2, S>) -> State {
    (0..p.len())
        .map(|i| {
            let (x, u) = (p.x()[i], p.u()[i]);
            [x.x, x.y, u.x, u.y, p.rho()[i], p.p()[i]].map(f64::to_bits)
        })
        .collect()
}

/// The Taylor–Green vortex's particles in the store `S`.
fn particles<S: Store>() -> ModelParticles<f64, 2, S> {
    let heap = TaylorGreen::default().particles(SIDE).unwrap();
    let mut p = ModelParticles::<f64, 2, S>::default();
    for i in 0..heap.len() {
        let (x, u, m) = (heap.x()[i], heap.u()[i], heap.m()[i]);
        p.push_with(x, u, m, heap.rho()[i], heap.p()[i], heap.extra()[i])
            .unwrap();
    }
    p
}

/// A run's configuration: smoothing length over Δx, physics, parameters, remeshing.
struct Run<P> {
    hdx: f64,
    physics: P,
    params: Params<f64>,
    remeshed: bool,
}

/// `steps` steps of the vortex with the model's own time step, the state after each, and the
/// Verlet list's candidate count.
fn run<F: Filter, const N: usize, P, S, M>(
    cfg: &Run<P>,
    steps: usize,
) -> Result<(Vec<State>, usize), Error>
where
    P: Physics<f64, 2> + Copy,
    S: Scheme<f64> + Default,
    M: ModelStore,
{
    let tg = TaylorGreen::default();
    let dx = 1.0 / SIDE as f64;
    let mut model = Model::<F, 2, N, f64, P, S, M>::new(
        cfg.hdx * dx,
        tg.eos(),
        cfg.physics,
        cfg.params,
        tg.domain(),
        Par::Seq,
    )?;
    let lattice = Lattice::new(tg.domain(), dx)?;
    let mut p = particles::<M::Particles>();
    let mut states = Vec::new();
    for _ in 0..steps {
        let dt = model.dt(&p)?;
        model.step(&mut p, dt)?;
        if cfg.remeshed {
            remesh::<Lambda42, f64, 2>(&mut p, &lattice)?;
        }
        states.push(state(&p));
    }
    Ok((states, model.neighbour_slots()))
}

/// Runs `f` on a thread with room for fixed-capacity models on its stack.
fn on_big_stack<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(256 << 20)
            .spawn_scoped(s, f)
            .unwrap()
            .join()
            .unwrap()
    })
}

fn viscous() -> Viscous<f64> {
    Terms::new(
        LaplacianViscosity {
            mu: TaylorGreen::default().nu(),
        },
        Default::default(),
        Default::default(),
        Default::default(),
    )
}

/// The driver's default SPH-i: G₉ n = 1 at h/Δx 3, adjoint, symplectic, remeshed every step.
fn sph_i() -> Run<Viscous<f64>> {
    Run {
        hdx: 3.0,
        physics: viscous(),
        params: Params {
            integrator: Integrator::Symplectic,
            ..Params::default()
        },
        remeshed: true,
    }
}

/// The driver's textbook baseline: Wendland C6 at h/Δx 1.5, midpoint, shifted, not remeshed.
fn textbook() -> Run<ShiftedViscous<f64>> {
    Run {
        hdx: 1.5,
        physics: Terms::new(
            LaplacianViscosity {
                mu: TaylorGreen::default().nu(),
            },
            Default::default(),
            Default::default(),
            FickianShifting { coefficient: 0.3 },
        ),
        params: Params::textbook(),
        remeshed: false,
    }
}

#[test]
fn a_model_over_fixed_storage_steps_as_the_growable_one_does_bit_for_bit() {
    on_big_stack(|| {
        let steps = 8;
        let (heap, slots) = run::<Rational<9>, 1, _, Adjoint, Heap>(&sph_i(), steps).unwrap();
        let (fixed, fixed_slots) =
            run::<Rational<9>, 1, _, Adjoint, Fits>(&sph_i(), steps).unwrap();
        assert!(slots <= SLOTS, "{slots} candidates");
        assert_eq!(fixed_slots, slots);
        for (k, (a, b)) in heap.iter().zip(&fixed).enumerate() {
            assert!(a == b, "SPH-i: step {} differs", k + 1);
        }
        let (heap, _) = run::<WendlandC6, 0, _, Paper, Heap>(&textbook(), steps).unwrap();
        let (fixed, _) = run::<WendlandC6, 0, _, Paper, Fits>(&textbook(), steps).unwrap();
        for (k, (a, b)) in heap.iter().zip(&fixed).enumerate() {
            assert!(a == b, "textbook: step {} differs", k + 1);
        }
        // The runs moved: a comparison of unchanged states would prove nothing.
        assert_ne!(heap[0], heap[steps - 1]);
    });
}

/// The first step of SPH-i over the run's stores at h/Δx `hdx`: its error and whether the
/// particles kept their state (as a set: the cell list sorts them before a later refusal). The
/// same model type as the run: a capacity is exceeded by the support, not by another type.
fn first_step(hdx: f64) -> (Error, bool) {
    type M = Fits;
    let tg = TaylorGreen::default();
    let dx = 1.0 / SIDE as f64;
    let cfg = sph_i();
    let mut model = Model::<Rational<9>, 2, 1, f64, Viscous<f64>, Adjoint, M>::new(
        hdx * dx,
        tg.eos(),
        cfg.physics,
        cfg.params,
        tg.domain(),
        Par::Seq,
    )
    .unwrap();
    let mut p = particles::<<M as ModelStore>::Particles>();
    let sorted = |p: &ModelParticles<f64, 2, <M as ModelStore>::Particles>| {
        let mut s = state(p);
        s.sort_unstable();
        s
    };
    let before = sorted(&p);
    let dt = model.dt(&p).unwrap();
    let e = model.step(&mut p, dt).unwrap_err();
    (e, sorted(&p) == before)
}

#[test]
fn capacities_too_small_for_the_run_are_refused_by_name_and_leave_the_state() {
    on_big_stack(|| {
        // Candidates: a support of h/Δx 3.5 has more than the slots sized for 3.
        let (e, kept) = first_step(3.5);
        assert!(
            matches!(
                e,
                Error::CapacityExceeded {
                    storage: Storage::Pairs,
                    capacity: SLOTS,
                    required,
                } if required > SLOTS
            ),
            "{e:?}"
        );
        assert!(kept, "the refused step changed the particles");
        // Cells: at h/Δx 0.5 the grid of the support and its skin has 14 × 14 cells, not 63.
        let (e, kept) = first_step(0.5);
        assert!(
            matches!(
                e,
                Error::CapacityExceeded {
                    storage: Storage::Cells,
                    capacity: 64,
                    required,
                } if required > 64
            ),
            "{e:?}"
        );
        assert!(kept, "the refused step changed the particles");
        // Remeshing onto more nodes than the particle store holds.
        let mut p = particles::<sphi::particles::Fixed<COUNT>>();
        let before = state(&p);
        let tg = TaylorGreen::default();
        let finer = Lattice::new(tg.domain(), 1.0 / (SIDE + 1) as f64).unwrap();
        let e = remesh::<Lambda42, f64, 2>(&mut p, &finer).unwrap_err();
        assert!(
            matches!(
                e,
                Error::CapacityExceeded {
                    storage: Storage::Particles,
                    capacity: COUNT,
                    required,
                } if required == COUNT + 1
            ),
            "{e:?}"
        );
        assert!(
            state(&p) == before,
            "the refused remeshing changed the particles"
        );
    });
}
