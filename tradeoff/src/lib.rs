//! The speed–accuracy sweep of `sphi`: for each configuration, the error it reaches and what
//! it costs, on a static operator case and on the Taylor–Green vortex; then the Pareto set.
//!
//! Written as a downstream crate writes it: only `sphi`'s public API, and a harness generic over
//! the filter `F`, the dimension `D`, the order `N` and the scalar `T` ([`static_case`]), or over
//! `F`, `N` and the model's scheme ([`vortex`]). `src/main.rs` runs the grid of `docs/tradeoff.md`.

#[path = "../../examples/shared/linear.rs"]
#[allow(dead_code)]
mod linear;

use nalgebra::SVector;
use sphi::model::{
    Adjoint, FickianShifting, Integrator, Lambda42, LaplacianViscosity, Lattice, Model,
    ModelParticles, NoBodyForce, NoDiffusion, NoShifting, Paper, Params, Physics, Scheme, Terms,
    remesh,
};
use sphi::ops::FluidOutputs;
use sphi::scene::TaylorGreen;
use sphi::{CellList, Domain, Fields, Filter, FitForm, Neighbours, Par, Particles, Real, Sph};
use sphi_support::measure::{seconds_per_call, xorshift};
use std::time::Instant;

/// What a configuration costs, with the error it reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// The case's error (max-norm relative for the static case, L2 velocity error for the vortex).
    pub error: f64,
    /// Wall seconds per step (per evaluation, for the static case) on one core.
    pub step_seq: f64,
    /// The same with rayon on every core.
    pub step_par: f64,
    /// Steps per unit simulated time (1 for the static case).
    pub steps_per_time: f64,
    /// Neighbours per particle (the particle itself included).
    pub neighbours: f64,
    /// Largest stable CFL number of the linearised model on the lattice (NaN where not
    /// computed: the static case, or when asked not to).
    pub cfl_max: f64,
}

impl Cost {
    /// Wall seconds per unit simulated time on one core.
    pub fn per_time_seq(&self) -> f64 {
        self.step_seq * self.steps_per_time
    }
    /// Wall seconds per unit simulated time with rayon.
    pub fn per_time_par(&self) -> f64 {
        self.step_par * self.steps_per_time
    }
}

/// A point that ran, or one that failed (kept, with why: an unstable configuration is a result).
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It ran; its error and cost.
    Done(Cost),
    /// It did not: the reason.
    Failed(String),
}

/// One point of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `"lattice"`, `"perturbed"` (the static case) or `"vortex"`.
    pub case: &'static str,
    /// Filter name ([`Filter::NAME`]).
    pub filter: &'static str,
    /// Order n.
    pub order: usize,
    /// Model variant ([`Variant::name`]) or, for the static case, `"textbook"` / `"sph-i"`.
    pub model: &'static str,
    /// h/Δx.
    pub hdx: f64,
    /// Particles per unit length.
    pub resolution: usize,
    /// What it gave.
    pub outcome: Outcome,
    /// On the Pareto front of its case (no other point of the case is both cheaper and more
    /// accurate); set by [`mark_pareto`].
    pub pareto: bool,
}

impl Point {
    /// The cost, if it ran.
    pub fn cost(&self) -> Option<&Cost> {
        match &self.outcome {
            Outcome::Done(c) => Some(c),
            Outcome::Failed(_) => None,
        }
    }
}

