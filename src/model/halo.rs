//! The seam a domain decomposition plugs into: [`Model::step_with`] runs a step on a rank's
//! particles, its own and copies of its neighbours' (ghosts), and hands every column that a
//! later neighbour pass reads to a [`Halo`], which overwrites the ghosts' entries with their
//! owners' values. The core moves no data between processes itself (it stays `no_std`); the
//! `sphi-mpi` crate implements the trait over MPI, and [`NoHalo`] is the serial step.
//!
//! A ghost's row of the step's Verlet list holds only the ghost itself, so the passes skip it
//! (what they write there is overwritten by the next exchange): a rank computes its own
//! particles, and they see exactly the neighbours, values and summation order of the serial
//! step, provided the ghosts cover one cell of the model's cell list beyond the rank's own
//! cells and the local set is in the serial order restricted to it (`sphi-mpi`'s docs say how
//! it arranges both).
//!
//! [`Model::step_with`]: crate::model::Model::step_with

use crate::error::Error;
use crate::math::real::Real;
use nalgebra::{SMatrix, SVector};

/// One per-particle column of a step, as the halo exchange sees it.
pub enum Column<'a, T, const D: usize> {
    /// One number per particle.
    Scalar(&'a mut [T]),
    /// A vector per particle.
    Vector(&'a mut [SVector<T, D>]),
    /// A D × D matrix per particle.
    Matrix(&'a mut [SMatrix<T, D, D>]),
}

impl<T, const D: usize> Column<'_, T, D> {
    /// Numbers per particle.
    pub fn width(&self) -> usize {
        match self {
            Column::Scalar(_) => 1,
            Column::Vector(_) => D,
            Column::Matrix(_) => D * D,
        }
    }

    /// Particles in the column.
    pub fn len(&self) -> usize {
        match self {
            Column::Scalar(c) => c.len(),
            Column::Vector(c) => c.len(),
            Column::Matrix(c) => c.len(),
        }
    }

    /// Whether the column holds no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl<T: Real, const D: usize> Column<'_, T, D> {
    /// Number `k` (0 ≤ k < [`Column::width`]) of particle `i`: vectors by component, matrices
    /// column-major (nalgebra's storage order).
    pub fn get(&self, i: usize, k: usize) -> T {
        match self {
            Column::Scalar(c) => c[i],
            Column::Vector(c) => c[i][k],
            Column::Matrix(c) => c[i][k],
        }
    }

    /// Sets number `k` of particle `i` (the order of [`Column::get`]).
    pub fn set(&mut self, i: usize, k: usize, v: T) {
        match self {
            Column::Scalar(c) => c[i] = v,
            Column::Vector(c) => c[i][k] = v,
            Column::Matrix(c) => c[i][k] = v,
        }
    }
}

/// What a step needs from a domain decomposition.
///
/// Every rank calls [`Halo::exchange`] at the same points of a step, in the same order, with
/// the same columns (the calls depend only on the model's type and parameters, never on a
/// rank's particles). If a rank's step fails between two exchanges, its peers are waiting in
/// the next one: an implementation must end that exchange on every rank with an error (the
/// rank that failed takes part through its own bookkeeping after the step), so that no rank
/// hangs and every rank leaves the step.
pub trait Halo<T, const D: usize> {
    /// Whether particles are shared with other ranks at all (`false` for [`NoHalo`]). A
    /// distributed step refuses what the exchange cannot carry: the corrected free-surface
    /// schemes (their per-row corrections are not columns) and [`Params::reuse_neighbours`]
    /// (a rebuild inside a step would reorder the ghosts).
    ///
    /// [`Params::reuse_neighbours`]: crate::model::Params::reuse_neighbours
    fn distributed(&self) -> bool;

    /// Whether local particle `i` is a copy of another rank's (the end-of-step checks skip it).
    fn is_ghost(&self, i: usize) -> bool;

    /// Overwrites the ghosts' entries of every column with their owners' values. An error (a
    /// peer that failed) ends the step with it.
    fn exchange(&mut self, columns: &mut [Column<'_, T, D>]) -> Result<(), Error>;
}

/// The serial step: no ghosts, nothing exchanged.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHalo;

impl<T, const D: usize> Halo<T, D> for NoHalo {
    #[inline]
    fn distributed(&self) -> bool {
        false
    }

    #[inline]
    fn is_ghost(&self, _: usize) -> bool {
        false
    }

    #[inline]
    fn exchange(&mut self, _: &mut [Column<'_, T, D>]) -> Result<(), Error> {
        Ok(())
    }
}
