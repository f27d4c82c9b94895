//! Cost of one kernel evaluation: w, dw/dq, φ_n and dφ_n/dq for every filter and admissible
//! order, in f32 and f64 (ν = 2; the closed forms do not depend on ν in cost).
//!
//! ```text
//! cargo bench --bench filters
//! cargo run --release --example bench_table -- filters   # the table in the README
//! ```
//!
//! `w-expanded` evaluates the Wendland filters as one plain Horner polynomial (envelope
//! multiplied out), the same degree as their φ_n: the baseline the "φ_n costs about w"
//! argument assumes. The crate evaluates w itself in factored form, which is cheaper.
//!
//! Each iteration evaluates 1024 distances spread over the support (a fixed pseudo-random
//! set, the same for every kernel) into a buffer, so the per-element time is the throughput
//! cost of one evaluation in a neighbour loop, branch mispredictions at knots included.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sphi::math::poly::Poly;
use sphi::math::radial::{Env, Var};
use sphi::{Adf, Filter, Real};
use std::hint::black_box;
use std::time::Duration;

const POINTS: usize = 1024;

fn distances<T: Real>(support: f64) -> Vec<T> {
    // xorshift: deterministic and dependency-free
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..POINTS)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            T::of((s >> 11) as f64 / (1u64 << 53) as f64 * support)
        })
        .collect()
}

fn bench_kernel<F: Filter, const N: usize, T: Real>(c: &mut Criterion, ty: &str) {
    let mut g = c.benchmark_group(format!("filters/{}/{ty}", F::NAME));
    g.throughput(Throughput::Elements(POINTS as u64));
    let q = distances::<T>(F::SUPPORT);
    let mut out = vec![T::zero(); POINTS];
    // Results go to a buffer: a running sum would time the adder's latency chain instead.
    g.bench_function(BenchmarkId::new("phi", N), |b| {
        b.iter(|| {
            for (o, &x) in out.iter_mut().zip(black_box(&q)) {
                *o = Adf::<F, 2, N>::phi(x);
            }
            black_box(&mut out);
        })
    });
    g.bench_function(BenchmarkId::new("dphi", N), |b| {
        b.iter(|| {
            for (o, &x) in out.iter_mut().zip(black_box(&q)) {
                *o = Adf::<F, 2, N>::dphi(x);
            }
            black_box(&mut out);
        })
    });
    g.finish();
}

/// w of a one-piece polynomial filter (Wendland) with its edge envelope multiplied out: the
/// plain Horner evaluation of the same degree that φ_n needs, for comparison.
struct Expanded<F>(F);

impl<F: Filter> Expanded<F> {
    const POLY: Poly = {
        let p = &Adf::<F, 2, 0>::TABLE.value.pieces[0];
        assert!(matches!(p.var, Var::Q { center } if center == 0.0));
        match p.env {
            Env::Edge { r, a } => p.poly.mul_pow(Poly::linear(1.0, -1.0 / r), a),
            _ => panic!("not a one-piece polynomial filter"),
        }
    };

    #[inline]
    fn w<T: Real>(q: T) -> T {
        if q >= T::of(F::SUPPORT) {
            return T::zero();
        }
        let c = &Self::POLY.c;
        let mut acc = T::of(c[Self::POLY.len - 1]);
        let mut i = Self::POLY.len - 1;
        while i > 0 {
            i -= 1;
            acc = acc * q + T::of(c[i]);
        }
        acc
    }
}

fn bench_expanded<F: Filter, T: Real>(c: &mut Criterion, ty: &str) {
    let mut g = c.benchmark_group(format!("filters/{}/{ty}", F::NAME));
    g.throughput(Throughput::Elements(POINTS as u64));
    let q = distances::<T>(F::SUPPORT);
    let mut out = vec![T::zero(); POINTS];
    g.bench_function(BenchmarkId::new("w-expanded", 0), |b| {
        b.iter(|| {
            for (o, &x) in out.iter_mut().zip(black_box(&q)) {
                *o = Expanded::<F>::w(x);
            }
            black_box(&mut out);
        })
    });
    g.finish();
}

/// Rational-16 at its even orders only, to bound the run time.
macro_rules! filter_benches {
    ($c:ident; $($name:literal => $f:ty: [$($n:literal)*];)*) => {
        $( $( if $name != "rational-16" || $n % 2 == 0 {
            bench_kernel::<$f, $n, f32>($c, "f32");
            bench_kernel::<$f, $n, f64>($c, "f64");
        } )* )*
    };
}

fn all(c: &mut Criterion) {
    bench_expanded::<sphi::WendlandC2, f64>(c, "f64");
    bench_expanded::<sphi::WendlandC4, f64>(c, "f64");
    bench_expanded::<sphi::WendlandC6, f64>(c, "f64");
    bench_expanded::<sphi::WendlandC2, f32>(c, "f32");
    bench_expanded::<sphi::WendlandC4, f32>(c, "f32");
    bench_expanded::<sphi::WendlandC6, f32>(c, "f32");
    sphi::filters!(filter_benches(c;): "gaussian", "wendland-c2", "wendland-c4", "wendland-c6",
        "cubic-spline", "quintic-spline", "rational-9", "rational-16");
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800))
        .sample_size(20);
    targets = all
}
criterion_main!(benches);
