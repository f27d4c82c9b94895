//! Cost of the particle operators at about 10⁵ particles, in 2D and 3D.
//!
//! ```text
//! cargo bench --features rayon --bench operators
//! cargo run --release --example bench_table -- operators
//! ```
//!
//! Lattice with a seeded 0.25 Δx jitter, h/Δx = 1.5, periodic unit box. Gathers report pair
//! evaluations per second (throughput = pairs); the neighbour rebuild reports particles.
//! `seq` runs one thread, `par` rayon on every core.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector};
use sphi::ops::{FluidOutputs, LaplacianInputs, OperatorOutputs};
use sphi::{
    CellList, Domain, Fields, Filter, FitForm, Neighbours, PairList, Par, Particles, Rational,
    Real, Sph, VerletList, WendlandC4, WendlandC6,
};
use std::hint::black_box;
use std::time::Duration;

const RATIO: f64 = 1.5;

struct Setup<const D: usize, T: Real = f64> {
    p: Particles<T, D>,
    cells: CellList<T, D>,
    pairs: usize,
    h: T,
    sigma: Vec<SMatrix<T, D, D>>,
}

fn setup<F: Filter, const D: usize, T: Real>(per_axis: usize) -> Setup<D, T> {
    setup_with::<F, D, T>(per_axis, RATIO, None)
}

/// The lattice at h/Δx `hdx`, its cell list at `cells_per_radius` (`None`: the default); the
/// same lattice in either precision (drawn in f64, then rounded).
fn setup_with<F: Filter, const D: usize, T: Real>(
    per_axis: usize,
    hdx: f64,
    cells_per_radius: Option<usize>,
) -> Setup<D, T> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let dx = 1.0 / per_axis as f64;
    let mut p = Particles::<T, D>::new();
    for k in 0..per_axis.pow(D as u32) {
        let mut rem = k;
        let x = SVector::<T, D>::from_fn(|_, _| {
            let i = rem % per_axis;
            rem /= per_axis;
            T::of((i as f64 + 0.5 + 0.5 * (rnd() - 0.5)) * dx)
        });
        p.push(
            x,
            SVector::from_fn(|_, _| T::of(rnd())),
            T::of(dx.powi(D as i32)),
            T::one(),
            T::of(rnd()),
        )
        .unwrap();
    }
    let h = T::of(hdx * dx);
    let mut cells = CellList::new();
    if let Some(k) = cells_per_radius {
        cells.set_cells_per_radius(k).unwrap();
    }
    cells
        .rebuild(&mut p, &Domain::unit_periodic(), h * T::of(F::SUPPORT))
        .unwrap();
    let mut pairs = 0;
    for i in 0..p.len() {
        cells.for_each(p.x(), i, |_, _, _| pairs += 1).unwrap();
    }
    let n = p.len();
    Setup {
        p,
        cells,
        pairs,
        h,
        sigma: vec![SMatrix::identity(); n],
    }
}

fn pars() -> Vec<(&'static str, Par)> {
    #[allow(unused_mut)]
    let mut v = vec![("seq", Par::Seq)];
    #[cfg(feature = "rayon")]
    v.push(("par", Par::rayon()));
    v
}

fn rebuild<F: Filter, const D: usize>(c: &mut Criterion, per_axis: usize) {
    let mut s = setup::<F, D, f64>(per_axis);
    let mut g = c.benchmark_group(format!("operators/{D}d/{}/rebuild", F::NAME));
    g.throughput(Throughput::Elements(s.p.len() as u64));
    let dom = Domain::unit_periodic();
    let radius = s.h * F::SUPPORT;
    g.bench_function("cells", |b| {
        b.iter(|| s.cells.rebuild(black_box(&mut s.p), &dom, radius).unwrap())
    });
    for (name, par) in pars() {
        let mut pl = PairList::<f64, D>::new();
        g.bench_function(BenchmarkId::new("pairs", name), |b| {
            b.iter(|| pl.rebuild(par, &s.cells, s.p.x()).unwrap())
        });
        let mut vl = VerletList::<f64, D>::new();
        g.bench_function(BenchmarkId::new("verlet", name), |b| {
            b.iter(|| vl.rebuild(par, &s.cells, s.p.x(), &dom).unwrap())
        });
    }
    g.finish();
}

