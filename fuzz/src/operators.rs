//! Every particle operator on small arbitrary particle sets (1 to 24 particles, clustered or
//! scattered, values from 5e-324 to 1.8e308 of either sign): no panic; `Ok` means every output
//! is finite; a refusal is a typed error; G(p|φ) and D(σ|φ) conserve momentum to round-off.

use crate::choose;
use crate::input::Input;
use nalgebra::{SMatrix, SVector};
use sphi::ops::{FluidOutputs, LaplacianInputs, OperatorOutputs};
use sphi::{
    CellList, Domain, Error, Fields, Filter, FitForm, Par, Particles, Quantity, Sph, VolumeElement,
};

const D: usize = 2;
type V = SVector<f64, D>;
type M = SMatrix<f64, D, D>;

/// Checks one case drawn from `data` (panics on a broken promise).
pub fn check(data: &[u8]) {
    let mut u = Input::new(data);
    let entry = u.below(usize::MAX);
    let order = u.byte() as usize;
    sphi::filters!(choose(entry, order, run(&mut u);): "wendland-c2", "wendland-c6", "cubic-spline", "quintic-spline", "gaussian", "rational-9");
}

/// An operator's outcome: `Ok` with finite outputs, or one of the refusals the docs name.
fn outcome(what: &str, r: Result<(), Error>, finite: bool) {
    match r {
        Ok(()) => assert!(finite, "{what}: Ok with a non-finite output"),
        Err(Error::NonFinite {
            quantity: Quantity::Output,
            ..
        }) => {}
        Err(Error::NonPositive { .. }) => {}
        Err(e) => panic!("{what}: unexpected refusal {e}"),
    }
}

fn finite<R: sphi::ops::Finite>(v: &[R]) -> bool {
    v.iter().all(|r| r.is_finite_row())
}

