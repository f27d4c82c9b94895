//! Moment-corrected kernels: w, φ_N and their gradients made consistent on any particle set.
//!
//! On a lattice the particle sums Σ_j V_j K_ij p(x_j) of a smooth kernel K reproduce the
//! continuous convolution K ∗ p to spectral accuracy; on disordered particles, or where a free
//! surface or a wall cuts the support, they do not, and deconvolution (φ_N's large negative lobe)
//! amplifies the difference (`docs/tradeoff.md`, the perturbed table). The correction here
//! restores, per particle i, the discrete moments of each kernel on its actual neighbours to the
//! continuous ones up to degree m:
//!
//! ```text
//! K̃_ij = K_ij + W_ij c_i·P(s_ij),   s_ij = (x_j − x_i)/ℓ,   P = (He_α(s))_{|α| ≤ m},
//! Σ_j V_j K̃_ij P(s_ij) = ∫ K P = b_K   ⇔   M_i c_i = b_K − Σ_j V_j K_ij P(s_ij),
//! M_i = Σ_j V_j W_ij P(s_ij) P(s_ij)ᵀ,
//! ```
//!
//! the reproducing-kernel (moving least squares) idea applied to each of w, φ_N, ∇w and ∇φ_N
//! with w as the positive window: one symmetric K × K solve per particle (K the number of
//! monomials, 10 for m = 3 in 2D), with one right-hand side per kernel, reused by every pass. The
//! correction is additive, so where the discrete moments are already exact (a fine lattice) it
//! vanishes. With m = 2N + 1, DIT∘FIT and D(u|φ) are exact for polynomials of degree m (φ_N ∗ w
//! reproduces them), so their error is O(h^{2N+2}) at fixed h/Δx on any particle set whose
//! neighbours determine M_i; [`Targets::Identity`] instead corrects towards the moments of δ
//! and ∇δ, the reproducing-kernel particle method, a consistent textbook baseline.
//!
//! What is lost: the corrected kernels are not symmetric in i ↔ j, so the pair sums of the
//! gradient are no longer antisymmetric and momentum is not conserved by construction (the
//! model's adjoint form can restore it; `docs/boundaries.md` measures both).

use super::Sph;
use super::gather::Rows;
use crate::error::{Error, Quantity};
use crate::kernel::{Adf, Filter};
use crate::math::real::Real;
use crate::neighbours::Neighbours;
use crate::par::{Par, Split};
use crate::particles::check_len;
use alloc::vec;
use alloc::vec::Vec;
use core::ops::{Add, Mul};
use core::sync::atomic::{AtomicUsize, Ordering};
use nalgebra::SVector;

/// A basis of the polynomials of degree ≤ m in D dimensions: the Hermite products
/// He_α(σ) = Π_a He_{α_a}(σ_a) with |α| ≤ m, in graded order (degree 0 first).
///
/// The span is that of the monomials σ^α. With σ in units of the kernel's standard deviation
/// per axis (as [`Sph::corrections`] takes it), the Hermite products are orthonormal for a
/// Gaussian weight and nearly so for the compact kernels, which keeps the moment matrix M far
/// better conditioned than the monomials (or the Legendre products) do at the degrees φ_N
/// needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomials<const D: usize> {
    degree: usize,
    exps: Vec<[u8; D]>,
}

pub use super::MAX_DEGREE;

/// The largest basis: (MAX_DEGREE + 3 choose 3) functions in 3D.
pub(crate) const MAX_SIDE: usize = 56;

/// ℓ[k][j]: the coefficient of σ^j in the (probabilists') Hermite polynomial He_k, from
/// He_{k+1} = σ He_k − k He_{k−1}.
const HERMITE: [[f64; MAX_DEGREE + 1]; MAX_DEGREE + 1] = {
    let mut l = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    l[0][0] = 1.0;
    l[1][1] = 1.0;
    let mut k = 1;
    while k < MAX_DEGREE {
        let mut j = 0;
        while j <= MAX_DEGREE {
            let up = if j > 0 { l[k][j - 1] } else { 0.0 };
            l[k + 1][j] = up - k as f64 * l[k - 1][j];
            j += 1;
        }
        k += 1;
    }
    l
};

