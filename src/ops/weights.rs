//! The filter as a sparse matrix: w_ij V_j on the candidate slots of a [`VerletList`], computed
//! in one pass over the pairs and replayed by every sum with the same weights at the same
//! positions and volumes (in a model's evaluation: the FIT of ρ, p and u, the scalar FITs of
//! the thermal diffusion, ⟨Q⟩ of the adjoint momentum and the relaxation's Shepard passes).
//! A replayed pair costs a load of its weight instead of a separation, a square root and a
//! kernel evaluation, and its term is the same product as in the gather, so the sums are the
//! same to the bit.

use super::Sph;
use super::gather::{Rows, Sum, fill_rows};
use crate::error::Storage;
use crate::error::{Error, Quantity};
use crate::kernel::Filter;
use crate::math::real::Real;
use crate::neighbours::{LANES, SlotRows, VerletList};
use crate::par::{Par, for_blocks};
use crate::particles::{Column, DefaultStore, Store, check_len};
use nalgebra::SVector;

/// w_ij V_j for every candidate slot of a [`VerletList`], in its order: zero for a candidate
/// beyond the list's radius (and w itself is zero beyond the support), whose term then adds an
/// exact zero to a finite sum, which leaves it unchanged. Valid for the positions and volumes
/// it was computed from; its owner recomputes it when either changes.
/// The slots live in the store `P` (the Verlet list's slot store).
pub(crate) struct Weights<T: Copy + Send + Sync, P: Store = DefaultStore> {
    w: P::Col<T>,
    built_for: usize,
    /// The [`VerletList`] build the slots belong to.
    generation: u64,
}

