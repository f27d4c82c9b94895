//! Neighbour candidates kept for several passes: a Verlet list with a skin.

use super::pairs::{
    append_rows, check_pair_capacity, check_row_capacity, check_source, count_rows, store_positions,
};
use super::{Neighbours, check_call};
use crate::error::{Error, Storage};
use crate::math::real::Real;
use crate::par::{Par, Split, for_blocks};
use crate::particles::{Column, DefaultStore, Domain, Store};
use nalgebra::SVector;

/// Candidates per batch of [`VerletList::batches`].
pub(crate) const LANES: usize = 16;

/// Whether `for_each_within` evaluates the radial factor over a whole batch (vectorised) or per
/// visited pair. Over a batch it also runs for the lanes that are not visited (the row's tail,
/// the skin), which only pays where a vector holds four f64 or more: with SSE2's two the
/// batched kernel measured 0.84-0.92x the per-pair one, with AVX-512 1.2-1.6x
/// (docs/bench-operators.md). A compile-time choice: no dispatch in the loop.
const BATCH_KERNEL: bool = cfg!(any(target_feature = "avx2", target_feature = "avx512f"));

/// The neighbour candidates of every particle, found once by another [`Neighbours`] at its
/// radius and replayed, with the separations recomputed from the current positions, by every
/// pass until a particle has moved too far (a Verlet list; compressed rows of indices).
///
/// A source built at radius R + s answers every pass whose support is at most R while no
/// particle has moved more than s/2 from where it was at the rebuild
/// ([`Neighbours::check_positions`] measures it). It visits a particle's candidates in the
/// source's order and skips those now beyond the radius, so a sum over it is the sum over the
/// source, bit for bit, whenever the terms vanish beyond the support: the pairs it cannot see
/// lie beyond R. It replaces the cell list's candidate test of three (2D) to six (3D) times as
/// many particles by one of about (1 + s/R)^ν times the neighbours, for
/// `4 + size_of::<SVector<T, D>>() / (pairs per particle)` bytes per pair.
///
/// Periodic images are the nearest ones, which is what the source visits: a periodic axis must
/// be at least twice the radius long.
///
/// ```
/// use nalgebra::Vector2;
/// use sphi::{CellList, Domain, Neighbours, Par, Particles, VerletList};
///
/// let mut p = Particles::<f64, 2>::new();
/// for k in 0..400 {
///     let x = Vector2::new((k % 20) as f64 + 0.5, (k / 20) as f64 + 0.5) / 20.0;
///     p.push(x, Vector2::zeros(), 1.0 / 400.0, 1.0, 0.0)?;
/// }
/// let domain = Domain::unit_periodic();
/// let mut cells = CellList::new();
/// cells.rebuild(&mut p, &domain, 0.11)?; // support 0.1, skin 0.01
/// let mut verlet = VerletList::new();
/// verlet.rebuild(Par::Seq, &cells, p.x(), &domain)?;
/// // Moves of up to half the skin keep it valid for a support of 0.1 ...
/// p.columns_mut().x[7].x += 0.004;
/// assert!(verlet.check_positions(p.x(), 0.1).is_ok());
/// // ... farther, it asks for a rebuild.
/// p.columns_mut().x[7].x += 0.002;
/// assert!(verlet.check_positions(p.x(), 0.1).is_err());
/// # Ok::<(), sphi::Error>(())
/// ```
pub struct VerletList<T: Real, const D: usize, S: Store = DefaultStore, P: Store = S> {
    offsets: S::Col<u32>,
    j: P::Col<u32>,
    /// The positions at the rebuild, against which moves are measured.
    x0: S::Col<SVector<T, D>>,
    radius: T,
    radius2: T,
    /// The period of each axis (zero where it is not periodic) and half of it.
    period: [T; D],
    half: [T; D],
    /// Counts the rebuilds that changed the list, so that a table made for one build (the
    /// weights of `ops::weights`) is refused by another with the same counts.
    generation: u64,
    /// Per-task candidate buffers of the parallel one-pass build (kept for their capacity).
    #[cfg(feature = "rayon")]
    chunks: alloc::vec::Vec<Chunk>,
}

/// The candidates of one block of particles, and how many each has.
#[cfg(feature = "rayon")]
#[derive(Default)]
struct Chunk {
    j: alloc::vec::Vec<u32>,
    count: alloc::vec::Vec<u32>,
    /// An allocation failed.
    full: bool,
}

