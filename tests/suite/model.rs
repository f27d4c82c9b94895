//! Short runs of the SPH-i model against analytic solutions, conservation laws, rejected
//! configurations and the instability report.
//!
//! The error bounds are the values measured at these resolutions (`cargo test --release --test
//! model -- --nocapture` prints them) with a margin of about 1.5×; they guard against
//! regressions, while the analytic reference (not the code) supplies every expected value.

use nalgebra::Vector2;
use sphi::model::{
    Eos, FickianShifting, Inviscid, LaplacianViscosity, Model, ModelParticles, Newtonian,
    NoBodyForce, NoDiffusion, NoShifting, NoTensileTreatment, Params, Physics, ShiftedViscous,
    Terms, ThermalDiffusion, UniformBody, Viscosity, Viscous,
};
use sphi::scene::{Cavity, Poiseuille, TaylorGreen};
use sphi::{Error, Filter, Par, Quantity, WendlandC6};

type M<const N: usize, P> = Model<WendlandC6, 2, N, f64, P>;

/// Steps `model` to `t_end` with its own stable time step.
fn advance<const N: usize, P: Physics<f64, 2>>(
    model: &mut M<N, P>,
    p: &mut ModelParticles<f64, 2>,
    t_end: f64,
) -> Result<(), Error> {
    while model.time() < t_end * (1.0 - 1e-12) {
        let dt = model.dt(p).unwrap().min(t_end - model.time());
        model.step(p, dt)?;
    }
    Ok(())
}

/// The driver's physics: Laplacian viscosity μ and shifting 0.3, nothing else.
fn driver_terms(mu: f64) -> ShiftedViscous<f64> {
    Terms {
        viscosity: LaplacianViscosity { mu },
        diffusion: NoDiffusion,
        body: NoBodyForce,
        shifting: FickianShifting { coefficient: 0.3 },
        tensile: NoTensileTreatment,
    }
}

fn params(textbook: bool) -> Params<f64> {
    Params {
        textbook,
        ..Params::default()
    }
}

/// The Taylor–Green vortex at `n` per unit length, h/Δx = `hdx`, Laplacian viscosity and
/// shifting 0.3 (the driver's defaults), to `t_end`.
fn taylor_green<const N: usize>(
    n: usize,
    hdx: f64,
    textbook: bool,
    t_end: f64,
) -> (sphi::scene::TaylorGreenErrors, f64) {
    let tg = TaylorGreen::default();
    let mut p = tg.particles(n).unwrap();
    let terms = driver_terms(tg.nu() * tg.rho0);
    let h = hdx / n as f64;
    let mut model =
        M::<N, _>::new(h, tg.eos(), terms, params(textbook), tg.domain(), Par::Seq).unwrap();
    let ke0 = model.diagnostics(&p).unwrap().kinetic_energy;
    advance(&mut model, &mut p, t_end).unwrap();
    let ke = model.diagnostics(&p).unwrap().kinetic_energy / ke0;
    (tg.errors(t_end, &p).unwrap(), ke / tg.energy_ratio(t_end))
}

#[test]
fn taylor_green_textbook_baseline_decays_at_the_viscous_rate() {
    // Textbook WCSPH, Wendland C6 at h/Δx = 3, 24² particles, t = 0.5 (KE falls to 0.45).
    let (e, ke) = taylor_green::<0>(24, 3.0, true, 0.5);
    eprintln!("textbook: {e:?}, KE/exact {ke}");
    // Measured: KE/exact 1.032 (the energy decays 3 % slower than exp(−16π²νt)), L2 0.047,
    // decay-amplitude error 0.025.
    assert!((ke - 1.0).abs() < 0.05, "KE/exact = {ke}");
    assert!(e.l2 < 0.07, "{e:?}");
    assert!(e.decay_amplitude < 0.04, "{e:?}");
}

/// 24² to t = 0.5; asserts |KE/exact − 1| < `ke_margin` and L2 < `l2_max`.
fn taylor_green_bounded<const N: usize>(hdx: f64, ke_margin: f64, l2_max: f64) {
    let (e, ke) = taylor_green::<N>(24, hdx, false, 0.5);
    eprintln!("SPH-i n={N} h/dx={hdx}: {e:?}, KE/exact {ke}");
    assert!((ke - 1.0).abs() < ke_margin, "KE/exact = {ke}");
    assert!(e.l2 < l2_max, "{e:?}");
}

