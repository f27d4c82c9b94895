//! Structure-of-arrays particle storage and the simulation domain.
//!
//! [`Particles`] holds, per particle, position, velocity, mass, volume, the de-filtered density
//! and pressure and their filtered counterparts (⟨ρ⟩, ⟨p⟩, ũ), plus a scene-defined extra
//! record `X` (zero-sized by default, so a scene that needs none pays nothing). Columns live in
//! a [`Store`]: `Vec` ([`Heap`]) or `heapless::Vec`
//! ([`Fixed`]). Every insertion is validated, so operators can trust the
//! data; a rejected insertion leaves the set unchanged.

mod domain;
mod fields;
pub mod store;

pub use domain::Domain;
pub(crate) use fields::check_len;
pub use fields::{ColumnsMut, Fields};
#[cfg(feature = "alloc")]
pub use store::Heap;
pub use store::{Capacity, Column, DefaultModelStore, DefaultStore, Fixed, ModelStore, Store};

use crate::error::{Error, Quantity, Storage};
use crate::math::real::Real;
use nalgebra::SVector;

/// The most particles (and cells) a neighbour structure indexes: 31 bits, so that every index
/// and count fits a `u32` with a bit to spare.
pub const MAX_PARTICLES: usize = (u32::MAX >> 1) as usize;

/// A layout size computed from a parameter, checked: `size` is the count built with checked
/// arithmetic (`None` where it overflowed). Refused with [`Error::TooManyParticles`] naming the
/// parameter and [`MAX_PARTICLES`] when it overflowed or exceeds that limit, so that no layout
/// helper panics (with overflow checks) or wraps (without) on a large argument.
pub fn layout_size(name: &'static str, value: f64, size: Option<usize>) -> Result<usize, Error> {
    match size {
        Some(n) if n <= MAX_PARTICLES => Ok(n),
        _ => Err(Error::TooManyParticles {
            name,
            value,
            limit: MAX_PARTICLES,
        }),
    }
}

/// A count from a non-negative `f64` (rounded, floored or ceiled by the caller), checked as in
/// [`layout_size`]: NaN, infinities and values above [`MAX_PARTICLES`] are refused.
pub fn layout_count(name: &'static str, value: f64, count: f64) -> Result<usize, Error> {
    let fits = count >= 0.0 && count <= MAX_PARTICLES as f64;
    layout_size(name, value, fits.then_some(count as usize))
}

/// Something whose particles a neighbour structure may reorder.
pub trait ParticleSet<T: Real, const D: usize> {
    /// Number of particles.
    fn len(&self) -> usize;
    /// Whether there are no particles.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Positions.
    fn positions(&self) -> &[SVector<T, D>];
    /// Positions, for wrapping into a periodic box.
    fn positions_mut(&mut self) -> &mut [SVector<T, D>];
    /// Reorders every per-particle column: new index k holds old index `order[k]`.
    ///
    /// `order` must be a permutation of `0..len` (else an error, and nothing moves); it is used
    /// as scratch and restored on return.
    fn permute(&mut self, order: &mut [u32]) -> Result<(), Error>;
}

const MARK: u32 = 1 << 31;

/// Checks that `order` is a permutation of `0..len` (every entry below `len` and none twice),
/// marking entries in the top bit of `order` and restoring them. On failure the error names the
/// first offending position.
pub fn check_permutation(order: &mut [u32], len: usize) -> Result<(), Error> {
    let n = order.len();
    let mut bad = None;
    if n != len || n > MARK as usize {
        bad = Some(n.min(len));
    } else {
        for k in 0..n {
            // Target t is marked as taken in the entry at t (whose low bits keep its value).
            let t = (order[k] & !MARK) as usize;
            if t >= n || order[t] & MARK != 0 {
                bad = Some(k);
                break;
            }
            order[t] |= MARK;
        }
    }
    for o in order.iter_mut() {
        *o &= !MARK;
    }
    match bad {
        None => Ok(()),
        Some(k) => Err(Error::InvalidParameter {
            name: "order",
            value: k as f64,
            requirement: "a permutation of 0..len (the value is the first offending position)",
        }),
    }
}

