//! The dam break (`sphi::scene::DamBreak`): the hydrostatic tank, energy, the surge front
//! against the experiments, a particle leaving the tank, bad input, and the energy conservation
//! of the adjoint scheme at a free surface with either form of the FIT. Short runs at small
//! resolutions; `docs/dam_break.md` has the measurements at larger ones.

#[path = "../../examples/shared/dam.rs"]
mod dam;
#[path = "../../examples/shared/defaults.rs"]
mod defaults;

use dam::{Run, Thermal, Variant, hydrostatic_error, run};
use nalgebra::Vector2;
use sphi::model::{
    Adjoint, AdjointSurfaceCorrected, ConsistentSurface, Eos, Euler, Integrator, Model,
    ModelParticles, NoRelaxation, NoShifting, NoTensileTreatment, Operators, Paper, Params, Tag,
    Walls,
};
use sphi::scene::{DamBreak, FrontRule, Scene};
use sphi::{Domain, Error, FitForm, Par, Quantity, WendlandC6};

type W6 = WendlandC6;

/// SPH-i n = 1 (Wendland C6, adjoint) in `scene` at N = 10 to T = `t_end` with `outputs`
/// samples, which must not stop.
fn order_1(scene: &DamBreak, v: Variant, t_end: f64, outputs: usize) -> Run {
    let r = run::<W6, 1, Adjoint, NoShifting, NoTensileTreatment, Thermal>(
        scene,
        10,
        v,
        t_end,
        outputs,
        Par::Seq,
    )
    .unwrap();
    let (walls, cap) = (v.walls, v.wall_cap);
    assert!(
        r.stopped.is_none(),
        "{walls:?}, cap {cap:?}: {:?}",
        r.stopped
    );
    r
}

#[test]
fn the_hydrostatic_tank_stays_at_rest() {
    let scene = DamBreak::hydrostatic();
    let cases = [
        ("textbook", Variant::textbook(1.5)),
        ("SPH-i n = 0", Variant::sph_i(1.5, FitForm::Difference)),
    ];
    for (name, v) in cases {
        let r = run::<W6, 0, Adjoint, NoShifting, NoTensileTreatment, Thermal>(
            &scene,
            10,
            v,
            3.0,
            3,
            Par::Seq,
        )
        .unwrap();
        assert!(r.stopped.is_none(), "{name}: {:?}", r.stopped);
        // Measured (T = 3, N = 10): textbook mean 1.7e-3, max 1.1e-2 of ρ₀gH; SPH-i n = 0 with
        // the difference FIT 6.7e-3, 2.5e-2; kinetic energy 5e-7 and 1.5e-6 M g L.
        let (mean, max) = hydrostatic_error(&scene, &r.particles, 0.1);
        eprintln!("{name}: p − ρ₀gd mean {mean:.2e}, max {max:.2e} of ρ₀gH");
        assert!(
            mean < 1e-2 && max < 4e-2,
            "{name}: p − ρ₀gd mean {mean:.2e}, max {max:.2e}"
        );
        let last = r.rows.last().unwrap();
        eprintln!("{name}: kinetic energy {:.2e} M g L", last.kinetic);
        assert!(
            last.kinetic < 1e-5,
            "{name}: kinetic energy {:.2e} M g L",
            last.kinetic
        );
        for (x, t) in r.particles.x().iter().zip(r.particles.extra()) {
            if !t.wall {
                assert!(
                    x.x > 0.0 && x.x < scene.column && x.y > 0.0,
                    "{name}: {x:?} left the tank"
                );
            }
        }
    }
}

#[test]
fn the_tank_at_order_1_holds_its_pressure_with_dynamic_walls_and_not_with_adjoint_ones() {
    // Measured (N = 10, T = 3, docs/dam_break.md section 7): |p − ρ₀gd| 7.9e-3 mean, 3.8e-2 max
    // of ρ₀gH with dynamic walls; the adjoint walls cut the second sum of the momentum at the
    // wall: 0.26 and 2.2. Textbook SPH: 1.7e-3, 1.1e-2.
    let scene = DamBreak::hydrostatic();
    let tank = |walls: Walls, wall_cap: Option<f64>| {
        let v = Variant {
            walls,
            wall_cap,
            ..Variant::sph_i(3.0, FitForm::Difference)
        };
        hydrostatic_error(&scene, &order_1(&scene, v, 3.0, 3).particles, 0.1)
    };
    let (dynamic, adjoint) = (tank(Walls::Dynamic, None), tank(Walls::Adjoint, None));
    let capped = tank(Walls::Dynamic, Some(1.5));
    eprintln!(
        "p − ρ₀gd (mean, max) of ρ₀gH: dynamic walls {:.2e}, {:.2e}; capped at 1.5 {:.2e}, \
         {:.2e}; adjoint {:.2e}, {:.2e}",
        dynamic.0, dynamic.1, capped.0, capped.1, adjoint.0, adjoint.1
    );
    // The cap's clamp at zero pressure costs little (measured 8.2e-3, 4.7e-2) now that a wall's
    // own rates carry no diffusion: with them, 1.9e-2 and 0.20.
    assert!(
        capped.0 < 1.5 * dynamic.0 && capped.1 < 0.1 && capped.0 < 0.1 * adjoint.0,
        "capped dynamic walls: {:.2e}, {:.2e}",
        capped.0,
        capped.1
    );
    assert!(
        dynamic.0 < 2e-2 && dynamic.1 < 8e-2,
        "dynamic walls: {:.2e}, {:.2e}",
        dynamic.0,
        dynamic.1
    );
    assert!(adjoint.0 > 0.1, "adjoint walls: {:.2e}", adjoint.0);
}