impl<const D: usize> Polynomials<D> {
    /// The largest degree offered (K = 56 basis functions in 3D).
    pub const MAX_DEGREE: usize = MAX_DEGREE;

    /// The basis of degree at most `degree`; refused above [`Polynomials::MAX_DEGREE`].
    pub fn new(degree: usize) -> Result<Self, Error> {
        let () = crate::math::Dim::<D>::CHECK;
        if degree > Self::MAX_DEGREE {
            return Err(Error::InvalidParameter {
                name: "degree",
                value: degree as f64,
                requirement: "at most 5",
            });
        }
        let mut exps = Vec::new();
        for total in 0..=degree {
            // Every α with |α| = total, the first exponent largest first.
            let mut a = [0u8; D];
            fill(&mut exps, &mut a, 0, total);
        }
        Ok(Polynomials { degree, exps })
    }

    /// The degree m.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The number of basis functions K.
    pub fn len(&self) -> usize {
        self.exps.len()
    }

    /// Whether there are none (never: degree 0 has the constant).
    pub fn is_empty(&self) -> bool {
        self.exps.is_empty()
    }

    /// The multi-indices α, in the order of [`Polynomials::eval`].
    pub fn exponents(&self) -> &[[u8; D]] {
        &self.exps
    }

    /// P(σ) = (He_α(σ)) into `out` (at least [`Polynomials::len`] entries).
    #[inline(always)]
    pub fn eval<T: Real>(&self, s: &SVector<T, D>, out: &mut [T]) {
        let mut pw = [[T::one(); MAX_DEGREE + 1]; D];
        for (a, row) in pw.iter_mut().enumerate() {
            if self.degree > 0 {
                row[1] = s[a];
            }
            for k in 1..self.degree {
                row[k + 1] = s[a] * row[k] - T::of(k as f64) * row[k - 1];
            }
        }
        for (o, e) in out.iter_mut().zip(&self.exps) {
            let mut v = pw[0][e[0] as usize];
            for (a, row) in pw.iter().enumerate().skip(1) {
                v *= row[e[a] as usize];
            }
            *o = v;
        }
    }

    /// ∫ f(|s|) He_α(s) ds for every α, for a radial f with the axis moments
    /// `axis(k)` = ∫ f s₁^{2k} ds.
    pub fn radial_moments(&self, axis: impl Fn(usize) -> f64) -> Vec<f64> {
        self.to_basis(&self.monomial_moments(axis))
    }

    /// ∫ f s^α ds: zero where an exponent is odd, else Π_a (α_a − 1)!! / (|α| − 1)!! times the
    /// axis moment of order |α|/2.
    fn monomial_moments(&self, axis: impl Fn(usize) -> f64) -> Vec<f64> {
        self.exps
            .iter()
            .map(|e| {
                if e.iter().any(|&x| x % 2 == 1) {
                    return 0.0;
                }
                let total: usize = e.iter().map(|&x| x as usize).sum();
                let num: f64 = e.iter().map(|&x| double_factorial(x as i64 - 1)).product();
                num / double_factorial(total as i64 - 1) * axis(total / 2)
            })
            .collect()
    }

    /// From the moments against the monomials s^β to those against
    /// He_α = Σ_β Π_a ℓ[α_a][β_a] s^β.
    fn to_basis(&self, mono: &[f64]) -> Vec<f64> {
        self.exps
            .iter()
            .map(|alpha| {
                self.exps
                    .iter()
                    .zip(mono)
                    .map(|(beta, m)| {
                        let t: f64 = (0..D)
                            .map(|a| HERMITE[alpha[a] as usize][beta[a] as usize])
                            .product();
                        t * m
                    })
                    .sum()
            })
            .collect()
    }

    /// ∫ ∂_a f(s) He_α(s) ds from the monomial moments `of_f` of f: by parts,
    /// ∫ ∂_a f s^β = −β_a ∫ f s^{β − e_a}, then to the basis.
    fn derivative_moments(&self, of_f: &[f64], a: usize) -> Vec<f64> {
        let mono: Vec<f64> = self
            .exps
            .iter()
            .map(|e| {
                if e[a] == 0 {
                    return 0.0;
                }
                let mut lower = *e;
                lower[a] -= 1;
                let k = self.exps.iter().position(|x| *x == lower).unwrap_or(0);
                -(e[a] as f64) * of_f[k]
            })
            .collect();
        self.to_basis(&mono)
    }
}

