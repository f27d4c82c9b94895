//! The moment-corrected kernels (`sphi::ops::corrected`) against what they promise, by routes
//! independent of the correction: DIT∘FIT reproduces every polynomial of degree 2N + 1 exactly
//! (φ_N ∗ w does, by the deconvolution identity), D(u|φ) gives ∇·u exactly for such velocity
//! fields, on random particle sets and where the box cuts the support; and on the jittered
//! lattice the corrected operators converge at more than second order at fixed h/Δx.

use crate::common::Lcg;
use nalgebra::SVector;
use sphi::ops::corrected::{MAX_DEGREE, Targets};
use sphi::{CellList, Domain, Fields, Filter, Par, Particles, Sph};
use sphi_support::measure::convergence_order;

/// `side`^D particles of spacing `dx` in the box [0, side·dx]^D (not periodic, so that the box
/// cuts the supports near its faces), jittered by up to ±`jitter`·dx, or uniformly random where
/// `jitter` is `None`.
fn set<const D: usize>(side: usize, dx: f64, jitter: Option<f64>, seed: u64) -> Particles<f64, D> {
    let mut rng = Lcg(seed);
    let mut p = Particles::<f64, D>::new();
    let count = side.pow(D as u32);
    let vol = dx.powi(D as i32);
    for k in 0..count {
        let mut x = SVector::<f64, D>::zeros();
        let mut rem = k;
        for a in 0..D {
            let c = (rem % side) as f64;
            rem /= side;
            x[a] = match jitter {
                Some(j) => (c + 0.5 + j * (2.0 * rng.next() - 1.0)) * dx,
                None => rng.next() * side as f64 * dx,
            };
        }
        p.push(x, SVector::zeros(), vol, 1.0, 0.0).unwrap();
    }
    p
}

/// A polynomial of degree `m` in D variables with fixed pseudo-random coefficients, and its
/// gradient, both by direct evaluation of the monomials (independent of the crate's basis).
fn poly<const D: usize>(
    m: usize,
    seed: u64,
) -> impl Fn(&SVector<f64, D>) -> (f64, SVector<f64, D>) {
    let mut rng = Lcg(seed);
    let mut terms: Vec<(f64, [u32; D])> = Vec::new();
    let mut e = [0u32; D];
    loop {
        if e.iter().sum::<u32>() as usize <= m {
            terms.push((2.0 * rng.next() - 1.0, e));
        }
        // Next exponent vector in [0, m]^D.
        let mut a = 0;
        loop {
            if a == D {
                return move |x: &SVector<f64, D>| {
                    let mut v = 0.0;
                    let mut g = SVector::<f64, D>::zeros();
                    for (c, e) in &terms {
                        let t: f64 = (0..D).map(|a| x[a].powi(e[a] as i32)).product();
                        v += c * t;
                        for b in 0..D {
                            if e[b] > 0 {
                                let d: f64 = (0..D)
                                    .map(|a| {
                                        if a == b {
                                            e[a] as f64 * x[a].powi(e[a] as i32 - 1)
                                        } else {
                                            x[a].powi(e[a] as i32)
                                        }
                                    })
                                    .product();
                                g[b] += c * d;
                            }
                        }
                    }
                    (v, g)
                };
            }
            e[a] += 1;
            if e[a] as usize <= m {
                break;
            }
            e[a] = 0;
            a += 1;
        }
    }
}

