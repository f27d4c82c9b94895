//! The one neighbour loop every operator runs.
//!
//! An operator is a [`PairSum`]: an accumulator per particle, a term per neighbour pair and a
//! finishing step that turns the accumulator into the particle's output row. [`Sph::gather`]
//! owns everything else (the length and neighbour checks, the parallel blocks, the traversal),
//! so the pair terms in [`defiltered`](super::defiltered) and [`filtering`](super::filtering)
//! are the only operator-specific code, and a user's own operator runs with the same
//! determinism (every particle sums its neighbours in a fixed order) and parallelism.

use super::Sph;
use crate::error::{Error, Quantity};
use crate::kernel::{Adf, Filter};
use crate::math::real::Real;
use crate::neighbours::Neighbours;
use crate::par::{Par, Split, for_blocks};
use crate::particles::check_len;
use core::sync::atomic::{AtomicUsize, Ordering};
use nalgebra::SVector;

/// An operator written as a sum over the neighbours of each particle.
///
/// ```
/// use nalgebra::Vector1;
/// use sphi::{CellList, Domain, Par, Particles, Sph, WendlandC4};
/// use sphi::ops::PairSum;
///
/// /// Σ_j V_j w_ij, the kernel sum (1 on a uniform lattice).
/// struct KernelSum<'a> { sph: &'a Sph<WendlandC4, 1, 0, f64>, vol: &'a [f64] }
/// impl PairSum<f64, 1> for KernelSum<'_> {
///     type Acc = f64;
///     type Row = f64;
///     fn init(&self, _i: usize) -> f64 { 0.0 }
///     fn pair(&self, s: &mut f64, _i: usize, j: usize, _r: &Vector1<f64>, r: f64) {
///         *s += self.sph.w(r) * self.vol[j];
///     }
///     fn finish(&self, _i: usize, s: f64) -> f64 { s }
/// }
///
/// let mut p = Particles::<f64, 1>::new();
/// for k in 0..64 {
///     p.push(Vector1::new((k as f64 + 0.5) / 64.0), Vector1::zeros(), 1.0 / 64.0, 1.0, 0.0)?;
/// }
/// let sph = Sph::<WendlandC4, 1, 0, f64>::new(2.0 / 64.0)?;
/// let mut cells = CellList::new();
/// cells.rebuild(&mut p, &Domain::unit_periodic(), sph.radius())?;
/// let mut sum = vec![0.0; p.len()];
/// let op = KernelSum { sph: &sph, vol: p.vol() };
/// sph.gather(Par::Seq, &cells, p.x(), &op, &mut sum[..])?;
/// assert!(sum.iter().all(|s| (s - 1.0).abs() < 1e-3));
/// # Ok::<(), sphi::Error>(())
/// ```
pub trait PairSum<T: Real, const D: usize>: Sync {
    /// The running sum of one particle.
    type Acc;
    /// What the operator writes for one particle (see [`Rows`]).
    type Row;
    /// The accumulator of particle `i`, before its neighbours.
    fn init(&self, i: usize) -> Self::Acc;
    /// Adds the pair (i, j), with r_ij = x_i − x_j (periodic image chosen by the neighbour
    /// structure) and r = |r_ij|; called for i itself too, at r = 0.
    fn pair(&self, acc: &mut Self::Acc, i: usize, j: usize, rij: &SVector<T, D>, r: T);
    /// Particle `i`'s output from its accumulator.
    fn finish(&self, i: usize, acc: Self::Acc) -> Self::Row;
    /// `Some(row)` for a particle whose output is known without visiting its neighbours (the
    /// model's wall particles); `None`, the default, sums every particle.
    #[inline(always)]
    fn skip(&self, _i: usize) -> Option<Self::Row> {
        None
    }
    /// `true` when every pair term is an exact zero from the kernel's support radius on (a term
    /// weighted by w, φ_N or their gradients, which are cut there by
    /// [`Radial::value`](crate::math::radial::Radial::value)): the gather then skips the
    /// candidates that the neighbour structure's skin adds beyond the support (a sixth of a
    /// Verlet list's in 2D, a quarter in 3D) instead of adding their zeros. The sums are the
    /// same to the bit: a sum that starts at +0 is never −0, so adding ±0 leaves it unchanged.
    /// (A non-finite input of a skipped neighbour no longer reaches the row: check the inputs
    /// first, as the crate's operators do.) `false`, the default, visits every pair within the
    /// structure's radius.
    const WITHIN_SUPPORT: bool = false;
    /// The radial factor the pair term reads at distance `r` (w(r), φ_N(r) or a gradient
    /// factor such as [`Sph::grad_factor`]), for a [`PairSum::WITHIN_SUPPORT`] sum: the
    /// traversal evaluates it for a batch of candidates at once, where the compiler can
    /// vectorise it (see [`Neighbours::for_each_within`]), and hands it to
    /// [`PairSum::pair_with`]. It must be a pure function of `r`; it is also evaluated for
    /// candidates that are not visited (beyond the support, or i itself at r = 0 for a
    /// gradient factor), whose values are discarded. The default is zero, for a term that
    /// evaluates its kernel in [`PairSum::pair`].
    #[inline(always)]
    fn kernel(&self, _r: T) -> T {
        T::zero()
    }
    /// [`PairSum::pair`] with `k` = [`PairSum::kernel`]`(r)` evaluated by the traversal; the
    /// default ignores `k` and calls `pair`. An operator that overrides `kernel` computes the
    /// same term from `k` here as `pair` does from `kernel(r)`, so either path gives its sums to
    /// the bit.
    #[inline(always)]
    fn pair_with(&self, acc: &mut Self::Acc, i: usize, j: usize, rij: &SVector<T, D>, r: T, k: T) {
        let _ = k;
        self.pair(acc, i, j, rij, r)
    }
}

