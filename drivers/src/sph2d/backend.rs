//! Where a run's steps happen: in this process ([`Serial`], what `sph2d` does), or on the ranks
//! of a domain decomposition (`sphi-mpi`'s `sph2d-mpi`), behind one object-safe trait, so that
//! the run loop and every output are the same code for both.

use super::cli::Config;
use super::report::remesh_named;
use sphi::model::{Lattice, ModelParticles, Stepper};

/// The steps of a run and the state they advance. Every process of a run calls every method at
/// the same points, in the same order: a distributed backend's methods are collectives.
pub trait Backend {
    /// Takes the run's initial particles (the whole set, on every process).
    fn start(
        &mut self,
        model: &dyn Stepper<f64, 2>,
        particles: ModelParticles<f64, 2>,
    ) -> Result<(), String>;
    /// The stable time step of the whole set ([`Stepper::dt`]).
    fn dt(&mut self, model: &dyn Stepper<f64, 2>) -> Result<f64, String>;
    /// One step of the whole set ([`Stepper::step`]); the message is the model's error's.
    fn step(&mut self, model: &mut dyn Stepper<f64, 2>, dt: f64) -> Result<(), String>;
    /// The remeshing the configuration names.
    fn remesh(
        &mut self,
        cfg: &Config,
        model: &dyn Stepper<f64, 2>,
        lattice: &Lattice<f64, 2>,
    ) -> Result<(), String>;
    /// The whole set, in the serial order, on the process that writes the outputs (`None` on
    /// the others).
    fn whole(&mut self) -> Option<ModelParticles<f64, 2>>;
    /// The writing process's `decision`, on every process (whether to go on).
    fn agree(&mut self, decision: bool) -> bool;
    /// Whether this process writes the outputs and the summary.
    fn writes(&self) -> bool;
}

/// The run in this process: the particles and [`Stepper::step`].
#[derive(Default)]
pub struct Serial {
    particles: ModelParticles<f64, 2>,
}

impl Backend for Serial {
    fn start(
        &mut self,
        _: &dyn Stepper<f64, 2>,
        particles: ModelParticles<f64, 2>,
    ) -> Result<(), String> {
        self.particles = particles;
        Ok(())
    }
    fn dt(&mut self, model: &dyn Stepper<f64, 2>) -> Result<f64, String> {
        model.dt(&self.particles).map_err(|e| e.to_string())
    }
    fn step(&mut self, model: &mut dyn Stepper<f64, 2>, dt: f64) -> Result<(), String> {
        model
            .step(&mut self.particles, dt)
            .map_err(|e| e.to_string())
    }
    fn remesh(
        &mut self,
        cfg: &Config,
        model: &dyn Stepper<f64, 2>,
        lattice: &Lattice<f64, 2>,
    ) -> Result<(), String> {
        let (kernel, density, walls) = (cfg.remesh_kernel, cfg.remesh_density, cfg.remesh_walls);
        remesh_named(
            kernel,
            density,
            walls,
            model.eos(),
            &mut self.particles,
            lattice,
        )
        .map_err(|e| e.to_string())
    }
    fn whole(&mut self) -> Option<ModelParticles<f64, 2>> {
        Some(self.particles.clone())
    }
    fn agree(&mut self, decision: bool) -> bool {
        decision
    }
    fn writes(&self) -> bool {
        true
    }
}
