//! Where a run's steps happen: in this process ([`Serial`], what `sph2d` and `sph3d` do), or on
//! the ranks of a domain decomposition (`sphi-mpi`'s `sph2d-mpi` and `sph3d-mpi`), behind one
//! object-safe trait, so that each driver's run loop and outputs are the same code for both.

use crate::sph2d::cli::{RemeshDensityName, RemeshKernelName, RemeshWallsName};
use sphi::model::{
    AtWalls, Diagnostics, Eos, Lambda42, Lattice, M4, M4Prime, ModelParticles, NodeDensity,
    Stepper, remesh_at_walls, remesh_bounded,
};

/// The remeshing a driver's command line names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Remeshing {
    /// The kernel.
    pub kernel: RemeshKernelName,
    /// The nodes' density.
    pub density: RemeshDensityName,
    /// The treatment next to walls.
    pub walls: RemeshWallsName,
}

impl Remeshing {
    /// The nodes' density as named; `eos` is the model's, for the density from the pressure.
    pub fn density(self, eos: Eos<f64>) -> NodeDensity<f64> {
        match self.density {
            RemeshDensityName::Mass => NodeDensity::Mass,
            RemeshDensityName::Pressure => NodeDensity::Pressure(eos),
            RemeshDensityName::Shepard => NodeDensity::Shepard(eos),
        }
    }

    /// The wall treatment as named.
    pub fn walls(self) -> AtWalls {
        match self.walls {
            RemeshWallsName::Mirror => AtWalls::Mirror,
            RemeshWallsName::Renormalise => AtWalls::Renormalise,
        }
    }

    /// Remeshes `p` onto `lattice` as named; `eos` is the model's.
    pub fn apply<const D: usize>(
        self,
        eos: Eos<f64>,
        p: &mut ModelParticles<f64, D>,
        lattice: &Lattice<f64, D>,
    ) -> Result<(), sphi::Error> {
        let (density, walls) = (self.density(eos), self.walls());
        match self.kernel {
            RemeshKernelName::Lambda42 => {
                remesh_at_walls::<Lambda42, f64, D>(p, lattice, density, walls)
            }
            RemeshKernelName::M4prime => {
                remesh_at_walls::<M4Prime, f64, D>(p, lattice, density, walls)
            }
            RemeshKernelName::M4 => remesh_at_walls::<M4, f64, D>(p, lattice, density, walls),
            RemeshKernelName::Lambda42Bounded => {
                remesh_bounded::<Lambda42, M4, f64, D>(p, lattice, density, walls).map(|_| ())
            }
        }
    }
}

/// The steps of a run and the state they advance. Every process of a run calls every method at
/// the same points, in the same order: a distributed backend's methods are collectives.
pub trait Backend<const D: usize> {
    /// Takes the run's initial particles (the whole set, on every process).
    fn start(
        &mut self,
        model: &dyn Stepper<f64, D>,
        particles: ModelParticles<f64, D>,
    ) -> Result<(), String>;
    /// The stable time step of the whole set ([`Stepper::dt`]).
    fn dt(&mut self, model: &dyn Stepper<f64, D>) -> Result<f64, String>;
    /// One step of the whole set ([`Stepper::step`]); the message is the model's error's.
    fn step(&mut self, model: &mut dyn Stepper<f64, D>, dt: f64) -> Result<(), String>;
    /// The remeshing `how`.
    fn remesh(
        &mut self,
        how: Remeshing,
        model: &dyn Stepper<f64, D>,
        lattice: &Lattice<f64, D>,
    ) -> Result<(), String>;
    /// [`Stepper::diagnostics`] of the whole set, on every process.
    fn diagnostics(&mut self, model: &dyn Stepper<f64, D>) -> Result<Diagnostics<f64, D>, String>;
    /// The whole set, in the serial order, on the process that writes the outputs (`None` on
    /// the others).
    fn whole(&mut self) -> Option<ModelParticles<f64, D>>;
    /// The writing process's `decision`, on every process (whether to go on).
    fn agree(&mut self, decision: bool) -> bool;
    /// Whether this process writes the outputs and the summary.
    fn writes(&self) -> bool;
}

/// The run in this process: the particles and [`Stepper::step`].
pub struct Serial<const D: usize> {
    particles: ModelParticles<f64, D>,
}

impl<const D: usize> Default for Serial<D> {
    fn default() -> Self {
        Serial {
            particles: ModelParticles::default(),
        }
    }
}

impl<const D: usize> Backend<D> for Serial<D> {
    fn start(
        &mut self,
        _: &dyn Stepper<f64, D>,
        particles: ModelParticles<f64, D>,
    ) -> Result<(), String> {
        self.particles = particles;
        Ok(())
    }
    fn dt(&mut self, model: &dyn Stepper<f64, D>) -> Result<f64, String> {
        model.dt(&self.particles).map_err(|e| e.to_string())
    }
    fn step(&mut self, model: &mut dyn Stepper<f64, D>, dt: f64) -> Result<(), String> {
        model
            .step(&mut self.particles, dt)
            .map_err(|e| e.to_string())
    }
    fn remesh(
        &mut self,
        how: Remeshing,
        model: &dyn Stepper<f64, D>,
        lattice: &Lattice<f64, D>,
    ) -> Result<(), String> {
        how.apply(model.eos(), &mut self.particles, lattice)
            .map_err(|e| e.to_string())
    }
    fn diagnostics(&mut self, model: &dyn Stepper<f64, D>) -> Result<Diagnostics<f64, D>, String> {
        model
            .diagnostics(&self.particles)
            .map_err(|e| e.to_string())
    }
    fn whole(&mut self) -> Option<ModelParticles<f64, D>> {
        Some(self.particles.clone())
    }
    fn agree(&mut self, decision: bool) -> bool {
        decision
    }
    fn writes(&self) -> bool {
        true
    }
}