/// Applies `new[k] = old[order[k]]` in place by following cycles, marking visited entries in
/// the top bit of `order` (restored before returning). Allocation-free. `order` must be a
/// permutation of `0..data.len()`; anything else is refused with `data` unchanged.
pub fn permute_in_place<E: Copy>(data: &mut [E], order: &mut [u32]) -> Result<(), Error> {
    check_permutation(order, data.len())?;
    apply_permutation(data, order);
    Ok(())
}

/// [`permute_in_place`] for an `order` already checked.
fn apply_permutation<E: Copy>(data: &mut [E], order: &mut [u32]) {
    for s in 0..order.len() {
        if order[s] & MARK != 0 {
            continue;
        }
        let first = data[s];
        let mut k = s;
        loop {
            let src = (order[k] & !MARK) as usize;
            order[k] |= MARK;
            if src == s {
                data[k] = first;
                break;
            }
            data[k] = data[src];
            k = src;
        }
    }
    for o in order.iter_mut() {
        *o &= !MARK;
    }
}

/// Per-particle fields in structure-of-arrays form.
///
/// ```
/// use sphi::Particles;
/// use nalgebra::Vector2;
/// let mut p = Particles::<f64, 2>::new();
/// let i = p.push(Vector2::new(0.1, 0.2), Vector2::zeros(), 1e-3, 1.0, 0.0).unwrap();
/// assert_eq!(i, 0);
/// assert!(p.push(Vector2::new(f64::NAN, 0.0), Vector2::zeros(), 1e-3, 1.0, 0.0).is_err());
/// assert_eq!(p.len(), 1); // the rejected particle left no trace
/// ```
pub struct Particles<
    T: Real,
    const D: usize,
    S: Store = DefaultStore,
    X: Copy + Default + Send + Sync = (),
> {
    x: S::Col<SVector<T, D>>,
    u: S::Col<SVector<T, D>>,
    m: S::Col<T>,
    vol: S::Col<T>,
    rho: S::Col<T>,
    p: S::Col<T>,
    rho_f: S::Col<T>,
    p_f: S::Col<T>,
    u_f: S::Col<SVector<T, D>>,
    extra: S::Col<X>,
}

impl<T: Real, const D: usize, S: Store, X: Copy + Default + Send + Sync> Default
    for Particles<T, D, S, X>
{
    fn default() -> Self {
        Particles {
            x: Default::default(),
            u: Default::default(),
            m: Default::default(),
            vol: Default::default(),
            rho: Default::default(),
            p: Default::default(),
            rho_f: Default::default(),
            p_f: Default::default(),
            u_f: Default::default(),
            extra: Default::default(),
        }
    }
}

impl<T: Real, const D: usize, S: Store, X: Copy + Default + Send + Sync> Clone
    for Particles<T, D, S, X>
{
    fn clone(&self) -> Self {
        Particles {
            x: self.x.clone(),
            u: self.u.clone(),
            m: self.m.clone(),
            vol: self.vol.clone(),
            rho: self.rho.clone(),
            p: self.p.clone(),
            rho_f: self.rho_f.clone(),
            p_f: self.p_f.clone(),
            u_f: self.u_f.clone(),
            extra: self.extra.clone(),
        }
    }
}

