//! The filtering integral transform (FIT, a gather with w) and its inverse (DIT, a scatter
//! with φ_N), and the kernel-sum volume element (5.8).

use super::{Fields, Sph, check_len};
use crate::error::{Error, Quantity};
use crate::filter::Filter;
use crate::neighbors::Neighbours;
use crate::par::{Par, for_blocks};
use crate::real::Real;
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

impl<T, const D: usize> FluidOutputs<'_, T, D> {
    fn check(&self, n: usize) -> Result<(), Error> {
        for len in [self.rho.len(), self.p.len(), self.u.len()] {
            check_len(Quantity::Output, n, len)?;
        }
        Ok(())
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
        let n = f.len();
        f.check_lengths()?;
        out.check(n)?;
        self.prepare(nb, n)?;
        match form {
            FitForm::Direct => self.fit_form::<false, Nb>(par, nb, f, out),
            FitForm::Difference => self.fit_form::<true, Nb>(par, nb, f, out),
        }
        Ok(())
    }

    fn fit_form<const DIFF: bool, Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        f: &Fields<'_, T, D>,
        out: FluidOutputs<'_, T, D>,
    ) {
        let Fields {
            x, vol, rho, p, u, ..
        } = *f;
        for_blocks(par, (out.rho, out.p, out.u), |start, (ro, po, uo)| {
            for k in 0..ro.len() {
                let i = start + k;
                let (ri, pi, ui) = (rho[i], p[i], u[i]);
                let (mut sr, mut sp) = (T::zero(), T::zero());
                let mut su = SVector::<T, D>::zeros();
                nb.for_each(x, i, |j, _, r| {
                    let wv = self.w(r) * vol[j];
                    let mj = rho[j] * wv;
                    if DIFF {
                        sr += (ri - rho[j]) * wv;
                        sp += (pi - p[j]) * wv;
                        su += (ui - u[j]) * mj;
                    } else {
                        sr += mj;
                        sp += p[j] * wv;
                        su += u[j] * mj;
                    }
                });
                if DIFF {
                    let rf = ri - sr;
                    ro[k] = rf;
                    po[k] = pi - sp;
                    uo[k] = ui - su / rf;
                } else {
                    ro[k] = sr;
                    po[k] = sp;
                    uo[k] = su / sr;
                }
            }
        });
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
        check_len(Quantity::Output, n, out.len())?;
        self.prepare(nb, n)?;
        let diff = form == FitForm::Difference;
        for_blocks(par, out, |start, o: &mut [T]| {
            for (k, ok) in o.iter_mut().enumerate() {
                let i = start + k;
                let fi = field[i];
                let mut s = T::zero();
                if diff {
                    nb.for_each(x, i, |j, _, r| s += (fi - field[j]) * (self.w(r) * vol[j]));
                    *ok = fi - s;
                } else {
                    nb.for_each(x, i, |j, _, r| s += field[j] * (self.w(r) * vol[j]));
                    *ok = s;
                }
            }
        });
        Ok(())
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
        check_len(Quantity::Output, n, out.len())?;
        self.prepare(nb, n)?;
        for_blocks(par, out, |start, o: &mut [T]| {
            for (k, ok) in o.iter_mut().enumerate() {
                let mut s = T::zero();
                nb.for_each(x, start + k, |j, _, r| {
                    s += filtered[j] * self.phi(r) * vol[j]
                });
                *ok = s;
            }
        });
        Ok(())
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
        let n = f.len();
        f.check_lengths()?;
        out.check(n)?;
        self.prepare(nb, n)?;
        let Fields {
            x,
            vol,
            rho_f,
            p_f,
            u_f,
            ..
        } = *f;
        for_blocks(par, (out.rho, out.p, out.u), |start, (ro, po, uo)| {
            for k in 0..ro.len() {
                let (mut sr, mut sp) = (T::zero(), T::zero());
                let mut su = SVector::<T, D>::zeros();
                nb.for_each(x, start + k, |j, _, r| {
                    let pv = self.phi(r) * vol[j];
                    sr += rho_f[j] * pv;
                    sp += p_f[j] * pv;
                    su += u_f[j] * (rho_f[j] * pv);
                });
                ro[k] = sr;
                po[k] = sp;
                uo[k] = su / sr;
            }
        });
        Ok(())
    }

    /// Shepard interpolation with w at arbitrary points:
    /// f(p) = Σ_j f_j w(p − x_j) V_j / Σ_j w(p − x_j) V_j (NaN where no particle is near).
    pub fn interpolate<S: crate::store::Store, C: crate::store::Store>(
        &self,
        cells: &crate::neighbors::CellList<T, D, S, C>,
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
        self.prepare(cells, n)?;
        for (o, p) in out.iter_mut().zip(points) {
            let (mut num, mut den) = (T::zero(), T::zero());
            cells.for_each_near(x, p, |j, _, r| {
                let wv = self.w(r) * vol[j];
                num += values[j] * wv;
                den += wv;
            });
            *o = if den > T::zero() { num / den } else { T::nan() };
        }
        Ok(())
    }

    /// Volume elements of the chosen kind into `out`: m/ρ, or (5.8).
    ///
    /// Validate-then-commit: a non-positive density or kernel-sum product is reported with its
    /// particle index and leaves `out` unchanged.
    pub fn volumes<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        kind: crate::particles::VolumeElement,
        x: &[SVector<T, D>],
        mass_density: (&[T], &[T]),
        out: &mut [T],
    ) -> Result<(), Error> {
        let (m, rho) = mass_density;
        match kind {
            crate::particles::VolumeElement::KernelSums => self.kernel_volumes(par, nb, x, out),
            crate::particles::VolumeElement::MassOverDensity => {
                let n = x.len();
                check_len(Quantity::Mass, n, m.len())?;
                check_len(Quantity::Density, n, rho.len())?;
                check_len(Quantity::Output, n, out.len())?;
                for (i, (&mi, &ri)) in m.iter().zip(rho).enumerate() {
                    let v = mi / ri;
                    if !(v.is_finite() && v > T::zero()) {
                        return Err(Error::NonPositive {
                            quantity: Quantity::Volume,
                            index: i,
                            value: v.as_f64(),
                        });
                    }
                }
                for ((o, &mi), &ri) in out.iter_mut().zip(m).zip(rho) {
                    *o = mi / ri;
                }
                Ok(())
            }
        }
    }

    /// The volume element (5.8), V_i = 1/√(Σ_j φ_ij · Σ_j w_ij), into `out`.
    ///
    /// Validate-then-commit: if some product of sums is not positive, the error names that
    /// particle and `out` is left unchanged.
    pub fn kernel_volumes<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        out: &mut [T],
    ) -> Result<(), Error> {
        let n = x.len();
        check_len(Quantity::Output, n, out.len())?;
        self.prepare(nb, n)?;
        let product = |i: usize| {
            let (mut sp, mut sw) = (T::zero(), T::zero());
            nb.for_each(x, i, |_, _, r| {
                sp += self.phi(r);
                sw += self.w(r);
            });
            sp * sw
        };
        for i in 0..n {
            let v = product(i);
            if !(v.is_finite() && v > T::zero()) {
                return Err(Error::NonPositive {
                    quantity: Quantity::Volume,
                    index: i,
                    value: v.as_f64(),
                });
            }
        }
        for_blocks(par, out, |start, o: &mut [T]| {
            for (k, ok) in o.iter_mut().enumerate() {
                *ok = product(start + k).sqrt().recip();
            }
        });
        Ok(())
    }
}