#[test]
fn the_dam_break_never_gains_energy() {
    // Textbook SPH, whose operators with the walls' mirrored fields lose energy only to the
    // artificial viscosity and the diffusion: measured (N = 10, to T = 2.5, before the front
    // meets the right wall) the change falls to −3.4e-2 M g L and is at most −5.5e-5 after the
    // start; the bound allows 1e-6 (far above the sums' round-off).
    let scene = DamBreak::default();
    let r = run::<W6, 0, Paper, NoShifting, NoTensileTreatment, Thermal>(
        &scene,
        10,
        Variant::textbook(1.5),
        2.5,
        25,
        Par::Seq,
    )
    .unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    let (worst, last) = r.energy_changes();
    eprintln!("energy change: largest {worst:.2e}, last {last:.2e} M g L");
    assert!(worst <= 1e-6, "energy grew by {worst:.2e} M g L");
    assert!(last < -1e-3, "no dissipation at all? {last:.2e}");
}

#[test]
fn sph_i_at_order_0_never_gains_energy_either() {
    // SPH-i n = 0 (adjoint, difference FIT; the walls are outside the adjoint pair, so only the
    // dissipation makes the sign): measured (N = 10, to T = 2.5) at most −3.5e-5 M g L after
    // the start, −5.4e-2 at T = 2.5. The same bound as textbook SPH's.
    let scene = DamBreak::default();
    let r = run::<W6, 0, Adjoint, NoShifting, NoTensileTreatment, Thermal>(
        &scene,
        10,
        Variant::sph_i(1.5, FitForm::Difference),
        2.5,
        25,
        Par::Seq,
    )
    .unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    let (worst, last) = r.energy_changes();
    eprintln!("SPH-i n = 0 energy change: largest {worst:.2e}, last {last:.2e} M g L");
    assert!(
        worst <= 1e-6 && last < 0.0,
        "largest {worst:.2e}, last {last:.2e}"
    );
}

#[test]
fn the_surge_front_follows_the_experiments() {
    let scene = DamBreak::default();
    let r = run::<W6, 0, Paper, NoShifting, NoTensileTreatment, Thermal>(
        &scene,
        16,
        Variant::textbook(1.5),
        2.6,
        26,
        Par::Seq,
    )
    .unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    // The three experimental series spread by 0.09, 0.06 and 0.24 L at T = 1.5, 2, 2.5. Weakly
    // compressible SPH runs ahead of them (a late start of the experiments, docs/dam_break.md
    // section 5), by a
    // measured 0.13, 0.24, 0.26 L beyond the experiments' range at N = 16: the margin is
    // 0.35 L beyond it.
    for t in [1.5, 2.0, 2.5] {
        let z = r.front_at(t).unwrap();
        let (lo, hi) = DamBreak::reference_front(t).unwrap();
        eprintln!("T = {t}: front {z:.3} L, experiments {lo:.3}..{hi:.3}");
        assert!(
            z > lo - 0.35 && z < hi + 0.35,
            "T = {t}: front {z:.3} L, experiments {lo:.3}..{hi:.3}"
        );
    }
}

#[test]
fn the_front_rules_read_the_floor_layer_the_leading_particle_and_the_joined_water() {
    // N = 10 (Δx = 0.1): a floor layer joined from the wall to x = 0.95, a drop on the floor
    // 0.4 further (a gap of 4Δx), a particle in the air further still, and a wall particle
    // beyond all of them, which no rule may read.
    let scene = DamBreak::default();
    let set = |drop: f64| {
        let mut p = ModelParticles::<f64, 2>::default();
        let fluid = Tag::default();
        let wall = Tag {
            wall: true,
            slip: true,
            ..Tag::default()
        };
        let mut put = |x: f64, y: f64, tag: Tag<f64, 2>| {
            p.push_with(Vector2::new(x, y), Vector2::zeros(), 10.0, 1000.0, 0.0, tag)
                .unwrap()
        };
        for k in 0..10 {
            put(0.05 + 0.1 * k as f64, 0.05, fluid);
            put(0.05 + 0.1 * k as f64, 0.15, fluid);
        }
        put(drop, 0.12, fluid);
        put(1.6, 0.5, fluid);
        put(2.05, 0.05, wall);
        p
    };
    let p = set(1.35);
    let read = |rule| scene.front_by(rule, 10, &p);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(
        close(read(FrontRule::Floor), 1.4),
        "{}",
        read(FrontRule::Floor)
    );
    assert!(
        close(read(FrontRule::Leading), 1.65),
        "{}",
        read(FrontRule::Leading)
    );
    assert!(
        close(read(FrontRule::Connected), 1.0),
        "{}",
        read(FrontRule::Connected)
    );
    // A gap of 2Δx still joins: the drop at 0.95 + 0.2 (less a round-off's margin).
    let p = set(1.15 - 1e-9);
    let z = scene.front_by(FrontRule::Connected, 10, &p);
    assert!((z - 1.2).abs() < 1e-8, "{z}");
    // The scene's diagnostics read by its own rule.
    let by = |front_rule| {
        DamBreak {
            front_rule,
            ..scene
        }
        .front(10, &p)
        .0
    };
    assert!(close(by(FrontRule::Leading), 1.65) && (by(FrontRule::Floor) - 1.2).abs() < 1e-8);
}

#[test]
fn no_slip_walls_hold_the_surge_back() {
    // The no-slip walls apply the artificial viscosity at the walls; measured at N = 10,
    // α = 0.1, T = 1.5: the front 0.16 L behind the free-slip one (1.72 against 1.88), and
    // 0.22 L at N = 20 (docs/dam_break.md, section 5). Free-slip with the same α must not be
    // held back: the difference is the walls'.
    let free = DamBreak {
        alpha: 0.1,
        ..DamBreak::default()
    };
    let stuck = DamBreak {
        no_slip: true,
        ..free
    };
    let setup = stuck.setup(10, 2).unwrap();
    assert!(
        setup.particles.extra().iter().all(|t| !t.slip),
        "a no-slip scene tags no wall free-slip"
    );
    let front = |scene: &DamBreak| {
        let r = run::<W6, 0, Paper, NoShifting, NoTensileTreatment, Thermal>(
            scene,
            10,
            Variant::textbook(1.5),
            1.5,
            6,
            Par::Seq,
        )
        .unwrap();
        assert!(r.stopped.is_none(), "{:?}", r.stopped);
        r.front_at(1.5).unwrap()
    };
    let (zf, zs) = (front(&free), front(&stuck));
    eprintln!("T = 1.5, N = 10: free-slip {zf:.3} L, no-slip {zs:.3} L");
    assert!(zf - zs > 0.08, "free-slip {zf:.3} L, no-slip {zs:.3} L");
}