fn finite_vec<T: Real, const D: usize>(v: &SVector<T, D>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn check_positive<T: Real>(quantity: Quantity, index: usize, v: T) -> Result<(), Error> {
    if !v.is_finite() {
        return Err(Error::NonFinite { quantity, index });
    }
    if v <= T::zero() {
        return Err(Error::NonPositive {
            quantity,
            index,
            value: v.as_f64(),
        });
    }
    Ok(())
}

impl<T: Real, const D: usize> Particles<T, D> {
    /// An empty set with the default store (`Vec` with `alloc`); any other store starts from
    /// `Default::default()`, e.g. `Particles::<f64, 2, Fixed<1024>>::default()`.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<T: Real, const D: usize, S: Store, X: Copy + Default + Send + Sync> Particles<T, D, S, X> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a particle with position `x`, velocity `u`, mass `m`, density `rho` and pressure
    /// `p`; its filtered fields start equal to the de-filtered ones and its volume at m/ρ.
    /// Returns its index.
    pub fn push(
        &mut self,
        x: SVector<T, D>,
        u: SVector<T, D>,
        m: T,
        rho: T,
        p: T,
    ) -> Result<usize, Error> {
        self.push_with(x, u, m, rho, p, X::default())
    }

    /// [`Particles::push`] with the scene's extra record.
    pub fn push_with(
        &mut self,
        x: SVector<T, D>,
        u: SVector<T, D>,
        m: T,
        rho: T,
        p: T,
        extra: X,
    ) -> Result<usize, Error> {
        let index = self.len();
        if !finite_vec(&x) {
            return Err(Error::NonFinite {
                quantity: Quantity::Position,
                index,
            });
        }
        if !finite_vec(&u) {
            return Err(Error::NonFinite {
                quantity: Quantity::Velocity,
                index,
            });
        }
        check_positive(Quantity::Mass, index, m)?;
        check_positive(Quantity::Density, index, rho)?;
        if !p.is_finite() {
            return Err(Error::NonFinite {
                quantity: Quantity::Pressure,
                index,
            });
        }
        let vol = m / rho;
        check_positive(Quantity::Volume, index, vol)?;
        if index >= self.x.max_len() {
            return Err(Error::CapacityExceeded {
                storage: Storage::Particles,
                capacity: self.x.max_len(),
                required: index + 1,
            });
        }
        // Every column has the same capacity, so none of these can fail now.
        let ok = self.x.try_push(x).is_ok()
            & self.u.try_push(u).is_ok()
            & self.m.try_push(m).is_ok()
            & self.vol.try_push(vol).is_ok()
            & self.rho.try_push(rho).is_ok()
            & self.p.try_push(p).is_ok()
            & self.rho_f.try_push(rho).is_ok()
            & self.p_f.try_push(p).is_ok()
            & self.u_f.try_push(u).is_ok()
            & self.extra.try_push(extra).is_ok();
        debug_assert!(ok);
        Ok(index)
    }

    /// Removes every particle (keeps the allocations).
    pub fn clear(&mut self) {
        self.x.clear();
        self.u.clear();
        self.m.clear();
        self.vol.clear();
        self.rho.clear();
        self.p.clear();
        self.rho_f.clear();
        self.p_f.clear();
        self.u_f.clear();
        self.extra.clear();
    }

    /// Positions.
    pub fn x(&self) -> &[SVector<T, D>] {
        &self.x
    }
    /// Velocities (de-filtered).
    pub fn u(&self) -> &[SVector<T, D>] {
        &self.u
    }
    /// Masses.
    pub fn m(&self) -> &[T] {
        &self.m
    }
    /// Volume elements.
    pub fn vol(&self) -> &[T] {
        &self.vol
    }
    /// De-filtered densities.
    pub fn rho(&self) -> &[T] {
        &self.rho
    }
    /// De-filtered pressures.
    pub fn p(&self) -> &[T] {
        &self.p
    }
    /// Filtered densities ⟨ρ⟩.
    pub fn rho_f(&self) -> &[T] {
        &self.rho_f
    }
    /// Filtered pressures ⟨p⟩.
    pub fn p_f(&self) -> &[T] {
        &self.p_f
    }
    /// Filtered velocities ũ.
    pub fn u_f(&self) -> &[SVector<T, D>] {
        &self.u_f
    }
    /// The scene's extra records.
    pub fn extra(&self) -> &[X] {
        &self.extra
    }
    /// The scene's extra records, mutable.
    pub fn extra_mut(&mut self) -> &mut [X] {
        &mut self.extra
    }

    /// Mutable access to every column at once, for integrators and operator outputs.
    pub fn columns_mut(&mut self) -> ColumnsMut<'_, T, D, X> {
        ColumnsMut {
            x: &mut self.x,
            u: &mut self.u,
            m: &mut self.m,
            vol: &mut self.vol,
            rho: &mut self.rho,
            p: &mut self.p,
            rho_f: &mut self.rho_f,
            p_f: &mut self.p_f,
            u_f: &mut self.u_f,
            extra: &mut self.extra,
        }
    }

    /// The fields the operators read, borrowed.
    pub fn fields(&self) -> Fields<'_, T, D> {
        Fields {
            x: &self.x,
            vol: &self.vol,
            rho: &self.rho,
            p: &self.p,
            u: &self.u,
            rho_f: &self.rho_f,
            p_f: &self.p_f,
            u_f: &self.u_f,
        }
    }

    /// Recomputes V = m/ρ, checking every density (all or nothing).
    pub fn update_mass_volumes(&mut self) -> Result<(), Error> {
        for (i, (&m, &rho)) in self.m.iter().zip(self.rho.iter()).enumerate() {
            check_positive(Quantity::Density, i, rho)?;
            check_positive(Quantity::Volume, i, m / rho)?;
        }
        for ((v, &m), &rho) in self.vol.iter_mut().zip(self.m.iter()).zip(self.rho.iter()) {
            *v = m / rho;
        }
        Ok(())
    }

    /// Checks every field: finite, masses, densities and volumes positive.
    pub fn validate(&self) -> Result<(), Error> {
        for i in 0..self.len() {
            let vectors = [
                (Quantity::Position, &self.x[i]),
                (Quantity::Velocity, &self.u[i]),
                (Quantity::FilteredVelocity, &self.u_f[i]),
            ];
            for (quantity, v) in vectors {
                if !finite_vec(v) {
                    return Err(Error::NonFinite { quantity, index: i });
                }
            }
            check_positive(Quantity::Mass, i, self.m[i])?;
            check_positive(Quantity::Density, i, self.rho[i])?;
            check_positive(Quantity::Volume, i, self.vol[i])?;
            check_positive(Quantity::FilteredDensity, i, self.rho_f[i])?;
            for (quantity, v) in [
                (Quantity::Pressure, self.p[i]),
                (Quantity::FilteredPressure, self.p_f[i]),
            ] {
                if !v.is_finite() {
                    return Err(Error::NonFinite { quantity, index: i });
                }
            }
        }
        Ok(())
    }
}

