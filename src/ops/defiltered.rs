//! The de-filtered operators D(u|φ), G(p|φ), D(σ|φ), L(κ,p|φ) of (3.24)–(3.27), and their
//! pair terms, shared by the separate operators, the fused pass and the model's momentum pass.

use super::Sph;
use crate::error::{Error, Quantity};
use crate::kernel::Filter;
use crate::math::real::Real;
use crate::math::small::{mat_vec, outer};
use crate::neighbours::Neighbours;
use crate::par::Par;
use crate::particles::{Fields, check_len};
use nalgebra::{SMatrix, SVector};

/// Output buffers of [`Sph::operators`], one entry per particle each.
pub struct OperatorOutputs<'a, T, const D: usize> {
    /// D(u|φ).
    pub divergence: &'a mut [T],
    /// G(p|φ).
    pub gradient: &'a mut [SVector<T, D>],
    /// D(σ|φ).
    pub stress_divergence: &'a mut [SVector<T, D>],
    /// L(κ,p|φ).
    pub laplacian: &'a mut [T],
}

/// Inputs of L(κ, p|φ): a coefficient κ and a field p, each de-filtered and filtered.
#[derive(Clone, Copy, Debug)]
pub struct LaplacianInputs<'a, T> {
    /// κ.
    pub kappa: &'a [T],
    /// ⟨κ⟩.
    pub kappa_f: &'a [T],
    /// p.
    pub p: &'a [T],
    /// ⟨p⟩.
    pub p_f: &'a [T],
}

impl<'a, T> LaplacianInputs<'a, T> {
    fn check(&self, n: usize) -> Result<(), Error> {
        for len in [
            self.kappa.len(),
            self.kappa_f.len(),
            self.p.len(),
            self.p_f.len(),
        ] {
            check_len(Quantity::Coefficient, n, len)?;
        }
        Ok(())
    }
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// D(u|φ) (3.25), the de-filtered velocity divergence.
    pub fn divergence<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: &mut [T],
    ) -> Result<(), Error> {
        f.check_lengths()?;
        let Fields {
            x,
            vol,
            rho,
            u,
            rho_f,
            u_f,
            ..
        } = *f;
        let op = self.sum_kernel(
            |_| T::zero(),
            |r| self.grad_factor(r),
            move |s, i, j, rij, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    *s += divergence_term(u[i], u_f[j], rho_f[j], rij, gv);
                }
            },
            |i, s| -s / rho[i],
        );
        self.gather(par, nb, x, &op, out)
    }

    /// The de-filtered velocity gradient, the tensor form of (3.25):
    /// (∇u)_i = −(1/ρ_i) Σ_j V_j ⟨ρ⟩_j (u_i − ũ_j) ⊗ ∇φ_ij, entry (a, b) = ∂u_a/∂x_b.
    /// Its trace is D(u|φ) bit for bit up to summation order.
    pub fn velocity_gradient<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: &mut [SMatrix<T, D, D>],
    ) -> Result<(), Error> {
        f.check_lengths()?;
        let Fields {
            x,
            vol,
            rho,
            u,
            rho_f,
            u_f,
            ..
        } = *f;
        let op = self.sum_kernel(
            |_| SMatrix::<T, D, D>::zeros(),
            |r| self.grad_factor(r),
            move |s, i, j, rij, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    *s += outer(&(u[i] - u_f[j]), &(rij * (gv * rho_f[j])));
                }
            },
            |i, s| s * (-rho[i].recip()),
        );
        self.gather(par, nb, x, &op, out)
    }

    /// G(p|φ) (3.24), the de-filtered pressure gradient (antisymmetric).
    pub fn gradient<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: &mut [SVector<T, D>],
    ) -> Result<(), Error> {
        f.check_lengths()?;
        let Fields {
            x,
            vol,
            rho,
            p,
            rho_f,
            ..
        } = *f;
        let op = self.sum_kernel(
            |i| (SVector::<T, D>::zeros(), p[i] / rho[i]),
            |r| self.grad_factor(r),
            move |(s, ai), i, j, rij, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    *s += gradient_term(*ai, rho_f[i], p[j] / rho[j], rho_f[j], rij, gv);
                }
            },
            |_, (s, _)| s,
        );
        self.gather(par, nb, x, &op, out)
    }

    /// D(σ|φ) (3.26), the de-filtered divergence of a symmetric stress σ (antisymmetric).
    pub fn stress_divergence<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        sigma: &[SMatrix<T, D, D>],
        out: &mut [SVector<T, D>],
    ) -> Result<(), Error> {
        f.check_lengths()?;
        check_len(Quantity::Coefficient, f.len(), sigma.len())?;
        let Fields {
            x, vol, rho, rho_f, ..
        } = *f;
        let op = self.sum_kernel(
            |i| (SVector::<T, D>::zeros(), sigma[i] / rho[i]),
            |r| self.grad_factor(r),
            move |(s, si), i, j, rij, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    *s += stress_term(si, rho_f[i], &sigma[j], rho[j], rho_f[j], rij, gv);
                }
            },
            |_, (s, _)| s,
        );
        self.gather(par, nb, x, &op, out)
    }

    /// L(κ, p|φ) (3.27) ≈ ∇·(κ∇p).
    pub fn laplacian<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        l: &LaplacianInputs<'_, T>,
        out: &mut [T],
    ) -> Result<(), Error> {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        l.check(n)?;
        let half = T::of(0.5);
        let op = self.sum_kernel(
            |_| T::zero(),
            |r| self.grad_factor(r),
            move |s, i, j, _, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    *s += laplacian_pair(l, i, j) * gv;
                }
            },
            |_, s| half * s,
        );
        self.gather(par, nb, x, &op, out)
    }

    /// D(u|φ), G(p|φ), D(σ|φ) and L(κ,p|φ) in one pass over the pairs (one kernel
    /// evaluation per pair instead of four); bit-identical to the four separate calls.
    pub fn operators<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        sigma: &[SMatrix<T, D, D>],
        l: &LaplacianInputs<'_, T>,
        out: OperatorOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        let n = f.len();
        f.check_lengths()?;
        check_len(Quantity::Coefficient, n, sigma.len())?;
        l.check(n)?;
        let Fields {
            x,
            vol,
            rho,
            p,
            u,
            rho_f,
            u_f,
            ..
        } = *f;
        let half = T::of(0.5);
        let zero = SVector::<T, D>::zeros();
        let op = self.sum_kernel(
            |i| {
                (
                    T::zero(),
                    zero,
                    zero,
                    T::zero(),
                    p[i] / rho[i],
                    sigma[i] / rho[i],
                )
            },
            |r| self.grad_factor(r),
            move |(sd, sg, ss, sl, ai, si), i, j, rij, r, g| {
                if r > T::zero() {
                    let gv = g * vol[j];
                    let bi = rho_f[i];
                    *sd += divergence_term(u[i], u_f[j], rho_f[j], rij, gv);
                    *sg += gradient_term(*ai, bi, p[j] / rho[j], rho_f[j], rij, gv);
                    *ss += stress_term(si, bi, &sigma[j], rho[j], rho_f[j], rij, gv);
                    *sl += laplacian_pair(l, i, j) * gv;
                }
            },
            |i, (sd, sg, ss, sl, _, _)| (-sd / rho[i], sg, ss, half * sl),
        );
        let rows = (
            out.divergence,
            out.gradient,
            out.stress_divergence,
            out.laplacian,
        );
        self.gather(par, nb, x, &op, rows)
    }
}

