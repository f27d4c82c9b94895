//! Column storage: growable (`Vec`, with `alloc`) or fixed-capacity (`heapless::Vec`).
//!
//! Particle sets and neighbour structures are generic over a [`Store`], a zero-sized marker
//! that names the column type, so that one implementation serves the desktop and the
//! allocation-free embedded build. Running out of a fixed capacity is an
//! [`Error::CapacityExceeded`], never a panic or a silent drop.

use crate::error::{Error, Storage};
use core::ops::{Deref, DerefMut};

/// A resizable column of `E`.
pub trait Column<E: Copy + Send + Sync>:
    Deref<Target = [E]> + DerefMut + Default + Clone + Send + Sync
{
    /// Largest length the column can hold (`usize::MAX` when growable).
    fn max_len(&self) -> usize;
    /// Appends, or gives the element back when full.
    fn try_push(&mut self, e: E) -> Result<(), E>;
    /// Resizes to `n`, filling with `e`; `Err(capacity)` when `n` does not fit (then unchanged).
    fn try_resize(&mut self, n: usize, e: E) -> Result<(), usize>;
    /// Removes every element (keeps the allocation).
    fn clear(&mut self);

    /// [`Column::try_resize`], refused as [`Error::CapacityExceeded`] in `storage`.
    fn resize_in(&mut self, storage: Storage, n: usize, e: E) -> Result<(), Error> {
        self.try_resize(n, e)
            .map_err(|capacity| Error::CapacityExceeded {
                storage,
                capacity,
                required: n,
            })
    }

    /// [`Column::try_push`], refused as [`Error::CapacityExceeded`] in `storage`.
    fn push_in(&mut self, storage: Storage, e: E) -> Result<(), Error> {
        let required = self.len() + 1;
        self.try_push(e).map_err(|_| Error::CapacityExceeded {
            storage,
            capacity: self.max_len(),
            required,
        })
    }
}

#[cfg(feature = "alloc")]
impl<E: Copy + Send + Sync> Column<E> for alloc::vec::Vec<E> {
    fn max_len(&self) -> usize {
        usize::MAX
    }
    // `try_reserve` first: an allocation that fails is a typed error, not an abort.
    fn try_push(&mut self, e: E) -> Result<(), E> {
        if self.try_reserve(1).is_err() {
            return Err(e);
        }
        self.push(e);
        Ok(())
    }
    fn try_resize(&mut self, n: usize, e: E) -> Result<(), usize> {
        if n > self.len() && self.try_reserve(n - self.len()).is_err() {
            return Err(self.capacity());
        }
        self.resize(n, e);
        Ok(())
    }
    fn clear(&mut self) {
        alloc::vec::Vec::clear(self)
    }
}

impl<E: Copy + Send + Sync, const N: usize> Column<E> for heapless::Vec<E, N> {
    fn max_len(&self) -> usize {
        N
    }
    fn try_push(&mut self, e: E) -> Result<(), E> {
        self.push(e)
    }
    fn try_resize(&mut self, n: usize, e: E) -> Result<(), usize> {
        if n > N {
            return Err(N);
        }
        self.resize(n, e).map_err(|_| N)
    }
    fn clear(&mut self) {
        heapless::Vec::clear(self)
    }
}

/// Chooses the column type of particle sets and neighbour structures.
pub trait Store: 'static {
    /// The column of `E`.
    type Col<E: Copy + Send + Sync>: Column<E>;
}

/// Growable columns (`Vec`): the default with `alloc`.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug, Default)]
pub struct Heap;

#[cfg(feature = "alloc")]
impl Store for Heap {
    type Col<E: Copy + Send + Sync> = alloc::vec::Vec<E>;
}

/// Fixed-capacity columns of at most `N` entries (`heapless::Vec`), for `#![no_std]` without an
/// allocator.
#[derive(Clone, Copy, Debug, Default)]
pub struct Fixed<const N: usize>;

impl<const N: usize> Store for Fixed<N> {
    type Col<E: Copy + Send + Sync> = heapless::Vec<E, N>;
}

/// `Heap` with `alloc`, a 1024-particle `Fixed` store otherwise.
#[cfg(feature = "alloc")]
pub type DefaultStore = Heap;
/// `Heap` with `alloc`, a 1024-particle `Fixed` store otherwise.
#[cfg(not(feature = "alloc"))]
pub type DefaultStore = Fixed<1024>;

/// The stores of a [`Model`](crate::model::Model): per-particle columns (its particle set and
/// every scratch column of a step), the cells of its cell list, and the candidate slots of its
/// Verlet list (and of the kernel weights on them). [`Heap`] grows all three; [`Capacity`]
/// fixes each at compile time, so that a model runs without an allocator.
pub trait ModelStore: 'static {
    /// Per-particle columns.
    type Particles: Store;
    /// Per-cell columns of the cell list (one more entry than cells).
    type Cells: Store;
    /// Per-candidate columns: the Verlet list's neighbour indices and the weights on them.
    type Slots: Store;
}

#[cfg(feature = "alloc")]
impl ModelStore for Heap {
    type Particles = Heap;
    type Cells = Heap;
    type Slots = Heap;
}

/// Fixed capacities for a model without an allocator: per-particle columns of `PARTICLES`
/// entries, which hold `PARTICLES − 1` particles (the Verlet list's row offsets need one entry
/// more than rows), `CELLS` entries per cell column (a grid of `CELLS − 1` cells), `SLOTS`
/// candidate pairs in the Verlet list (about π (1.1 R/Δx)² per particle in 2D,
/// (4π/3)(1.1 R/Δx)³ in 3D, R the support radius; [`Model::neighbour_slots`] tells a run's).
/// A run that needs more is refused with
/// [`Error::CapacityExceeded`] naming the storage and what it
/// lacked, the particles left as the step found them. Fixed columns hold their capacity inline,
/// so a model's scratch columns for terms that are off still take their space (about 180 bytes
/// per particle in 2D `f32`, all columns together), and the Verlet list and the weights take
/// `SLOTS` × 8 bytes in `f32`.
///
/// [`Model::neighbour_slots`]: crate::model::Model::neighbour_slots
#[derive(Clone, Copy, Debug, Default)]
pub struct Capacity<const PARTICLES: usize, const CELLS: usize, const SLOTS: usize>;

impl<const PARTICLES: usize, const CELLS: usize, const SLOTS: usize> ModelStore
    for Capacity<PARTICLES, CELLS, SLOTS>
{
    type Particles = Fixed<PARTICLES>;
    type Cells = Fixed<CELLS>;
    type Slots = Fixed<SLOTS>;
}

/// The default [`ModelStore`]: [`Heap`] with `alloc`, else room for 1024 particles (with up to
/// 64 candidates each) in 2D.
#[cfg(feature = "alloc")]
pub type DefaultModelStore = Heap;
/// The default [`ModelStore`]: [`Heap`] with `alloc`, else room for 1024 particles (with up to
/// 64 candidates each) in 2D.
#[cfg(not(feature = "alloc"))]
pub type DefaultModelStore = Capacity<1024, 1024, 65536>;