fn fill<const D: usize>(out: &mut Vec<[u8; D]>, a: &mut [u8; D], axis: usize, left: usize) {
    if axis == D - 1 {
        a[axis] = left as u8;
        out.push(*a);
        return;
    }
    for k in (0..=left).rev() {
        a[axis] = k as u8;
        fill(out, a, axis + 1, left - k);
    }
}

fn double_factorial(n: i64) -> f64 {
    let mut p = 1.0;
    let mut k = n;
    while k > 1 {
        p *= k as f64;
        k -= 2;
    }
    p
}

/// What the corrected kernels reproduce.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Targets {
    /// Each kernel's own continuous moments: the particle sums become the continuous
    /// convolutions w ∗ p, φ_N ∗ p and their gradients, for every polynomial p of degree ≤ m.
    #[default]
    Kernels,
    /// The moments of δ and ∇δ for w, φ_N and their gradients alike: the sums become p(x_i) and
    /// ∇p(x_i) themselves (the reproducing-kernel particle method, no smoothing left).
    Identity,
}

/// The corrected kernels' index in a particle's coefficients: w, φ_N, then ∇w and ∇φ_N per axis.
const W: usize = 0;
const PHI: usize = 1;
const fn grad_w(a: usize) -> usize {
    2 + a
}
const fn grad_phi<const D: usize>(a: usize) -> usize {
    2 + D + a
}

/// Per-particle moment corrections of w, φ_N, ∇w and ∇φ_N (see the [module docs](self)), from
/// [`Sph::corrections`], for the particle positions and neighbour structure they were built on.
#[derive(Clone, Debug)]
pub struct Corrections<T, const D: usize> {
    basis: Polynomials<D>,
    /// Per particle, (2 + 2D) × K coefficients.
    coef: Vec<T>,
    /// 1/ℓ, ℓ = h √c₁ the kernel's standard deviation per axis: the unit of the basis.
    inv_ell: T,
    n: usize,
}

impl<T: Real, const D: usize> Corrections<T, D> {
    /// The monomial basis.
    pub fn basis(&self) -> &Polynomials<D> {
        &self.basis
    }

    /// Particles covered.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether no particle is covered.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn stride(&self) -> usize {
        (2 + 2 * D) * self.basis.len()
    }

    /// c_i·P for the kernel `kind` of particle `i`.
    #[inline(always)]
    fn dot(&self, i: usize, kind: usize, p: &[T]) -> T {
        let k = self.basis.len();
        let c = &self.coef[i * self.stride() + kind * k..][..k];
        c.iter().zip(p).fold(T::zero(), |s, (a, b)| s + *a * *b)
    }

    fn check(&self, n: usize) -> Result<(), Error> {
        if self.n != n {
            return Err(Error::StaleNeighbours {
                built_for: self.n,
                given: n,
            });
        }
        Ok(())
    }
}

