//! Cached neighbour pairs in compressed-row form.

use super::{Neighbours, check_call};
use crate::error::{Error, Storage};
use crate::math::real::Real;
use crate::par::{Par, Split, for_blocks};
use crate::particles::{Column, DefaultStore, Store};
use nalgebra::SVector;

/// The pairs (j, r_ij, |r_ij|) of every particle, found once by another [`Neighbours`] and
/// replayed by every pass of a step (compressed rows: the pairs of particle i are
/// `offsets[i]..offsets[i + 1]`).
///
/// Caching pays when a step makes several passes over the same pairs (the FIT, then the
/// de-filtered operators); it costs `4 + (D + 1)·size_of::<T>()` bytes per pair.
pub struct PairList<T: Real, const D: usize, S: Store = DefaultStore, P: Store = S> {
    offsets: S::Col<u32>,
    j: P::Col<u32>,
    r_vec: P::Col<SVector<T, D>>,
    r: P::Col<T>,
    /// The positions the pairs were found for (the separations above are theirs).
    x0: S::Col<SVector<T, D>>,
    radius: T,
}

impl<T: Real, const D: usize, S: Store, P: Store> Default for PairList<T, D, S, P> {
    fn default() -> Self {
        PairList {
            offsets: Default::default(),
            j: Default::default(),
            r_vec: Default::default(),
            r: Default::default(),
            x0: Default::default(),
            radius: T::zero(),
        }
    }
}

/// One block of particles' pair rows, for parallel filling.
struct Rows<'a, T, const D: usize> {
    offsets: &'a [u32],
    j: &'a mut [u32],
    r_vec: &'a mut [SVector<T, D>],
    r: &'a mut [T],
}

impl<T: Send, const D: usize> Split for Rows<'_, T, D> {
    fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let cut = (self.offsets[mid] - self.offsets[0]) as usize;
        let (j0, j1) = self.j.split_at_mut(cut);
        let (v0, v1) = self.r_vec.split_at_mut(cut);
        let (r0, r1) = self.r.split_at_mut(cut);
        (
            Rows {
                offsets: &self.offsets[..=mid],
                j: j0,
                r_vec: v0,
                r: r0,
            },
            Rows {
                offsets: &self.offsets[mid..],
                j: j1,
                r_vec: v1,
                r: r1,
            },
        )
    }
}

impl<T: Real, const D: usize> PairList<T, D> {
    /// An empty list with the default store; call [`PairList::rebuild`] before use. Other
    /// stores start from `Default::default()`.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<T: Real, const D: usize, S: Store, P: Store> PairList<T, D, S, P> {
    /// Number of cached pairs.
    pub fn pairs(&self) -> usize {
        self.j.len()
    }

    /// Finds and stores the pairs of every particle with `source`: one traversal with growable
    /// columns on one thread, two (count, fill) in parallel, three (check, count, fill) with
    /// fixed-capacity columns. On a capacity error with fixed columns the list is left as it
    /// was; a failed allocation of growable ones leaves it empty.
    pub fn rebuild<N: Neighbours<T, D>>(
        &mut self,
        par: Par,
        source: &N,
        x: &[SVector<T, D>],
    ) -> Result<(), Error> {
        // Every capacity before anything changes, so that a refusal leaves the previous list
        // usable. Fixed-capacity pair columns cost one more counting pass for that.
        check_source(source, x)?;
        source.check_positions(x, source.radius())?;
        check_row_capacity(&self.offsets, &self.x0, x.len())?;
        let pair_cap = self
            .j
            .max_len()
            .min(self.r_vec.max_len())
            .min(self.r.max_len())
            .min(u32::MAX as usize);
        let fixed = [self.j.max_len(), self.r_vec.max_len(), self.r.max_len()]
            .iter()
            .any(|&m| m != usize::MAX);
        if fixed {
            check_pair_capacity(source, x, |_| true, pair_cap)?;
        }
        // In parallel, two traversals split over the threads beat one whose 4 + (D + 1)·8
        // bytes per pair are then copied in order on one thread (2D: 0.7× the serial build).
        match par {
            Par::Seq if !fixed => self.fill_in_one_pass(source, x)?,
            _ => self.fill_in_two_passes(par, source, x)?,
        }
        store_positions(&mut self.x0, x)?;
        self.radius = source.radius();
        Ok(())
    }