#[test]
fn a_particle_that_leaves_the_tank_is_reported() {
    let scene = DamBreak::default();
    let layers = sphi::scene::wall_layers(1.5 * 2.0).unwrap();
    let setup = scene.setup(8, layers).unwrap();
    let mut p = setup.particles;
    // The top fluid particle of the first column, shot upwards at 0.4 c₀.
    let top = (0..p.len())
        .filter(|&i| !p.extra()[i].wall)
        .max_by(|&a, &b| (p.x()[a].y - p.x()[a].x).total_cmp(&(p.x()[b].y - p.x()[b].x)))
        .unwrap();
    p.columns_mut().u[top] = Vector2::new(0.0, 0.4 * setup.eos.c0);
    let h = 1.5 * setup.dx;
    let physics = sphi::model::Terms::new(
        sphi::model::LaplacianViscosity { mu: setup.mu },
        sphi::model::NoDiffusion,
        sphi::model::UniformBody { b: setup.body },
        NoShifting,
    );
    let mut model = Model::<W6, 2, 0, f64, _, Paper>::new(
        h,
        setup.eos,
        physics,
        Params::textbook(),
        setup.domain,
        Par::Seq,
    )
    .unwrap();
    let err = loop {
        let dt = model.dt(&p).unwrap();
        if let Err(e) = model.step(&mut p, dt) {
            break e;
        }
        assert!(model.steps() < 10_000, "the particle never left");
    };
    match err {
        Error::Unstable {
            index,
            quantity: Quantity::Position,
            step,
            time,
            value,
        } => {
            // The state of the step's start is kept: the named particle is the fast one, just
            // below the walls' top, and the coordinate it reached is above it.
            assert_eq!(step, model.steps());
            assert!(time > 0.0 && time == model.time());
            assert!(p.u()[index].y > 0.3 * setup.eos.c0, "{:?}", p.u()[index]);
            assert!(value > scene.walls * scene.column, "{value}");
            assert!(p.x()[index].y <= scene.walls * scene.column);
        }
        e => panic!("expected an Unstable position, got {e}"),
    }
}

#[test]
fn the_pressure_cap_frees_the_surge_that_dynamic_walls_hold_back_and_only_dissipates() {
    // N = 10 to T = 2 (docs/dam_break.md, section 7: the front at T = 2 is 0.82 L with plain
    // dynamic walls, 2.20 L with the cap at 1.5; the experiments 2.30..2.35 L, textbook SPH 2.54).
    // The experiments are the reference: the capped front must lie within 0.3 L of their range.
    let v = Variant {
        walls: Walls::Dynamic,
        ..Variant::sph_i(3.0, FitForm::Difference)
    };
    let surge = |wall_cap: Option<f64>| {
        let r = order_1(&DamBreak::default(), Variant { wall_cap, ..v }, 2.0, 20);
        (r.front_at(2.0).unwrap(), r.energy_changes().0)
    };
    let (lo, hi) = DamBreak::reference_front(2.0).unwrap();
    let ((capped, rise), (plain, _)) = (surge(Some(1.5)), surge(None));
    eprintln!(
        "front at T = 2: capped {capped:.3} L (largest ΔE {rise:+.2e} M g L), plain {plain:.3} L, \
         experiments {lo:.3}..{hi:.3}"
    );
    assert!(
        capped > lo - 0.3 && capped < hi + 0.3,
        "capped front {capped:.3} L, experiments {lo:.3}..{hi:.3}"
    );
    assert!(plain < lo - 0.5, "plain dynamic walls' front {plain:.3} L");
    // The cap moves a wall's ρ towards the density of zero pressure only, so it can only take
    // energy out: none above the start beyond the sums' round-off.
    assert!(rise <= 1e-9, "the energy rose by {rise:+.2e} M g L");
}

#[test]
fn a_wall_cap_is_refused_without_dynamic_walls_and_below_one() {
    let scene = DamBreak::default();
    let v = Variant::sph_i(3.0, FitForm::Difference);
    for (walls, cap) in [
        (Walls::Mirrored, 2.0),
        (Walls::Adjoint, 2.0),
        (Walls::Dynamic, 0.5),
        (Walls::Dynamic, f64::INFINITY),
        (Walls::Dynamic, f64::NAN),
    ] {
        let variant = Variant {
            walls,
            wall_cap: Some(cap),
            ..v
        };
        match run::<W6, 1, Adjoint, NoShifting, NoTensileTreatment, Thermal>(
            &scene,
            10,
            variant,
            0.1,
            1,
            Par::Seq,
        ) {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "wall_cap"),
            Err(e) => panic!("{walls:?}, {cap}: {e}"),
            Ok(_) => panic!("{walls:?}, {cap} was accepted"),
        }
    }
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let d = DamBreak::default();
    let cases = [
        (DamBreak { column: -1.0, ..d }, "column"),
        (DamBreak { g: f64::NAN, ..d }, "g"),
        (DamBreak { rho0: 0.0, ..d }, "rho0"),
        (DamBreak { tank: 0.5, ..d }, "tank"),
        (DamBreak { walls: 1.0, ..d }, "walls"),
        (DamBreak { mach: 0.2, ..d }, "mach"),
        (DamBreak { alpha: -0.1, ..d }, "alpha"),
    ];
    for (scene, name) in cases {
        match scene.setup(10, 4) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            Err(e) => panic!("{name}: {e}"),
            Ok(_) => panic!("{name} was accepted"),
        }
    }
    assert!(matches!(
        d.setup(3, 4),
        Err(Error::InvalidParameter {
            name: "resolution",
            ..
        })
    ));
}

