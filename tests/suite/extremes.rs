//! The operators at the extremes, each regime against the behaviour the rustdoc promises:
//! smoothing lengths from 1e-6 to 1e6 in f32 and f64 (dimensional analysis is the reference),
//! pairs closer than 1e-10 h, the highest admissible order of every filter, fully random
//! positions, 2 to several hundred neighbours, values near the float limits, and empty and
//! single-particle sets. Sized for CI (a few seconds); `fuzz/` searches the same promises far
//! longer.

use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use sphi::ops::{FluidOutputs, LaplacianInputs};
use sphi::{CellList, Domain, Error, Fields, Filter, FitForm, Par, Particles, Quantity, Real, Sph};

/// An n^D lattice of spacing `dx` in its periodic box [0, n dx)^D, with ρ = 1 and the field
/// `f(x)` as pressure; the velocity is (f, −f, ...).
fn lattice<T: Real, const D: usize>(
    n: usize,
    dx: T,
    f: impl Fn(&SVector<T, D>) -> T,
) -> (Particles<T, D>, Domain<T, D>) {
    let len = dx * T::of(n as f64);
    let domain = Domain::new([T::zero(); D], [len; D], [true; D]).unwrap();
    let mut p = Particles::<T, D>::new();
    let total = (0..D).fold(1, |a, _| a * n);
    let vol = (0..D).fold(T::one(), |v, _| v * dx);
    for k in 0..total {
        let mut rem = k;
        let x = SVector::<T, D>::from_fn(|_, _| {
            let i = rem % n;
            rem /= n;
            (T::of(i as f64) + T::of(0.5)) * dx
        });
        let v = f(&x);
        let u = SVector::<T, D>::from_fn(|a, _| if a % 2 == 0 { v } else { -v });
        p.push(x, u, vol, T::one(), v).unwrap();
    }
    (p, domain)
}

/// ⟨p⟩, the DIT of it and G(p|φ) on `p` (positions sorted by `cells`).
fn fit_dit_gradient<F: Filter, const D: usize, const N: usize, T: Real>(
    sph: &Sph<F, D, N, T>,
    cells: &CellList<T, D>,
    p: &Particles<T, D>,
) -> (Vec<T>, Vec<T>, Vec<SVector<T, D>>) {
    let n = p.len();
    let base = Fields::textbook(p.x(), p.vol(), p.rho(), p.p(), p.u());
    let (mut rf, mut pf, mut uf) = (
        vec![T::zero(); n],
        vec![T::zero(); n],
        vec![SVector::zeros(); n],
    );
    let out = FluidOutputs {
        rho: &mut rf,
        p: &mut pf,
        u: &mut uf,
    };
    sph.fit(Par::Seq, cells, FitForm::Direct, &base, out)
        .unwrap();
    let mut back = vec![T::zero(); n];
    sph.dit(Par::Seq, cells, p.x(), p.vol(), &pf, &mut back)
        .unwrap();
    let f = Fields {
        rho_f: &rf,
        p_f: &pf,
        u_f: &uf,
        ..base
    };
    let mut g = vec![SVector::zeros(); n];
    sph.gradient(Par::Seq, cells, &f, &mut g).unwrap();
    (pf, back, g)
}