impl<T: Real, const D: usize, S: Store, P: Store> Default for VerletList<T, D, S, P> {
    fn default() -> Self {
        VerletList {
            offsets: Default::default(),
            j: Default::default(),
            x0: Default::default(),
            radius: T::zero(),
            radius2: T::zero(),
            period: [T::zero(); D],
            half: [T::zero(); D],
            generation: 0,
            #[cfg(feature = "rayon")]
            chunks: alloc::vec::Vec::new(),
        }
    }
}

impl<T: Real, const D: usize> VerletList<T, D> {
    /// An empty list with the default store; call [`VerletList::rebuild`] before use. Other
    /// stores start from `Default::default()`.
    pub fn new() -> Self {
        Self::default()
    }
}

/// One value per candidate slot for a block of particles' rows (their offsets, the block's first
/// and one past its last included), for filling in parallel blocks.
pub(crate) struct SlotRows<'a, E> {
    pub(crate) offsets: &'a [u32],
    pub(crate) slots: &'a mut [E],
}

impl<E: Send> Split for SlotRows<'_, E> {
    fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (s0, s1) = self
            .slots
            .split_at_mut((self.offsets[mid] - self.offsets[0]) as usize);
        (
            SlotRows {
                offsets: &self.offsets[..=mid],
                slots: s0,
            },
            SlotRows {
                offsets: &self.offsets[mid..],
                slots: s1,
            },
        )
    }
}

impl<T: Real, const D: usize, S: Store, P: Store> VerletList<T, D, S, P> {
    /// x_i − x_j at the nearest image, as the source chose it: x_i − x_j ∓ L is what a cell list
    /// computes for a neighbour across the boundary, to the bit.
    #[inline(always)]
    pub(crate) fn separation(&self, xi: &SVector<T, D>, xj: &SVector<T, D>) -> SVector<T, D> {
        let mut r = xi - xj;
        for a in 0..D {
            r[a] = self.wrap(a, r[a]);
        }
        r
    }

    /// One coordinate of a separation moved to the nearest image along axis `a`, without a
    /// branch (so that it vectorises): r − L where r > L/2, r + L where r < −L/2, else r. The
    /// image is subtracted as r − L or r − (−L), and zero as r − 0, which are the branchy
    /// form's results to the bit (r − (−L) is r + L exactly, r − 0 is r even for r = −0); a
    /// non-periodic axis has L = 0 and leaves r as it is.
    #[inline(always)]
    pub(crate) fn wrap(&self, a: usize, r: T) -> T {
        let (l, half) = (self.period[a], self.half[a]);
        let up = if r > half { l } else { T::zero() };
        let down = if r < -half { -l } else { T::zero() };
        r - up - down
    }

    /// Row `i`'s candidates in batches of [`LANES`]: `f(js, r, r2)` with the batch's indices,
    /// the separations r_ij axis by axis (`r[a][lane]`, to the nearest image) and r·r. The
    /// coordinates are loaded lane by lane (a gather), then the separations run over the whole
    /// batch with no branch, which the compiler vectorises; r·r is summed axis by axis from
    /// zero, as `SVector::dot` sums it, so both are `for_each`'s to the bit. Lanes beyond
    /// `js.len()` hold stale finite values. The caller checks the list against `x`.
    #[inline(always)]
    pub(crate) fn batches<F>(&self, x: &[SVector<T, D>], i: usize, mut f: F)
    where
        F: FnMut(&[u32], &[[T; LANES]; D], &[T; LANES]),
    {
        let xi = x[i];
        let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        let mut rs = [[T::zero(); LANES]; D];
        let mut r2 = [T::zero(); LANES];
        for js in self.j[lo..hi].chunks(LANES) {
            for (lane, &j) in js.iter().enumerate() {
                let xj = &x[j as usize];
                for a in 0..D {
                    rs[a][lane] = xj[a];
                }
            }
            for lane in 0..LANES {
                let mut s = T::zero();
                for a in 0..D {
                    let r = self.wrap(a, xi[a] - rs[a][lane]);
                    rs[a][lane] = r;
                    s += r * r;
                }
                r2[lane] = s;
            }
            f(js, &rs, &r2);
        }
    }

    /// The rows' offsets into [`VerletList::candidates`] (one more than the particles).
    pub(crate) fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// Every particle's candidates, row after row.
    pub(crate) fn candidates(&self) -> &[u32] {
        &self.j
    }

    /// Which build of the list this is (see the field).
    pub(crate) fn generation(&self) -> u64 {
        self.generation
    }