/// (⟨κ⟩_i + ⟨κ⟩_j)(p_i − p_j) + (κ_i + κ_j)(⟨p⟩_i − ⟨p⟩_j); with ∇φ_ij = g r_ij the pair term
/// of (3.27) is this times g (since r_ij·∇φ_ij/r_ij² = g).
#[inline(always)]
pub fn laplacian_pair<T: Real>(l: &LaplacianInputs<'_, T>, i: usize, j: usize) -> T {
    (l.kappa_f[i] + l.kappa_f[j]) * (l.p[i] - l.p[j])
        + (l.kappa[i] + l.kappa[j]) * (l.p_f[i] - l.p_f[j])
}

/// [`laplacian_pair`] of p − q for a field q known only by its pair difference `dq` = q_i − q_j
/// (the same in p and ⟨p⟩: q linear, as a resting column's pressure is).
#[inline(always)]
pub fn laplacian_pair_less<T: Real>(l: &LaplacianInputs<'_, T>, i: usize, j: usize, dq: T) -> T {
    (l.kappa_f[i] + l.kappa_f[j]) * (l.p[i] - l.p[j] - dq)
        + (l.kappa[i] + l.kappa[j]) * (l.p_f[i] - l.p_f[j] - dq)
}

// The pair terms of (3.24)–(3.26). `gv` is g V_j with ∇φ_ij = g r_ij (see
// [`Sph::grad_factor`]).

/// D(u|φ): (u_i − ũ_j)·r_ij g V_j ⟨ρ⟩_j (the sum is scaled by −1/ρ_i).
#[inline(always)]
pub fn divergence_term<T: Real, const D: usize>(
    u_i: SVector<T, D>,
    u_f_j: SVector<T, D>,
    rho_f_j: T,
    rij: &SVector<T, D>,
    gv: T,
) -> T {
    (u_i - u_f_j).dot(rij) * (gv * rho_f_j)
}

/// G(p|φ): r_ij (a_i ⟨ρ⟩_j + a_j ⟨ρ⟩_i) g V_j with a = p/ρ.
#[inline(always)]
pub fn gradient_term<T: Real, const D: usize>(
    a_i: T,
    rho_f_i: T,
    a_j: T,
    rho_f_j: T,
    rij: &SVector<T, D>,
    gv: T,
) -> SVector<T, D> {
    rij * ((a_i * rho_f_j + a_j * rho_f_i) * gv)
}

/// D(σ|φ): (s_i ⟨ρ⟩_j + σ_j ⟨ρ⟩_i/ρ_j) r_ij g V_j with s_i = σ_i/ρ_i.
#[inline(always)]
pub fn stress_term<T: Real, const D: usize>(
    s_i: &SMatrix<T, D, D>,
    rho_f_i: T,
    sigma_j: &SMatrix<T, D, D>,
    rho_j: T,
    rho_f_j: T,
    rij: &SVector<T, D>,
    gv: T,
) -> SVector<T, D> {
    mat_vec(&(s_i * rho_f_j + sigma_j * (rho_f_i / rho_j)), rij) * gv
}
