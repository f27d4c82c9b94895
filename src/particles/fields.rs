//! Borrowed views of a particle set: the fields the operators read, and every column at once
//! for integrators.

use crate::error::{Error, Quantity};
use crate::math::real::Real;
use nalgebra::SVector;

/// The per-particle fields an operator reads, as borrowed slices of equal length.
///
/// `rho`, `p`, `u` are the de-filtered fields, `rho_f`, `p_f`, `u_f` the filtered ⟨ρ⟩, ⟨p⟩, ũ.
#[derive(Clone, Copy, Debug)]
pub struct Fields<'a, T, const D: usize> {
    /// Positions.
    pub x: &'a [SVector<T, D>],
    /// Volume elements V.
    pub vol: &'a [T],
    /// De-filtered density ρ.
    pub rho: &'a [T],
    /// De-filtered pressure p.
    pub p: &'a [T],
    /// De-filtered velocity u.
    pub u: &'a [SVector<T, D>],
    /// Filtered density ⟨ρ⟩.
    pub rho_f: &'a [T],
    /// Filtered pressure ⟨p⟩.
    pub p_f: &'a [T],
    /// Filtered velocity ũ.
    pub u_f: &'a [SVector<T, D>],
}

impl<'a, T: Real, const D: usize> Fields<'a, T, D> {
    /// Fields for textbook SPH: the filtered fields are the de-filtered ones (FIT skipped).
    pub fn textbook(
        x: &'a [SVector<T, D>],
        vol: &'a [T],
        rho: &'a [T],
        p: &'a [T],
        u: &'a [SVector<T, D>],
    ) -> Self {
        Fields {
            x,
            vol,
            rho,
            p,
            u,
            rho_f: rho,
            p_f: p,
            u_f: u,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Checks that every field has one entry per particle.
    pub fn check_lengths(&self) -> Result<(), Error> {
        let n = self.x.len();
        for (quantity, len) in [
            (Quantity::Volume, self.vol.len()),
            (Quantity::Density, self.rho.len()),
            (Quantity::Pressure, self.p.len()),
            (Quantity::Velocity, self.u.len()),
            (Quantity::FilteredDensity, self.rho_f.len()),
            (Quantity::FilteredPressure, self.p_f.len()),
            (Quantity::FilteredVelocity, self.u_f.len()),
        ] {
            check_len(quantity, n, len)?;
        }
        Ok(())
    }
}

/// Every column of a [`Particles`](super::Particles) set, mutably borrowed at once.
pub struct ColumnsMut<'a, T, const D: usize, X> {
    /// Positions.
    pub x: &'a mut [SVector<T, D>],
    /// Velocities (de-filtered).
    pub u: &'a mut [SVector<T, D>],
    /// Masses.
    pub m: &'a mut [T],
    /// Volume elements.
    pub vol: &'a mut [T],
    /// De-filtered densities.
    pub rho: &'a mut [T],
    /// De-filtered pressures.
    pub p: &'a mut [T],
    /// Filtered densities ⟨ρ⟩.
    pub rho_f: &'a mut [T],
    /// Filtered pressures ⟨p⟩.
    pub p_f: &'a mut [T],
    /// Filtered velocities ũ.
    pub u_f: &'a mut [SVector<T, D>],
    /// The scene's extra records.
    pub extra: &'a mut [X],
}

/// `Ok` when a field has one entry per particle, else the mismatch naming the field.
pub(crate) fn check_len(quantity: Quantity, expected: usize, found: usize) -> Result<(), Error> {
    if expected == found {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            quantity,
            expected,
            found,
        })
    }
}