/// DIT∘FIT of p and D(u|φ) of u = (p, p, …) on `x`, against p and Σ_a ∂_a p, relative to the
/// largest |p| and |∇·u|.
fn reproduction<F: Filter, const D: usize, const N: usize>(
    mut particles: Particles<f64, D>,
    h: f64,
    m: usize,
    poly_degree: usize,
) -> (f64, f64) {
    let sph = Sph::<F, D, N, f64>::new(h).unwrap();
    let lo = particles.x().iter().fold([f64::MAX; D], |mut l, x| {
        for a in 0..D {
            l[a] = l[a].min(x[a] - 1.0);
        }
        l
    });
    let hi = particles.x().iter().fold([f64::MIN; D], |mut u, x| {
        for a in 0..D {
            u[a] = u[a].max(x[a] + 1.0);
        }
        u
    });
    let domain = Domain::new(lo, hi, [false; D]).unwrap();
    let mut cells = CellList::new();
    cells
        .rebuild(&mut particles, &domain, sph.radius())
        .unwrap();
    let (x, vol) = (particles.x(), particles.vol());
    let c = sph
        .corrections(Par::Seq, &cells, x, vol, m, Targets::Kernels)
        .unwrap_or_else(|e| panic!("{} n={N} {D}D, h = {h}: {e}", F::NAME));
    let p = poly::<D>(poly_degree, 7 + poly_degree as u64);
    let values: Vec<f64> = x.iter().map(|x| p(x).0).collect();
    let mut filtered = vec![0.0; x.len()];
    sph.fit_corrected(Par::Seq, &cells, &c, x, vol, &values, &mut filtered)
        .unwrap();
    let mut back = vec![0.0; x.len()];
    sph.dit_corrected(Par::Seq, &cells, &c, x, vol, &filtered, &mut back)
        .unwrap();
    let scale = values.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let e_dit = back
        .iter()
        .zip(&values)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()))
        / scale;
    // D(u|φ) with ρ = 1: ⟨ρ⟩ = 1 and ũ = FIT(u).
    let u: Vec<SVector<f64, D>> = values.iter().map(|&v| SVector::repeat(v)).collect();
    let mut u_f = vec![SVector::zeros(); x.len()];
    sph.fit_corrected(Par::Seq, &cells, &c, x, vol, &u, &mut u_f)
        .unwrap();
    let ones = vec![1.0; x.len()];
    let zeros = vec![0.0; x.len()];
    let f = Fields {
        x,
        vol,
        rho: &ones,
        p: &zeros,
        u: &u,
        rho_f: &ones,
        p_f: &zeros,
        u_f: &u_f,
    };
    let mut div = vec![0.0; x.len()];
    sph.divergence_corrected(Par::Seq, &cells, &c, &f, &mut div)
        .unwrap();
    let exact: Vec<f64> = x.iter().map(|x| p(x).1.sum()).collect();
    let dscale = exact.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let e_div = div
        .iter()
        .zip(&exact)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()))
        / dscale;
    (e_dit, e_div)
}

/// Degree 2N + 1, capped at the basis' largest (5).
fn degree(n: usize) -> usize {
    (2 * n + 1).min(MAX_DEGREE)
}

/// Round-off bound for "exact": the corrections solve a K × K system whose condition grows
/// with the degree, and at a corner of the box the corrected kernel extrapolates from a
/// quarter of its support. Measured worst cases: about 1e-11 at degree 3, 3e-7 at degree 5
/// (rational-9 in 3D). The control asserts that one degree more misses by at least a hundred
/// times as much (the smallest ratio measured is about 1e4), so "exact" is told from
/// "inexact" by the data, not by the bound alone.
const EXACT: f64 = 1e-6;
const GAP: f64 = 100.0;

/// h/Δx large enough that the corner particles see more neighbours than the basis has
/// functions (21 at degree 5 in 2D).
fn hdx(m: usize) -> f64 {
    if m <= 3 { 3.0 } else { 3.5 }
}

fn reproduce_2d<F: Filter, const N: usize>() {
    let m = degree(N);
    let dx = 0.1;
    for (jitter, seed) in [(Some(0.25), 1), (Some(0.5), 2), (None, 3)] {
        let side = 14;
        let p = set::<2>(side, dx, jitter, seed);
        let (e_dit, e_div) = reproduction::<F, 2, N>(p.clone(), hdx(m) * dx, m, m);
        let (miss_dit, miss_div) = reproduction::<F, 2, N>(p, hdx(m) * dx, m, m + 1);
        let (exact, miss) = (e_dit.max(e_div), miss_dit.max(miss_div));
        assert!(
            exact < EXACT && miss > GAP * exact,
            "{} n={N} 2D {jitter:?}: degree {m}: DIT∘FIT {e_dit:.2e}, D(u|φ) {e_div:.2e}; \
             degree {}: {miss_dit:.2e}, {miss_div:.2e}",
            F::NAME,
            m + 1
        );
    }
}

fn reproduce_3d<F: Filter, const N: usize>() {
    let dx = 0.1;
    let m = degree(N);
    let p = set::<3>(8, dx, Some(0.3), 11);
    let (e_dit, e_div) = reproduction::<F, 3, N>(p.clone(), 3.0 * dx, m, m);
    let (miss_dit, miss_div) = reproduction::<F, 3, N>(p, 3.0 * dx, m, m + 1);
    let (exact, miss) = (e_dit.max(e_div), miss_dit.max(miss_div));
    assert!(
        exact < EXACT && miss > GAP * exact,
        "{} n={N} 3D: degree {m}: DIT∘FIT {e_dit:.2e}, D(u|φ) {e_div:.2e}; \
         degree {}: {miss_dit:.2e}, {miss_div:.2e}",
        F::NAME,
        m + 1
    );
}

macro_rules! reproduce_all {
    ($f:ty, [$($n:literal)*]) => {
        $( reproduce_2d::<$f, $n>(); <Order<$n> as ThreeD>::run::<$f>(); )*
    };
}