    fn clear_pairs(&mut self) {
        self.j.clear();
        self.r_vec.clear();
        self.r.clear();
    }

    /// The refusal of a build whose pairs do not fit (the list left empty).
    fn refuse(&mut self, capacity: usize, required: usize) -> Error {
        self.clear_pairs();
        self.offsets.clear();
        Error::CapacityExceeded {
            storage: Storage::Pairs,
            capacity,
            required,
        }
    }

    /// Growable columns, one thread: the pairs appended as the source visits them, one
    /// traversal (their capacity is kept, so a steady run does not allocate).
    fn fill_in_one_pass<N: Neighbours<T, D>>(
        &mut self,
        source: &N,
        x: &[SVector<T, D>],
    ) -> Result<(), Error> {
        self.clear_pairs();
        let (jj, rv, rr) = (&mut self.j, &mut self.r_vec, &mut self.r);
        let appended = append_rows(source, x, &mut self.offsets, |j, v, r| {
            Some(jj.try_push(j as u32).is_ok() & rv.try_push(v).is_ok() & rr.try_push(r).is_ok())
        });
        appended.map_err(|required| self.refuse(u32::MAX as usize, required))
    }

    /// Fixed-capacity columns, or in parallel: count, then fill, each pass in blocks.
    fn fill_in_two_passes<N: Neighbours<T, D>>(
        &mut self,
        par: Par,
        source: &N,
        x: &[SVector<T, D>],
    ) -> Result<(), Error> {
        self.clear_pairs();
        let total = count_rows(par, source, x, |_| true, &mut self.offsets)?;
        let fit = self.j.try_resize(total, 0).is_ok()
            && self.r_vec.try_resize(total, SVector::zeros()).is_ok()
            && self.r.try_resize(total, T::zero()).is_ok();
        if !fit || total > u32::MAX as usize {
            let capacity = self.j.max_len().min(u32::MAX as usize);
            return Err(self.refuse(capacity, total));
        }
        // Pass 2: fill, in the same order as pass 1 visited.
        let rows = Rows {
            offsets: &self.offsets,
            j: &mut self.j,
            r_vec: &mut self.r_vec,
            r: &mut self.r,
        };
        for_blocks(par, rows, |start, rows: Rows<'_, T, D>| {
            let base = rows.offsets[0] as usize;
            let (jj, rv, rr) = (rows.j, rows.r_vec, rows.r);
            for k in 0..rows.offsets.len() - 1 {
                let mut p = rows.offsets[k] as usize - base;
                let visited = source.for_each(x, start + k, |j, v, r| {
                    jj[p] = j as u32;
                    rv[p] = v;
                    rr[p] = r;
                    p += 1;
                });
                debug_assert!(visited.is_ok());
            }
        });
        Ok(())
    }
}

/// Refuses a source that was not built for the particles at `x`.
pub(crate) fn check_source<T: Real, const D: usize, N: Neighbours<T, D>>(
    source: &N,
    x: &[SVector<T, D>],
) -> Result<(), Error> {
    if source.built_for() != x.len() {
        return Err(Error::StaleNeighbours {
            built_for: source.built_for(),
            given: x.len(),
        });
    }
    Ok(())
}

/// Refuses, before anything changes, `n` particles that the row offsets (n + 1 entries) or the
/// stored positions (n) cannot hold.
pub(super) fn check_row_capacity<T: Real, const D: usize>(
    offsets: &impl Column<u32>,
    x0: &impl Column<SVector<T, D>>,
    n: usize,
) -> Result<(), Error> {
    if n + 1 > offsets.max_len() || n > x0.max_len() {
        return Err(Error::CapacityExceeded {
            storage: Storage::Particles,
            capacity: offsets.max_len().saturating_sub(1).min(x0.max_len()),
            required: n,
        });
    }
    Ok(())
}

/// Keeps a copy of the positions a list was built for (capacity checked before).
pub(super) fn store_positions<T: Real, const D: usize>(
    x0: &mut impl Column<SVector<T, D>>,
    x: &[SVector<T, D>],
) -> Result<(), Error> {
    x0.resize_in(Storage::Particles, x.len(), SVector::zeros())?;
    x0.copy_from_slice(x);
    Ok(())
}