/// A 20 × 20 blob in rigid rotation about `centre`, free on every side (no walls, no gravity),
/// its lattice jittered by up to ±`jitter` Δx per axis (a state without the square's point
/// symmetry, which otherwise cancels the momentum errors of any scheme).
fn blob_about(centre: Vector2<f64>, jitter: f64) -> ModelParticles<f64, 2> {
    let mut rng = crate::common::Lcg(0x9e37_79b9_7f4a_7c15);
    let mut uniform = move || rng.next() * 2.0 - 1.0;
    let n = 20;
    let dx = 1.0 / n as f64;
    let mut p = ModelParticles::<f64, 2>::default();
    for k in 0..n * n {
        let x = Vector2::new(
            (k % n) as f64 + 0.5 + jitter * uniform(),
            (k / n) as f64 + 0.5 + jitter * uniform(),
        ) * dx;
        let c = x - centre;
        let u = Vector2::new(-c.y, c.x) * 0.5;
        p.push_with(x, u, dx * dx, 1.0, 0.0, Tag::default())
            .unwrap();
    }
    p
}

/// The blob's equation of state (ρ₀ = 1, c₀ = 5) and its open domain, far from every side.
fn blob_space() -> (Eos<f64>, Domain<f64, 2>) {
    let eos = Eos {
        rho0: 1.0,
        c0: 5.0,
        p_background: 0.0,
    };
    let domain = Domain::new([-2.0, -2.0], [3.0, 3.0], [false, false]).unwrap();
    (eos, domain)
}

/// The relative change of kinetic + internal energy of the inviscid blob over t = 0.2 (about
/// three rotations of a particle across the support), symplectic, at the CFL number `cfl`.
fn blob_energy<const N: usize, S: sphi::model::Scheme<f64> + Default>(
    fit: FitForm,
    cfl: f64,
) -> f64 {
    blob_run::<N, S>(fit, cfl, Vector2::new(0.5, 0.5), 0.0).0
}

/// [`blob_energy`] for the blob of [`blob_about`], and the largest change of Σ m u over the
/// run relative to Σ m |u| at the start.
fn blob_run<const N: usize, S: sphi::model::Scheme<f64> + Default>(
    fit: FitForm,
    cfl: f64,
    centre: Vector2<f64>,
    jitter: f64,
) -> (f64, f64) {
    let (eos, domain) = blob_space();
    let params = Params {
        fit_form: fit,
        integrator: Integrator::Symplectic,
        cfl,
        ..Params::default()
    };
    let hdx = if N == 0 { 1.5 } else { 3.0 };
    let mut m = Model::<W6, 2, N, f64, Euler, S>::new(
        hdx / 20.0,
        eos,
        Euler::default(),
        params,
        domain,
        Par::Seq,
    )
    .unwrap();
    let mut p = blob_about(centre, jitter);
    let energy = |m: &Model<W6, 2, N, f64, Euler, S>, p: &ModelParticles<f64, 2>| {
        let d = m.diagnostics(p).unwrap();
        d.kinetic_energy + d.internal_energy
    };
    let e0 = energy(&m, &p);
    let scale: f64 = p.u().iter().zip(p.m()).map(|(u, m)| m * u.norm()).sum();
    let p0 = m.diagnostics(&p).unwrap().momentum;
    let mut momentum: f64 = 0.0;
    let t_end = 0.2;
    while m.time() < t_end * (1.0 - 1e-12) {
        let dt = m.dt(&p).unwrap().min(t_end - m.time());
        m.step(&mut p, dt).unwrap();
        momentum = momentum.max((m.diagnostics(&p).unwrap().momentum - p0).norm() / scale);
    }
    ((energy(&m, &p) - e0) / e0, momentum)
}

#[test]
fn the_adjoint_scheme_conserves_energy_at_a_free_surface_with_either_fit() {
    // Semi-discrete conservation: what is left is the symplectic integrator's O(Δt²) error,
    // so halving the step must divide the drift by about 4 (at least 2.5 here). The paper's
    // scheme creates energy in the semi-discrete equations: its drift does not fall with Δt.
    for fit in [FitForm::Direct, FitForm::Difference] {
        for (n, (coarse, fine)) in [
            (
                0,
                (
                    blob_energy::<0, Adjoint>(fit, 0.2),
                    blob_energy::<0, Adjoint>(fit, 0.1),
                ),
            ),
            (
                1,
                (
                    blob_energy::<1, Adjoint>(fit, 0.2),
                    blob_energy::<1, Adjoint>(fit, 0.1),
                ),
            ),
        ] {
            eprintln!("adjoint {fit:?} n = {n}: drift {coarse:.2e} (CFL 0.2), {fine:.2e} (0.1)");
            assert!(
                fine.abs() < coarse.abs() / 2.5 && coarse.abs() < 1e-4,
                "{fit:?} n = {n}: drift {coarse:.2e} at CFL 0.2, {fine:.2e} at 0.1"
            );
        }
    }
    let (coarse, fine) = (
        blob_energy::<0, Paper>(FitForm::Difference, 0.2),
        blob_energy::<0, Paper>(FitForm::Difference, 0.1),
    );
    eprintln!("paper: drift {coarse:.2e} (CFL 0.2), {fine:.2e} (0.1)");
    assert!(
        fine.abs() > coarse.abs() / 2.0 && fine.abs() > 1e-5,
        "the paper's scheme converged too: {coarse:.2e}, {fine:.2e}"
    );
}

