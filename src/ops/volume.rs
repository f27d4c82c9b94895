//! Volume elements V_j for the particle sums: m/ρ (Remark 5.1) or the kernel sums of (5.8).

use super::Sph;
use crate::error::{Error, Quantity};
use crate::kernel::Filter;
use crate::math::real::Real;
use crate::neighbours::Neighbours;
use crate::par::Par;
use crate::particles::check_len;
use nalgebra::SVector;

/// Volume elements V_j for the particle sums.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VolumeElement {
    /// V = m/ρ with the de-filtered density (Remark 5.1).
    #[default]
    MassOverDensity,
    /// V_i = 1/√(Σ_j φ_ij · Σ_j w_ij), the alternative (5.8); computed by
    /// [`Sph::kernel_volumes`].
    KernelSums,
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// Volume elements of the chosen kind into `out`: m/ρ, or (5.8).
    ///
    /// Validate-then-commit: a non-positive density or kernel-sum product is reported with its
    /// particle index and leaves `out` unchanged.
    pub fn volumes<Nb: Neighbours<T, D>>(
        &self,
        par: Par,
        nb: &Nb,
        kind: VolumeElement,
        x: &[SVector<T, D>],
        mass_density: (&[T], &[T]),
        out: &mut [T],
    ) -> Result<(), Error> {
        let (m, rho) = mass_density;
        match kind {
            VolumeElement::KernelSums => self.kernel_volumes(par, nb, x, out),
            VolumeElement::MassOverDensity => {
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
        self.check_neighbours(nb, x)?;
        let pair = move |(sp, sw): &mut (T, T), _: usize, _: usize, _: &SVector<T, D>, r: T| {
            *sp += self.phi(r);
            *sw += self.w(r);
        };
        let zero = |_| (T::zero(), T::zero());
        let product = self.sum(zero, pair, |_, (sp, sw)| sp * sw);
        for i in 0..n {
            let v = self.row(nb, x, &product, i);
            if !(v.is_finite() && v > T::zero()) {
                return Err(Error::NonPositive {
                    quantity: Quantity::Volume,
                    index: i,
                    value: v.as_f64(),
                });
            }
        }
        let volume = self.sum(zero, pair, |_, (sp, sw)| (sp * sw).sqrt().recip());
        self.gather(par, nb, x, &volume, out)
    }
}