#[test]
fn taylor_green_sph_i_order_one_short_run() {
    // Measured: KE/exact 0.736, L2 0.37. SPH-i at order 1 dissipates far more than the
    // textbook baseline on this case (docs/validation.md); the bounds guard that finding.
    taylor_green_bounded::<1>(3.0, 0.4, 0.55);
}

#[test]
fn taylor_green_sph_i_order_zero_short_run() {
    // Measured: KE/exact 0.725, L2 0.19 (order 0 filters twice: FIT then DIT).
    taylor_green_bounded::<0>(1.5, 0.4, 0.3);
}

/// Mass exactly and momentum to round-off, for every viscous form and with thermal diffusion.
fn conserves<const N: usize, V: Viscosity<f64>, H: sphi::model::Diffusion<f64>>(
    viscosity: V,
    diffusion: H,
    textbook: bool,
) {
    let tg = TaylorGreen::default();
    let n = 20;
    let mut p = tg.particles(n).unwrap();
    let terms = Terms {
        viscosity,
        diffusion,
        body: NoBodyForce,
        shifting: FickianShifting { coefficient: 0.3 },
        tensile: NoTensileTreatment,
    };
    let mut model = M::<N, _>::new(
        3.0 / n as f64,
        tg.eos(),
        terms,
        params(textbook),
        tg.domain(),
        Par::Seq,
    )
    .unwrap();
    let d0 = model.diagnostics(&p).unwrap();
    let m0 = sorted_bits(p.m());
    let scale: f64 = p.m().iter().zip(p.u()).map(|(m, u)| m * u.norm()).sum();
    for _ in 0..40 {
        let dt = model.dt(&p).unwrap();
        model.step(&mut p, dt).unwrap();
    }
    let d = model.diagnostics(&p).unwrap();
    // Mass exactly: the same multiset of particle masses (the sum's rounding depends on order).
    assert_eq!(sorted_bits(p.m()), m0, "masses changed");
    let drift = (d.momentum - d0.momentum).norm() / scale;
    eprintln!("momentum drift {drift:e} (N = {N}, textbook {textbook})");
    // Measured 2e-17 – 1.3e-16: round-off (40 steps of sums over ~100 neighbours).
    assert!(drift < 1e-14, "momentum drift {drift:e}");
}

fn sorted_bits(v: &[f64]) -> Vec<u64> {
    let mut b: Vec<u64> = v.iter().map(|x| x.to_bits()).collect();
    b.sort_unstable();
    b
}

#[test]
fn mass_and_momentum_are_conserved_in_periodic_taylor_green() {
    let mu = TaylorGreen::default().nu();
    conserves::<1, _, _>(LaplacianViscosity { mu }, NoDiffusion, false);
    conserves::<2, _, _>(Newtonian { mu }, NoDiffusion, false);
    conserves::<0, _, _>(LaplacianViscosity { mu }, NoDiffusion, true);
    conserves::<1, _, _>(
        Inviscid,
        ThermalDiffusion {
            alpha: 1e-3,
            gamma: 1.0,
        },
        false,
    );
}

/// The channel's physics: Laplacian viscosity and the driving body force.
fn poiseuille_terms(pf: &Poiseuille) -> sphi::model::Driven<f64, 2> {
    Terms {
        viscosity: LaplacianViscosity {
            mu: pf.nu * pf.rho0,
        },
        diffusion: NoDiffusion,
        body: UniformBody {
            b: Vector2::new(pf.force, 0.0),
        },
        shifting: NoShifting,
        tensile: NoTensileTreatment,
    }
}

/// Poiseuille flow from rest at `n` across the channel: profile errors at `t`.
fn poiseuille<const N: usize>(n: usize, hdx: f64, textbook: bool, t: f64) -> f64 {
    let pf = Poiseuille::default();
    let layers = sphi::scene::wall_layers(hdx * WendlandC6::SUPPORT).unwrap();
    let mut p = pf.particles(n, layers).unwrap();
    let terms = poiseuille_terms(&pf);
    let dx = pf.width / n as f64;
    let mut model = M::<N, _>::new(
        hdx * dx,
        pf.eos(),
        terms,
        params(textbook),
        pf.domain(n, layers).unwrap(),
        Par::Seq,
    )
    .unwrap();
    advance(&mut model, &mut p, t).unwrap();
    let e = pf.errors(n, t, &p).unwrap();
    eprintln!("Poiseuille N={N} textbook {textbook} t={t}: {e:?}");
    e.l2
}