#[test]
fn the_corrected_surface_keeps_the_adjoint_conservation_and_the_consistent_rows_do_not() {
    // CorrectedSurface transposes its corrected kernels in the adjoint's second term, so the
    // momentum stays the negative adjoint of the continuity equation: momentum to round-off
    // (the pair sums cancel exactly; 400 particles of O(1) terms), and the energy drift of
    // the symplectic integrator alone, falling like Δt². ConsistentSurface's rows are not
    // adjoint: its drift does not fall with Δt, and its momentum is not conserved.
    let c = Vector2::new(0.3, 0.6);
    let run = blob_run::<1, AdjointSurfaceCorrected>;
    let ((coarse, p_coarse), (fine, p_fine)) = (
        run(FitForm::Difference, 0.2, c, 0.1),
        run(FitForm::Difference, 0.1, c, 0.1),
    );
    eprintln!(
        "corrected surface: drift {coarse:.2e} (CFL 0.2), {fine:.2e} (0.1); \
         momentum {p_coarse:.1e}, {p_fine:.1e}"
    );
    assert!(
        fine.abs() < coarse.abs() / 2.5 && coarse.abs() < 1e-4,
        "drift {coarse:.2e} at CFL 0.2, {fine:.2e} at 0.1"
    );
    assert!(
        p_coarse.max(p_fine) < 1e-13,
        "momentum {p_coarse:.1e}, {p_fine:.1e}"
    );
    type Consistent = Operators<true, false, NoRelaxation, ConsistentSurface<1>>;
    let run = blob_run::<1, Consistent>;
    let ((coarse, p_coarse), (fine, _)) = (
        run(FitForm::Difference, 0.2, c, 0.1),
        run(FitForm::Difference, 0.1, c, 0.1),
    );
    eprintln!(
        "consistent rows: drift {coarse:.2e} (CFL 0.2), {fine:.2e} (0.1); momentum {p_coarse:.1e}"
    );
    assert!(
        fine.abs() > coarse.abs() / 2.0 && p_coarse > 1e-10,
        "the consistent rows conserved: drift {coarse:.2e}, {fine:.2e}, momentum {p_coarse:.1e}"
    );
}

#[test]
fn consistent_surface_rows_balance_the_resting_column_where_the_support_is_cut() {
    // The resting column's rates (closed form: du/dt = 0) in the bands d < 2h below the free
    // surface. Rows corrected to reproduce linear fields exactly leave only the weakly
    // compressible ρ ≠ ρ₀ of the hydrostatic state (measured, N = 10: 2.5e-4 to 1.1e-3 g); the
    // plain adjoint n = 1 misses by 0.04–0.18 g there, the corrected-kernel adjoint by
    // 0.04–0.06 g (N = 20 in `docs/dam_break.md`).
    type Consistent = Operators<true, false, NoRelaxation, ConsistentSurface<1>>;
    let truncated = |b: [f64; 4]| b[0].max(b[1]).max(b[2]);
    let consistent =
        dam::balance::<W6, 1, Consistent>(10, false, FitForm::Difference, 3.0).unwrap();
    let corrected =
        dam::balance::<W6, 1, AdjointSurfaceCorrected>(10, false, FitForm::Difference, 3.0)
            .unwrap();
    let plain = dam::balance::<W6, 1, Adjoint>(10, false, FitForm::Difference, 3.0).unwrap();
    eprintln!(
        "mean |du/dt|/g by band: consistent {consistent:?}, corrected {corrected:?}, plain {plain:?}"
    );
    assert!(
        truncated(consistent) < 2e-3,
        "consistent rows {consistent:?}"
    );
    assert!(
        truncated(plain) > 2e-2,
        "the plain adjoint balanced it? {plain:?}"
    );
    assert!(
        truncated(corrected) < truncated(plain),
        "corrected {corrected:?}, plain {plain:?}"
    );
}

#[path = "../../examples/shared/energy.rs"]
mod energy;

/// The model of `energy::particles`' closed box: Wendland C6 with smoothing length `h`, no
/// body force or viscosity (`Euler`), the difference FIT, the symplectic integrator, one thread.
fn box_model<const N: usize, S: sphi::model::Scheme<f64> + Default>(
    walls: Walls,
    h: f64,
    eos: Eos<f64>,
) -> Result<Model<W6, 2, N, f64, Euler, S>, Error> {
    let params = Params {
        fit_form: FitForm::Difference,
        integrator: Integrator::Symplectic,
        walls,
        ..Params::default()
    };
    let domain = Domain::new([-4.0, -4.0], [4.0, 4.0], [false, false])?;
    Model::new(h, eos, Euler::default(), params, domain, Par::Seq)
}

/// The power of the pressure terms at one instant in the closed box of `energy::Vessel::Box`
/// (20 across, inviscid, no diffusion or gravity), its lattice jittered by up to ±0.2Δx and its
/// density by up to ±1 % (p = p(ρ)): Σ_f m u·du/dt + Σ_f m p/ρ² dρ/dt over the fluid particles,
/// the rate of change of K + Σ m e(ρ), which the exact adjoint makes zero. Returned relative to
/// Σ_f m |u·du/dt|.
fn wall_power<const N: usize, S: sphi::model::Scheme<f64> + Default>(
    walls: Walls,
    hdx: f64,
) -> Result<f64, Error> {
    let eos = Eos::new(1000.0, 10.0, 0.0)?;
    let nx = 20;
    let layers = sphi::scene::wall_layers(hdx * <W6 as sphi::Filter>::SUPPORT)?;
    let mut p = energy::particles(energy::Vessel::Box, nx, layers)?;
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let dx = 2.0 / nx as f64;
    let dynamic = walls == Walls::Dynamic;
    let c = p.columns_mut();
    for i in 0..c.x.len() {
        if !c.extra[i].wall {
            c.x[i] += Vector2::new(uniform(), uniform()) * (0.2 * dx);
        }
        // Dynamic walls carry a state of their own, so it is disturbed too.
        if !c.extra[i].wall || dynamic {
            c.rho[i] *= 1.0 + 0.01 * uniform();
            c.p[i] = eos.pressure(c.rho[i]);
        }
    }
    let mut m = box_model::<N, S>(walls, hdx * dx, eos)?;
    let r = m.rates(&mut p)?;
    let (mut power, mut scale) = (0.0, 0.0);
    for i in 0..p.len() {
        let (mass, rho) = (p.m()[i], p.rho()[i]);
        let internal = mass * p.p()[i] / (rho * rho) * r.density[i];
        if p.extra()[i].wall {
            // A resting wall has no kinetic energy; a dynamic one has internal energy.
            if dynamic {
                power += internal;
            } else {
                assert_eq!(r.density[i], 0.0, "wall {i}");
            }
            continue;
        }
        let kinetic = mass * p.u()[i].dot(&r.velocity[i]);
        power += kinetic + internal;
        scale += kinetic.abs();
    }
    Ok(power / scale)
}

