//! Neighbour search: which particles lie within the support radius of each particle.
//!
//! [`CellList`] finds neighbours on the fly from a grid of cells; [`PairList`] caches the pairs
//! (index, r_ij, |r_ij|) it found, for schemes that make several passes per step. Both visit
//! the neighbours of a particle (itself included, at r = 0) in a fixed order, so every gather
//! built on them is deterministic and bit-identical between sequential and parallel runs.

mod cell;
mod pairs;

pub use cell::CellList;
pub use pairs::PairList;

use crate::math::real::Real;
use nalgebra::SVector;

/// Visits the neighbours of a particle.
pub trait Neighbours<T: Real, const D: usize>: Sync {
    /// Search radius.
    fn radius(&self) -> T;
    /// Number of particles the structure was built for.
    fn built_for(&self) -> usize;
    /// Calls `f(j, r_ij, |r_ij|)` for every j with |r_ij| < radius, i itself included, where
    /// r_ij = x_i − x_j with the periodic image chosen by the structure.
    fn for_each<F: FnMut(usize, SVector<T, D>, T)>(&self, x: &[SVector<T, D>], i: usize, f: F);
}

/// A neighbour structure that also answers queries at arbitrary points (sampling, probes).
pub trait PointNeighbours<T: Real, const D: usize>: Neighbours<T, D> {
    /// Calls `f(j, r, |r|)` for every particle j within the radius of `point`, with
    /// r = point − x_j (periodic image chosen as for particles). On non-periodic axes the point
    /// must lie in the domain; periodic coordinates are wrapped.
    fn for_each_near<F: FnMut(usize, SVector<T, D>, T)>(
        &self,
        x: &[SVector<T, D>],
        point: &SVector<T, D>,
        f: F,
    );
}
