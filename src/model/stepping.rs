//! [`Stepper`]: a model as an object, for code that steps models of any type behind one
//! `&mut dyn Stepper` (a driver's run loop, a domain decomposition, a browser page) and is
//! then compiled once instead of once per filter, order, scheme and physics.

use super::halo::Halo;
use super::stepper::{Diagnostics, Model, TimeStepLimits};
use super::{Eos, ModelParticles, Params, Physics, Scheme};
use crate::error::Error;
use crate::kernel::Filter;
use crate::math::real::Real;
use crate::particles::{DefaultModelStore, Domain, ModelStore};

/// What a run loop needs of a [`Model`], object safe; every model implements it by calling its
/// own methods of the same names (see those for the details).
pub trait Stepper<T: Real, const D: usize, M: ModelStore = DefaultModelStore> {
    /// [`Model::time`].
    fn time(&self) -> T;
    /// [`Model::steps`].
    fn steps(&self) -> usize;
    /// [`Model::params`].
    fn params(&self) -> &Params<T>;
    /// [`Model::eos`].
    fn eos(&self) -> Eos<T>;
    /// [`Model::domain`].
    fn domain(&self) -> &Domain<T, D>;
    /// [`Model::neighbour_radius`].
    fn neighbour_radius(&self) -> T;
    /// Cells per axis of the last step's cell list ([`Model::cells`]).
    fn cell_grid(&self) -> [usize; D];
    /// [`Model::dt`].
    fn dt(&self, particles: &ModelParticles<T, D, M::Particles>) -> Result<T, Error>;
    /// [`Model::worst_time_step_limits`].
    fn worst_time_step_limits(&self) -> TimeStepLimits<T>;
    /// [`Model::diagnostics`].
    fn diagnostics(
        &self,
        particles: &ModelParticles<T, D, M::Particles>,
    ) -> Result<Diagnostics<T, D>, Error>;
    /// [`Model::extrapolate_walls`].
    fn extrapolate_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error>;
    /// [`Model::start_walls`].
    fn start_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error>;
    /// [`Model::step`].
    fn step(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
    ) -> Result<(), Error>;
    /// [`Model::step_with`].
    fn step_with(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error>;
}

impl<F, const D: usize, const N: usize, T, P, S, M> Stepper<T, D, M> for Model<F, D, N, T, P, S, M>
where
    F: Filter,
    T: Real,
    P: Physics<T, D>,
    S: Scheme<T>,
    M: ModelStore,
{
    fn time(&self) -> T {
        Model::time(self)
    }
    fn steps(&self) -> usize {
        Model::steps(self)
    }
    fn params(&self) -> &Params<T> {
        Model::params(self)
    }
    fn eos(&self) -> Eos<T> {
        *Model::eos(self)
    }
    fn domain(&self) -> &Domain<T, D> {
        Model::domain(self)
    }
    fn neighbour_radius(&self) -> T {
        Model::neighbour_radius(self)
    }
    fn cell_grid(&self) -> [usize; D] {
        Model::cells(self).cells()
    }
    fn dt(&self, particles: &ModelParticles<T, D, M::Particles>) -> Result<T, Error> {
        Model::dt(self, particles)
    }
    fn worst_time_step_limits(&self) -> TimeStepLimits<T> {
        Model::worst_time_step_limits(self)
    }
    fn diagnostics(
        &self,
        particles: &ModelParticles<T, D, M::Particles>,
    ) -> Result<Diagnostics<T, D>, Error> {
        Model::diagnostics(self, particles)
    }
    fn extrapolate_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error> {
        Model::extrapolate_walls(self, particles)
    }
    fn start_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error> {
        Model::start_walls(self, particles)
    }
    fn step(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
    ) -> Result<(), Error> {
        Model::step(self, particles, dt)
    }
    fn step_with(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        Model::step_with(self, particles, dt, halo)
    }
}