#[test]
fn adjoint_walls_are_the_exact_adjoint_of_the_continuity_equation() {
    // Σ m u·a + Σ m (p/ρ²) dρ/dt = 0 is the adjoint pairing with the walls in it: a closed form,
    // zero to round-off whatever the state. The mirrored walls do work no energy accounts for.
    // Dynamic walls: the same with the walls' internal energy in the sum.
    for (n, hdx, adjoint, dynamic, mirrored) in [
        (
            0,
            1.5,
            wall_power::<0, Adjoint>(Walls::Adjoint, 1.5).unwrap(),
            wall_power::<0, Adjoint>(Walls::Dynamic, 1.5).unwrap(),
            wall_power::<0, Adjoint>(Walls::Mirrored, 1.5).unwrap(),
        ),
        (
            1,
            3.0,
            wall_power::<1, Adjoint>(Walls::Adjoint, 3.0).unwrap(),
            wall_power::<1, Adjoint>(Walls::Dynamic, 3.0).unwrap(),
            wall_power::<1, Adjoint>(Walls::Mirrored, 3.0).unwrap(),
        ),
    ] {
        eprintln!(
            "n = {n}, h/Δx {hdx}: power / scale, adjoint walls {adjoint:.2e}, dynamic {dynamic:.2e}, \
             mirrored {mirrored:.2e}"
        );
        assert!(
            adjoint.abs() < 1e-12,
            "n = {n}: adjoint walls {adjoint:.2e}"
        );
        assert!(
            dynamic.abs() < 1e-12,
            "n = {n}: dynamic walls {dynamic:.2e}"
        );
        assert!(
            mirrored.abs() > 1e-4,
            "n = {n}: mirrored walls {mirrored:.2e}"
        );
    }
    // Only the adjoint scheme has an adjoint to keep.
    for walls in [Walls::Adjoint, Walls::Dynamic] {
        let refused = wall_power::<0, Paper>(walls, 1.5);
        assert!(
            matches!(refused, Err(Error::InvalidParameter { name: "walls", .. })),
            "{walls:?}: {refused:?}"
        );
    }
}

#[test]
fn the_closed_box_keeps_its_energy_with_adjoint_walls_and_gains_with_mirrored_ones() {
    // Inviscid, no gravity: with adjoint walls what is left is the integrator's O(Δt²), so
    // halving the step divides the drift by about 4 (at least 2.5 here); the mirrored walls'
    // drift is semi-discrete and does not fall with Δt.
    let box_run = |walls: Walls, cfl: f64| {
        let b = energy::run::<W6, 1, Adjoint>(
            energy::Vessel::Box,
            walls,
            false,
            3.0,
            20,
            0.1,
            cfl,
            Par::Seq,
        )
        .unwrap();
        assert!(b.stopped.is_none(), "{walls:?}: {:?}", b.stopped);
        b.change
    };
    let (coarse, fine) = (box_run(Walls::Adjoint, 0.2), box_run(Walls::Adjoint, 0.1));
    // Dynamic walls: the same, with the walls' e(ρ) in the balance (`Model::diagnostics`).
    let (d_coarse, d_fine) = (box_run(Walls::Dynamic, 0.2), box_run(Walls::Dynamic, 0.1));
    let (m_coarse, m_fine) = (box_run(Walls::Mirrored, 0.2), box_run(Walls::Mirrored, 0.1));
    eprintln!(
        "ΔE/K(0) at CFL 0.2, 0.1: adjoint walls {coarse:+.2e}, {fine:+.2e}; dynamic {d_coarse:+.2e}, \
         {d_fine:+.2e}; mirrored {m_coarse:+.2e}, {m_fine:+.2e}"
    );
    assert!(
        coarse.abs() > 2.5 * fine.abs(),
        "adjoint: {coarse:.2e} → {fine:.2e}"
    );
    assert!(
        d_coarse.abs() > 2.5 * d_fine.abs() && m_fine.abs() > 10.0 * d_fine.abs(),
        "dynamic: {d_coarse:.2e} → {d_fine:.2e}"
    );
    assert!(
        m_fine.abs() > 10.0 * fine.abs() && m_fine.abs() > 0.5 * m_coarse.abs(),
        "mirrored: {m_coarse:.2e} → {m_fine:.2e} against adjoint {fine:.2e}"
    );
}

#[test]
fn the_dam_break_at_order_1_stops_gaining_energy_with_adjoint_walls() {
    // N = 10 to T = 1.2, before the surge meets the far wall (docs/dam_break.md, section 6: the
    // mirrored walls gain +1.1e-2 M g L by then, δ-SPH diffusion included).
    let v = Variant::sph_i(3.0, FitForm::Difference);
    let largest = |walls: Walls| {
        order_1(&DamBreak::default(), Variant { walls, ..v }, 1.2, 12)
            .energy_changes()
            .0
    };
    let (adjoint, mirrored) = (largest(Walls::Adjoint), largest(Walls::Mirrored));
    eprintln!(
        "largest ΔE after the start (M g L): adjoint walls {adjoint:+.2e}, mirrored {mirrored:+.2e}"
    );
    assert!(adjoint < 1e-4, "adjoint walls: {adjoint:+.2e}");
    assert!(mirrored > 1e-3, "mirrored walls: {mirrored:+.2e}");
}