    /// The square of the radius the list answers for.
    pub(crate) fn radius2(&self) -> T {
        self.radius2
    }

    /// Number of stored candidate pairs.
    pub fn pairs(&self) -> usize {
        self.j.len()
    }

    /// Whether `x` are exactly (to the bit) the positions of the last rebuild. A rebuild from
    /// the same source, rebuilt for the same set in the same domain at the same radius, would
    /// then store the same candidates in the same order, so it can be skipped: a remeshed run
    /// starts every step on the same lattice.
    pub fn built_at(&self, x: &[SVector<T, D>]) -> bool {
        x.len() == self.built_for() && x.iter().zip(self.x0.iter()).all(|(a, b)| a == b)
    }

    /// How far a particle may move from its position at the rebuild before the list stops
    /// answering for a support of radius `support`: half of what the radius leaves beyond it.
    pub fn allowed_move(&self, support: T) -> T {
        (self.radius - support) * T::of(0.5)
    }

    /// Stores the candidates of every particle as `source` visits them, at `source`'s radius,
    /// for the particles at `x` in `domain` (the source's domain: its periodic axes decide the
    /// images): [`VerletList::rebuild_within`] at that radius.
    pub fn rebuild<N: Neighbours<T, D>>(
        &mut self,
        par: Par,
        source: &N,
        x: &[SVector<T, D>],
        domain: &Domain<T, D>,
    ) -> Result<(), Error> {
        self.rebuild_within(par, source, x, domain, source.radius())
    }

    /// Stores the candidates closer than `radius` (at most the source's radius) of every
    /// particle as `source` visits them, for the particles at `x` in `domain` (the source's
    /// domain: its periodic axes decide the images). A smaller radius than the source's asks
    /// less of it: a cell list whose particles have left their cells too far for its own radius
    /// may still answer for a smaller one. One pass over the source with growable columns (in
    /// parallel blocks, each block into a buffer of its own, then copied in order); three
    /// (check, count, fill) with fixed-capacity columns. Refused when `source` was not built
    /// for `x` or cannot answer at `radius` ([`Neighbours::check_positions`]), when `radius` is
    /// not positive or exceeds the source's, or when a periodic axis is shorter than twice it
    /// (the list left as it was), or when a capacity is exceeded (fixed columns: left as it was;
    /// growable ones, an allocation that failed: left empty).
    pub fn rebuild_within<N: Neighbours<T, D>>(
        &mut self,
        par: Par,
        source: &N,
        x: &[SVector<T, D>],
        domain: &Domain<T, D>,
        radius: T,
    ) -> Result<(), Error> {
        check_source(source, x)?;
        if !(radius > T::zero() && radius <= source.radius()) {
            return Err(Error::InvalidParameter {
                name: "radius",
                value: radius.as_f64(),
                requirement: "positive and at most the source's radius",
            });
        }
        source.check_positions(x, radius)?;
        domain.check_radius(radius)?;
        check_row_capacity(&self.offsets, &self.x0, x.len())?;
        let pair_cap = self.j.max_len().min(u32::MAX as usize);
        // The same test as `for_each`'s, on the same r_ij.
        let radius2 = radius * radius;
        let keep = move |r: &SVector<T, D>| r.dot(r) < radius2;
        // From here on the list changes, even where a capacity refuses it (it is then emptied).
        self.generation = self.generation.wrapping_add(1);
        match par {
            Par::Seq if self.j.max_len() == usize::MAX => self.fill_in_one_pass(source, x, keep)?,
            #[cfg(feature = "rayon")]
            Par::Rayon { block } if self.j.max_len() == usize::MAX => {
                self.fill_in_parallel(block.max(1), source, x, keep)?
            }
            _ => self.fill_in_two_passes(par, source, x, keep, pair_cap)?,
        }
        store_positions(&mut self.x0, x)?;
        self.radius = radius;
        self.radius2 = radius * radius;
        for a in 0..D {
            let l = if domain.periodic()[a] {
                domain.length(a)
            } else {
                T::zero()
            };
            self.period[a] = l;
            self.half[a] = l * T::of(0.5);
        }
        Ok(())
    }