/// Marks the Pareto front of each case, by one-core wall time per unit time against error.
pub fn mark_pareto(points: &mut [Point]) {
    let snapshot: Vec<(usize, &'static str, f64, f64)> = points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| p.cost().map(|c| (k, p.case, c.per_time_seq(), c.error)))
        .filter(|(_, _, t, e)| t.is_finite() && e.is_finite())
        .collect();
    for p in points.iter_mut() {
        p.pareto = false;
    }
    for &(k, case, t, e) in &snapshot {
        let dominated = snapshot
            .iter()
            .any(|&(j, c, t2, e2)| j != k && c == case && t2 <= t && e2 <= e && (t2 < t || e2 < e));
        points[k].pareto = !dominated;
    }
}

/// The static case of `docs/accuracy.md`: D(u|φ) of u_a = Π_b sin 2πx_b on an n^D lattice in the
/// periodic unit box (jittered by up to ±¼Δx per axis when `perturbed`), against the exact
/// divergence, max-norm relative to its maximum. SPH-i (`textbook == false`) runs the FIT first
/// and its cost counts; textbook SPH reads the particle fields directly (order 0 only).
pub fn static_case<F: Filter, const D: usize, const N: usize, T: Real>(
    n: usize,
    hdx: f64,
    perturbed: bool,
    textbook: bool,
    timing: f64,
) -> Outcome {
    let run = || -> Result<Cost, sphi::Error> {
        let dx = 1.0 / n as f64;
        let tau = 2.0 * std::f64::consts::PI;
        let mut seed = 0x9E37_79B9_7F4A_7C15_u64 ^ (n as u64);
        let mut p = Particles::<T, D>::new();
        let mut exact = Vec::new();
        for k in 0..n.pow(D as u32) {
            let mut rem = k;
            let x = SVector::<f64, D>::from_fn(|_, _| {
                let i = rem % n;
                rem /= n;
                let j = if perturbed {
                    0.5 * (xorshift(&mut seed) - 0.5)
                } else {
                    0.0
                };
                ((i as f64 + 0.5 + j) * dx).rem_euclid(1.0)
            });
            let s: Vec<f64> = (0..D).map(|a| (tau * x[a]).sin()).collect();
            let f: f64 = s.iter().product();
            let div: f64 = (0..D)
                .map(|a| {
                    tau * (tau * x[a]).cos()
                        * (0..D).filter(|&b| b != a).map(|b| s[b]).product::<f64>()
                })
                .sum();
            let xt = x.map(T::of);
            p.push(
                xt,
                SVector::from_element(T::of(f)),
                T::of(dx.powi(D as i32)),
                T::one(),
                T::of(f),
            )?;
            exact.push(div);
        }
        let sph = Sph::<F, D, N, T>::new(T::of(hdx * dx))?;
        let mut cells = CellList::new();
        // The cell list sorts the particles: sort the exact values with them.
        let ids: Vec<usize> = (0..p.len()).collect();
        let mut tagged = Particles::<T, D, sphi::particles::Heap, usize>::default();
        for (i, &id) in ids.iter().enumerate() {
            tagged.push_with(p.x()[i], p.u()[i], p.m()[i], p.rho()[i], p.p()[i], id)?;
        }
        cells.rebuild(&mut tagged, &Domain::unit_periodic(), sph.radius())?;
        let exact: Vec<f64> = tagged.extra().iter().map(|&id| exact[id]).collect();
        let len = tagged.len();
        let mut pairs = 0usize;
        for i in 0..len {
            cells.for_each(tagged.x(), i, |_, _, _| pairs += 1)?;
        }
        let base = Fields::textbook(
            tagged.x(),
            tagged.vol(),
            tagged.rho(),
            tagged.p(),
            tagged.u(),
        );
        let (mut rf, mut pf, mut uf) = (
            vec![T::zero(); len],
            vec![T::zero(); len],
            vec![SVector::zeros(); len],
        );
        let mut div = vec![T::zero(); len];
        let mut once = |par: Par, div: &mut [T]| -> Result<(), sphi::Error> {
            if textbook {
                sph.divergence(par, &cells, &base, div)
            } else {
                let out = FluidOutputs {
                    rho: &mut rf,
                    p: &mut pf,
                    u: &mut uf,
                };
                sph.fit(par, &cells, FitForm::Direct, &base, out)?;
                let f = Fields {
                    rho_f: &rf,
                    p_f: &pf,
                    u_f: &uf,
                    ..base
                };
                sph.divergence(par, &cells, &f, div)
            }
        };
        once(Par::Seq, &mut div)?;
        let peak = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let error = div
            .iter()
            .zip(&exact)
            .map(|(d, e)| (d.as_f64() - e).abs())
            .fold(0.0, f64::max)
            / peak;
        let mut scratch = div.clone();
        let step_seq = seconds_per_call(timing, || once(Par::Seq, &mut scratch).unwrap_or(()));
        let step_par = seconds_per_call(timing, || once(Par::rayon(), &mut scratch).unwrap_or(()));
        Ok(Cost {
            error,
            step_seq,
            step_par,
            steps_per_time: 1.0,
            neighbours: pairs as f64 / len as f64,
            cfl_max: f64::NAN,
        })
    };
    match run() {
        Ok(c) if c.error.is_finite() => Outcome::Done(c),
        Ok(c) => Outcome::Failed(format!("non-finite error {}", c.error)),
        Err(e) => Outcome::Failed(e.to_string()),
    }
}

/// The model variants of the vortex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Textbook weakly compressible SPH: order 0, the FIT skipped, the paper's operators,
    /// midpoint integrator, Fickian shifting 0.3 (the driver's `--baseline`).
    Textbook,
    /// Textbook SPH remeshed with Λ₄,₂ after every step, symplectic, no shifting: its best
    /// variant in `docs/validation.md`.
    TextbookRemeshed,
    /// The paper's SPH-i: its operators (3.24)–(3.27), midpoint integrator, shifting 0.3.
    Paper,
    /// SPH-i with the adjoint momentum operators, the symplectic integrator and remeshing with
    /// Λ₄,₂ after every step (the driver's default, `docs/validation.md`).
    Ordered,
}

impl Variant {
    /// Name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Textbook => "textbook",
            Variant::TextbookRemeshed => "textbook remeshed",
            Variant::Paper => "sph-i paper",
            Variant::Ordered => "sph-i ordered",
        }
    }
}