#[test]
fn start_walls_extrapolates_the_dynamic_walls_and_leaves_the_others_alone() {
    // Dynamic walls start from Adami's extrapolation and then keep their own state; the other
    // walls are extrapolated at every evaluation, so readying them changes nothing, not even
    // the particles' order. The fluid's density is disturbed so that the extrapolation differs
    // from the walls' initial state, which makes the Dynamic case able to fail.
    let eos = Eos::new(1000.0, 10.0, 0.0).unwrap();
    let (nx, hdx) = (10, 1.5);
    let dx = 2.0 / nx as f64;
    let layers = sphi::scene::wall_layers(hdx * <W6 as sphi::Filter>::SUPPORT).unwrap();
    let set = || {
        let mut p = energy::particles(energy::Vessel::Box, nx, layers).unwrap();
        let c = p.columns_mut();
        for i in 0..c.x.len() {
            if !c.extra[i].wall {
                c.rho[i] *= 1.0 + 0.01 * ((i % 7) as f64 - 3.0) / 3.0;
                c.p[i] = eos.pressure(c.rho[i]);
            }
        }
        p
    };
    let model = |walls| box_model::<0, Adjoint>(walls, hdx * dx, eos).unwrap();
    let columns = |p: &ModelParticles<f64, 2>| (p.x().to_vec(), p.rho().to_vec(), p.p().to_vec());
    for walls in [Walls::Mirrored, Walls::Adjoint, Walls::Dynamic] {
        let (before, mut started, mut extrapolated) = (set(), set(), set());
        model(walls).start_walls(&mut started).unwrap();
        model(walls).extrapolate_walls(&mut extrapolated).unwrap();
        if walls == Walls::Dynamic {
            assert_eq!(columns(&started), columns(&extrapolated), "{walls:?}");
            // The walls' densities as a set (the extrapolation reorders the particles).
            let walls_rho = |p: &ModelParticles<f64, 2>| {
                let mut r: Vec<u64> = (0..p.len())
                    .filter(|&i| p.extra()[i].wall)
                    .map(|i| p.rho()[i].to_bits())
                    .collect();
                r.sort_unstable();
                r
            };
            assert_ne!(
                walls_rho(&started),
                walls_rho(&before),
                "{walls:?}: unchanged"
            );
        } else {
            assert_eq!(columns(&started), columns(&before), "{walls:?}");
        }
    }
}

/// The largest |ρ − ρ(p)|/ρ₀ over t = 0.2 of the jittered blob of [`blob_about`] (SPH-i n = 1,
/// adjoint, difference FIT) with the diffusion `H` at δ = 0.1, against the equation of state's
/// closed form ρ(p) = ρ₀ + (p − p_b)/c₀².
fn blob_apart<H: sphi::model::Diffusion<f64>>() -> f64 {
    use sphi::model::{Inviscid, NoBodyForce, Terms};
    let (eos, domain) = blob_space();
    let h = 3.0 / 20.0;
    let physics = Terms::new(
        Inviscid,
        H::from_delta(0.1, h, eos.c0, 1.4),
        NoBodyForce,
        NoShifting,
    );
    let params = Params {
        fit_form: FitForm::Difference,
        integrator: Integrator::Symplectic,
        ..Params::default()
    };
    let mut m =
        Model::<W6, 2, 1, f64, _, Adjoint>::new(h, eos, physics, params, domain, Par::Seq).unwrap();
    let mut p = blob_about(Vector2::new(0.5, 0.5), 0.25);
    let mut apart: f64 = 0.0;
    while m.time() < 0.2 * (1.0 - 1e-12) {
        let dt = m.dt(&p).unwrap().min(0.2 - m.time());
        m.step(&mut p, dt).unwrap();
        for (rho, pr) in p.rho().iter().zip(p.p()) {
            apart = apart.max((rho - eos.density(*pr)).abs() / eos.rho0);
        }
    }
    apart
}

#[test]
fn the_barotropic_diffusion_keeps_the_density_on_the_pressure_and_the_thermal_one_does_not() {
    // The thermal form (4.7) changes p alone, so on a free, disordered blob ρ leaves ρ(p); the
    // barotropic one puts the same terms into the continuity equation and keeps ρ = ρ(p).
    use sphi::model::{BarotropicDiffusion, ThermalDiffusion};
    let (barotropic, thermal) = (
        blob_apart::<BarotropicDiffusion<f64>>(),
        blob_apart::<ThermalDiffusion<f64>>(),
    );
    eprintln!("max |ρ − ρ(p)|/ρ₀: barotropic {barotropic:.1e}, thermal {thermal:.1e}");
    assert!(barotropic < 1e-12, "barotropic {barotropic:.2e}");
    assert!(thermal > 1e-5, "thermal {thermal:.2e}");
}

/// The density and pressure rates, and which particles are walls, of the resting tank at N = 10
/// as it starts: SPH-i n = 1 with the capped dynamic walls (the driver's dam-break setting) and
/// the diffusion `H` at δ = 0.1.
fn tank_rates<H: sphi::model::Diffusion<f64>>() -> (Vec<f64>, Vec<f64>, Vec<bool>) {
    let (mut m, mut p) = dam::model::<W6, 1, Adjoint, NoShifting, NoTensileTreatment, H>(
        &DamBreak::hydrostatic(),
        10,
        Variant::capped_sph_i(),
        Par::Seq,
    )
    .unwrap();
    let r = m.rates(&mut p).unwrap();
    let (drho, dp) = (r.density.to_vec(), r.pressure.to_vec());
    let walls = p.extra().iter().map(|t| t.wall).collect();
    (drho, dp, walls)
}

#[test]
fn the_barotropic_forms_one_term_is_the_thermal_forms_two_where_the_density_is_the_pressures() {
    // With ρ = ρ(p) and the linear equation of state, (4.7)'s γα L(κ_s, p|φ) − α L(1/ρ, ρ|φ) is
    // (γ − 1)α L(κ_s, p|φ), which the barotropic form evaluates alone. The thermal form still
    // evaluates both terms, so on the resting tank as it starts (ρ = ρ(p) everywhere) their
    // dp/dt agree to round-off, and a wrong factor (γ for γ − 1, a lost half) would show at the
    // size of the diffusion's own change.
    use sphi::model::{BarotropicDiffusion, NoDiffusion, ThermalDiffusion};
    let (_, p0, walls) = tank_rates::<NoDiffusion>();
    let (_, p_b, _) = tank_rates::<BarotropicDiffusion<f64>>();
    let (_, p_t, _) = tank_rates::<ThermalDiffusion<f64>>();
    let fluid = || (0..walls.len()).filter(|&i| !walls[i]);
    let acted = fluid().map(|i| (p_t[i] - p0[i]).abs()).fold(0.0, f64::max);
    let apart = fluid().map(|i| (p_b[i] - p_t[i]).abs()).fold(0.0, f64::max);
    eprintln!("largest dp/dt of the diffusion {acted:.3e}, barotropic − thermal {apart:.1e}");
    assert!(acted > 0.0, "the diffusion did not act");
    assert!(apart < 1e-9 * acted, "{apart:.2e} against {acted:.2e}");
}