impl<T: Real, const D: usize, S: Store, X: Copy + Default + Send + Sync> ParticleSet<T, D>
    for Particles<T, D, S, X>
{
    fn len(&self) -> usize {
        self.x.len()
    }
    fn positions(&self) -> &[SVector<T, D>] {
        &self.x
    }
    fn positions_mut(&mut self) -> &mut [SVector<T, D>] {
        &mut self.x
    }
    fn permute(&mut self, order: &mut [u32]) -> Result<(), Error> {
        check_permutation(order, self.x.len())?;
        apply_permutation(&mut self.x, order);
        apply_permutation(&mut self.u, order);
        apply_permutation(&mut self.m, order);
        apply_permutation(&mut self.vol, order);
        apply_permutation(&mut self.rho, order);
        apply_permutation(&mut self.p, order);
        apply_permutation(&mut self.rho_f, order);
        apply_permutation(&mut self.p_f, order);
        apply_permutation(&mut self.u_f, order);
        apply_permutation(&mut self.extra, order);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_follows_cycles() {
        let mut data = [10, 11, 12, 13, 14];
        let mut order = [3u32, 0, 4, 1, 2];
        permute_in_place(&mut data, &mut order).unwrap();
        assert_eq!(data, [13, 10, 14, 11, 12]);
        assert_eq!(order, [3, 0, 4, 1, 2]);
    }

    #[test]
    fn a_non_permutation_is_refused_and_nothing_moves() {
        // These looped forever before the check.
        for (bad, at) in [
            (vec![0u32, 0], 1.0),
            (vec![1, 1, 0], 1.0),
            (vec![0, 5], 1.0),
        ] {
            let mut data = [7, 8, 9][..bad.len()].to_vec();
            let (old, mut order) = (data.clone(), bad.clone());
            match permute_in_place(&mut data, &mut order) {
                Err(Error::InvalidParameter {
                    name: "order",
                    value,
                    ..
                }) => assert_eq!(value, at),
                r => panic!("{bad:?}: expected a refusal, got {r:?}"),
            }
            assert_eq!((data, order), (old, bad));
        }
        let mut data = [1, 2];
        assert!(permute_in_place(&mut data, &mut [0u32, 1, 2]).is_err());
    }
}