/// Refuses, before anything changes, a set whose pairs (counted with `source`) exceed `cap`:
/// the extra counting pass that fixed-capacity pair columns need.
pub(super) fn check_pair_capacity<T: Real, const D: usize, N: Neighbours<T, D>>(
    source: &N,
    x: &[SVector<T, D>],
    keep: impl Fn(&SVector<T, D>) -> bool,
    cap: usize,
) -> Result<(), Error> {
    let mut total = 0usize;
    for i in 0..x.len() {
        source.for_each(x, i, |_, r, _| total += keep(&r) as usize)?;
    }
    if total > cap {
        return Err(Error::CapacityExceeded {
            storage: Storage::Pairs,
            capacity: cap,
            required: total,
        });
    }
    Ok(())
}

/// The one traversal of a compressed-row build into growable columns: `push(j, r_ij, |r_ij|)`
/// for every pair as `source` visits it (`None`: not kept; `Some(false)`: a column is full),
/// each row's end appended to `offsets` (cleared first). `Err(pairs appended)` when something
/// did not fit; the caller then empties its columns.
pub(super) fn append_rows<T: Real, const D: usize, N: Neighbours<T, D>>(
    source: &N,
    x: &[SVector<T, D>],
    offsets: &mut impl Column<u32>,
    mut push: impl FnMut(usize, SVector<T, D>, T) -> Option<bool>,
) -> Result<(), usize> {
    offsets.clear();
    let mut total = 0usize;
    let mut full = offsets.try_push(0).is_err();
    for i in 0..x.len() {
        if full {
            break;
        }
        // Cannot be refused: `x` is the source's set (checked by the caller).
        let visited = source.for_each(x, i, |j, v, r| match push(j, v, r) {
            Some(true) => total += 1,
            Some(false) => full = true,
            None => {}
        });
        debug_assert!(visited.is_ok());
        full |= total > u32::MAX as usize || offsets.try_push(total as u32).is_err();
    }
    if full { Err(total) } else { Ok(()) }
}

/// The first pass of a compressed-row build: `offsets[i]..offsets[i + 1]` becomes the range of
/// particle i's pairs as `source` visits them, those with `keep(r_ij)` (checked by the caller
/// against `x`); returns the number of pairs.
pub(super) fn count_rows<T, const D: usize, N, C>(
    par: Par,
    source: &N,
    x: &[SVector<T, D>],
    keep: impl Fn(&SVector<T, D>) -> bool + Sync,
    offsets: &mut C,
) -> Result<usize, Error>
where
    T: Real,
    N: Neighbours<T, D>,
    C: Column<u32>,
{
    let n = x.len();
    offsets.resize_in(Storage::Particles, n + 1, 0)?;
    for_blocks(par, &mut offsets[1..], |start, block: &mut [u32]| {
        for (k, o) in block.iter_mut().enumerate() {
            let mut c = 0u32;
            // Cannot be refused: `x` is the source's set and start + k < n (checked by the
            // caller).
            let visited = source.for_each(x, start + k, |_, r, _| c += keep(&r) as u32);
            debug_assert!(visited.is_ok());
            *o = c;
        }
    });
    offsets[0] = 0;
    let mut total: u64 = 0;
    for o in offsets.iter_mut().skip(1) {
        total += *o as u64;
        *o = total.min(u32::MAX as u64) as u32;
    }
    Ok(total as usize)
}

impl<T: Real, const D: usize, S: Store, P: Store> Neighbours<T, D> for PairList<T, D, S, P> {
    fn radius(&self) -> T {
        self.radius
    }

    fn built_for(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    #[inline(always)]
    fn for_each<F: FnMut(usize, SVector<T, D>, T)>(
        &self,
        x: &[SVector<T, D>],
        i: usize,
        mut f: F,
    ) -> Result<(), Error> {
        check_call(self.built_for(), x.len(), i)?;
        let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        for p in lo..hi {
            f(self.j[p] as usize, self.r_vec[p], self.r[p]);
        }
        Ok(())
    }

    /// Positions must be exactly those of the rebuild: the list replays their separations.
    fn check_positions(&self, x: &[SVector<T, D>], _support: T) -> Result<(), Error> {
        if x.len() != self.built_for() {
            return Err(Error::StaleNeighbours {
                built_for: self.built_for(),
                given: x.len(),
            });
        }
        match x.iter().zip(self.x0.iter()).position(|(a, b)| a != b) {
            Some(index) => Err(Error::MovedSinceRebuild {
                index,
                allowed: 0.0,
            }),
            None => Ok(()),
        }
    }
}
