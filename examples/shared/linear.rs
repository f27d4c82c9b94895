//! The linear (von Neumann) stability analysis of the model about rest, shared by
//! `examples/diagnosis.rs` and `examples/stability.rs`.

use nalgebra::{Complex, SMatrix, SVector, Vector2};
use sphi::model::{Eos, Integrator, Model, ModelParticles, Params, Physics, Scheme};
use sphi::scene::TaylorGreen;
use sphi::{Filter, Par};
use std::f64::consts::PI;

type C = Complex<f64>;
type Sym = SMatrix<C, 6, 6>;

/// The lattice of the linear analysis: n × n particles in the periodic unit square.
pub const LATTICE: usize = 24;
/// Relative size of the probing perturbations.
const EPS: f64 = 1e-6;

/// A model of the Taylor–Green set-up with background pressure `p0`.
fn model<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64> + Default>(
    hdx: f64,
    textbook: bool,
    physics: P,
    p0: f64,
    n: usize,
) -> Result<Model<F, 2, N, f64, P, S>, sphi::Error> {
    let tg = TaylorGreen::default();
    let eos = Eos::new(tg.rho0, tg.eos().c0, p0)?;
    let params = Params {
        textbook,
        ..Params::default()
    };
    Model::new(hdx / n as f64, eos, physics, params, tg.domain(), Par::Seq)
}

/// Rest on the lattice, plus `amp` × (cos or sin)(k·x) in variable `var` (0–1 x, 2–3 u, 4 ρ, 5 p).
fn perturbed(
    n: usize,
    p0: f64,
    k: Vector2<f64>,
    var: usize,
    amp: f64,
    sin: bool,
) -> ModelParticles<f64, 2> {
    let dx = 1.0 / n as f64;
    let mut p = ModelParticles::<f64, 2>::default();
    for idx in 0..n * n {
        let mut x = Vector2::new((idx % n) as f64 + 0.5, (idx / n) as f64 + 0.5) * dx;
        let phase = k.dot(&x);
        let s = amp * if sin { phase.sin() } else { phase.cos() };
        let mut u = Vector2::zeros();
        let (mut rho, mut pr) = (1.0, p0);
        match var {
            0 | 1 => x[var] += s,
            2 | 3 => u[var - 2] = s,
            4 => rho += s,
            _ => pr += s,
        }
        // The mass of the unperturbed particle: ρ perturbs the volume m/ρ.
        p.push(x, u, dx * dx, rho, pr)
            .expect("a valid lattice particle");
    }
    p
}

/// The symbol J(k) of the linearised right-hand side, by Fourier probing.
fn symbol<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64>>(
    m: &mut Model<F, 2, N, f64, P, S>,
    n: usize,
    p0: f64,
    c0: f64,
    k: Vector2<f64>,
) -> Result<Sym, sphi::Error> {
    let dx = 1.0 / n as f64;
    let scale = [dx, dx, c0, c0, 1.0, c0 * c0];
    let mut j = Sym::zeros();
    for var in 0..6 {
        let amp = EPS * scale[var];
        let mut col = [C::new(0.0, 0.0); 6];
        for (sin, unit) in [(false, C::new(1.0, 0.0)), (true, C::new(0.0, 1.0))] {
            let mut resp = [[C::new(0.0, 0.0); 6]; 2];
            for (side, sign) in [(0, 1.0), (1, -1.0)] {
                let mut p = perturbed(n, p0, k, var, sign * amp, sin);
                let r = m.rates(&mut p)?;
                // Project every particle's response onto the mode: (1/n²) Σ R_i e^{−ik·x_i}.
                let mut acc = [C::new(0.0, 0.0); 6];
                for i in 0..p.len() {
                    let e = C::from_polar(1.0, -k.dot(&p.x()[i]));
                    let vals = [
                        p.u()[i].x,
                        p.u()[i].y,
                        r.velocity[i].x,
                        r.velocity[i].y,
                        r.density[i],
                        r.pressure[i],
                    ];
                    for (a, v) in acc.iter_mut().zip(vals) {
                        *a += e * v;
                    }
                }
                resp[side] = acc;
            }
            for q in 0..6 {
                col[q] += unit * (resp[0][q] - resp[1][q]) / (2.0 * amp * (n * n) as f64);
            }
        }
        for q in 0..6 {
            j[(q, var)] = col[q];
        }
    }
    Ok(j)
}