/// The corrected kernels of one pair, as the operators use them.
struct Pair<T, const D: usize> {
    w: T,
    phi: T,
    grad_phi: SVector<T, D>,
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// The moment corrections of every particle for the monomials of degree ≤ `degree` (2N + 1
    /// makes DIT∘FIT and D(u|φ) exact for polynomials of that degree), towards `targets`, from
    /// the positions `x`, volumes `vol` and the neighbour structure `nb`.
    ///
    /// Refused with [`Error::SingularMoments`] naming the first particle whose neighbours do not
    /// determine the correction (fewer than the basis has monomials, or all of them on a line).
    pub fn corrections<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        degree: usize,
        targets: Targets,
    ) -> Result<Corrections<T, D>, Error> {
        self.corrections_of(par, nb, x, vol, degree, targets, Select::All)
    }

    /// [`Sph::corrections`] for the particles `select` picks, the others left uncorrected (zero
    /// coefficients: their kernels stay the plain ones). A selected particle whose neighbours
    /// do not determine the correction is left uncorrected too, and counted in the second
    /// value: the model's rows at a free surface, where an isolated particle has no consistent
    /// gradient to offer and its plain difference-form row is the best one there is.
    #[allow(clippy::too_many_arguments)] // those of `corrections` and the selection
    pub(crate) fn corrections_where<Nb, Sel>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        degree: usize,
        targets: Targets,
        select: Sel,
    ) -> Result<(Corrections<T, D>, usize), Error>
    where
        Nb: Neighbours<T, D>,
        Sel: Fn(usize) -> bool + Sync,
    {
        let singular = AtomicUsize::new(0);
        let c = self.corrections_of(
            par,
            nb,
            x,
            vol,
            degree,
            targets,
            Select::Some(&select, &singular),
        )?;
        Ok((c, singular.into_inner()))
    }

    #[allow(clippy::too_many_arguments)]
    fn corrections_of<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        degree: usize,
        targets: Targets,
        rows: Select<'_>,
    ) -> Result<Corrections<T, D>, Error> {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        let basis = Polynomials::<D>::new(degree)?;
        let k = basis.len();
        let kinds = 2 + 2 * D;
        // The basis is taken in units of w's standard deviation per axis, ℓ = h √c₁ (c₁ the
        // second moment): the continuous moments ∫ κ(s) (s/√c₁)^α ds.
        let sigma = libm::sqrt(crate::kernel::Moments::<F, D>::C[1]);
        let moments = |n_order: usize| {
            basis.monomial_moments(|j| {
                let scale = libm::pow(sigma, -2.0 * j as f64);
                scale
                    * match n_order {
                        0 => Adf::<F, D, 0>::THETA[j] * Adf::<F, D, 0>::MOMENTS[j],
                        _ => Adf::<F, D, N>::THETA[j] * Adf::<F, D, N>::MOMENTS[j],
                    }
            })
        };
        let (bw, bphi) = match targets {
            Targets::Kernels => (moments(0), moments(N)),
            Targets::Identity => {
                let mut delta = vec![0.0; k];
                delta[0] = 1.0;
                (delta.clone(), delta)
            }
        };
        let mut b = vec![T::zero(); kinds * k];
        for (kind, mono) in [(W, &bw), (PHI, &bphi)] {
            for (m, v) in basis.to_basis(mono).into_iter().enumerate() {
                b[kind * k + m] = T::of(v);
            }
        }
        for a in 0..D {
            // The operators use ∇ with respect to x_i of K(x_i − x_j), which is −∂_a K at s:
            // its moments are minus those of ∂_a K.
            let gw = basis.derivative_moments(&bw, a);
            let gphi = basis.derivative_moments(&bphi, a);
            for m in 0..k {
                b[grad_w(a) * k + m] = T::of(-gw[m]);
                b[grad_phi::<D>(a) * k + m] = T::of(-gphi[m]);
            }
        }
        let ell = self.h() * T::of(sigma);
        let inv_ell = ell.recip();
        let basis_ref = &basis;
        let b_ref = &b;
        let op = self.sum_skipping(
            // An empty row is written as zero coefficients (`Chunks::set`), and costs no
            // allocation.
            |i| (!rows.picks(i)).then(Vec::new),
            |_| {
                (
                    vec![T::zero(); k * k],
                    vec![T::zero(); kinds * k],
                    vec![T::zero(); k],
                )
            },
            move |(mm, s, p): &mut (Vec<T>, Vec<T>, Vec<T>), _, j, rij, r| {
                // The sums Σ_j V_j K_ij P_ij, with ℓ ∇K for the gradients: the quadratures of
                // the (dimensionless) continuous moments in `b`.
                let v = vol[j];
                let (wv, kphi) = (self.w(r) * v, self.phi(r) * v);
                let gw = if r > T::zero() {
                    *rij * (self.grad_factor_w(r) * v * ell)
                } else {
                    SVector::zeros()
                };
                let gphi = if r > T::zero() {
                    *rij * (self.grad_factor(r) * v * ell)
                } else {
                    SVector::zeros()
                };
                let sij = -*rij * inv_ell;
                accumulate(basis_ref, &sij, [wv, kphi], [gw, gphi], mm, s, p);
            },
            move |_, (mut mm, s, _)| {
                // M c = b − Σ V K P, with M = Σ V W P Pᵀ.
                let mut rhs: Vec<T> = b_ref.iter().zip(&s).map(|(b, s)| *b - *s).collect();
                match (cholesky_solve(&mut mm, k, &mut rhs), rows) {
                    (Some(()), _) => rhs,
                    (None, Select::All) => vec![T::nan(); kinds * k],
                    (None, Select::Some(_, count)) => {
                        count.fetch_add(1, Ordering::Relaxed);
                        Vec::new()
                    }
                }
            },
        );
        let mut coef = vec![T::zero(); n * kinds * k];
        let out = Chunks {
            data: &mut coef[..],
            width: kinds * k,
        };
        match self.gather(par, nb, x, &op, out) {
            Err(Error::NonFinite {
                quantity: Quantity::Output,
                index,
            }) => return Err(Error::SingularMoments { index }),
            r => r?,
        }
        Ok(Corrections {
            basis,
            coef,
            inv_ell,
            n,
        })
    }

    /// The corrected w̃, φ̃ and ∇̃φ of the pair (i, j) at r_ij = x_i − x_j, |r_ij| = r; `p` is
    /// scratch of the basis' length.
    #[inline(always)]
    fn corrected(
        &self,
        c: &Corrections<T, D>,
        i: usize,
        rij: &SVector<T, D>,
        r: T,
        p: &mut [T],
    ) -> Pair<T, D> {
        let sij = -*rij * c.inv_ell;
        let (dw, dphi, dgrad) = correction_at(c, i, &sij, p);
        let w = self.w(r);
        let gphi = if r > T::zero() {
            *rij * self.grad_factor(r)
        } else {
            SVector::zeros()
        };
        let wh = w * c.inv_ell;
        Pair {
            w: w + w * dw,
            phi: self.phi(r) + w * dphi,
            grad_phi: SVector::from_fn(|a, _| gphi[a] + wh * dgrad[a]),
        }
    }

    /// The corrected gradient kernel of the pair (i, j) alone, ∇̃w_ij or (`ON_PHI`) ∇̃φ_ij, for
    /// the model's rows that use corrections; `p` is scratch of the basis' length.
    #[inline(always)]
    pub(crate) fn corrected_gradient<const ON_PHI: bool>(
        &self,
        c: &Corrections<T, D>,
        i: usize,
        rij: &SVector<T, D>,
        r: T,
        p: &mut [T],
    ) -> SVector<T, D> {
        let sij = -*rij * c.inv_ell;
        let d = gradient_correction_at::<T, D, ON_PHI>(c, i, &sij, p);
        let g = if r == T::zero() {
            T::zero()
        } else if ON_PHI {
            self.grad_factor(r)
        } else {
            self.grad_factor_w(r)
        };
        let wh = self.w(r) * c.inv_ell;
        SVector::from_fn(|a, _| rij[a] * g + wh * d[a])
    }

    /// The corrected FIT of one field (a scalar or a vector): ⟨f⟩_i = Σ_j V_j f_j w̃_ij.
    #[allow(clippy::too_many_arguments)] // the plain operator's arguments and the corrections
    pub fn fit_corrected<Nb, V>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        field: &[V],
        out: &mut [V],
    ) -> Result<(), Error>
    where
        Nb: Neighbours<T, D>,
        V: Field<T>,
    {
        self.corrected_sum(par, nb, c, x, vol, field, out, |k: &Pair<T, D>| k.w)
    }

    /// The corrected DIT of one field: f_i = Σ_j V_j ⟨f⟩_j φ̃_ij.
    #[allow(clippy::too_many_arguments)] // the plain operator's arguments and the corrections
    pub fn dit_corrected<Nb, V>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        filtered: &[V],
        out: &mut [V],
    ) -> Result<(), Error>
    where
        Nb: Neighbours<T, D>,
        V: Field<T>,
    {
        self.corrected_sum(par, nb, c, x, vol, filtered, out, |k: &Pair<T, D>| k.phi)
    }

    #[allow(clippy::too_many_arguments)]
    fn corrected_sum<Nb, V, K>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        field: &[V],
        out: &mut [V],
        kernel: K,
    ) -> Result<(), Error>
    where
        Nb: Neighbours<T, D>,
        V: Field<T>,
        K: Fn(&Pair<T, D>) -> T + Sync,
    {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        check_len(Quantity::Coefficient, n, field.len())?;
        c.check(n)?;
        let k = c.basis.len();
        let op = self.sum(
            |_| (V::zero(), vec![T::zero(); k]),
            move |(s, p): &mut (V, Vec<T>), i, j, rij, r| {
                let pair = self.corrected(c, i, rij, r, p);
                *s = *s + field[j] * (kernel(&pair) * vol[j]);
            },
            |_, (s, _)| s,
        );
        self.gather(par, nb, x, &op, out)
    }

    /// The corrected D(u|φ): −(1/ρ_i) Σ_j V_j ⟨ρ⟩_j (u_i − ũ_j)·∇̃φ_ij, from the de-filtered ρ,
    /// u and the filtered ⟨ρ⟩, ũ of `f`.
    pub fn divergence_corrected<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        f: &crate::particles::Fields<'_, T, D>,
        out: &mut [T],
    ) -> Result<(), Error> {
        f.check_lengths()?;
        let (x, vol, rho, u, rho_f, u_f) = (f.x, f.vol, f.rho, f.u, f.rho_f, f.u_f);
        c.check(x.len())?;
        let k = c.basis.len();
        let op = self.sum(
            |_| (T::zero(), vec![T::zero(); k]),
            move |(s, p): &mut (T, Vec<T>), i, j, rij, r| {
                let g = self.corrected(c, i, rij, r, p).grad_phi;
                *s += (u[i] - u_f[j]).dot(&g) * (vol[j] * rho_f[j]);
            },
            move |i, (s, _)| -s / rho[i],
        );
        self.gather(par, nb, x, &op, out)
    }

    /// The corrected gradient of φ_N ∗ f in difference form: Σ_j V_j (f_j − f_i) ∇̃φ_ij (exact
    /// for constants; with the corrections' degree m, exact for polynomials of degree m).
    #[allow(clippy::too_many_arguments)] // the plain operator's arguments and the corrections
    pub fn gradient_corrected<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        field: &[T],
        out: &mut [SVector<T, D>],
    ) -> Result<(), Error> {
        self.corrected_gradient_sum(par, nb, c, x, vol, field, out, |i, j, rij, r, p| {
            self.corrected(c, i, rij, r, p).grad_phi * ((field[j] - field[i]) * vol[j])
        })
    }

    /// The momentum-conserving form of the corrected gradient: Σ_j V_j (f_i + f_j) Â_ij with
    /// the antisymmetrised kernel Â_ij = (∇̃φ_ij − ∇̃φ_ji)/2, each side with its own particle's
    /// correction. Â_ji = −Â_ij, so the pressure forces −V_i Σ_j V_j (p_i + p_j) Â_ij of all
    /// particles sum to zero exactly; the price is consistency: Σ_j V_j Â_ij vanishes only
    /// where neighbouring corrections agree (measured in `docs/boundaries.md`).
    #[allow(clippy::too_many_arguments)] // the plain operator's arguments and the corrections
    pub fn gradient_conservative<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        field: &[T],
        out: &mut [SVector<T, D>],
    ) -> Result<(), Error> {
        let half = T::of(0.5);
        self.corrected_gradient_sum(par, nb, c, x, vol, field, out, |i, j, rij, r, p| {
            let gi = self.corrected(c, i, rij, r, p).grad_phi;
            let gj = self.corrected(c, j, &-*rij, r, p).grad_phi;
            (gi - gj) * ((field[i] + field[j]) * vol[j] * half)
        })
    }

    /// The checks and the gather of the corrected gradients: Σ_j `term(i, j, r_ij, r, p)`, `p`
    /// scratch of the basis' length.
    #[allow(clippy::too_many_arguments)]
    fn corrected_gradient_sum<Nb, K>(
        &self,
        par: Par,
        nb: &Nb,
        c: &Corrections<T, D>,
        x: &[SVector<T, D>],
        vol: &[T],
        field: &[T],
        out: &mut [SVector<T, D>],
        term: K,
    ) -> Result<(), Error>
    where
        Nb: Neighbours<T, D>,
        K: Fn(usize, usize, &SVector<T, D>, T, &mut [T]) -> SVector<T, D> + Sync,
    {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        check_len(Quantity::Coefficient, n, field.len())?;
        c.check(n)?;
        let k = c.basis.len();
        let op = self.sum(
            |_| (SVector::<T, D>::zeros(), vec![T::zero(); k]),
            move |(s, p): &mut (SVector<T, D>, Vec<T>), i, j, rij, r| *s += term(i, j, rij, r, p),
            |_, (s, _)| s,
        );
        self.gather(par, nb, x, &op, out)
    }
}