/// Scale invariance: on the same lattice in units of h, the FIT and the DIT are the same numbers
/// at every h and G(p|φ) scales as 1/h (every sum is Σ f w V with w ∝ h^−ν and V ∝ h^ν). This is
/// the promise of [`Sph::new`]: any h whose h^−(ν+2) is a normal number works as well as h = 1.
fn scale_invariant<F: Filter, const D: usize, const N: usize, T: Real>(h: f64, tol: f64) {
    // h/Δx not a divisor of the support: no lattice pair sits exactly on the cut, where a
    // truncated filter (Gaussian, rational) jumps and rounding would decide.
    let hdx = 3.1;
    let n = (2.2 * F::SUPPORT * hdx).ceil() as usize;
    let run = |h: T| {
        let dx = h / T::of(hdx);
        let k = T::of(2.0 * core::f64::consts::PI) / (dx * T::of(n as f64));
        let (mut p, dom) = lattice::<T, D>(n, dx, |x| (k * x[0]).sin());
        let sph = Sph::<F, D, N, T>::new(h).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let (f, d, g) = fit_dit_gradient(&sph, &cells, &p);
        // Back in lattice order: the cell sort may order the two scales differently where a
        // lattice plane lies on a cell face and rounding decides the side.
        let mut slot = vec![0; p.len()];
        for (i, x) in p.x().iter().enumerate() {
            let k = (0..D).rev().fold(0, |k, a| {
                k * n + ((*x)[a] / dx - T::of(0.5)).round().as_f64() as usize
            });
            slot[k] = i;
        }
        let f = slot.iter().map(|&i| f[i]).collect::<Vec<_>>();
        let d = slot.iter().map(|&i| d[i]).collect::<Vec<_>>();
        let g = slot.iter().map(|&i| g[i]).collect::<Vec<_>>();
        (f, d, g)
    };
    let (f1, d1, g1) = run(T::one());
    let (fh, dh, gh) = run(T::of(h));
    let worst = |a: &[T], b: &[T]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (*x - *y).abs().as_f64())
            .fold(0.0, f64::max)
    };
    assert!(
        worst(&f1, &fh) < tol,
        "{} h={h}: FIT differs by {:e}",
        F::NAME,
        worst(&f1, &fh)
    );
    assert!(
        worst(&d1, &dh) < tol,
        "{} h={h}: DIT differs by {:e}",
        F::NAME,
        worst(&d1, &dh)
    );
    let norm = |v: SVector<T, D>| {
        v.iter()
            .map(|x| x.as_f64() * x.as_f64())
            .sum::<f64>()
            .sqrt()
    };
    let scale = g1.iter().map(|g| norm(*g)).fold(0.0, f64::max);
    for (a, b) in g1.iter().zip(&gh) {
        let d = norm(*a - *b * T::of(h));
        assert!(
            d < tol * scale,
            "{} h={h}: h·G differs by {d:e} of {scale:e}",
            F::NAME
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10))]

    #[test]
    fn operators_are_scale_invariant_from_1e_minus_6_to_1e6(e in -6.0f64..6.0) {
        let h = 10f64.powf(e);
        scale_invariant::<sphi::WendlandC6, 2, 3, f64>(h, 1e-11);
        scale_invariant::<sphi::Rational<9>, 2, 4, f64>(h, 1e-11);
        scale_invariant::<sphi::WendlandC2, 3, 1, f64>(h, 1e-11);
        scale_invariant::<sphi::WendlandC4, 2, 2, f32>(h, 2e-4);
        scale_invariant::<sphi::QuinticSpline, 1, 2, f32>(h, 2e-4);
    }

    /// Fully random positions in the periodic box, 2 to ~400 neighbours: the difference form of
    /// the FIT reproduces a constant exactly ([`FitForm::Difference`]), G(p|φ) conserves momentum
    /// to round-off, and every output is finite.
    #[test]
    fn random_positions_keep_the_exact_identities(
        seed in 0u64..1000,
        n in 2usize..160,
        radius in 0.05f64..0.5,
    ) {
        let dom = Domain::<f64, 2>::unit_periodic();
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = || {
            s ^= s >> 12; s ^= s << 25; s ^= s >> 27;
            (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut p = Particles::<f64, 2>::new();
        for _ in 0..n {
            let x = SVector::<f64, 2>::new(next(), next());
            p.push(x, SVector::zeros(), 1.0 / n as f64, 1.0 + 0.5 * next(), 2.0 + next()).unwrap();
        }
        type F = sphi::WendlandC6;
        let sph = Sph::<F, 2, 3, f64>::new(radius / F::SUPPORT).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let c = 7.25;
        let ones = vec![c; n];
        let f = Fields::textbook(p.x(), p.vol(), p.rho(), p.p(), p.u());
        let mut out = vec![0.0; n];
        sph.fit_scalar(Par::Seq, &cells, FitForm::Difference, &f, &ones, &mut out).unwrap();
        for v in &out {
            prop_assert!((v - c).abs() <= 1e-14 * c, "difference FIT of a constant: {v}");
        }
        let mut g = vec![SVector::zeros(); n];
        sph.gradient(Par::Seq, &cells, &f, &mut g).unwrap();
        let total: SVector<f64, 2> = g.iter().zip(p.vol()).map(|(g, v)| g * *v).sum();
        let scale: f64 = g.iter().zip(p.vol()).map(|(g, v)| (g * *v).norm()).sum();
        prop_assert!(g.iter().all(|g| g.iter().all(|x| x.is_finite())));
        prop_assert!(total.norm() <= 1e-13 * scale.max(1e-300), "Σ V G = {:e} of {scale:e}", total.norm());
    }

    /// Neighbour counts from 2 to several hundred on a periodic lattice: the gradient of a
    /// constant vanishes (lattice symmetry pairs every r_ij with −r_ij) to round-off.
    #[test]
    fn constant_fields_have_no_gradient_at_any_neighbour_count(hdx in 0.55f64..5.0) {
        let n = 24;
        let dx = 1.0 / n as f64;
        let (mut p, dom) = lattice::<f64, 2>(n, dx, |_| 3.0);
        type F = sphi::WendlandC2;
        let sph = Sph::<F, 2, 1, f64>::new(hdx * dx).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let (_, _, g) = fit_dit_gradient(&sph, &cells, &p);
        let mut count = 0;
        sphi::Neighbours::for_each(&cells, p.x(), 0, |_, _, _| count += 1).unwrap();
        let scale = 3.0 / (hdx * dx);
        for v in &g {
            prop_assert!(v.norm() <= 1e-12 * scale, "{count} neighbours: |G| = {:e}", v.norm());
        }
    }
}

/// Every filter at its highest admissible order, ν = 2, f64 and f32, on a lattice with
/// h/Δx = 6: the FIT, the DIT and G(p|φ) are finite, and the DIT brings ⟨p⟩ back closer to p
/// than ⟨p⟩ itself (what the order is for).
///
/// Not at the driver's h/Δx of 3–4: there the lattice sums of the top-order φ_n alias and the
/// DIT is worse than no deconvolution (max error of p = sin 2πx, DIT against FIT: Wendland C4
/// n = 2 at h/Δx = 3 0.139 against 0.063, Wendland C6 n = 3 at 4 0.238 against 0.089, rational-16
/// n = 8 at 4 5.78 against 0.033; at 6: 0.0054, 0.066, 4.8e-5, `docs/stability.md`).
#[test]
fn the_highest_order_of_every_filter_is_usable() {
    fn check<F: Filter, const N: usize, T: Real>() {
        let hdx = 6.0;
        // The periodic box must hold twice the support radius.
        let n = 24usize.max((2.2 * F::SUPPORT * hdx).ceil() as usize);
        let dx = T::one() / T::of(n as f64);
        let two_pi = T::of(2.0 * core::f64::consts::PI);
        let (mut p, dom) = lattice::<T, 2>(n, dx, |x| (two_pi * x[0]).sin());
        let sph = Sph::<F, 2, N, T>::new(T::of(hdx) * dx).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let (pf, back, g) = fit_dit_gradient(&sph, &cells, &p);
        let err = |v: &[T]| {
            v.iter()
                .zip(p.p())
                .map(|(a, b)| (*a - *b).abs().as_f64())
                .fold(0.0, f64::max)
        };
        assert!(
            g.iter().all(|v| v.iter().all(|x| x.is_finite())),
            "{} n={N}",
            F::NAME
        );
        if N > 0 {
            assert!(
                err(&back) < err(&pf),
                "{} n={N} {}: DIT error {:e} ≥ FIT error {:e}",
                F::NAME,
                core::any::type_name::<T>(),
                err(&back),
                err(&pf)
            );
        }
    }
    macro_rules! top {
        ($($name:literal => $f:ty: [$($n:literal)*];)*) => {$(
            top!(@last $f; $($n)*);
        )*};
        (@last $f:ty; $n:literal) => { check::<$f, $n, f64>(); check::<$f, $n, f32>(); };
        (@last $f:ty; $n:literal $($rest:literal)+) => { top!(@last $f; $($rest)+); };
    }
    sphi::filters!(top: "gaussian", "wendland-c2", "wendland-c4", "wendland-c6", "cubic-spline",
        "quintic-spline", "polynomial-7", "rational-9", "rational-16");
}

/// Two particles 1e-10 h, 1e-200 h and 0 apart (plus a third far away): the gradient is finite,
/// antisymmetric and, for the coincident pair, zero (r = 0 has no direction).
#[test]
fn pairs_closer_than_1e_minus_10_h_stay_finite() {
    let h = 0.05;
    for gap in [1e-10 * h, 1e-200 * h, 0.0] {
        let dom = Domain::<f64, 2>::unit_periodic();
        let mut p = Particles::<f64, 2>::new();
        for x in [[0.5, 0.5], [0.5 + gap, 0.5], [0.53, 0.51]] {
            p.push(SVector::from(x), SVector::zeros(), 0.01, 1.0, x[0])
                .unwrap();
        }
        let sph = Sph::<sphi::WendlandC6, 2, 3, f64>::new(h).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let (pf, back, g) = fit_dit_gradient(&sph, &cells, &p);
        for v in pf.iter().chain(&back) {
            assert!(v.is_finite(), "gap {gap:e}: {v}");
        }
        let total: SVector<f64, 2> = g.iter().zip(p.vol()).map(|(g, v)| g * *v).sum();
        let scale: f64 = g.iter().zip(p.vol()).map(|(g, v)| (g * *v).norm()).sum();
        assert!(
            g.iter().all(|v| v.iter().all(|x| x.is_finite())),
            "gap {gap:e}: {g:?}"
        );
        assert!(
            total.norm() <= 1e-14 * scale,
            "gap {gap:e}: Σ V G = {total:?}"
        );
    }
}

/// Values near the float limits: a pressure of 1e308 on a lattice overflows the pair sums of
/// G(p|φ); the call says so with the first particle whose output is not finite
/// ([`Sph::gather`]) instead of returning infinities. At 1e150 everything is finite.
#[test]
fn overflow_is_reported_not_returned() {
    for (value, overflows) in [(1e150, false), (1e308, true), (f64::MAX, true)] {
        let (mut p, dom) = lattice::<f64, 2>(12, 1.0 / 12.0, |x| value * (0.5 + 0.5 * x[0]));
        let sph = Sph::<sphi::WendlandC4, 2, 2, f64>::new(0.25).unwrap();
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let f = Fields::textbook(p.x(), p.vol(), p.rho(), p.p(), p.u());
        let mut g = vec![SVector::zeros(); p.len()];
        let r = sph.gradient(Par::Seq, &cells, &f, &mut g);
        if overflows {
            assert!(
                matches!(
                    r,
                    Err(Error::NonFinite {
                        quantity: Quantity::Output,
                        ..
                    })
                ),
                "p ~ {value:e}: {r:?}"
            );
        } else {
            assert_eq!(r, Ok(()));
            assert!(g.iter().all(|v| v.iter().all(|x| x.is_finite())));
        }
    }
}

/// An empty set: every operator succeeds with nothing to write. A single particle in a
/// periodic box sees only itself: its FIT is ρ w(0) V, its gradients and divergences are 0.
#[test]
fn empty_and_single_particle_sets() {
    type S = Sph<sphi::WendlandC6, 2, 2, f64>;
    let sph = S::new(0.1).unwrap();
    let dom = Domain::<f64, 2>::unit_periodic();
    for n in [0usize, 1] {
        let mut p = Particles::<f64, 2>::new();
        if n == 1 {
            p.push(
                SVector::from([0.3, 0.7]),
                SVector::from([1.0, 2.0]),
                0.5,
                2.0,
                3.0,
            )
            .unwrap();
        }
        let mut cells = CellList::new();
        cells.rebuild(&mut p, &dom, sph.radius()).unwrap();
        let f = Fields::textbook(p.x(), p.vol(), p.rho(), p.p(), p.u());
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![SVector::zeros(); n]);
        sph.fit(
            Par::Seq,
            &cells,
            FitForm::Direct,
            &f,
            FluidOutputs {
                rho: &mut a,
                p: &mut b,
                u: &mut c,
            },
        )
        .unwrap();
        let mut g = vec![SVector::zeros(); n];
        sph.gradient(Par::Seq, &cells, &f, &mut g).unwrap();
        let mut d = vec![0.0; n];
        sph.divergence(Par::Seq, &cells, &f, &mut d).unwrap();
        let sigma = vec![SMatrix::<f64, 2, 2>::identity(); n];
        let mut ds = vec![SVector::zeros(); n];
        sph.stress_divergence(Par::Seq, &cells, &f, &sigma, &mut ds)
            .unwrap();
        let k = vec![1.0; n];
        let l = LaplacianInputs {
            kappa: &k,
            kappa_f: &k,
            p: p.p(),
            p_f: p.p(),
        };
        let mut lap = vec![0.0; n];
        sph.laplacian(Par::Seq, &cells, p.x(), p.vol(), &l, &mut lap)
            .unwrap();
        if n == 1 {
            // V = m/ρ = 0.25, w(0) = h^−2 w₀(0).
            let expect = 2.0 * sph.w(0.0) * 0.25;
            assert!(
                (a[0] - expect).abs() <= 1e-15 * expect,
                "{} vs {expect}",
                a[0]
            );
            assert_eq!(
                (g[0], d[0], ds[0], lap[0]),
                (SVector::zeros(), 0.0, SVector::zeros(), 0.0)
            );
        }
    }
}