#[test]
fn poiseuille_transient_and_steady_profiles_match_the_series_solution() {
    // Transient (t = 0.1: centre at 0.6 u_max) and nearly steady (t = 0.5). RMS error over
    // u_max, measured: textbook 0.014, 0.021; SPH-i n = 1 0.0076, 0.026.
    for t in [0.1, 0.5] {
        assert!(poiseuille::<0>(12, 3.0, true, t) < 0.03);
        assert!(poiseuille::<1>(12, 3.0, false, t) < 0.04);
    }
}

#[test]
fn cavity_reaches_a_bounded_steady_state() {
    // Re = 10: the viscous spin-up time L²/ν is 10, so a steady state comes within t ≈ 10 at a
    // resolution a test can afford (the driver runs Re = 100 at 40²; see docs/validation.md).
    let cav = Cavity {
        reynolds: 10.0,
        ..Cavity::default()
    };
    let (n, hdx) = (20, 1.5);
    let layers = sphi::scene::wall_layers(hdx * WendlandC6::SUPPORT).unwrap();
    let mut p = cav.particles(n, layers).unwrap();
    let terms = driver_terms(cav.nu() * cav.rho0);
    let mut model = M::<0, _>::new(
        hdx / n as f64,
        cav.eos(),
        terms,
        params(true),
        cav.domain(n, layers).unwrap(),
        Par::Seq,
    )
    .unwrap();
    // Steady: the mean kinetic energy over a window of 2 time units changes by less than 1 %
    // from one window to the next. (With 20² particles a single particle next to the lid
    // carries a few per cent of the energy, so the instantaneous energy never settles to 1e-3.)
    let window = |model: &mut M<0, _>, p: &mut ModelParticles<f64, 2>| {
        let t0 = model.time();
        let mut sum = 0.0;
        for k in 1..=20 {
            advance(model, p, t0 + 0.1 * k as f64).unwrap();
            sum += model.diagnostics(p).unwrap().kinetic_energy;
        }
        sum / 20.0
    };
    let mut last = window(&mut model, &mut p);
    let mut steady = false;
    while model.time() < 30.0 {
        let mean = window(&mut model, &mut p);
        eprintln!("cavity t = {:.1}: mean KE {mean:.5e}", model.time());
        if ((mean - last) / mean).abs() < 1e-2 {
            steady = true;
            break;
        }
        last = mean;
    }
    let d = model.diagnostics(&p).unwrap();
    eprintln!("cavity: steady {steady} at t = {}, {d:?}", model.time());
    assert!(steady, "no steady state by t = 30");
    assert!(d.max_speed.is_finite() && d.max_speed <= cav.lid, "{d:?}");
    // The primary vortex: u < 0 on the lower vertical centreline, v > 0 left and v < 0 right
    // on the horizontal one (the fluid turns with the lid).
    let (mut u_low, mut v_left, mut v_right) = (0.0, 0.0, 0.0);
    for ((x, u), t) in p.x().iter().zip(p.u()).zip(p.extra()) {
        if t.wall {
            continue;
        }
        if (x.x - 0.5).abs() < 0.1 && x.y < 0.4 {
            u_low += u.x;
        }
        if (x.y - 0.7).abs() < 0.1 {
            if x.x < 0.3 {
                v_left += u.y;
            } else if x.x > 0.7 {
                v_right += u.y;
            }
        }
    }
    assert!(
        u_low < 0.0 && v_left > 0.0 && v_right < 0.0,
        "{u_low} {v_left} {v_right}"
    );
}