/// 3D at orders 0–2 only, chosen by type so that the higher orders are not compiled: from
/// N = 2 on the degree is capped at 5. (A literal forwarded by `for_all_filters!` is opaque to
/// a second macro's literal patterns, hence a trait rather than a macro match.)
struct Order<const N: usize>;
trait ThreeD {
    fn run<F: Filter>();
}
macro_rules! three_d {
    (on: $($n:literal)*; off: $($m:literal)*) => {
        $( impl ThreeD for Order<$n> { fn run<F: Filter>() { reproduce_3d::<F, $n>() } } )*
        $( impl ThreeD for Order<$m> { fn run<F: Filter>() {} } )*
    };
}
three_d!(on: 0 1 2; off: 3 4 5 6 7 8);

/// Exact for polynomials of degree 2N + 1 on jittered, strongly jittered and fully random sets
/// whose supports the box cuts, for every filter and order, in 2D, and in 3D at every degree (N ≤ 2).
#[test]
fn corrected_operators_reproduce_polynomials() {
    for_all_filters!(reproduce_all);
}

/// The antisymmetrised gradient conserves momentum on a disordered set: the pressure forces
/// −V_i Σ_j V_j (p_i + p_j) Â_ij sum to zero to round-off (a conservation law, independent of
/// the corrections' values), for any field; the consistent difference form does not (the
/// control), which is what `docs/boundaries.md` section 3 measures.
#[test]
fn the_antisymmetrised_gradient_conserves_momentum() {
    fn check<F: Filter, const N: usize>(targets: Targets) {
        let mut particles = set::<2>(14, 0.1, None, 5);
        let sph = Sph::<F, 2, N, f64>::new(0.25).unwrap();
        let domain = Domain::new([-1.0, -1.0], [2.5, 2.5], [false; 2]).unwrap();
        let mut cells = CellList::new();
        cells
            .rebuild(&mut particles, &domain, sph.radius())
            .unwrap();
        let (x, vol) = (particles.x(), particles.vol());
        let c = sph
            .corrections(Par::Seq, &cells, x, vol, 3, targets)
            .unwrap();
        let mut rng = Lcg(17);
        let p: Vec<f64> = x.iter().map(|_| 2.0 * rng.next() - 1.0).collect();
        let residual = |g: &[SVector<f64, 2>]| {
            let sum: SVector<f64, 2> = g.iter().zip(vol).map(|(g, v)| g * *v).sum();
            let abs: f64 = g.iter().zip(vol).map(|(g, v)| g.norm() * v).sum();
            sum.norm() / abs
        };
        let mut g = vec![SVector::zeros(); x.len()];
        sph.gradient_conservative(Par::Seq, &cells, &c, x, vol, &p, &mut g)
            .unwrap();
        let conservative = residual(&g);
        sph.gradient_corrected(Par::Seq, &cells, &c, x, vol, &p, &mut g)
            .unwrap();
        let difference = residual(&g);
        assert!(
            conservative < 1e-13 && difference > 1e-6,
            "{} n={N} {targets:?}: residual {conservative:.2e} (antisymmetrised), \
             {difference:.2e} (difference form)",
            F::NAME
        );
    }
    check::<sphi::Rational<9>, 1>(Targets::Kernels);
    check::<sphi::WendlandC6, 1>(Targets::Kernels);
    check::<sphi::WendlandC6, 0>(Targets::Identity);
}