/// Output buffers written one particle's row at a time: a slice, or a tuple of slices of equal
/// length (up to four), whose row is the tuple of their elements.
pub trait Rows: Split {
    /// One particle's entries.
    type Row;
    /// Writes row `k` (an index into this block).
    fn set(&mut self, k: usize, row: Self::Row);
    /// Checks that every buffer has `n` entries.
    fn check(&self, n: usize) -> Result<(), Error>;
    /// Whether every number of `row` is finite.
    fn finite(row: &Self::Row) -> bool;
}

/// A value whose numbers can be checked for finiteness: the scalars, vectors and matrices the
/// operators write.
pub trait Finite {
    /// Whether every number in it is finite.
    fn is_finite_row(&self) -> bool;
}

impl<T: Real> Finite for T {
    #[inline(always)]
    fn is_finite_row(&self) -> bool {
        self.is_finite()
    }
}

impl<T: Real, const R: usize, const C: usize> Finite for nalgebra::SMatrix<T, R, C> {
    #[inline(always)]
    fn is_finite_row(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

impl<A: Send + Finite> Rows for &mut [A] {
    type Row = A;
    #[inline(always)]
    fn set(&mut self, k: usize, row: A) {
        self[k] = row;
    }
    #[inline(always)]
    fn finite(row: &A) -> bool {
        row.is_finite_row()
    }
    fn check(&self, n: usize) -> Result<(), Error> {
        check_len(Quantity::Output, n, <[A]>::len(self))
    }
}

macro_rules! rows_tuple {
    ($($name:ident $idx:tt),+) => {
        impl<$($name: Rows),+> Rows for ($($name,)+) {
            type Row = ($($name::Row,)+);
            #[inline(always)]
            fn set(&mut self, k: usize, row: Self::Row) {
                $( self.$idx.set(k, row.$idx); )+
            }
            fn check(&self, n: usize) -> Result<(), Error> {
                $( self.$idx.check(n)?; )+
                Ok(())
            }
            #[inline(always)]
            fn finite(row: &Self::Row) -> bool {
                true $( && $name::finite(&row.$idx) )+
            }
        }
    };
}
rows_tuple!(A 0, B 1);
rows_tuple!(A 0, B 1, C 2);
rows_tuple!(A 0, B 1, C 2, E 3);

/// The rows of a [`PairSum`] built from closures: `skip`, `init` and `finish` call its fields
/// of those names, with accumulator `A` and row `R`.
macro_rules! closure_rows {
    () => {
        type Acc = A;
        type Row = R;
        #[inline(always)]
        fn skip(&self, i: usize) -> Option<R> {
            (self.skip)(i)
        }
        #[inline(always)]
        fn init(&self, i: usize) -> A {
            (self.init)(i)
        }
        #[inline(always)]
        fn finish(&self, i: usize, acc: A) -> R {
            (self.finish)(i, acc)
        }
    };
}

/// A [`PairSum`] from closures (skip, init, pair, finish): how the crate's own operators are
/// written (see [`Sph::sum`]); `CUT` is its [`PairSum::WITHIN_SUPPORT`].
pub(crate) struct Sum<K, I, P, F, const CUT: bool = true> {
    pub(super) skip: K,
    pub(super) init: I,
    pub(super) pair: P,
    pub(super) finish: F,
}

impl<K, I, P, F> Sum<K, I, P, F> {
    /// The same sum over every pair within the neighbour structure's radius, for a pair term
    /// that does not vanish beyond the support (a minimum over the neighbours).
    #[cfg(any(feature = "alloc", test))]
    #[inline(always)]
    pub(crate) fn every_pair(self) -> Sum<K, I, P, F, false> {
        let Sum {
            skip,
            init,
            pair,
            finish,
        } = self;
        Sum {
            skip,
            init,
            pair,
            finish,
        }
    }
}

impl<T, const D: usize, A, R, K, I, P, F, const CUT: bool> PairSum<T, D> for Sum<K, I, P, F, CUT>
where
    T: Real,
    K: Fn(usize) -> Option<R> + Sync,
    I: Fn(usize) -> A + Sync,
    P: Fn(&mut A, usize, usize, &SVector<T, D>, T) + Sync,
    F: Fn(usize, A) -> R + Sync,
{
    closure_rows!();
    const WITHIN_SUPPORT: bool = CUT;
    #[inline(always)]
    fn pair(&self, acc: &mut A, i: usize, j: usize, rij: &SVector<T, D>, r: T) {
        (self.pair)(acc, i, j, rij, r)
    }
}

/// A [`PairSum`] whose pair term reads one radial factor `kernel(r)`, evaluated by the traversal
/// for a batch of candidates at once ([`PairSum::kernel`]): the closures (skip, init, kernel,
/// pair, finish), the pair term `pair(acc, i, j, r_ij, r, k)`. Always cut at the support.
pub(crate) struct KernelSum<K, I, G, P, F> {
    pub(super) skip: K,
    pub(super) init: I,
    pub(super) kernel: G,
    pub(super) pair: P,
    pub(super) finish: F,
}

impl<T, const D: usize, A, R, K, I, G, P, F> PairSum<T, D> for KernelSum<K, I, G, P, F>
where
    T: Real,
    K: Fn(usize) -> Option<R> + Sync,
    I: Fn(usize) -> A + Sync,
    G: Fn(T) -> T + Sync,
    P: Fn(&mut A, usize, usize, &SVector<T, D>, T, T) + Sync,
    F: Fn(usize, A) -> R + Sync,
{
    closure_rows!();
    const WITHIN_SUPPORT: bool = true;
    #[inline(always)]
    fn pair(&self, acc: &mut A, i: usize, j: usize, rij: &SVector<T, D>, r: T) {
        (self.pair)(acc, i, j, rij, r, (self.kernel)(r))
    }
    #[inline(always)]
    fn kernel(&self, r: T) -> T {
        (self.kernel)(r)
    }
    #[inline(always)]
    fn pair_with(&self, acc: &mut A, i: usize, j: usize, rij: &SVector<T, D>, r: T, k: T) {
        (self.pair)(acc, i, j, rij, r, k)
    }
}

/// Writes `row(i)` for every particle of `out` in parallel blocks; refused with the first
/// particle whose row is not finite, whatever the order the blocks ran in.
pub(super) fn fill_rows<O: Rows>(
    par: Par,
    out: O,
    row: impl Fn(usize) -> O::Row + Sync + Send,
) -> Result<(), Error> {
    let bad = AtomicUsize::new(usize::MAX);
    for_blocks(par, out, |start, mut block: O| {
        for k in 0..block.len() {
            let r = row(start + k);
            if !O::finite(&r) {
                bad.fetch_min(start + k, Ordering::Relaxed);
            }
            block.set(k, r);
        }
    });
    match bad.into_inner() {
        usize::MAX => Ok(()),
        index => Err(Error::NonFinite {
            quantity: Quantity::Output,
            index,
        }),
    }
}

impl<F: Filter, const D: usize, const N: usize, T: Real> Sph<F, D, N, T> {
    /// Runs the operator `op` for every particle: checks that `out` has one row per particle
    /// of `x` and that `nb` was built for these particles at a radius that covers the support,
    /// then sums each particle's neighbours in the structure's fixed order, in parallel blocks
    /// when `par` asks for it (bit-identical to [`Par::Seq`]).
    ///
    /// The caller checks the operator's own inputs before; `op` may index them with any
    /// neighbour index of `nb`.
    ///
    /// Every row is checked as it is written: if a number in it is not finite (a non-finite or
    /// zero input where the operator divides, or finite inputs so large that a sum
    /// overflows), the call returns [`Error::NonFinite`] naming [`Quantity::Output`] and the
    /// first such particle. The buffers are then written but must not be used.
    pub fn gather<Nb, O, P>(
        &self,
        par: Par,
        nb: &Nb,
        x: &[SVector<T, D>],
        op: &P,
        out: O,
    ) -> Result<(), Error>
    where
        Nb: Neighbours<T, D>,
        O: Rows,
        P: PairSum<T, D, Row = O::Row>,
    {
        out.check(x.len())?;
        self.check_neighbours(nb, x)?;
        fill_rows(par, out, |i| self.row(nb, x, op, i))
    }

    /// The operator with accumulator `init(i)`, pair term `pair(acc, i, j, r_ij, |r_ij|)` and
    /// output `finish(i, acc)`, for every particle; the pair term must vanish from the support
    /// on, as a kernel-weighted one does ([`PairSum::WITHIN_SUPPORT`]).
    #[inline(always)]
    pub(crate) fn sum<A, R, I, P, Fin>(
        &self,
        init: I,
        pair: P,
        finish: Fin,
    ) -> impl PairSum<T, D, Acc = A, Row = R>
    where
        I: Fn(usize) -> A + Sync,
        P: Fn(&mut A, usize, usize, &SVector<T, D>, T) + Sync,
        Fin: Fn(usize, A) -> R + Sync,
    {
        self.sum_skipping(|_| None, init, pair, finish)
    }

    /// [`Sph::sum`] with the pair term's radial factor `kernel(r)` passed to it as `k`, so
    /// that a Verlet list's batched visit can evaluate the kernel over a batch of candidates
    /// ([`KernelSum`]).
    #[inline(always)]
    pub(crate) fn sum_kernel<A, R, I, G, P, Fin>(
        &self,
        init: I,
        kernel: G,
        pair: P,
        finish: Fin,
    ) -> KernelSum<impl Fn(usize) -> Option<R> + Sync, I, G, P, Fin>
    where
        I: Fn(usize) -> A + Sync,
        G: Fn(T) -> T + Sync,
        P: Fn(&mut A, usize, usize, &SVector<T, D>, T, T) + Sync,
        Fin: Fn(usize, A) -> R + Sync,
    {
        self.sum_kernel_skipping(|_| None, init, kernel, pair, finish)
    }

    /// [`Sph::sum_kernel`] with `skip(i)` as in [`Sph::sum_skipping`].
    #[inline(always)]
    pub(crate) fn sum_kernel_skipping<A, R, K, I, G, P, Fin>(
        &self,
        skip: K,
        init: I,
        kernel: G,
        pair: P,
        finish: Fin,
    ) -> KernelSum<K, I, G, P, Fin>
    where
        K: Fn(usize) -> Option<R> + Sync,
        I: Fn(usize) -> A + Sync,
        G: Fn(T) -> T + Sync,
        P: Fn(&mut A, usize, usize, &SVector<T, D>, T, T) + Sync,
        Fin: Fn(usize, A) -> R + Sync,
    {
        KernelSum {
            skip,
            init,
            kernel,
            pair,
            finish,
        }
    }

    /// [`Sph::sum`] with `skip(i)`: `Some(row)` writes `row` for particle i without visiting
    /// its neighbours (see [`PairSum::skip`]). For a pair term that does not vanish beyond the
    /// support, [`Sum::every_pair`].
    #[inline(always)]
    pub(crate) fn sum_skipping<A, R, K, I, P, Fin>(
        &self,
        skip: K,
        init: I,
        pair: P,
        finish: Fin,
    ) -> Sum<K, I, P, Fin>
    where
        K: Fn(usize) -> Option<R> + Sync,
        I: Fn(usize) -> A + Sync,
        P: Fn(&mut A, usize, usize, &SVector<T, D>, T) + Sync,
        Fin: Fn(usize, A) -> R + Sync,
    {
        Sum {
            skip,
            init,
            pair,
            finish,
        }
    }

    /// Every closed form a kernel-weighted sum reads (w, φ_N, their derivatives) ends at the
    /// filter's support, which the cut of [`PairSum::WITHIN_SUPPORT`] therefore is.
    const CUT_IS_THE_SUPPORT: () = {
        let forms = [Adf::<F, D, 0>::TABLE, Adf::<F, D, N>::TABLE];
        let mut k = 0;
        while k < forms.len() {
            let f = &forms[k];
            assert!(
                f.value.support() == F::SUPPORT
                    && f.deriv.support() == F::SUPPORT
                    && f.deriv_over_q.support() == F::SUPPORT,
                "a kernel's closed form does not end at the filter's support"
            );
            k += 1;
        }
    };

    /// The output of `op` for particle `i` (unchecked: `i` and `nb` as in [`Sph::gather`]).
    #[inline(always)]
    pub(crate) fn row<Nb, P>(&self, nb: &Nb, x: &[SVector<T, D>], op: &P, i: usize) -> P::Row
    where
        Nb: Neighbours<T, D>,
        P: PairSum<T, D>,
    {
        if let Some(row) = op.skip(i) {
            return row;
        }
        let mut acc = op.init(i);
        // Cannot be refused: the gather checked `nb` against `x` and `i` is one of its particles.
        let visited = if P::WITHIN_SUPPORT {
            let () = Self::CUT_IS_THE_SUPPORT;
            // The kernels' own test, on the same q = r/h (`Sph::w`): zero from `end` on.
            let (inv_h, end) = (self.inv_h, T::of(F::SUPPORT));
            let kernel = |r| op.kernel(r);
            nb.for_each_within(x, i, inv_h, end, kernel, |j, rij, r, k| {
                op.pair_with(&mut acc, i, j, &rij, r, k)
            })
        } else {
            nb.for_each(x, i, |j, rij, r| op.pair(&mut acc, i, j, &rij, r))
        };
        debug_assert!(visited.is_ok());
        op.finish(i, acc)
    }
}