#[test]
fn configurations_that_cannot_run_are_refused() {
    let tg = TaylorGreen::default();
    let eos = tg.eos();
    let terms = Terms {
        viscosity: Newtonian { mu: 0.01 },
        diffusion: NoDiffusion,
        body: NoBodyForce,
        shifting: NoShifting,
        tensile: NoTensileTreatment,
    };
    let new = |h: f64, params: Params<f64>| {
        M::<1, _>::new(h, eos, terms, params, tg.domain(), Par::Seq).map(|_| ())
    };
    let name = |r: Result<(), Error>| match r {
        Err(Error::InvalidParameter { name, .. }) => name,
        Err(Error::InvalidSmoothingLength { .. }) => "h",
        other => panic!("expected a refusal, got {other:?}"),
    };
    for cfl in [0.0, -0.1, 1.5, f64::NAN] {
        let p = Params {
            cfl,
            ..Params::default()
        };
        assert_eq!(name(new(0.1, p)), "cfl");
    }
    assert_eq!(name(new(0.0, Params::default())), "h");
    assert_eq!(name(new(f64::INFINITY, Params::default())), "h");
    assert_eq!(
        name(new(0.1, params(true))),
        "order",
        "textbook needs order 0"
    );
    let band = Params {
        density_band: (1.2, 2.0),
        ..Params::default()
    };
    assert_eq!(name(new(0.1, band)), "density_band");
    for max_mach in [0.0, f64::NAN] {
        let mach = Params {
            max_mach,
            ..Params::default()
        };
        assert_eq!(name(new(0.1, mach)), "max_mach");
    }
    let bad_mu = Terms {
        viscosity: Newtonian { mu: -1.0 },
        ..terms
    };
    let r = M::<1, _>::new(0.1, eos, bad_mu, Params::default(), tg.domain(), Par::Seq);
    assert!(matches!(r, Err(Error::InvalidParameter { name: "mu", .. })));
    let bad_body = Terms {
        viscosity: Newtonian { mu: 0.01 },
        diffusion: NoDiffusion,
        body: UniformBody {
            b: Vector2::new(f64::NAN, 0.0),
        },
        shifting: NoShifting,
        tensile: NoTensileTreatment,
    };
    let r = M::<1, _>::new(0.1, eos, bad_body, Params::default(), tg.domain(), Par::Seq);
    assert!(matches!(
        r,
        Err(Error::InvalidParameter { name: "body", .. })
    ));
    assert!(Eos::new(1.0, 0.0, 0.0).is_err());
    assert!(Eos::new(f64::NAN, 10.0, 0.0).is_err());
    assert!(matches!(
        tg.particles(0),
        Err(Error::InvalidParameter {
            name: "resolution",
            ..
        })
    ));
    assert!(Poiseuille::default().domain(0, 3).is_err());
    assert!(Cavity::default().domain(2, 3).is_err());
}

/// Sorted (x, u, ρ, p) records: the state independent of the particle order.
fn state(p: &ModelParticles<f64, 2>) -> Vec<[u64; 6]> {
    let mut s: Vec<[u64; 6]> = (0..p.len())
        .map(|i| {
            let (x, u) = (p.x()[i], p.u()[i]);
            [x.x, x.y, u.x, u.y, p.rho()[i], p.p()[i]].map(f64::to_bits)
        })
        .collect();
    s.sort_unstable();
    s
}

/// SPH-i n = 1 at h/Δx = 3 with Laplacian viscosity and nothing else, for `n` per unit length.
fn plain_taylor_green(n: usize) -> M<1, Viscous<f64>> {
    let tg = TaylorGreen::default();
    let terms = Terms {
        viscosity: LaplacianViscosity { mu: tg.nu() },
        diffusion: NoDiffusion,
        body: NoBodyForce,
        shifting: NoShifting,
        tensile: NoTensileTreatment,
    };
    M::new(
        3.0 / n as f64,
        tg.eos(),
        terms,
        Params::default(),
        tg.domain(),
        Par::Seq,
    )
    .unwrap()
}