/// The cell list's grid: 1 to 3 cells per search radius at h/Δx 1.5 and 3, one thread. The
/// builds report particles, the density gather over the cells pairs.
fn grid<F: Filter, const D: usize>(c: &mut Criterion, per_axis: [usize; 2]) {
    let dom = Domain::unit_periodic();
    for (hdx, per_axis) in [(RATIO, per_axis[0]), (2.0 * RATIO, per_axis[1])] {
        for k in 1..=CellList::<f64, D>::MAX_CELLS_PER_RADIUS {
            let s = setup_with::<F, D, f64>(per_axis, hdx, Some(k));
            let name = format!("operators/{D}d/{}/grid/hdx{hdx}/k{k}", F::NAME);
            let mut g = c.benchmark_group(name);
            g.throughput(Throughput::Elements(s.p.len() as u64));
            let mut pl = PairList::<f64, D>::new();
            g.bench_function("pairs", |b| {
                b.iter(|| pl.rebuild(Par::Seq, &s.cells, s.p.x()).unwrap())
            });
            drop(pl);
            let mut vl = VerletList::<f64, D>::new();
            g.bench_function("verlet", |b| {
                b.iter(|| vl.rebuild(Par::Seq, &s.cells, s.p.x(), &dom).unwrap())
            });
            let sph = Sph::<F, D, 0, f64>::new(s.h).unwrap();
            let (m, ones) = (s.p.m().to_vec(), vec![1.0; s.p.len()]);
            let mf = Fields::textbook(s.p.x(), &ones, s.p.rho(), s.p.p(), s.p.u());
            let mut rf = vec![0.0; s.p.len()];
            g.throughput(Throughput::Elements(s.pairs as u64));
            g.bench_function("density", |b| {
                b.iter(|| {
                    sph.fit_scalar(Par::Seq, &s.cells, FitForm::Direct, &mf, &m, &mut rf)
                        .unwrap()
                })
            });
            g.finish();
        }
    }
}

/// The group name's precision part: none for f64 (the rows the tables read), `/f32` for f32.
fn precision<T: Real>() -> &'static str {
    if T::EPS == f64::EPSILON { "" } else { "/f32" }
}

/// The density gather ρ_i = Σ_j m_j w_ij (one field) and the full FIT (ρ, p, u).
fn fit<F: Filter, const D: usize, T: Real>(c: &mut Criterion, per_axis: usize) {
    let s = setup::<F, D, T>(per_axis);
    let n = s.p.len();
    let sph = Sph::<F, D, 0, T>::new(s.h).unwrap();
    let f = s.p.fields();
    let prec = precision::<T>();
    let mut g = c.benchmark_group(format!("operators/{D}d/{}{prec}/fit", F::NAME));
    g.throughput(Throughput::Elements(s.pairs as u64));
    let (mut rf, mut pf, mut uf) = (
        vec![T::zero(); n],
        vec![T::zero(); n],
        vec![SVector::zeros(); n],
    );
    let m = s.p.m().to_vec();
    let ones = vec![T::one(); n];
    let mf = Fields::textbook(s.p.x(), &ones, s.p.rho(), s.p.p(), s.p.u());
    // The cell list's candidates replayed (built at the support alone: no skin here).
    let mut verlet = VerletList::<T, D>::new();
    verlet
        .rebuild(Par::Seq, &s.cells, s.p.x(), &Domain::unit_periodic())
        .unwrap();
    for (name, par) in pars() {
        g.bench_function(BenchmarkId::new("density", name), |b| {
            b.iter(|| {
                sph.fit_scalar(par, &s.cells, FitForm::Direct, &mf, &m, &mut rf)
                    .unwrap()
            })
        });
        g.bench_function(BenchmarkId::new("fit", name), |b| {
            b.iter(|| {
                let out = FluidOutputs {
                    rho: &mut rf,
                    p: &mut pf,
                    u: &mut uf,
                };
                sph.fit(par, &s.cells, FitForm::Direct, &f, out).unwrap()
            })
        });
        g.bench_function(BenchmarkId::new("density-verlet", name), |b| {
            b.iter(|| {
                sph.fit_scalar(par, &verlet, FitForm::Direct, &mf, &m, &mut rf)
                    .unwrap()
            })
        });
        g.bench_function(BenchmarkId::new("fit-verlet", name), |b| {
            b.iter(|| {
                let out = FluidOutputs {
                    rho: &mut rf,
                    p: &mut pf,
                    u: &mut uf,
                };
                sph.fit(par, &verlet, FitForm::Direct, &f, out).unwrap()
            })
        });
    }
    g.finish();
}