    /// Growable columns, one thread: the candidates appended as the source visits them, one
    /// traversal (their capacity is kept, so a steady run does not allocate).
    fn fill_in_one_pass<N: Neighbours<T, D>>(
        &mut self,
        source: &N,
        x: &[SVector<T, D>],
        keep: impl Fn(&SVector<T, D>) -> bool,
    ) -> Result<(), Error> {
        self.j.clear();
        let j = &mut self.j;
        let appended = append_rows(source, x, &mut self.offsets, |k, r, _| {
            keep(&r).then(|| j.try_push(k as u32).is_ok())
        });
        appended.map_err(|required| {
            self.j.clear();
            self.offsets.clear();
            Error::CapacityExceeded {
                storage: Storage::Pairs,
                capacity: u32::MAX as usize,
                required,
            }
        })
    }

    /// Growable columns, parallel blocks: each block appends its candidates to its own buffer
    /// in one traversal, then the buffers are copied in order (4 bytes per pair).
    #[cfg(feature = "rayon")]
    fn fill_in_parallel<N: Neighbours<T, D>>(
        &mut self,
        block: usize,
        source: &N,
        x: &[SVector<T, D>],
        keep: impl Fn(&SVector<T, D>) -> bool + Sync,
    ) -> Result<(), Error> {
        let n = x.len();
        let blocks = n.div_ceil(block);
        self.chunks.resize_with(blocks, Chunk::default);
        // One task per chunk: the split goes down to single chunks.
        for_blocks(
            Par::Rayon { block: 1 },
            &mut self.chunks[..],
            |first, chunks: &mut [Chunk]| {
                for (k, c) in chunks.iter_mut().enumerate() {
                    let start = (first + k) * block;
                    c.j.clear();
                    c.count.clear();
                    c.full = false;
                    for i in start..(start + block).min(n) {
                        let before = c.j.len();
                        let (j, full) = (&mut c.j, &mut c.full);
                        // Cannot be refused: `x` is the source's set (checked by the caller).
                        let visited = source.for_each(x, i, |k, r, _| {
                            if keep(&r) {
                                *full |= j.try_push(k as u32).is_err();
                            }
                        });
                        debug_assert!(visited.is_ok());
                        c.full |= c.count.try_push((c.j.len() - before) as u32).is_err();
                    }
                }
            },
        );
        let total: usize = self.chunks.iter().map(|c| c.j.len()).sum();
        let refuse = |required| Error::CapacityExceeded {
            storage: Storage::Pairs,
            capacity: u32::MAX as usize,
            required,
        };
        self.j.clear();
        self.offsets.clear();
        if total > u32::MAX as usize
            || self.chunks.iter().any(|c| c.full)
            || self.j.try_resize(total, 0).is_err()
            || self.offsets.try_resize(n + 1, 0).is_err()
        {
            self.j.clear();
            self.offsets.clear();
            return Err(refuse(total));
        }
        let (mut p, mut i) = (0usize, 0usize);
        for c in &self.chunks {
            self.j[p..p + c.j.len()].copy_from_slice(&c.j);
            for &k in &c.count {
                self.offsets[i + 1] = self.offsets[i] + k;
                i += 1;
            }
            p += c.j.len();
        }
        Ok(())
    }

    /// Fixed-capacity columns: count, then fill, each pass in blocks.
    fn fill_in_two_passes<N: Neighbours<T, D>>(
        &mut self,
        par: Par,
        source: &N,
        x: &[SVector<T, D>],
        keep: impl Fn(&SVector<T, D>) -> bool + Sync,
        pair_cap: usize,
    ) -> Result<(), Error> {
        if self.j.max_len() != usize::MAX {
            check_pair_capacity(source, x, &keep, pair_cap)?;
        }
        self.j.clear();
        let total = count_rows(par, source, x, &keep, &mut self.offsets)?;
        if total > pair_cap || self.j.try_resize(total, 0).is_err() {
            self.j.clear();
            self.offsets.clear();
            return Err(Error::CapacityExceeded {
                storage: Storage::Pairs,
                capacity: pair_cap,
                required: total,
            });
        }
        let rows = SlotRows {
            offsets: &self.offsets,
            slots: &mut self.j,
        };
        for_blocks(par, rows, |start, rows: SlotRows<'_, u32>| {
            let base = rows.offsets[0] as usize;
            let jj = rows.slots;
            for k in 0..rows.offsets.len() - 1 {
                let mut p = rows.offsets[k] as usize - base;
                // Cannot be refused: `x` is the source's set (checked by the caller).
                let visited = source.for_each(x, start + k, |j, r, _| {
                    if keep(&r) {
                        jj[p] = j as u32;
                        p += 1;
                    }
                });
                debug_assert!(visited.is_ok());
            }
        });
        Ok(())
    }
}