#[test]
fn an_unstable_step_names_step_time_and_particle_and_keeps_the_state() {
    let tg = TaylorGreen::default();
    let n = 16;
    let mut p = tg.particles(n).unwrap();
    let mut model = plain_taylor_green(n);
    for _ in 0..3 {
        let dt = model.dt(&p).unwrap();
        model.step(&mut p, dt).unwrap();
    }
    let before = state(&p);
    // A step beyond the largest that `step` accepts is refused before anything moves.
    let h_over_c0 = 3.0 / n as f64 / tg.eos().c0;
    let too_long = 1.01 * sphi::model::MAX_CFL * h_over_c0;
    assert!(matches!(
        model.step(&mut p, too_long),
        Err(Error::InvalidParameter { name: "dt", .. })
    ));
    assert_eq!(state(&p), before, "a refused step changed the particles");
    // The largest accepted step, 0.99 MAX_CFL h/c₀, is far beyond the midpoint integrator's
    // limit (about 0.2 for this model, `docs/diagnosis.md`): the acoustic modes grow until a
    // step fails.
    let dt = 0.99 * sphi::model::MAX_CFL * h_over_c0;
    let (err, t, before) = loop {
        let (t, before) = (model.time(), state(&p));
        match model.step(&mut p, dt) {
            Ok(()) => assert!(model.steps() < 200, "no instability within 200 steps"),
            Err(e) => break (e, t, before),
        }
    };
    let steps = model.steps();
    match err {
        Error::Unstable {
            step,
            time,
            index,
            quantity,
            ..
        } => {
            assert_eq!(step, steps);
            assert_eq!(time, t);
            assert!(index < p.len());
            assert!(matches!(
                quantity,
                Quantity::Density | Quantity::Position | Quantity::Velocity | Quantity::Pressure
            ));
        }
        e => panic!("expected Unstable, got {e:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("step {steps}")) && msg.contains("particle"),
        "{msg}"
    );
    assert_eq!(state(&p), before, "a failed step changed the particles");
    assert_eq!(model.steps(), steps);
    assert!(matches!(
        model.step(&mut p, f64::NAN),
        Err(Error::InvalidParameter { name: "dt", .. })
    ));
}

#[test]
fn a_runaway_velocity_is_reported_even_with_a_sane_density() {
    let tg = TaylorGreen::default();
    let n = 16;
    let mut p = tg.particles(n).unwrap();
    // One particle at 0.6 c₀, above the default Mach limit 0.5; the density band cannot see
    // it within one step.
    let c0 = tg.eos().c0;
    let k = 37;
    p.columns_mut().u[k] = Vector2::new(0.6 * c0, 0.0);
    // Volumes that are not m/ρ, so that a step which rewrites them and fails is seen.
    for v in p.columns_mut().vol.iter_mut() {
        *v *= 1.25;
    }
    let mut model = plain_taylor_green(n);
    let dt = model.dt(&p).unwrap();
    let volumes = |p: &ModelParticles<f64, 2>| {
        let mut v: Vec<(u64, u64, u64)> = (0..p.len())
            .map(|i| {
                (
                    p.x()[i].x.to_bits(),
                    p.x()[i].y.to_bits(),
                    p.vol()[i].to_bits(),
                )
            })
            .collect();
        v.sort_unstable();
        v
    };
    let before = volumes(&p);
    let result = model.step(&mut p, dt);
    assert_eq!(volumes(&p), before, "a failed step left rewritten volumes");
    match result.unwrap_err() {
        Error::Unstable {
            index,
            quantity: Quantity::Velocity,
            value,
            ..
        } => {
            // The state is restored (in cell order), so the culprit still has its speed.
            assert!((p.u()[index].norm() - 0.6 * c0).abs() < 1e-12 * c0);
            assert!(value > 0.5 * c0, "{value}");
        }
        e => panic!("expected a velocity instability, got {e:?}"),
    }
}

#[test]
fn strong_thermal_diffusion_is_stable_at_the_reported_time_step() {
    // α = δ h c₀/(γ − 1) with δ = 1: the net density diffusion of (4.7) is δ-SPH's δ h c₀ at
    // δ = 1, ten times its usual value. At the acoustic step alone this ran away in 4 steps;
    // the time step must include the diffusion limit.
    let tg = TaylorGreen::default();
    let n = 20;
    let h = 3.0 / n as f64;
    let mut p = tg.particles(n).unwrap();
    let gamma = 1.4;
    let terms = Terms {
        viscosity: LaplacianViscosity { mu: tg.nu() },
        diffusion: ThermalDiffusion {
            alpha: h * tg.eos().c0 / (gamma - 1.0),
            gamma,
        },
        body: NoBodyForce,
        shifting: FickianShifting { coefficient: 0.3 },
        tensile: NoTensileTreatment,
    };
    let mut model =
        M::<1, _>::new(h, tg.eos(), terms, Params::default(), tg.domain(), Par::Seq).unwrap();
    let ke0 = model.diagnostics(&p).unwrap().kinetic_energy;
    for _ in 0..60 {
        let dt = model.dt(&p).unwrap();
        model.step(&mut p, dt).unwrap();
    }
    // Diffusion acts on p and ρ only: the energy still decays, never grows.
    let ke = model.diagnostics(&p).unwrap().kinetic_energy;
    assert!(ke < ke0 && ke > 0.5 * ke0, "{ke} vs {ke0}");
}

/// The Poiseuille channel at G₉, n = 1, h/Δx = 3, 20 across, the symplectic integrator: with the
/// viscous Laplacian on ∇φ₁ (the `Adjoint` scheme) the fluid rows beside the walls ran away
/// within ten steps at the former viscous limit 0.125 h²/ν, which ignored that φ₁'s Laplacian
/// has 3.3 times w's spectral radius; at the limit built on it the run follows the series
/// solution and beats the same sums on ∇w (`AdjointOnW`: measured L2 / u_max 5.2e-3 against
/// 1.25e-2 at t = 0.1).
#[test]
fn the_viscous_laplacian_on_phi_runs_at_its_own_time_step_and_beats_the_sums_on_w() {
    use sphi::Rational;
    use sphi::model::{Adjoint, AdjointOnW, Integrator, Scheme};
    /// Steps to `t_end` at the model's step, or at `fixed` where given.
    fn run<S: Scheme<f64> + Default>(
        t_end: f64,
        fixed: Option<f64>,
    ) -> Result<(usize, f64), Error> {
        let pf = Poiseuille::default();
        let (n, hdx) = (20, 3.0);
        let layers = sphi::scene::wall_layers(hdx * Rational::<9>::SUPPORT).unwrap();
        let mut p = pf.particles(n, layers).unwrap();
        let terms = poiseuille_terms(&pf);
        let params = Params {
            integrator: Integrator::Symplectic,
            ..Params::default()
        };
        let h = hdx * pf.width / n as f64;
        let domain = pf.domain(n, layers).unwrap();
        let mut model = Model::<Rational<9>, 2, 1, f64, _, S>::new(
            h,
            pf.eos(),
            terms,
            params,
            domain,
            Par::Seq,
        )?;
        while model.time() < t_end * (1.0 - 1e-12) {
            let dt = fixed.unwrap_or(model.dt(&p)?).min(t_end - model.time());
            model.step(&mut p, dt)?;
        }
        Ok((model.steps(), pf.errors(n, t_end, &p)?.l2))
    }
    let pf = Poiseuille::default();
    let h = 3.0 * pf.width / 20.0;
    match run::<Adjoint>(0.1, Some(0.125 * h * h / pf.nu)) {
        Err(Error::Unstable { step, .. }) => assert!(step < 20, "unstable only at step {step}"),
        other => panic!("the former limit should run away: {other:?}"),
    }
    let (steps_phi, l2_phi) = run::<Adjoint>(0.1, None).unwrap();
    let (steps_w, l2_w) = run::<AdjointOnW>(0.1, None).unwrap();
    eprintln!(
        "Poiseuille, G9 n = 1 to t = 0.1: on phi {steps_phi} steps, L2/u_max {l2_phi:.3e}; \
         on w {steps_w} steps, {l2_w:.3e}"
    );
    assert!(l2_phi < 0.5 * l2_w, "{l2_phi} against {l2_w}");
    assert!(l2_w < 0.02, "{l2_w}");
}

/// The largest |λ| of v ↦ J v = read(rates at set(v)) − read(rates at set(0)), by power
/// iteration from `v`.
fn power<F: Filter, const D: usize, const N: usize, S, P>(
    model: &mut Model<F, D, N, f64, P, S>,
    p: &mut ModelParticles<f64, D>,
    mut v: Vec<f64>,
    set: impl Fn(&mut ModelParticles<f64, D>, &[f64]),
    read: impl Fn(&sphi::model::Rates<'_, f64, D>) -> Vec<f64>,
) -> f64
where
    S: sphi::model::Scheme<f64>,
    P: Physics<f64, D>,
{
    set(p, &vec![0.0; v.len()]);
    let base = read(&model.rates(p).unwrap());
    let mut lambda = 0.0;
    for _ in 0..150 {
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        v.iter_mut().for_each(|a| *a /= norm);
        set(p, &v);
        v = read(&model.rates(p).unwrap())
            .iter()
            .zip(&base)
            .map(|(r, b)| r - b)
            .collect();
        lambda = v.iter().map(|a| a * a).sum::<f64>().sqrt();
    }
    lambda
}

/// λΔt of the viscous and the diffusive limit: the largest eigenvalue of du/dt as a function
/// of u (p uniform, the x component) and of dp/dt as one of p (u = 0), both linear there, times
/// the limit, at the particles `p` of the periodic box from `lo` of side `side`, spacing `dx`,
/// jittered by ±`jitter`·dx.
#[allow(clippy::too_many_arguments)]
fn spectral_steps<F: Filter, const D: usize, const N: usize, S, Dif>(
    mut p: ModelParticles<f64, D>,
    domain: sphi::Domain<f64, D>,
    eos: Eos<f64>,
    (lo, side, dx): (f64, f64, f64),
    hdx: f64,
    textbook: bool,
    jitter: f64,
) -> [f64; 2]
where
    S: sphi::model::Scheme<f64> + Default,
    Dif: sphi::model::Diffusion<f64>,
{
    let h = hdx * dx;
    let terms = Terms {
        viscosity: LaplacianViscosity { mu: 1e-2 },
        diffusion: Dif::from_delta(0.1, h, eos.c0, 1.4),
        body: NoBodyForce,
        shifting: NoShifting,
        tensile: NoTensileTreatment,
    };
    let mut model =
        Model::<F, D, N, f64, _, S>::new(h, eos, terms, params(textbook), domain, Par::Seq)
            .unwrap();
    let mut rng = crate::common::Lcg(0x9e37_79b9_7f4a_7c15);
    let mut next = || rng.next();
    for x in p.columns_mut().x.iter_mut() {
        for c in x.iter_mut() {
            *c = lo + (*c - lo + jitter * dx * (2.0 * next() - 1.0)).rem_euclid(side);
        }
    }
    p.columns_mut().u.iter_mut().for_each(|u| *u *= 0.0);
    model.init_pressure(&mut p);
    model.rates(&mut p).unwrap(); // sorts the particles by cell, once
    let limits = model.time_step_limits(&p).unwrap();
    let len = p.len();
    let (u0, p0) = (p.u().to_vec(), p.p().to_vec());
    let start: Vec<f64> = (0..len).map(|_| next() - 0.5).collect();
    let lambda_p = power(
        &mut model,
        &mut p,
        start.clone(),
        |p, v| {
            for (i, q) in p.columns_mut().p.iter_mut().enumerate() {
                *q = p0[i] + v[i];
            }
        },
        |r| r.pressure.to_vec(),
    );
    p.columns_mut().p.copy_from_slice(&p0);
    // u along x only: the viscous sums act on each component alike.
    let lambda_u = power(
        &mut model,
        &mut p,
        start,
        |p, v| {
            for (i, u) in p.columns_mut().u.iter_mut().enumerate() {
                *u = u0[i];
                u[0] += v[i];
            }
        },
        |r| r.velocity.iter().map(|a| a[0]).collect(),
    );
    [
        lambda_u * limits.viscous.unwrap(),
        lambda_p * limits.diffusion.unwrap(),
    ]
}

/// The viscous and diffusive time-step limits against the spectral radius of the operators
/// they guard, measured by power iteration of the model's own rates (`Model::rates`) on the
/// periodic lattice and on one jittered by ±¼Δx. Under u' = −λu both integrators are stable
/// for λΔt ≤ 2 (the midpoint rule's p too); the limit must keep λΔt below that with a margin
/// (≤ 1.8) and not waste more than 2.5 times the step (≥ 0.8), for textbook SPH and SPH-i at
/// n = 0..2 with the sums on ∇φ_n and on ∇w, Wendland C6 and G₉, in 2D and 3D.
#[test]
fn the_dissipative_time_step_limits_follow_the_operators_spectral_radius() {
    use sphi::Rational;
    use sphi::model::BarotropicDiffusion;
    use sphi::model::{AdjointOnW, Paper};
    use sphi::scene::TaylorGreen3d;
    type Th = ThermalDiffusion<f64>;
    type Ba = BarotropicDiffusion<f64>;
    fn flat<F: Filter, const N: usize, S, Dif>(hdx: f64, textbook: bool, jitter: f64) -> [f64; 2]
    where
        S: sphi::model::Scheme<f64> + Default,
        Dif: sphi::model::Diffusion<f64>,
    {
        let (tg, n) = (TaylorGreen::default(), 16);
        let p = tg.particles(n).unwrap();
        let box_ = (0.0, 1.0, 1.0 / n as f64);
        spectral_steps::<F, 2, N, S, Dif>(p, tg.domain(), tg.eos(), box_, hdx, textbook, jitter)
    }
    fn solid<F: Filter, const N: usize, S, Dif>(hdx: f64, textbook: bool, jitter: f64) -> [f64; 2]
    where
        S: sphi::model::Scheme<f64> + Default,
        Dif: sphi::model::Diffusion<f64>,
    {
        // At least two supports across the box: 2 · 2h < n Δx.
        let (tg, n) = (TaylorGreen3d::default(), (4.0 * hdx).ceil() as usize + 2);
        let p = tg.particles(n).unwrap();
        let pi = core::f64::consts::PI;
        let box_ = (-pi, 2.0 * pi, 2.0 * pi / n as f64);
        let domain = tg.domain().unwrap();
        spectral_steps::<F, 3, N, S, Dif>(p, domain, tg.eos(), box_, hdx, textbook, jitter)
    }
    type Case = (&'static str, fn(f64) -> [f64; 2]);
    let cases: [Case; 13] = [
        ("textbook C6, h/dx 1.5", |j| {
            flat::<WendlandC6, 0, Paper, Th>(1.5, true, j)
        }),
        ("textbook G9, h/dx 3", |j| {
            flat::<Rational<9>, 0, Paper, Th>(3.0, true, j)
        }),
        ("C6 n = 0", |j| {
            flat::<WendlandC6, 0, Paper, Th>(3.0, false, j)
        }),
        ("C6 n = 1", |j| {
            flat::<WendlandC6, 1, Paper, Th>(3.0, false, j)
        }),
        ("C6 n = 2", |j| {
            flat::<WendlandC6, 2, Paper, Th>(3.0, false, j)
        }),
        ("C6 n = 1 on w", |j| {
            flat::<WendlandC6, 1, AdjointOnW, Th>(3.0, false, j)
        }),
        ("G9 n = 1", |j| {
            flat::<Rational<9>, 1, Paper, Th>(3.0, false, j)
        }),
        ("G9 n = 2", |j| {
            flat::<Rational<9>, 2, Paper, Th>(3.0, false, j)
        }),
        ("G9 n = 2 on w", |j| {
            flat::<Rational<9>, 2, AdjointOnW, Th>(3.0, false, j)
        }),
        ("3D textbook C6, h/dx 1.5", |j| {
            solid::<WendlandC6, 0, Paper, Th>(1.5, true, j)
        }),
        ("3D G9 n = 1, h/dx 2", |j| {
            solid::<Rational<9>, 1, Paper, Th>(2.0, false, j)
        }),
        // The barotropic forms' own diffusivity of p is (γ − 1)α, not γα (`Diffusion`).
        ("textbook C6, h/dx 1.5, barotropic", |j| {
            flat::<WendlandC6, 0, Paper, Ba>(1.5, true, j)
        }),
        ("C6 n = 1, barotropic", |j| {
            flat::<WendlandC6, 1, Paper, Ba>(3.0, false, j)
        }),
    ];
    for (name, case) in cases {
        for jitter in [0.0, 0.25] {
            let [zu, zp] = case(jitter);
            eprintln!("{name}, jitter {jitter}: lambda dt viscous {zu:.3}, diffusive {zp:.3}");
            for z in [zu, zp] {
                assert!(
                    (0.8..=1.8).contains(&z),
                    "{name}, jitter {jitter}: {zu}, {zp}"
                );
            }
        }
    }
}

/// Reused neighbour lists: fewer builds, the same run to round-off over a short run (the sums
/// add the same terms in the order of an earlier build), serial and rayon the same to the bit.
#[test]
fn reused_neighbour_lists_build_less_and_change_the_run_by_round_off_only() {
    let tg = TaylorGreen::default();
    let n = 24;
    let run = |reuse: bool, par: Par| {
        let mut p = tg.particles(n).unwrap();
        let params = Params {
            textbook: true,
            reuse_neighbours: reuse,
            ..Params::default()
        };
        let terms = driver_terms(tg.nu() * tg.rho0);
        let mut model =
            M::<0, _>::new(1.5 / n as f64, tg.eos(), terms, params, tg.domain(), par).unwrap();
        let dt = model.dt(&p).unwrap();
        for _ in 0..40 {
            model.step(&mut p, dt).unwrap();
        }
        let ke = model.diagnostics(&p).unwrap().kinetic_energy;
        (model.neighbour_builds(), ke, state(&p))
    };
    let (fresh, ke_fresh, _) = run(false, Par::Seq);
    let (kept, ke_kept, s_kept) = run(true, Par::Seq);
    assert_eq!(fresh, 40);
    // A step moves a particle by about 0.04 Δx here and the lists allow 0.075 Δx: at least
    // every other step keeps them.
    assert!(kept <= 20, "{kept} builds in 40 steps");
    assert!(
        (ke_kept - ke_fresh).abs() <= 1e-12 * ke_fresh,
        "kinetic energy {ke_kept} with reuse against {ke_fresh}"
    );
    #[cfg(feature = "rayon")]
    {
        let (_, _, s_par) = run(true, Par::rayon());
        assert!(s_par == s_kept, "rayon differs from serial with reuse");
    }
    #[cfg(not(feature = "rayon"))]
    let _ = s_kept;
}