/// One neighbour's terms of the moment sums of [`Sph::corrections`]: P(s) into `p`, then
/// M += wv P Pᵀ (lower triangle) and the sums of the kernels `[w, φ]` V_j and of their scaled
/// gradients `[∇w, ∇φ]` against P. Generic in the scalar and the dimension only, and kept out
/// of line, so that every (filter, order) shares one copy of the K²-term loop (compile time:
/// the corrected operators are instantiated for every entry of the catalogue).
#[inline(never)]
fn accumulate<T: Real, const D: usize>(
    basis: &Polynomials<D>,
    sij: &SVector<T, D>,
    [wv, kphi]: [T; 2],
    [gw, gphi]: [SVector<T, D>; 2],
    mm: &mut [T],
    s: &mut [T],
    p: &mut [T],
) {
    let k = basis.len();
    basis.eval(sij, p);
    for (a, &pa) in p.iter().enumerate() {
        let row = &mut mm[a * k..][..k];
        let wpa = wv * pa;
        for (m, &pb) in row.iter_mut().zip(p.iter()).take(a + 1) {
            *m += wpa * pb;
        }
        s[W * k + a] += wpa;
        s[PHI * k + a] += kphi * pa;
        for d in 0..D {
            s[grad_w(d) * k + a] += gw[d] * pa;
            s[grad_phi::<D>(d) * k + a] += gphi[d] * pa;
        }
    }
}