/// log ρ(A) by Gelfand's formula, ρ(A) = lim ‖A^{2^m}‖^{1/2^m}, squaring with renormalisation:
/// robust where an iterative eigensolver may stall on the defective matrices of a step.
fn log_spectral_radius(a: &Sym) -> f64 {
    const SQUARINGS: i32 = 40;
    let norm = |m: &Sym| m.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let n0 = norm(a);
    if n0 == 0.0 {
        return f64::NEG_INFINITY;
    }
    let mut b = a / C::new(n0, 0.0);
    let mut log = n0.ln();
    for _ in 0..SQUARINGS {
        b = b * b;
        let nb = norm(&b);
        if nb == 0.0 {
            return f64::NEG_INFINITY;
        }
        log = 2.0 * log + nb.ln();
        b /= C::new(nb, 0.0);
    }
    log / 2f64.powi(SQUARINGS)
}

/// The largest real part of the eigenvalues of J: log ρ(e^{Jτ})/τ, with e^{Jτ} by a Taylor series
/// at a τ small enough for it to converge fast.
fn growth_rate(j: &Sym) -> f64 {
    let scale = j.iter().map(|c| c.norm()).fold(0.0, f64::max).max(1e-300);
    let tau = 0.05 / scale;
    let mut e = Sym::identity();
    let mut term = Sym::identity();
    for k in 1..30 {
        term = term * j * C::new(tau / k as f64, 0.0);
        e += term;
    }
    log_spectral_radius(&e) / tau
}

/// One step of an integrator for dy/dt = J y (y = x, u, ρ, p), as a matrix.
fn step_matrix(j: &Sym, dt: f64, integrator: Integrator) -> Sym {
    let mut a = Sym::zeros();
    for b in 0..6 {
        let mut y = SVector::<C, 6>::zeros();
        y[b] = C::new(1.0, 0.0);
        let rate = |y: &SVector<C, 6>| j * y;
        let h = C::new(0.5 * dt, 0.0);
        let d = C::new(dt, 0.0);
        let out = match integrator {
            Integrator::Midpoint => {
                let r1 = rate(&y);
                let ys = y + r1 * h;
                let r2 = rate(&ys);
                let mut o = y + r2 * d;
                for q in 0..2 {
                    o[q] = y[q] + (y[q + 2] + o[q + 2]) * h;
                }
                o
            }
            Integrator::Symplectic => {
                let r1 = rate(&y);
                let mut yh = y + r1 * h;
                for q in 0..2 {
                    yh[q] = y[q] + y[q + 2] * h;
                }
                let r2 = rate(&yh);
                let mut y1 = yh;
                for q in 0..2 {
                    y1[q + 2] = y[q + 2] + r2[q + 2] * d;
                    y1[q] = y[q] + (y[q + 2] + y1[q + 2]) * h;
                }
                let r3 = rate(&y1);
                for q in 4..6 {
                    y1[q] = yh[q] + r3[q] * h;
                }
                y1
            }
        };
        a.set_column(b, &out);
    }
    a
}

/// Growth per unit time below which a run to t = 1 counts as stable.
pub const GROWTH_TOL: f64 = 0.1;

/// The linear analysis of one configuration: (growth rate, its k, largest stable CFL per
/// integrator).
pub struct Linear {
    pub growth: f64,
    pub k: (usize, usize),
    pub cfl: [f64; 2],
}

pub fn linear<F: Filter, const N: usize, P: Physics<f64, 2>, S: Scheme<f64> + Default>(
    hdx: f64,
    textbook: bool,
    physics: P,
    p0: f64,
) -> Result<Linear, sphi::Error> {
    let n = LATTICE;
    let mut m = model::<F, N, P, S>(hdx, textbook, physics, p0, n)?;
    let c0 = TaylorGreen::default().eos().c0;
    let mut syms = Vec::new();
    for m1 in 0..=n / 2 {
        for m2 in 0..=m1 {
            let k = Vector2::new(m1 as f64, m2 as f64) * (2.0 * PI);
            syms.push(((m1, m2), symbol(&mut m, n, p0, c0, k)?));
        }
    }
    let (mut growth, mut at) = (f64::NEG_INFINITY, (0, 0));
    for (k, j) in &syms {
        let g = growth_rate(j);
        if g > growth {
            growth = g;
            at = *k;
        }
    }
    let h = hdx / n as f64;
    let mut cfl = [0.0; 2];
    for (slot, integrator) in [Integrator::Midpoint, Integrator::Symplectic]
        .into_iter()
        .enumerate()
    {
        let stable = |c: f64| {
            let dt = c * h / c0;
            syms.iter().all(|(_, j)| {
                log_spectral_radius(&step_matrix(j, dt, integrator)) / dt <= GROWTH_TOL
            })
        };
        let (mut lo, mut hi) = (0.0, 2.0);
        if stable(hi) {
            lo = hi;
        } else {
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if stable(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        cfl[slot] = lo;
    }
    Ok(Linear { growth, k: at, cfl })
}