#[test]
fn the_hydrostatic_diffusion_leaves_a_resting_column_alone_and_no_diffusion_reaches_the_walls() {
    // A column at rest has p − ρ₀ g d = 0, so the hydrostatic form's pair differences
    // p_i − p_j − ρ₀ b·r_ij vanish; the barotropic form diffuses the whole hydrostatic density
    // where the free surface cuts the support. Against the rates without diffusion, as the
    // column starts. Measured: 46.8 and 6.9 (ρ₀c₀/L), both at the top layer. What the
    // subtraction leaves is the FIT's: ⟨p⟩ of a linear p is not linear where the support is cut,
    // and its differences are not ρ₀ b·r_ij (2.5 Δx below the surface the two forms change dρ/dt
    // alike, by 4.5); a sign error in the subtraction would double the barotropic change.
    use sphi::model::{BarotropicDiffusion, HydrostaticDiffusion, NoDiffusion, ThermalDiffusion};
    let (rho0, p0, walls) = tank_rates::<NoDiffusion>();
    let fluid_change = |rho: &[f64]| {
        (0..rho.len())
            .filter(|&i| !walls[i])
            .map(|i| (rho[i] - rho0[i]).abs())
            .fold(0.0, f64::max)
    };
    let (rho_b, p_b, _) = tank_rates::<BarotropicDiffusion<f64>>();
    let (rho_h, p_h, _) = tank_rates::<HydrostaticDiffusion<f64>>();
    let (rho_t, p_t, _) = tank_rates::<ThermalDiffusion<f64>>();
    let (barotropic, hydrostatic) = (fluid_change(&rho_b), fluid_change(&rho_h));
    eprintln!(
        "largest |Δ dρ/dt| of the fluid: barotropic {barotropic:.2e}, hydrostatic {hydrostatic:.2e}"
    );
    assert!(barotropic > 0.0, "the barotropic form did not act");
    assert!(
        hydrostatic < 0.2 * barotropic,
        "hydrostatic {hydrostatic:.2e} against barotropic {barotropic:.2e}"
    );
    // A dynamic wall's own ρ and p follow its continuity equation alone, in every form.
    for i in (0..walls.len()).filter(|&i| walls[i]) {
        for (rho, p) in [(&rho_b, &p_b), (&rho_h, &p_h), (&rho_t, &p_t)] {
            assert_eq!((rho[i], p[i]), (rho0[i], p0[i]), "wall {i}");
        }
    }
}

#[test]
fn at_n_20_the_tank_at_order_1_is_closer_to_hydrostatic_than_textbook_sph_with_either_diffusion() {
    // Goal 4d at the next resolution: N = 20, T = 3 (docs/dam_break.md, section 8). Measured:
    // SPH-i n = 1's default 4.8e-4 mean, 2.2e-3 max of ρ₀gH; textbook SPH 3.2e-3 and 3.4e-2
    // with the thermal diffusion (its default), 2.7e-3 and 2.2e-2 with the hydrostatic one. At
    // N = 10 SPH-i is 1.07 times textbook's mean and 1.6 times its max (the test above).
    use sphi::model::HydrostaticDiffusion;
    type Hh = HydrostaticDiffusion<f64>;
    let scene = DamBreak::hydrostatic();
    let tb = Variant::textbook(1.5);
    let go = |r: Result<Run, Error>| {
        let r = r.unwrap();
        assert!(r.stopped.is_none(), "{:?}", r.stopped);
        hydrostatic_error(&scene, &r.particles, 0.1)
    };
    let sph_i = go(run::<W6, 1, Adjoint, NoShifting, NoTensileTreatment, Hh>(
        &scene,
        20,
        Variant::capped_sph_i(),
        3.0,
        3,
        Par::Seq,
    ));
    let thermal = go(
        run::<W6, 0, Paper, NoShifting, NoTensileTreatment, Thermal>(
            &scene,
            20,
            tb,
            3.0,
            3,
            Par::Seq,
        ),
    );
    let hydrostatic = go(run::<W6, 0, Paper, NoShifting, NoTensileTreatment, Hh>(
        &scene,
        20,
        tb,
        3.0,
        3,
        Par::Seq,
    ));
    eprintln!("mean, max of rho0 g H: SPH-i {sph_i:?}, textbook {thermal:?}, {hydrostatic:?}");
    for (name, t) in [("thermal", thermal), ("hydrostatic", hydrostatic)] {
        assert!(
            sph_i.0 < 0.5 * t.0 && sph_i.1 < 0.5 * t.1,
            "SPH-i {sph_i:?} against textbook {name} {t:?}"
        );
    }
}

#[test]
fn the_tank_with_the_hydrostatic_diffusion_at_order_1_is_near_textbook_sph() {
    // Measured (N = 10, T = 3, docs/dam_break.md section 7): |p − ρ₀gd| 1.9e-3 mean, 1.8e-2 max
    // of ρ₀gH (textbook SPH 1.75e-3, 1.14e-2; SPH-i without diffusion, the driver's default
    // before, 9.3e-3, 4.6e-2; the barotropic form with the walls' own rates diffused 3.0e-2).
    use sphi::model::HydrostaticDiffusion;
    let scene = DamBreak::hydrostatic();
    let r = dam::run::<W6, 1, Adjoint, NoShifting, NoTensileTreatment, HydrostaticDiffusion<f64>>(
        &scene,
        10,
        Variant::capped_sph_i(),
        3.0,
        3,
        Par::Seq,
    )
    .unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    let (mean, max) = hydrostatic_error(&scene, &r.particles, 0.1);
    eprintln!("p − ρ₀gd mean {mean:.2e}, max {max:.2e} of ρ₀gH");
    assert!(mean < 3e-3 && max < 3e-2, "mean {mean:.2e}, max {max:.2e}");
}