/// The jittered N × N lattice of the periodic unit square (±¼Δx per axis, seeded) with
/// f = sin 2πx sin 2πy and u = (f, f): D(u|φ) and DIT∘FIT errors (max-norm, relative to the
/// largest exact value) against ∇·u = 2π(cos 2πx sin 2πy + sin 2πx cos 2πy) and f, for the
/// corrected operators of degree `m` (or the plain ones for `None`).
fn jittered_errors<F: Filter, const N: usize>(n: usize, hdx: f64, m: Option<usize>) -> (f64, f64) {
    use std::f64::consts::TAU;
    let dx = 1.0 / n as f64;
    let mut rng = Lcg(0x5EED ^ n as u64);
    let mut particles = Particles::<f64, 2>::new();
    for k in 0..n * n {
        let mut jit = || 0.25 * (2.0 * rng.next() - 1.0);
        let x = SVector::<f64, 2>::new(
            ((k % n) as f64 + 0.5 + jit()) * dx,
            ((k / n) as f64 + 0.5 + jit()) * dx,
        );
        let f = (TAU * x.x).sin() * (TAU * x.y).sin();
        particles
            .push(x, SVector::repeat(f), dx * dx, 1.0, f)
            .unwrap();
    }
    let sph = Sph::<F, 2, N, f64>::new(hdx * dx).unwrap();
    let mut cells = CellList::new();
    cells
        .rebuild(&mut particles, &Domain::unit_periodic(), sph.radius())
        .unwrap();
    let (x, vol, len) = (particles.x(), particles.vol(), particles.len());
    let values = particles.p().to_vec();
    let base = Fields::textbook(x, vol, particles.rho(), particles.p(), particles.u());
    let (mut pf, mut uf) = (vec![0.0; len], vec![SVector::zeros(); len]);
    let (mut div, mut back) = (vec![0.0; len], vec![0.0; len]);
    let ones = vec![1.0; len];
    match m {
        Some(m) => {
            let c = sph
                .corrections(Par::Seq, &cells, x, vol, m, Targets::Kernels)
                .unwrap();
            sph.fit_corrected(Par::Seq, &cells, &c, x, vol, &values, &mut pf)
                .unwrap();
            sph.fit_corrected(Par::Seq, &cells, &c, x, vol, base.u, &mut uf)
                .unwrap();
            let f = Fields {
                rho_f: &ones,
                p_f: &pf,
                u_f: &uf,
                ..base
            };
            sph.divergence_corrected(Par::Seq, &cells, &c, &f, &mut div)
                .unwrap();
            sph.dit_corrected(Par::Seq, &cells, &c, x, vol, &pf, &mut back)
                .unwrap();
        }
        None => {
            let mut rf = vec![0.0; len];
            let out = sphi::ops::FluidOutputs {
                rho: &mut rf,
                p: &mut pf,
                u: &mut uf,
            };
            sph.fit(Par::Seq, &cells, sphi::FitForm::Direct, &base, out)
                .unwrap();
            let f = Fields {
                rho_f: &rf,
                p_f: &pf,
                u_f: &uf,
                ..base
            };
            sph.divergence(Par::Seq, &cells, &f, &mut div).unwrap();
            sph.dit(Par::Seq, &cells, x, vol, &pf, &mut back).unwrap();
        }
    }
    let (mut e_div, mut e_dit) = (0.0f64, 0.0f64);
    for (i, x) in x.iter().enumerate() {
        let (s0, s1, c0, c1) = (
            (TAU * x.x).sin(),
            (TAU * x.y).sin(),
            (TAU * x.x).cos(),
            (TAU * x.y).cos(),
        );
        e_div = e_div.max((div[i] - TAU * (c0 * s1 + s0 * c1)).abs());
        e_dit = e_dit.max((back[i] - s0 * s1).abs());
    }
    // max |∇·u| = 2π·max|sin(2π(x + y))| = 2π; max |f| = 1.
    (e_div / TAU, e_dit)
}

/// On the jittered lattice at fixed h/Δx, n = 1 with the corrections of degree 3 converges at
/// the order the degree promises (D(u|φ) third order, DIT∘FIT fourth: exact for cubics, so the
/// error is the next Taylor term), fitted over N = 16, 32, 64; the thresholds sit half an order
/// below. The plain operators (the control) do not converge at all there, which is what the
/// correction is for (`docs/boundaries.md` section 1).
#[test]
fn corrected_operators_converge_above_second_order_on_the_jittered_lattice() {
    fn check<F: Filter>() {
        let ns = [16, 32, 64];
        let corrected: Vec<(usize, (f64, f64))> = ns
            .iter()
            .map(|&n| (n, jittered_errors::<F, 1>(n, 2.0, Some(3))))
            .collect();
        let div: Vec<(usize, f64)> = corrected.iter().map(|&(n, e)| (n, e.0)).collect();
        let dit: Vec<(usize, f64)> = corrected.iter().map(|&(n, e)| (n, e.1)).collect();
        let (o_div, o_dit) = (convergence_order(&div), convergence_order(&dit));
        assert!(
            o_div > 2.5 && o_dit > 3.5,
            "{}: corrected orders D(u|φ) {o_div:.2} ({div:?}), DIT∘FIT {o_dit:.2} ({dit:?})",
            F::NAME
        );
        let plain: Vec<(usize, f64)> = ns
            .iter()
            .map(|&n| (n, jittered_errors::<F, 1>(n, 3.0, None).0))
            .collect();
        let o_plain = convergence_order(&plain);
        assert!(
            o_plain < 1.0 && plain[2].1 > 100.0 * div[2].1,
            "{}: the plain D(u|φ) was expected not to converge: order {o_plain:.2} ({plain:?})",
            F::NAME
        );
    }
    check::<sphi::Rational<9>>();
    check::<sphi::WendlandC6>();
}