/// c_i·P(s) for w, φ_N and each component of ∇φ_N of particle `i` (`p` scratch of the basis'
/// length): out of line and generic in the scalar and dimension only, like [`accumulate`].
#[inline(never)]
fn correction_at<T: Real, const D: usize>(
    c: &Corrections<T, D>,
    i: usize,
    sij: &SVector<T, D>,
    p: &mut [T],
) -> (T, T, SVector<T, D>) {
    c.basis.eval(sij, p);
    (
        c.dot(i, W, p),
        c.dot(i, PHI, p),
        gradient_dots::<T, D, true>(c, i, p),
    )
}

/// c_i·P(s) for each component of ∇w, or (`ON_PHI`) of ∇φ_N, alone: the model's corrected
/// rows ([`Sph::corrected_gradient`]); out of line like [`correction_at`].
#[inline(never)]
fn gradient_correction_at<T: Real, const D: usize, const ON_PHI: bool>(
    c: &Corrections<T, D>,
    i: usize,
    sij: &SVector<T, D>,
    p: &mut [T],
) -> SVector<T, D> {
    c.basis.eval(sij, p);
    gradient_dots::<T, D, ON_PHI>(c, i, p)
}

/// The gradient kernels' c_i·P, P already in `p`.
#[inline(always)]
fn gradient_dots<T: Real, const D: usize, const ON_PHI: bool>(
    c: &Corrections<T, D>,
    i: usize,
    p: &[T],
) -> SVector<T, D> {
    SVector::from_fn(|a, _| {
        let kind = if ON_PHI { grad_phi::<D>(a) } else { grad_w(a) };
        c.dot(i, kind, p)
    })
}