impl<T: Real, const D: usize, S: Store, P: Store> Neighbours<T, D> for VerletList<T, D, S, P> {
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
        let xi = x[i];
        let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        for &j in &self.j[lo..hi] {
            let j = j as usize;
            let r = self.separation(&xi, &x[j]);
            let r2 = r.dot(&r);
            if r2 < self.radius2 {
                f(j, r, r2.sqrt());
            }
        }
        Ok(())
    }

    /// The candidates in batches of sixteen, their separations, distances, both tests and
    /// (where the target has wide vectors, see `BATCH_KERNEL`) the radial factor `g` computed
    /// over the batch with no branch, which the compiler vectorises; the kept lanes are then
    /// visited in order. The separations are `for_each`'s to the bit and `g` is the same
    /// function of the same distance, so the calls are `for_each`'s followed by the support
    /// test.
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
        check_call(self.built_for(), x.len(), i)?;
        let mut rr = [T::zero(); LANES];
        let mut gs = [T::zero(); LANES];
        let mut keep = [false; LANES];
        self.batches(x, i, |js, rs, r2| {
            for lane in 0..LANES {
                let r = r2[lane].sqrt();
                rr[lane] = r;
                if BATCH_KERNEL {
                    gs[lane] = g(r);
                }
                keep[lane] = (r2[lane] < self.radius2) & (r * scale < end);
            }
            for (lane, &j) in js.iter().enumerate() {
                if keep[lane] {
                    let k = if BATCH_KERNEL { gs[lane] } else { g(rr[lane]) };
                    f(
                        j as usize,
                        SVector::from_fn(|a, _| rs[a][lane]),
                        rr[lane],
                        k,
                    );
                }
            }
        });
        Ok(())
    }

    /// Every particle within [`VerletList::allowed_move`] of its position at the rebuild, so
    /// that no pair closer than `support` can be missing from the candidates.
    fn check_positions(&self, x: &[SVector<T, D>], support: T) -> Result<(), Error> {
        if x.len() != self.built_for() {
            return Err(Error::StaleNeighbours {
                built_for: self.built_for(),
                given: x.len(),
            });
        }
        let allowed = self.allowed_move(support);
        let allowed2 = allowed * allowed;
        // `!(d² <= a²)` also refuses a NaN position and a support beyond the radius.
        match x.iter().zip(self.x0.iter()).position(|(a, b)| {
            let d = a - b;
            !(allowed >= T::zero() && d.dot(&d) <= allowed2)
        }) {
            Some(index) => Err(Error::MovedSinceRebuild {
                index,
                allowed: allowed.max(T::zero()).as_f64(),
            }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::VerletList;
    use crate::neighbours::CellList;
    use crate::par::Par;
    use crate::particles::{Domain, Particles};
    use nalgebra::Vector2;

    /// The branch-free nearest image equals the branchy definition to the bit (signs of zero
    /// included) on a periodic and a walled axis, at and around ±L/2 and beyond.
    #[test]
    fn branch_free_wrap_is_the_branchy_one_to_the_bit() {
        let dom = Domain::<f64, 2>::new([0.0, 0.0], [1.0, 2.0], [true, false]).unwrap();
        let mut p = Particles::<f64, 2>::new();
        for k in 0..64 {
            let x = Vector2::new((k % 8) as f64 / 8.0 + 0.01, (k / 8) as f64 / 4.0 + 0.02);
            p.push(x, Vector2::zeros(), 1.0 / 64.0, 1.0, 0.0).unwrap();
        }
        let mut cells = CellList::<f64, 2>::new();
        cells.rebuild(&mut p, &dom, 0.3).unwrap();
        let mut verlet = VerletList::<f64, 2>::new();
        verlet.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
        let branchy = |periodic: bool, l: f64, r: f64| {
            if periodic && r > l / 2.0 {
                r - l
            } else if periodic && r < -l / 2.0 {
                r + l
            } else {
                r
            }
        };
        let mut values: alloc::vec::Vec<f64> = alloc::vec![
            0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 0.7, -0.7, 1.5, -1.5, 2.0, -2.0
        ];
        for &v in &values.clone() {
            values.extend([v.next_up(), v.next_down(), v * 0.999_999_9, v * 1.000_000_1]);
        }
        for r in values {
            for (a, periodic, l) in [(0, true, 1.0), (1, false, 2.0)] {
                let (got, want) = (verlet.wrap(a, r), branchy(periodic, l, r));
                assert_eq!(got.to_bits(), want.to_bits(), "axis {a}, r = {r:e}");
            }
        }
    }
}