fn run<F: Filter, const N: usize>(u: &mut Input) {
    let n = 1 + u.below(24);
    let periodic = [u.flag(), u.flag()];
    let domain = Domain::new([0.0; D], [1.0; D], periodic).unwrap();
    let radius = 0.02 + 0.48 * u.unit();
    let Ok(sph) = Sph::<F, D, N, f64>::new(radius / F::SUPPORT) else {
        return;
    };
    let spread = if u.flag() {
        1.0
    } else {
        u.magnitude(-12.0, 0.0).abs()
    };
    let mut p = Particles::<f64, D>::new();
    for _ in 0..n {
        let x = V::new(
            0.5 + spread * (u.unit() - 0.5),
            0.5 + spread * (u.unit() - 0.5),
        );
        let vel = V::new(u.value(1.0), u.value(1.0));
        let (m, rho, pr) = (
            u.value(1.0 / n as f64).abs(),
            u.value(1.0).abs(),
            u.value(1.0),
        );
        if p.push(x, vel, m, rho, pr).is_err() {
            return; // refused at the door (zero mass or density): nothing to evaluate
        }
    }
    let mut cells = CellList::new();
    cells.rebuild(&mut p, &domain, sph.radius()).unwrap();
    let n = p.len();
    let kappa: Vec<f64> = (0..n).map(|_| u.value(1.0)).collect();
    let sigma: Vec<M> = (0..n)
        .map(|_| {
            let (a, b, c) = (u.value(1.0), u.value(1.0), u.value(1.0));
            M::new(a, b, b, c)
        })
        .collect();
    // Volumes: validate-then-commit (a refusal leaves `out` as it was).
    let mut vol = p.vol().to_vec();
    for kind in [VolumeElement::MassOverDensity, VolumeElement::KernelSums] {
        let before = vol.clone();
        let r = sph.volumes(Par::Seq, &cells, kind, p.x(), (p.m(), p.rho()), &mut vol);
        if r.is_err() {
            assert_eq!(vol, before, "{kind:?}: a refused call changed its output");
        }
        outcome("volumes", r, finite(&vol));
    }
    let vol = p.vol().to_vec();
    let base = Fields::textbook(p.x(), &vol, p.rho(), p.p(), p.u());
    let (mut rf, mut pf, mut uf) = (vec![0.0; n], vec![0.0; n], vec![V::zeros(); n]);
    for form in [FitForm::Direct, FitForm::Difference] {
        let r = sph.fit(
            Par::Seq,
            &cells,
            form,
            &base,
            FluidOutputs {
                rho: &mut rf,
                p: &mut pf,
                u: &mut uf,
            },
        );
        outcome("fit", r, finite(&rf) && finite(&pf) && finite(&uf));
    }
    // The operators read the filtered fields: take them from the FIT where it succeeded, else
    // use the de-filtered ones (the textbook reduction).
    let f = if finite(&rf) && finite(&pf) && finite(&uf) && rf.iter().all(|&v| v > 0.0) {
        Fields {
            rho_f: &rf,
            p_f: &pf,
            u_f: &uf,
            ..base
        }
    } else {
        base
    };
    let mut s = vec![0.0; n];
    outcome(
        "fit_scalar",
        sph.fit_scalar(Par::Seq, &cells, FitForm::Direct, &f, &kappa, &mut s),
        finite(&s),
    );
    outcome(
        "dit",
        sph.dit(Par::Seq, &cells, p.x(), &vol, &kappa, &mut s),
        finite(&s),
    );
    let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![V::zeros(); n]);
    let r = sph.dit_fields(
        Par::Seq,
        &cells,
        &f,
        FluidOutputs {
            rho: &mut a,
            p: &mut b,
            u: &mut c,
        },
    );
    outcome("dit_fields", r, finite(&a) && finite(&b) && finite(&c));
    let mut div = vec![0.0; n];
    outcome(
        "divergence",
        sph.divergence(Par::Seq, &cells, &f, &mut div),
        finite(&div),
    );
    let mut grad_u = vec![M::zeros(); n];
    outcome(
        "velocity_gradient",
        sph.velocity_gradient(Par::Seq, &cells, &f, &mut grad_u),
        finite(&grad_u),
    );
    let mut g = vec![V::zeros(); n];
    let r = sph.gradient(Par::Seq, &cells, &f, &mut g);
    let ok = r.is_ok();
    outcome("gradient", r, finite(&g));
    if ok {
        let bound = pair_bound(&sph, &cells, &f, |i| f.p[i] / f.rho[i], |_| 1.0);
        conserved("G(p|φ)", &g, &vol, bound, n);
    }
    let mut ds = vec![V::zeros(); n];
    let r = sph.stress_divergence(Par::Seq, &cells, &f, &sigma, &mut ds);
    let ok = r.is_ok();
    outcome("stress_divergence", r, finite(&ds));
    if ok {
        let norm = |i: usize| sigma[i].iter().map(|v| v.abs()).sum::<f64>();
        let bound = pair_bound(&sph, &cells, &f, |i| norm(i) / f.rho[i], |_| 1.0);
        conserved("D(σ|φ)", &ds, &vol, bound, n);
    }
    let l = LaplacianInputs {
        kappa: &kappa,
        kappa_f: &kappa,
        p: f.p,
        p_f: f.p_f,
    };
    let mut lap = vec![0.0; n];
    outcome(
        "laplacian",
        sph.laplacian(Par::Seq, &cells, p.x(), &vol, &l, &mut lap),
        finite(&lap),
    );
    let (mut o1, mut o2, mut o3, mut o4) = (
        vec![0.0; n],
        vec![V::zeros(); n],
        vec![V::zeros(); n],
        vec![0.0; n],
    );
    let out = OperatorOutputs {
        divergence: &mut o1,
        gradient: &mut o2,
        stress_divergence: &mut o3,
        laplacian: &mut o4,
    };
    let r = sph.operators(Par::Seq, &cells, &f, &sigma, &l, out);
    let all = finite(&o1) && finite(&o2) && finite(&o3) && finite(&o4);
    let ok = r.is_ok();
    outcome("operators", r, all);
    if ok && finite(&div) && finite(&g) {
        assert_eq!(
            (o1, o2),
            (div, g),
            "the fused pass differs from the separate operators"
        );
    }
    let mut tau = vec![M::zeros(); n];
    outcome(
        "sub_particle_stress",
        sph.sub_particle_stress(Par::Seq, &cells, FitForm::Direct, &f, &mut tau),
        finite(&tau),
    );
    // Shepard interpolation: finite where a particle is near, NaN (documented) elsewhere.
    let points: Vec<V> = (0..4)
        .map(|_| V::new(1.2 * u.unit() - 0.1, 1.2 * u.unit() - 0.1))
        .collect();
    let mut vals = vec![0.0; points.len()];
    let inside = points
        .iter()
        .all(|q| (0..D).all(|a| periodic[a] || (0.0..=1.0).contains(&q[a])));
    if inside {
        let r = sph.interpolate(&cells, p.x(), &vol, &kappa, &points, &mut vals);
        let fine = vals.iter().all(|v| v.is_finite() || v.is_nan());
        outcome("interpolate", r, fine);
    }
}

