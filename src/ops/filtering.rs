//! The filtering integral transform (FIT, a gather with w), its inverse (DIT, a scatter with
//! φ_N) and Shepard interpolation at arbitrary points.

use super::Sph;
use super::Weights;
use crate::error::{Error, Quantity};
use crate::kernel::Filter;
use crate::math::real::Real;
use crate::neighbours::VerletList;
use crate::neighbours::{Neighbours, PointNeighbours};
use crate::par::Par;
use crate::particles::Store;
use crate::particles::{Fields, check_len};
use nalgebra::SVector;

/// Output buffers for the three fluid fields (ρ, p, u), filtered or de-filtered.
pub struct FluidOutputs<'a, T, const D: usize> {
    /// Density.
    pub rho: &'a mut [T],
    /// Pressure.
    pub p: &'a mut [T],
    /// Velocity.
    pub u: &'a mut [SVector<T, D>],
}

impl<'a, T, const D: usize> FluidOutputs<'a, T, D> {
    fn rows(self) -> (&'a mut [T], &'a mut [T], &'a mut [SVector<T, D>]) {
        (self.rho, self.p, self.u)
    }
}

/// The FIT's pair term with the weight wv = w_ij V_j (one place for the gather and the
/// replay of [`Weights`], so that both sum the same products).
#[inline(always)]
fn fit_term<const DIFF: bool, T: Real, const D: usize>(
    f: &Fields<'_, T, D>,
    (sr, sp, su): &mut (T, T, SVector<T, D>),
    i: usize,
    j: usize,
    wv: T,
) {
    let (rho, p, u) = (f.rho, f.p, f.u);
    let mj = rho[j] * wv;
    if DIFF {
        *sr += (rho[i] - rho[j]) * wv;
        *sp += (p[i] - p[j]) * wv;
        *su += (u[i] - u[j]) * mj;
    } else {
        *sr += mj;
        *sp += p[j] * wv;
        *su += u[j] * mj;
    }
}

/// The FIT's output row from its sums.
#[inline(always)]
fn fit_finish<const DIFF: bool, T: Real, const D: usize>(
    f: &Fields<'_, T, D>,
    i: usize,
    (sr, sp, su): (T, T, SVector<T, D>),
) -> (T, T, SVector<T, D>) {
    let (rho, p, u) = (f.rho, f.p, f.u);
    if DIFF {
        let rf = rho[i] - sr;
        (rf, p[i] - sp, u[i] - su / rf)
    } else {
        (sr, sp, su / sr)
    }
}

