//! Neighbour search: which particles lie within the support radius of each particle.
//!
//! [`CellList`] finds neighbours on the fly from a grid of cells; [`PairList`] caches the pairs
//! (index, r_ij, |r_ij|) it found, for schemes that make several passes per step, and
//! [`VerletList`] keeps the indices only and recomputes r_ij, so that it stays valid while the
//! particles move by less than half its skin. All three visit
//! the neighbours of a particle (itself included, at r = 0) in a fixed order, so every gather
//! built on them is deterministic and bit-identical between sequential and parallel runs.

mod cell;
mod pairs;
mod verlet;

pub use cell::CellList;
pub use pairs::PairList;
pub(crate) use pairs::check_source;
pub(crate) use verlet::LANES;
pub(crate) use verlet::SlotRows;
pub use verlet::VerletList;

use crate::error::Error;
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
    ///
    /// `x` must be the positions the structure was built for (a cell list stores indices into
    /// them, a pair list the pairs themselves). Refused, with nothing visited:
    /// [`Error::StaleNeighbours`] when `x.len()` differs from [`built_for`](Self::built_for),
    /// [`Error::IndexOutOfRange`] when `i` is not a particle of the set.
    fn for_each<F: FnMut(usize, SVector<T, D>, T)>(
        &self,
        x: &[SVector<T, D>],
        i: usize,
        f: F,
    ) -> Result<(), Error>;

    /// `Ok` when `x` is still a set this structure answers correctly for a kernel of support
    /// radius `support`: every pair closer than `support` in `x` is among the pairs it visits.
    /// Positions may change after a rebuild by what the structure allows: a [`CellList`] up to
    /// half of what its stencil's reach (k cells of edge e: k·e ≥ its radius) leaves beyond
    /// `support` (particles move between the stages of a time step), a [`VerletList`] by half of what its radius leaves beyond `support`, a
    /// [`PairList`] not at all (it replays the separations it stored).
    ///
    /// Every operator ([`Sph::gather`](crate::Sph::gather) and the interpolation) calls it once
    /// per call, before anything is summed: one pass over the positions, against a gather's pass
    /// over every pair. [`Neighbours::for_each`] itself does not (it runs once per particle);
    /// code that calls it directly checks once with this. Refused with
    /// [`Error::StaleNeighbours`] when the count differs, [`Error::MovedSinceRebuild`] naming
    /// the first particle that moved too far.
    fn check_positions(&self, x: &[SVector<T, D>], support: T) -> Result<(), Error>;

    /// [`Neighbours::for_each`] for the neighbours with |r_ij|·`scale` < `end` only, with a
    /// radial factor: calls `f(j, r_ij, |r_ij|, g(|r_ij|))`. These are the pairs within a
    /// kernel's support for `scale` = 1/h and `end` its support in q (the test
    /// [`Sph::gather`](crate::Sph::gather) applies for a
    /// [`PairSum::WITHIN_SUPPORT`](crate::ops::PairSum::WITHIN_SUPPORT) sum), and `g` the
    /// kernel the pair term reads ([`PairSum::kernel`](crate::ops::PairSum::kernel)). The same
    /// calls in the same order as `for_each` followed by that test. A structure may compute the
    /// separations and `g` for a batch of candidates at once (the [`VerletList`] does, and the
    /// compiler vectorises both), which changes no bit of them: `g` must be a pure function of
    /// the distance, and may be evaluated for candidates that are not visited.
    #[inline(always)]
    fn for_each_within<G, F>(
        &self,
        x: &[SVector<T, D>],
        i: usize,
        scale: T,
        end: T,
        g: G,
        mut f: F,
    ) -> Result<(), Error>
    where
        G: Fn(T) -> T,
        F: FnMut(usize, SVector<T, D>, T, T),
    {
        self.for_each(x, i, |j, rij, r| {
            if r * scale < end {
                f(j, rij, r, g(r))
            }
        })
    }
}

/// A neighbour structure that also answers queries at arbitrary points (sampling, probes).
pub trait PointNeighbours<T: Real, const D: usize>: Neighbours<T, D> {
    /// Calls `f(j, r, |r|)` for every particle j within the radius of `point`, with
    /// r = point − x_j (periodic image chosen as for particles). On non-periodic axes the point
    /// may lie anywhere (a point farther than the radius from the domain has no neighbours);
    /// periodic coordinates are wrapped. A point with a NaN coordinate has no neighbours.
    /// Refused as in [`Neighbours::for_each`] when `x` is not the set the structure was built
    /// for.
    fn for_each_near<F: FnMut(usize, SVector<T, D>, T)>(
        &self,
        x: &[SVector<T, D>],
        point: &SVector<T, D>,
        f: F,
    ) -> Result<(), Error>;
}

/// `inner` with the rows of the particles flagged in `ghost` cut down to the particle itself:
/// the source a domain decomposition's rank builds its Verlet list from, so that every pass of
/// a step skips the ghosts' rows (their values are overwritten by the halo exchange anyway)
/// while the other rows are `inner`'s, candidate for candidate.
pub(crate) struct OwnRows<'a, N> {
    pub(crate) inner: &'a N,
    pub(crate) ghost: &'a [bool],
}

impl<T: Real, const D: usize, N: Neighbours<T, D>> Neighbours<T, D> for OwnRows<'_, N> {
    fn radius(&self) -> T {
        self.inner.radius()
    }

    fn built_for(&self) -> usize {
        self.inner.built_for()
    }

    #[inline]
    fn for_each<F: FnMut(usize, SVector<T, D>, T)>(
        &self,
        x: &[SVector<T, D>],
        i: usize,
        mut f: F,
    ) -> Result<(), Error> {
        if self.ghost.get(i).copied().unwrap_or(false) {
            check_call(self.inner.built_for(), x.len(), i)?;
            f(i, SVector::zeros(), T::zero());
            return Ok(());
        }
        self.inner.for_each(x, i, f)
    }

    fn check_positions(&self, x: &[SVector<T, D>], support: T) -> Result<(), Error> {
        self.inner.check_positions(x, support)
    }
}

/// The checks every [`Neighbours::for_each`] makes before it visits anything.
#[inline(always)]
pub(crate) fn check_call(built_for: usize, given: usize, i: usize) -> Result<(), Error> {
    if given != built_for {
        return Err(Error::StaleNeighbours { built_for, given });
    }
    if i >= built_for {
        return Err(Error::IndexOutOfRange {
            index: i,
            len: built_for,
        });
    }
    Ok(())
}