/// Σ_i V_i Σ_j |r_ij| |g_ij| V_j (|a_i| ⟨ρ⟩_j + |a_j| ⟨ρ⟩_i) b_j: the sum of the magnitudes of the
/// pair terms of an antisymmetric operator with per-particle factor a, the scale its total is
/// conserved against. `None` when a factor or product of a pair term is subnormal: gradual
/// underflow loses relative precision that a large factor multiplied in afterwards turns into
/// an absolute error no relative bound covers (`regressions/operators/crash-9f34…`: a subnormal
/// G_i times V_i = 2.8e189; `crash-d83a…`: V = 7e-310 beside ⟨ρ⟩ = 1.8e308), so the promise is
/// for normal numbers (`crash-8a35…`: g V_j subnormal with V_j = 2.8e-308, just normal).
/// (`crash-2863…` is a total whose norm overflows; `crash-866a…` a pair term that underflows
/// to zero in the scale, found by CI.)
fn pair_bound<F: Filter, const N: usize>(
    sph: &Sph<F, D, N, f64>,
    cells: &CellList<f64, D>,
    f: &Fields<'_, f64, D>,
    a: impl Fn(usize) -> f64,
    b: impl Fn(usize) -> f64,
) -> Option<f64> {
    use sphi::Neighbours;
    let normal = |v: f64| v == 0.0 || !v.is_finite() || v.abs() >= f64::MIN_POSITIVE;
    // A product of non-zero factors that underflows (to a subnormal or to 0) is not normal.
    let product = |x: f64, y: f64| x == 0.0 || y == 0.0 || (normal(x * y) && x * y != 0.0);
    let mut total = 0.0;
    let mut all_normal = true;
    for i in 0..f.len() {
        cells
            .for_each(f.x, i, |j, r, d| {
                if d > 0.0 {
                    // The operator's own intermediates in both directions of the pair:
                    // g V_j, s g V_j, and the same with V_i…
                    let gf = sph.grad_factor(d).abs();
                    let g = gf * d;
                    let (s1, s2) = (a(i).abs() * f.rho_f[j].abs(), a(j).abs() * f.rho_f[i].abs());
                    let (gi, gj) = (gf * f.vol[i], gf * f.vol[j]);
                    let pieces = [
                        gf,
                        g,
                        f.vol[i],
                        f.vol[j],
                        a(i),
                        a(j),
                        s1,
                        s2,
                        gi,
                        gj,
                        (s1 + s2) * gi,
                        (s1 + s2) * gj,
                        (s1 + s2) * gj * d * f.vol[i],
                    ];
                    all_normal &= pieces.iter().all(|&v| normal(v));
                    all_normal &= product(gf, f.vol[i]) && product(gf, f.vol[j]);
                    all_normal &= product(s1 + s2, gi) && product(s1 + s2, gj);
                    // and each component of the pair term, r_a s g V_j (times V_i in the total).
                    all_normal &= r.iter().all(|ra| {
                        let c = ra.abs() * (s1 + s2) * gj;
                        product(ra.abs(), (s1 + s2) * gj) && product(c, f.vol[i])
                    });
                    total += g * f.vol[j] * f.vol[i] * (s1 + s2) * b(j);
                }
            })
            .unwrap();
    }
    all_normal.then_some(total)
}

/// |Σ_i V_i G_i| ≤ (4 + 2n) ε · bound: each pair term and its mirror differ by a few roundings,
/// and the sums over ≤ n neighbours and n particles add at most n roundings each.
fn conserved(name: &str, g: &[V], vol: &[f64], bound: Option<f64>, n: usize) {
    let Some(bound) = bound.filter(|b| b.is_finite() && *b >= f64::MIN_POSITIVE) else {
        return; // subnormal pieces, or a scale that overflows: no statement at this size
    };
    let total: V = g.iter().zip(vol).map(|(g, v)| g * *v).sum();
    if !total.iter().all(|t| t.is_finite()) {
        return; // finite rows whose V_i-weighted sum overflows
    }
    let tol = (4.0 + 2.0 * n as f64) * f64::EPSILON * bound;
    // The largest component, not the norm: its square may overflow.
    let size = total.amax();
    assert!(size <= tol, "{name}: Σ V G = {size:e} > {tol:e} (n = {n})");
}