/// Which of the two equivalent forms of (4.1)–(4.5) the FIT uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FitForm {
    /// ⟨f⟩_i = Σ_j f_j w_ij V_j (the first line of each of (4.1)–(4.5)).
    #[default]
    Direct,
    /// ⟨f⟩_i = f_i − Σ_j (f_i − f_j) w_ij V_j: exact for constant fields even where
    /// Σ_j w_ij V_j ≠ 1 (free surfaces, disordered particles).
    Difference,
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// The FIT (4.1)–(4.5): ⟨ρ⟩, ⟨p⟩ and ũ from the de-filtered ρ, p, u of `f` (its filtered
    /// fields are not read).
    pub fn fit<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        form: FitForm,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        f.check_lengths()?;
        match form {
            FitForm::Direct => self.fit_form::<false, Nb>(par, nb, f, out),
            FitForm::Difference => self.fit_form::<true, Nb>(par, nb, f, out),
        }
    }

    fn fit_form<const DIFF: bool, Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        let Fields { x, vol, .. } = *f;
        let op = self.sum_kernel(
            |_| (T::zero(), T::zero(), SVector::<T, D>::zeros()),
            |r| self.w(r),
            move |acc, i, j, _, _, w| fit_term::<DIFF, T, D>(f, acc, i, j, w * vol[j]),
            |i, acc| fit_finish::<DIFF, T, D>(f, i, acc),
        );
        self.gather(par, nb, x, &op, out.rows())
    }

    /// [`Sph::fit`] from the weights of `nb` at these fields' positions and volumes.
    pub(crate) fn fit_weighted<S: Store, P: Store>(
        &self,
        par: Par,
        nb: &VerletList<T, D, S, P>,
        weights: &Weights<T, P>,
        form: FitForm,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        f.check_lengths()?;
        match form {
            FitForm::Direct => self.fit_weighted_form::<false, S, P>(par, nb, weights, f, out),
            FitForm::Difference => self.fit_weighted_form::<true, S, P>(par, nb, weights, f, out),
        }
    }

    fn fit_weighted_form<const DIFF: bool, S: Store, P: Store>(
        &self,
        par: Par,
        nb: &VerletList<T, D, S, P>,
        weights: &Weights<T, P>,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        let op = self.weighted(
            |_| None,
            |_| (T::zero(), T::zero(), SVector::<T, D>::zeros()),
            |acc, i, j, wv| fit_term::<DIFF, T, D>(f, acc, i, j, wv),
            |i, acc| fit_finish::<DIFF, T, D>(f, i, acc),
        );
        self.replay(par, nb, weights, &op, out.rows())
    }

    /// [`Sph::fit_scalar`] from the weights of `nb` at these fields' positions and volumes.
    pub(crate) fn fit_scalar_weighted<S: Store, P: Store>(
        &self,
        par: Par,
        nb: &VerletList<T, D, S, P>,
        weights: &Weights<T, P>,
        form: FitForm,
        field: &[T],
        out: &mut [T],
    ) -> Result<(), Error> {
        check_len(Quantity::Coefficient, out.len(), field.len())?;
        match form {
            FitForm::Direct => {
                let op = self.weighted(
                    |_| None,
                    |_| T::zero(),
                    move |s, _, j, wv| *s += field[j] * wv,
                    |_, s| s,
                );
                self.replay(par, nb, weights, &op, out)
            }
            FitForm::Difference => {
                let op = self.weighted(
                    |_| None,
                    |_| T::zero(),
                    move |s, i, j, wv| *s += (field[i] - field[j]) * wv,
                    |i, s| field[i] - s,
                );
                self.replay(par, nb, weights, &op, out)
            }
        }
    }

    /// The FIT of one scalar field (a coefficient such as κ): ⟨f⟩_i = Σ_j f_j w_ij V_j, or the
    /// difference form; positions and volumes are taken from `f`.
    pub fn fit_scalar<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        form: FitForm,
        f: &Fields<'_, T, D>,
        field: &[T],
        out: &mut [T],
    ) -> Result<(), Error> {
        let (x, vol) = (f.x, f.vol);
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        check_len(Quantity::Coefficient, n, field.len())?;
        match form {
            FitForm::Direct => {
                let op = self.sum_kernel(
                    |_| T::zero(),
                    |r| self.w(r),
                    move |s, _, j, _, _, w| *s += field[j] * (w * vol[j]),
                    |_, s| s,
                );
                self.gather(par, nb, x, &op, out)
            }
            FitForm::Difference => {
                let op = self.sum_kernel(
                    |_| T::zero(),
                    |r| self.w(r),
                    move |s, i, j, _, _, w| *s += (field[i] - field[j]) * (w * vol[j]),
                    |i, s| field[i] - s,
                );
                self.gather(par, nb, x, &op, out)
            }
        }
    }

    /// The DIT (5.7) of one field: f_i = Σ_j ⟨f⟩_j φ_ij V_j.
    pub fn dit<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        filtered: &[T],
        out: &mut [T],
    ) -> Result<(), Error> {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        check_len(Quantity::Coefficient, n, filtered.len())?;
        let op = self.sum_kernel(
            |_| T::zero(),
            |r| self.phi(r),
            move |s, _, j, _, _, phi| *s += filtered[j] * phi * vol[j],
            |_, s| s,
        );
        self.gather(par, nb, x, &op, out)
    }

    /// The DIT of the fluid fields (3.1)–(3.3): ρ = Σ⟨ρ⟩φV, p = Σ⟨p⟩φV, ρu = Σ⟨ρ⟩ũφV, from
    /// the filtered fields of `f`.
    pub fn dit_fields<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) -> Result<(), Error> {
        f.check_lengths()?;
        let Fields {
            x,
            vol,
            rho_f,
            p_f,
            u_f,
            ..
        } = *f;
        let op = self.sum_kernel(
            |_| (T::zero(), T::zero(), SVector::<T, D>::zeros()),
            |r| self.phi(r),
            move |(sr, sp, su), _, j, _, _, phi| {
                let pv = phi * vol[j];
                *sr += rho_f[j] * pv;
                *sp += p_f[j] * pv;
                *su += u_f[j] * (rho_f[j] * pv);
            },
            |_, (sr, sp, su)| (sr, sp, su / sr),
        );
        self.gather(par, nb, x, &op, out.rows())
    }

    /// Shepard interpolation with w at arbitrary points:
    /// f(p) = Σ_j f_j w(p − x_j) V_j / Σ_j w(p − x_j) V_j, NaN where no particle is near (the
    /// one non-finite value an operator returns on purpose). A point where particles are near
    /// but the quotient is not finite (non-finite or huge values) is reported as
    /// [`Error::NonFinite`] with [`Quantity::Output`] and the point's index, after every point
    /// is written.
    pub fn interpolate<Nb: PointNeighbours<T, D>>(
        &self,
        nb: &Nb,
        x: &[SVector<T, D>],
        vol: &[T],
        values: &[T],
        points: &[SVector<T, D>],
        out: &mut [T],
    ) -> Result<(), Error> {
        let n = x.len();
        check_len(Quantity::Volume, n, vol.len())?;
        check_len(Quantity::Coefficient, n, values.len())?;
        check_len(Quantity::Output, points.len(), out.len())?;
        self.check_neighbours(nb, x)?;
        let mut bad = None;
        for (k, (o, p)) in out.iter_mut().zip(points).enumerate() {
            let (mut num, mut den) = (T::zero(), T::zero());
            nb.for_each_near(x, p, |j, _, r| {
                let wv = self.w(r) * vol[j];
                num += values[j] * wv;
                den += wv;
            })?;
            *o = if den > T::zero() { num / den } else { T::nan() };
            if den > T::zero() && !o.is_finite() && bad.is_none() {
                bad = Some(k);
            }
        }
        match bad {
            None => Ok(()),
            Some(index) => Err(Error::NonFinite {
                quantity: Quantity::Output,
                index,
            }),
        }
    }
}
