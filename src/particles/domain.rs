//! The simulation box with per-axis periodicity.

use crate::error::{Error, Quantity};
use crate::math::real::Real;
use nalgebra::SVector;

/// An axis-aligned box with per-axis periodicity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<T: Real, const D: usize> {
    lo: [T; D],
    hi: [T; D],
    periodic: [bool; D],
}

impl<T: Real, const D: usize> Domain<T, D> {
    /// A box `lo ≤ x < hi` (closed on non-periodic axes), periodic where `periodic[a]`.
    /// Refused with [`Error::InvalidDomain`] unless every bound is finite, `lo < hi` and the
    /// length `hi − lo` is finite too (bounds near ±`T::MAX` overflow it, and a periodic wrap
    /// by an infinite length gives NaN separations).
    pub fn new(lo: [T; D], hi: [T; D], periodic: [bool; D]) -> Result<Self, Error> {
        let () = crate::math::Dim::<D>::CHECK;
        for a in 0..D {
            let length = hi[a] - lo[a];
            if !(lo[a].is_finite() && hi[a].is_finite() && lo[a] < hi[a] && length.is_finite()) {
                return Err(Error::InvalidDomain { axis: a });
            }
        }
        Ok(Domain { lo, hi, periodic })
    }

    /// The unit box `[0, 1)^D`, periodic on every axis.
    pub fn unit_periodic() -> Self {
        Domain {
            lo: [T::zero(); D],
            hi: [T::one(); D],
            periodic: [true; D],
        }
    }

    /// Lower corner.
    pub fn lo(&self) -> [T; D] {
        self.lo
    }
    /// Upper corner.
    pub fn hi(&self) -> [T; D] {
        self.hi
    }
    /// Periodicity per axis.
    pub fn periodic(&self) -> [bool; D] {
        self.periodic
    }
    /// Edge length of axis `a`.
    pub fn length(&self, a: usize) -> T {
        self.hi[a] - self.lo[a]
    }

    /// `Ok` when every periodic axis is at least twice `radius` long, so that a neighbour
    /// within `radius` has one nearest image; [`Error::PeriodicAxisTooShort`] naming the first
    /// axis that is not.
    pub fn check_radius(&self, radius: T) -> Result<(), Error> {
        for a in 0..D {
            if self.periodic[a] && self.length(a) < radius + radius {
                return Err(Error::PeriodicAxisTooShort {
                    axis: a,
                    length: self.length(a).as_f64(),
                    radius: radius.as_f64(),
                });
            }
        }
        Ok(())
    }

    /// Checks a position: finite, and inside on non-periodic axes.
    pub fn check(&self, index: usize, x: &SVector<T, D>) -> Result<(), Error> {
        for a in 0..D {
            if !x[a].is_finite() {
                return Err(Error::NonFinite {
                    quantity: Quantity::Position,
                    index,
                });
            }
            let inside = x[a] >= self.lo[a] && x[a] <= self.hi[a];
            if !(self.periodic[a] || inside) {
                return Err(Error::OutsideDomain {
                    index,
                    axis: a,
                    coordinate: x[a].as_f64(),
                });
            }
        }
        Ok(())
    }

    /// Maps a (checked) position into the box on periodic axes.
    pub fn wrap(&self, x: &mut SVector<T, D>) {
        for a in 0..D {
            if self.periodic[a] && !(x[a] >= self.lo[a] && x[a] < self.hi[a]) {
                let l = self.length(a);
                let t = (x[a] - self.lo[a]) / l;
                let mut y = self.lo[a] + l * (t - t.floor());
                if y >= self.hi[a] {
                    y = self.lo[a]; // rounding landed on the upper edge
                }
                x[a] = y;
            }
        }
    }

    /// Minimum-image separation `a − b` (periodic axes wrapped into (−L/2, L/2]).
    pub fn separation(&self, a: &SVector<T, D>, b: &SVector<T, D>) -> SVector<T, D> {
        let mut r = a - b;
        for k in 0..D {
            if self.periodic[k] {
                let l = self.length(k);
                r[k] = r[k] - l * (r[k] / l).round();
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_minimum_image() {
        let d = Domain::<f64, 2>::new([0.0, 0.0], [1.0, 2.0], [true, false]).unwrap();
        let mut x = nalgebra::Vector2::new(-0.25, 1.0);
        d.wrap(&mut x);
        assert_eq!(x[0], 0.75);
        let r = d.separation(
            &nalgebra::Vector2::new(0.95, 0.5),
            &nalgebra::Vector2::new(0.05, 0.2),
        );
        assert!((r[0] + 0.1).abs() < 1e-15 && (r[1] - 0.3).abs() < 1e-15);
        assert!(matches!(
            d.check(7, &nalgebra::Vector2::new(0.5, 2.5)),
            Err(Error::OutsideDomain {
                index: 7,
                axis: 1,
                ..
            })
        ));
    }
}