impl<T: Copy + Send + Sync, P: Store> Default for Weights<T, P> {
    fn default() -> Self {
        Weights {
            w: Default::default(),
            built_for: 0,
            generation: 0,
        }
    }
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// w_ij V_j on the slots of `nb` for the particles at `x` with volumes `vol`. Refused like
    /// a gather over `nb` (a list that no longer answers for the support at `x`, a volume
    /// column of another length), leaving `out` as it was.
    pub(crate) fn weigh<S: Store, P: Store>(
        &self,
        par: Par,
        nb: &VerletList<T, D, S, P>,
        x: &[SVector<T, D>],
        vol: &[T],
        out: &mut Weights<T, P>,
    ) -> Result<(), Error> {
        check_len(Quantity::Volume, x.len(), vol.len())?;
        self.check_neighbours(nb, x)?;
        // The list's own slot store holds as many, so a fixed one fits them; refused (weights
        // unchanged) only where a growable one cannot allocate.
        out.w.resize_in(Storage::Pairs, nb.pairs(), T::zero())?;
        out.built_for = x.len();
        out.generation = nb.generation();
        let radius2 = nb.radius2();
        let rows = SlotRows {
            offsets: nb.offsets(),
            slots: &mut out.w[..],
        };
        for_blocks(par, rows, |start, rows: SlotRows<'_, T>| {
            let base = rows.offsets[0] as usize;
            // The separations come a batch at a time (`VerletList::batches`); the volumes are
            // gathered and the kernel runs over the whole batch with no branch, which the
            // compiler vectorises. Lanes beyond the row's end are not stored.
            let mut v = [T::zero(); LANES];
            let mut w = [T::zero(); LANES];
            for k in 0..rows.offsets.len() - 1 {
                let (lo, hi) = (rows.offsets[k] as usize, rows.offsets[k + 1] as usize);
                let mut slots = &mut rows.slots[lo - base..hi - base];
                nb.batches(x, start + k, |js, _, r2| {
                    for (lane, &j) in js.iter().enumerate() {
                        v[lane] = vol[j as usize];
                    }
                    for lane in 0..LANES {
                        // What the gather's `self.w(r) * vol[j]` is, for the pairs it visits.
                        let wv = self.w(r2[lane].sqrt()) * v[lane];
                        w[lane] = if r2[lane] < radius2 { wv } else { T::zero() };
                    }
                    let (now, rest) = core::mem::take(&mut slots).split_at_mut(js.len());
                    now.copy_from_slice(&w[..js.len()]);
                    slots = rest;
                });
            }
        });
        Ok(())
    }

    /// The operator of [`Sph::replay`]: `skip(i)` as in a gather, accumulator `init(i)`, pair
    /// term `pair(acc, i, j, w_ij V_j)`, output `finish(i, acc)`.
    #[inline(always)]
    pub(crate) fn weighted<A, R, K, I, Pr, Fin>(
        &self,
        skip: K,
        init: I,
        pair: Pr,
        finish: Fin,
    ) -> Sum<K, I, Pr, Fin>
    where
        K: Fn(usize) -> Option<R> + Sync,
        I: Fn(usize) -> A + Sync,
        Pr: Fn(&mut A, usize, usize, T) + Sync,
        Fin: Fn(usize, A) -> R + Sync,
    {
        Sum {
            skip,
            init,
            pair,
            finish,
        }
    }

    /// The weighted sum `op` over the slots of `nb`: for each particle not skipped,
    /// `finish(i, acc)` after `pair(acc, i, j, w_ij V_j)` for its candidates in the list's
    /// order. Refused with [`Error::StaleNeighbours`] when `weights` were not computed for this
    /// list's particles and slots, and like a gather for the output columns and a non-finite
    /// row.
    pub(crate) fn replay<S, P, O, A, K, I, Pr, Fin>(
        &self,
        par: Par,
        nb: &VerletList<T, D, S, P>,
        weights: &Weights<T, P>,
        op: &Sum<K, I, Pr, Fin>,
        out: O,
    ) -> Result<(), Error>
    where
        S: Store,
        P: Store,
        O: Rows,
        K: Fn(usize) -> Option<O::Row> + Sync,
        I: Fn(usize) -> A + Sync,
        Pr: Fn(&mut A, usize, usize, T) + Sync,
        Fin: Fn(usize, A) -> O::Row + Sync,
    {
        let n = nb.offsets().len().saturating_sub(1);
        if weights.built_for != n
            || weights.w.len() != nb.pairs()
            || weights.generation != nb.generation()
        {
            return Err(Error::StaleNeighbours {
                built_for: weights.built_for,
                given: n,
            });
        }
        out.check(n)?;
        let (offsets, cand, w) = (nb.offsets(), nb.candidates(), &weights.w[..]);
        fill_rows(par, out, |i| {
            if let Some(row) = (op.skip)(i) {
                return row;
            }
            let mut acc = (op.init)(i);
            let (lo, hi) = (offsets[i] as usize, offsets[i + 1] as usize);
            for (&j, &wv) in cand[lo..hi].iter().zip(&w[lo..hi]) {
                (op.pair)(&mut acc, i, j as usize, wv);
            }
            (op.finish)(i, acc)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Weights;
    use crate::error::Error;
    use crate::neighbours::{CellList, VerletList};
    use crate::ops::{FitForm, FluidOutputs, Sph};
    use crate::par::Par;
    use crate::particles::{Domain, Particles};
    use crate::{Rational, WendlandC6};
    use alloc::vec;
    use alloc::vec::Vec;
    use nalgebra::{SVector, Vector2};

    type Fit = (Vec<f64>, Vec<f64>, Vec<SVector<f64, 2>>);

    /// A jittered periodic lattice, its cell list at the support and a 10 % skin, the Verlet
    /// list of it, and every particle then moved by 0.99 of what the list allows, so that some
    /// candidates have left its radius and some pairs have entered the support.
    fn moved_set(sph_radius: f64, n: usize) -> (Particles<f64, 2>, VerletList<f64, 2>) {
        let dx = 1.0 / n as f64;
        let dom = Domain::<f64, 2>::unit_periodic();
        let mut p = Particles::<f64, 2>::new();
        for k in 0..n * n {
            let (i, j) = ((k % n) as f64, (k / n) as f64);
            let jitter = Vector2::new(libm::sin(3.1 * k as f64), libm::cos(1.3 * k as f64));
            let x = Vector2::new(i + 0.5, j + 0.5) * dx + jitter * (0.25 * dx);
            let u = Vector2::new(libm::sin(6.0 * x.y), libm::cos(5.0 * x.x));
            let vol = dx * dx * (1.0 + 0.1 * libm::sin(7.0 * x.x));
            p.push(x, u, vol, 1.0 + 0.01 * x.x, 0.1 * x.y).unwrap();
        }
        let mut cells = CellList::<f64, 2>::new();
        cells.rebuild(&mut p, &dom, sph_radius * 1.1).unwrap();
        let mut verlet = VerletList::<f64, 2>::new();
        verlet.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
        let allowed = verlet.allowed_move(sph_radius);
        for (k, x) in p.columns_mut().x.iter_mut().enumerate() {
            let a = 0.7 * k as f64;
            *x += Vector2::new(libm::cos(a), libm::sin(a)) * (0.99 * allowed);
        }
        (p, verlet)
    }

    fn outputs(m: usize) -> Fit {
        (vec![0.0; m], vec![0.0; m], vec![SVector::zeros(); m])
    }

    /// The replayed FIT (both forms) and scalar FIT equal the gathers over the same list to the
    /// bit, on one thread and in parallel blocks, for a rational and a polynomial filter.
    #[test]
    fn replayed_sums_equal_the_gathers_to_the_bit() {
        fn check<F: crate::kernel::Filter>() {
            let n = 24;
            let sph = Sph::<F, 2, 1, f64>::new(3.0 / n as f64).unwrap();
            let (p, verlet) = moved_set(sph.radius(), n);
            let f = p.fields();
            let pars = [
                Par::Seq,
                #[cfg(feature = "rayon")]
                Par::rayon(),
            ];
            for form in [FitForm::Direct, FitForm::Difference] {
                let mut gathered = outputs(p.len());
                let out = FluidOutputs {
                    rho: &mut gathered.0,
                    p: &mut gathered.1,
                    u: &mut gathered.2,
                };
                sph.fit(Par::Seq, &verlet, form, &f, out).unwrap();
                let mut scalar = vec![0.0; p.len()];
                sph.fit_scalar(Par::Seq, &verlet, form, &f, f.p, &mut scalar)
                    .unwrap();
                for par in pars {
                    let mut w = Weights::default();
                    sph.weigh(par, &verlet, f.x, f.vol, &mut w).unwrap();
                    let mut replayed = outputs(p.len());
                    let out = FluidOutputs {
                        rho: &mut replayed.0,
                        p: &mut replayed.1,
                        u: &mut replayed.2,
                    };
                    sph.fit_weighted(par, &verlet, &w, form, &f, out).unwrap();
                    assert_eq!(replayed, gathered);
                    let mut s = vec![0.0; p.len()];
                    sph.fit_scalar_weighted(par, &verlet, &w, form, f.p, &mut s)
                        .unwrap();
                    assert_eq!(s, scalar);
                }
            }
            // Not trivially equal: the FIT of a varying density is not the density.
            let mut fit = outputs(p.len());
            let out = FluidOutputs {
                rho: &mut fit.0,
                p: &mut fit.1,
                u: &mut fit.2,
            };
            sph.fit(Par::Seq, &verlet, FitForm::Direct, &f, out)
                .unwrap();
            assert_ne!(&fit.0[..], f.rho);
        }
        check::<Rational<9>>();
        check::<WendlandC6>();
    }

    /// Weights of an earlier build of the same list are refused, though every count matches.
    #[test]
    fn weights_of_an_earlier_build_are_refused() {
        let n = 16;
        let sph = Sph::<Rational<9>, 2, 1, f64>::new(3.0 / n as f64).unwrap();
        let (mut p, _) = moved_set(sph.radius(), n);
        let dom = Domain::<f64, 2>::unit_periodic();
        let mut cells = CellList::<f64, 2>::new();
        cells.rebuild(&mut p, &dom, sph.radius() * 1.1).unwrap();
        let mut verlet = VerletList::<f64, 2>::new();
        verlet.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
        let f = p.fields();
        let mut w = Weights::default();
        sph.weigh(Par::Seq, &verlet, f.x, f.vol, &mut w).unwrap();
        let mut out = vec![0.0; p.len()];
        sph.fit_scalar_weighted(Par::Seq, &verlet, &w, FitForm::Direct, f.p, &mut out)
            .unwrap();
        // Rebuilt from the same source at the same positions: the same particles and slots.
        let pairs = verlet.pairs();
        verlet.rebuild(Par::Seq, &cells, f.x, &dom).unwrap();
        assert_eq!(verlet.pairs(), pairs);
        let err = sph
            .fit_scalar_weighted(Par::Seq, &verlet, &w, FitForm::Direct, f.p, &mut out)
            .unwrap_err();
        assert!(matches!(err, Error::StaleNeighbours { .. }), "{err:?}");
        // Weighed again, the replay is accepted.
        sph.weigh(Par::Seq, &verlet, f.x, f.vol, &mut w).unwrap();
        sph.fit_scalar_weighted(Par::Seq, &verlet, &w, FitForm::Direct, f.p, &mut out)
            .unwrap();
    }

    /// Weights for another set, or a set moved beyond the list's skin, are refused.
    #[test]
    fn stale_weights_and_moved_particles_are_refused() {
        let n = 16;
        let sph = Sph::<Rational<9>, 2, 1, f64>::new(3.0 / n as f64).unwrap();
        let (mut p, verlet) = moved_set(sph.radius(), n);
        let (other, other_verlet) = moved_set(sph.radius(), n + 1);
        let mut w = Weights::default();
        {
            let f = other.fields();
            sph.weigh(Par::Seq, &other_verlet, f.x, f.vol, &mut w)
                .unwrap();
        }
        let f = p.fields();
        let mut out = vec![0.0; p.len()];
        let err = sph
            .fit_scalar_weighted(Par::Seq, &verlet, &w, FitForm::Direct, f.p, &mut out)
            .unwrap_err();
        assert!(matches!(err, Error::StaleNeighbours { .. }), "{err:?}");
        // Moved by twice the skin's allowance: the list no longer answers for the support.
        let allowed = verlet.allowed_move(sph.radius());
        p.columns_mut().x[5] += Vector2::new(2.0 * allowed, 0.0);
        let f = p.fields();
        let before = w.w.clone();
        let err = sph
            .weigh(Par::Seq, &verlet, f.x, f.vol, &mut w)
            .unwrap_err();
        assert!(matches!(err, Error::MovedSinceRebuild { .. }), "{err:?}");
        assert_eq!(
            w.w, before,
            "a refused weighing leaves the weights as they were"
        );
    }

    /// A kernel-weighted gather skips the candidates at and beyond the support
    /// (`PairSum::WITHIN_SUPPORT`): the same sums to the bit as the traversal of every
    /// candidate within the list's radius, the zeros of the skin left out, for a rational and
    /// a polynomial filter, with w, φ₁ and both gradients.
    #[test]
    fn the_cut_at_the_support_skips_the_skin_and_leaves_every_sum_to_the_bit() {
        fn check<F: crate::kernel::Filter>() {
            let n = 24;
            let sph = Sph::<F, 2, 1, f64>::new(3.0 / n as f64).unwrap();
            let (p, verlet) = moved_set(sph.radius(), n);
            let f = p.fields();
            let (u, vol) = (f.u, f.vol);
            type Acc = (f64, f64, SVector<f64, 2>, SVector<f64, 2>, usize);
            let pair = |s: &mut Acc, i: usize, j: usize, rij: &SVector<f64, 2>, r: f64| {
                s.0 += sph.w(r) * vol[j];
                s.1 += sph.phi(r) * vol[j];
                if r > 0.0 {
                    s.2 += rij * (sph.grad_factor(r) * vol[j]) * (u[i] - u[j]).x;
                    s.3 += rij * (sph.grad_factor_w(r) * vol[j]);
                }
                s.4 += 1;
            };
            let init = |_| (0.0, 0.0, SVector::zeros(), SVector::zeros(), 0);
            let finish = |_, s: Acc| s;
            let run = |cut: bool| {
                let mut out = vec![init(0); p.len()];
                let res = if cut {
                    let op = sph.sum_skipping(|_| None, init, pair, finish);
                    sph.gather(Par::Seq, &verlet, f.x, &op, Rowed(&mut out))
                } else {
                    let op = sph.sum_skipping(|_| None, init, pair, finish).every_pair();
                    sph.gather(Par::Seq, &verlet, f.x, &op, Rowed(&mut out))
                };
                res.unwrap();
                out
            };
            let (cut, every) = (run(true), run(false));
            let (mut visited, mut all, mut inside) = (0, 0, 0);
            for (i, (c, e)) in cut.iter().zip(&every).enumerate() {
                assert_eq!(c.0.to_bits(), e.0.to_bits(), "w at {i}");
                assert_eq!(c.1.to_bits(), e.1.to_bits(), "phi at {i}");
                for a in 0..2 {
                    assert_eq!(c.2[a].to_bits(), e.2[a].to_bits(), "grad phi at {i}");
                    assert_eq!(c.3[a].to_bits(), e.3[a].to_bits(), "grad w at {i}");
                }
                visited += c.4;
                all += e.4;
                // The pairs inside the support, counted from the positions directly.
                for j in 0..p.len() {
                    let r = verlet.separation(&f.x[i], &f.x[j]).norm();
                    if r < sph.radius() {
                        inside += 1;
                    }
                }
            }
            // The moved set has pairs in the skin, and the cut visits those inside alone (to
            // within the rounding of r at the support, where both counts are exact zeros' worth).
            assert!(visited < all, "{visited} against {all}");
            assert!(
                visited.abs_diff(inside) <= p.len() / 100,
                "{visited} against {inside}"
            );
        }
        check::<Rational<9>>();
        check::<WendlandC6>();
    }

    /// Rows of a plain slice of any accumulator type (the test's tuple is not `Finite`).
    struct Rowed<'a, A>(&'a mut [A]);

    impl<A: Send> crate::par::Split for Rowed<'_, A> {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn split_at(self, mid: usize) -> (Self, Self) {
            let (a, b) = self.0.split_at_mut(mid);
            (Rowed(a), Rowed(b))
        }
    }

    impl<A: Send> crate::ops::Rows for Rowed<'_, A> {
        type Row = A;
        fn set(&mut self, k: usize, row: A) {
            self.0[k] = row;
        }
        fn check(&self, n: usize) -> Result<(), Error> {
            assert_eq!(self.0.len(), n);
            Ok(())
        }
        fn finite(_: &A) -> bool {
            true
        }
    }
}