/// The Taylor–Green vortex (`sphi::scene::TaylorGreen`, Re = 100, Ma = 0.1) at `n` particles
/// per unit length and h/Δx = `hdx`, run with rayon to `t_end` at CFL 0.25: L2 velocity error
/// against the analytic solution; the one-core cost per step from `seq_steps` further steps
/// of a fresh run; the largest stable CFL number from the linear analysis when `linear`.
pub fn vortex<F: Filter, const N: usize>(
    variant: Variant,
    n: usize,
    hdx: f64,
    t_end: f64,
    seq_steps: usize,
    linear: bool,
) -> Outcome {
    let tg = TaylorGreen::default();
    let mu = tg.nu() * tg.rho0;
    let shifted = Terms::new(
        LaplacianViscosity { mu },
        NoDiffusion,
        NoBodyForce,
        FickianShifting { coefficient: 0.3 },
    );
    let plain = Terms::new(
        LaplacianViscosity { mu },
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    let result = match variant {
        Variant::Textbook => {
            run::<F, N, _, Paper>(variant, shifted, n, hdx, t_end, seq_steps, linear)
        }
        Variant::TextbookRemeshed => {
            run::<F, N, _, Paper>(variant, plain, n, hdx, t_end, seq_steps, linear)
        }
        Variant::Paper => run::<F, N, _, Paper>(variant, shifted, n, hdx, t_end, seq_steps, linear),
        Variant::Ordered => {
            run::<F, N, _, Adjoint>(variant, plain, n, hdx, t_end, seq_steps, linear)
        }
    };
    match result {
        Ok(c) => Outcome::Done(c),
        Err(e) => Outcome::Failed(e),
    }
}

fn run<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64> + Default>(
    variant: Variant,
    physics: P,
    n: usize,
    hdx: f64,
    t_end: f64,
    seq_steps: usize,
    linear: bool,
) -> Result<Cost, String> {
    let tg = TaylorGreen::default();
    let h = hdx / n as f64;
    let textbook = matches!(variant, Variant::Textbook | Variant::TextbookRemeshed);
    let remeshed = matches!(variant, Variant::Ordered | Variant::TextbookRemeshed);
    let integrator = if remeshed {
        Integrator::Symplectic
    } else {
        Integrator::Midpoint
    };
    let params = Params {
        textbook,
        integrator,
        ..Params::default()
    };
    let lattice = Lattice::new(tg.domain(), 1.0 / n as f64).map_err(|e| e.to_string())?;
    let model = |par: Par| {
        Model::<F, 2, N, f64, P, S>::new(h, tg.eos(), physics, params, tg.domain(), par)
            .map_err(|e| e.to_string())
    };
    let step = |m: &mut Model<F, 2, N, f64, P, S>, p: &mut ModelParticles<f64, 2>, dt: f64| {
        m.step(p, dt).map_err(|e| e.to_string())?;
        if remeshed {
            remesh::<Lambda42, f64, 2>(p, &lattice).map_err(|e| format!("remeshing: {e}"))?;
        }
        Ok::<(), String>(())
    };
    // The run: error and the parallel cost.
    let mut m = model(Par::rayon())?;
    let mut p = tg.particles(n).map_err(|e| e.to_string())?;
    let start = Instant::now();
    while m.time() < t_end * (1.0 - 1e-12) {
        let dt = m.dt(&p).map_err(|e| e.to_string())?.min(t_end - m.time());
        step(&mut m, &mut p, dt)?;
    }
    let steps = m.steps();
    let step_par = start.elapsed().as_secs_f64() / steps as f64;
    let error = tg.errors(t_end, &p).map_err(|e| e.to_string())?.l2;
    // One core: a few steps of a fresh run.
    let mut m = model(Par::Seq)?;
    let mut q = tg.particles(n).map_err(|e| e.to_string())?;
    let dt = m.dt(&q).map_err(|e| e.to_string())?;
    step(&mut m, &mut q, dt)?; // warm-up
    let start = Instant::now();
    for _ in 0..seq_steps.max(1) {
        step(&mut m, &mut q, dt)?;
    }
    let step_seq = start.elapsed().as_secs_f64() / seq_steps.max(1) as f64;
    let mut cells = CellList::new();
    let mut r = tg.particles(n).map_err(|e| e.to_string())?;
    cells
        .rebuild(&mut r, &tg.domain(), h * F::SUPPORT)
        .map_err(|e| e.to_string())?;
    let mut pairs = 0usize;
    for i in 0..r.len() {
        cells
            .for_each(r.x(), i, |_, _, _| pairs += 1)
            .map_err(|e| e.to_string())?;
    }
    let cfl_max = if linear {
        linear::linear::<F, N, P, S>(hdx, textbook, physics, 0.0)
            .map(|l| {
                l.cfl[if integrator == Integrator::Midpoint {
                    0
                } else {
                    1
                }]
            })
            .unwrap_or(f64::NAN)
    } else {
        f64::NAN
    };
    Ok(Cost {
        error,
        step_seq,
        step_par,
        steps_per_time: steps as f64 / t_end,
        neighbours: pairs as f64 / r.len() as f64,
        cfl_max,
    })
}