/// Which particles [`Sph::corrections_of`] corrects.
#[derive(Clone, Copy)]
enum Select<'a> {
    All,
    /// The rows picked, and a count of those left uncorrected because singular.
    Some(&'a (dyn Fn(usize) -> bool + Sync), &'a AtomicUsize),
}

impl Select<'_> {
    #[inline]
    fn picks(&self, i: usize) -> bool {
        match self {
            Select::All => true,
            Select::Some(f, _) => f(i),
        }
    }
}

/// A field the corrected FIT and DIT sum: a scalar or a vector.
pub trait Field<T>:
    Copy + Send + Sync + Add<Output = Self> + Mul<T, Output = Self> + super::Finite
{
    /// Zero.
    fn zero() -> Self;
}

impl<T: Real> Field<T> for T {
    fn zero() -> Self {
        T::zero()
    }
}

impl<T: Real, const D: usize> Field<T> for SVector<T, D> {
    fn zero() -> Self {
        SVector::zeros()
    }
}

/// Solves M x = rhs (columns of length k, several right-hand sides stacked) in place by Cholesky
/// on the lower triangle of `m` (row-major, k × k, overwritten); `None` when M is not safely
/// positive definite (a pivot below k ε of the largest diagonal entry).
fn cholesky_solve<T: Real>(m: &mut [T], k: usize, rhs: &mut [T]) -> Option<()> {
    // Jacobi scaling first (M → S M S, S = diag(M)^{-1/2}): the pivot test is then independent
    // of the monomials' units, and a relative pivot below ~k·10³ ε means a singular M.
    let mut scale = [T::zero(); MAX_SIDE];
    let scale = &mut scale[..k];
    for (i, s) in scale.iter_mut().enumerate() {
        let d = m[i * k + i];
        if !(d > T::zero() && d.is_finite()) {
            return None;
        }
        *s = d.sqrt().recip();
    }
    for i in 0..k {
        for j in 0..=i {
            m[i * k + j] *= scale[i] * scale[j];
        }
    }
    for col in rhs.chunks_mut(k) {
        for (c, s) in col.iter_mut().zip(scale.iter()) {
            *c *= *s;
        }
    }
    let floor = T::of(T::EPS * 1e3 * k as f64);
    for j in 0..k {
        let mut d = m[j * k + j];
        for l in 0..j {
            d -= m[j * k + l] * m[j * k + l];
        }
        if d.is_nan() || d <= floor {
            return None;
        }
        let d = d.sqrt();
        m[j * k + j] = d;
        for i in j + 1..k {
            let mut s = m[i * k + j];
            for l in 0..j {
                s -= m[i * k + l] * m[j * k + l];
            }
            m[i * k + j] = s / d;
        }
    }
    for col in rhs.chunks_mut(k) {
        for i in 0..k {
            let mut s = col[i];
            for l in 0..i {
                s -= m[i * k + l] * col[l];
            }
            col[i] = s / m[i * k + i];
        }
        for i in (0..k).rev() {
            let mut s = col[i];
            for l in i + 1..k {
                s -= m[l * k + i] * col[l];
            }
            col[i] = s / m[i * k + i];
        }
        for (c, s) in col.iter_mut().zip(scale.iter()) {
            *c *= *s;
        }
    }
    Some(())
}

/// A flat buffer written in rows of `width` (one particle's coefficients per row).
struct Chunks<'a, T> {
    data: &'a mut [T],
    width: usize,
}

impl<T: Send> Split for Chunks<'_, T> {
    fn len(&self) -> usize {
        self.data.len() / self.width.max(1)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a, b) = self.data.split_at_mut(mid * self.width);
        (
            Chunks {
                data: a,
                width: self.width,
            },
            Chunks {
                data: b,
                width: self.width,
            },
        )
    }
}

impl<T: Real> Rows for Chunks<'_, T> {
    type Row = Vec<T>;
    fn set(&mut self, k: usize, row: Vec<T>) {
        let out = &mut self.data[k * self.width..][..self.width];
        if row.is_empty() {
            out.fill(T::zero());
        } else {
            out.copy_from_slice(&row);
        }
    }
    fn check(&self, n: usize) -> Result<(), Error> {
        check_len(Quantity::Output, n * self.width, self.data.len())
    }
    fn finite(row: &Vec<T>) -> bool {
        row.iter().all(|v| v.is_finite())
    }
}