fn operators<F: Filter, const D: usize, const N: usize, T: Real>(
    c: &mut Criterion,
    s: &Setup<D, T>,
) {
    let n = s.p.len();
    let sph = Sph::<F, D, N, T>::new(s.h).unwrap();
    let f = s.p.fields();
    let kappa = vec![T::one(); n];
    let l = LaplacianInputs {
        kappa: &kappa,
        kappa_f: &kappa,
        p: s.p.p(),
        p_f: s.p.p_f(),
    };
    let prec = precision::<T>();
    let mut g = c.benchmark_group(format!("operators/{D}d/{}{prec}/n{N}", F::NAME));
    g.throughput(Throughput::Elements(s.pairs as u64));
    let mut d = vec![T::zero(); n];
    let mut gr = vec![SVector::zeros(); n];
    let mut ds = vec![SVector::zeros(); n];
    let mut lp = vec![T::zero(); n];
    let seq = Par::Seq;
    g.bench_function("divergence", |b| {
        b.iter(|| sph.divergence(seq, &s.cells, &f, &mut d).unwrap())
    });
    g.bench_function("gradient", |b| {
        b.iter(|| sph.gradient(seq, &s.cells, &f, &mut gr).unwrap())
    });
    g.bench_function("stress", |b| {
        b.iter(|| {
            sph.stress_divergence(seq, &s.cells, &f, &s.sigma, &mut ds)
                .unwrap()
        })
    });
    g.bench_function("laplacian", |b| {
        b.iter(|| {
            sph.laplacian(seq, &s.cells, f.x, f.vol, &l, &mut lp)
                .unwrap()
        })
    });
    // The cell list's candidates replayed (no skin), as in `fit`: the batched visit.
    let mut verlet = VerletList::<T, D>::new();
    verlet
        .rebuild(Par::Seq, &s.cells, s.p.x(), &Domain::unit_periodic())
        .unwrap();
    for (name, par) in pars() {
        for (id, verlet) in [("fused", None), ("fused-verlet", Some(&verlet))] {
            g.bench_function(BenchmarkId::new(id, name), |b| {
                b.iter(|| {
                    let out = OperatorOutputs {
                        divergence: &mut d,
                        gradient: &mut gr,
                        stress_divergence: &mut ds,
                        laplacian: &mut lp,
                    };
                    match verlet {
                        Some(v) => sph.operators(par, v, &f, &s.sigma, &l, out),
                        None => sph.operators(par, &s.cells, &f, &s.sigma, &l, out),
                    }
                    .unwrap()
                })
            });
        }
    }
    g.finish();
}

fn all(c: &mut Criterion) {
    // about 10⁵ particles
    const N2: usize = 316;
    const N3: usize = 46;
    rebuild::<WendlandC4, 2>(c, N2);
    rebuild::<WendlandC4, 3>(c, N3);
    grid::<WendlandC4, 2>(c, [N2, N2]);
    grid::<WendlandC4, 3>(c, [N3, 30]);
    fit::<WendlandC4, 2, f64>(c, N2);
    fit::<WendlandC6, 2, f64>(c, N2);
    fit::<WendlandC4, 3, f64>(c, N3);
    fit::<WendlandC6, 3, f64>(c, N3);
    fit::<Rational<9>, 2, f64>(c, N2);
    fit::<Rational<9>, 3, f64>(c, N3);
    // The same gathers in f32 (issue 26: "f32 about twice f64"), Wendland C4 and G₉.
    fit::<WendlandC4, 2, f32>(c, N2);
    fit::<WendlandC4, 3, f32>(c, N3);
    fit::<Rational<9>, 2, f32>(c, N2);
    let s = setup::<WendlandC4, 2, f64>(N2);
    operators::<WendlandC4, 2, 0, f64>(c, &s);
    operators::<WendlandC4, 2, 1, f64>(c, &s);
    operators::<WendlandC4, 2, 2, f64>(c, &s);
    let s = setup::<WendlandC6, 2, f64>(N2);
    operators::<WendlandC6, 2, 0, f64>(c, &s);
    operators::<WendlandC6, 2, 1, f64>(c, &s);
    operators::<WendlandC6, 2, 2, f64>(c, &s);
    operators::<WendlandC6, 2, 3, f64>(c, &s);
    // The rational G₉ (the driver's default filter) at the driver's orders.
    let s = setup::<Rational<9>, 2, f64>(N2);
    operators::<Rational<9>, 2, 0, f64>(c, &s);
    operators::<Rational<9>, 2, 1, f64>(c, &s);
    let s = setup::<WendlandC4, 3, f64>(N3);
    operators::<WendlandC4, 3, 0, f64>(c, &s);
    operators::<WendlandC4, 3, 2, f64>(c, &s);
    let s = setup::<WendlandC6, 3, f64>(N3);
    operators::<WendlandC6, 3, 0, f64>(c, &s);
    operators::<WendlandC6, 3, 3, f64>(c, &s);
    let s = setup::<Rational<9>, 3, f64>(N3);
    operators::<Rational<9>, 3, 0, f64>(c, &s);
    operators::<Rational<9>, 3, 1, f64>(c, &s);
    let s = setup::<WendlandC4, 2, f32>(N2);
    operators::<WendlandC4, 2, 1, f32>(c, &s);
    let s = setup::<Rational<9>, 2, f32>(N2);
    operators::<Rational<9>, 2, 1, f32>(c, &s);
    let s = setup::<WendlandC4, 3, f32>(N3);
    operators::<WendlandC4, 3, 2, f32>(c, &s);
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .sample_size(10);
    targets = all
}
criterion_main!(benches);
