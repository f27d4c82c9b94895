//! The drivers' steps on the ranks: [`Ranks`] is `sph2d`'s and `sph3d`'s [`Backend`] over a
//! [`Rank`], so that `sph2d-mpi` and `sph3d-mpi` run the drivers' own loops, outputs and
//! summaries, written by rank 0 from the gathered set.

use crate::{Failure, Rank};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sphi::model::{
    AtWalls, Diagnostics, Eos, Lambda42, Lattice, M4, M4Prime, ModelParticles, NodeDensity, Stepper,
};
use sphi_drivers::backend::{Backend, Remeshing};
use sphi_drivers::sph2d::cli::{RemeshDensityName, RemeshKernelName, RemeshWallsName};

/// A driver's steps on the ranks of `world`.
pub struct Ranks<'w, const D: usize> {
    world: &'w SimpleCommunicator,
    rank: Option<Rank<'w, D>>,
}

impl<'w, const D: usize> Ranks<'w, D> {
    /// The backend over every rank of `world`.
    pub fn new(world: &'w SimpleCommunicator) -> Self {
        Ranks { world, rank: None }
    }

    /// The rank, once the run has started.
    pub fn rank(&self) -> Option<&Rank<'w, D>> {
        self.rank.as_ref()
    }

    fn rank_mut(&mut self) -> Result<&mut Rank<'w, D>, String> {
        self.rank
            .as_mut()
            .ok_or_else(|| "the run has not started".to_string())
    }
}

/// Why the decomposition cannot carry the remeshing `how` (`None`: it can): the Shepard density
/// and the bounded kernel take a sum over the whole lattice. The drivers refuse these before
/// the run.
pub fn unsupported(how: Remeshing) -> Option<&'static str> {
    match (how.density, how.kernel) {
        (RemeshDensityName::Shepard, _) => {
            Some("--remesh-density shepard (its mass offset is a sum over the whole lattice)")
        }
        (_, RemeshKernelName::Lambda42Bounded) => Some(
            "--remesh-kernel lambda42-bounded (its energy bound is a sum over the whole lattice)",
        ),
        _ => None,
    }
}

/// The message the serial driver would print for the same failure: a model error's own text.
fn text(f: Failure) -> String {
    match f {
        Failure::Model { error, .. } => error.to_string(),
        f => f.to_string(),
    }
}

impl<const D: usize> Backend<D> for Ranks<'_, D> {
    fn start(
        &mut self,
        model: &dyn Stepper<f64, D>,
        particles: ModelParticles<f64, D>,
    ) -> Result<(), String> {
        self.rank = Some(Rank::new(self.world, model, &particles).map_err(text)?);
        Ok(())
    }
    fn dt(&mut self, model: &dyn Stepper<f64, D>) -> Result<f64, String> {
        self.rank_mut()?.dt(model).map_err(text)
    }
    fn step(&mut self, model: &mut dyn Stepper<f64, D>, dt: f64) -> Result<(), String> {
        self.rank_mut()?.step(model, dt).map_err(text)
    }
    fn remesh(
        &mut self,
        how: Remeshing,
        model: &dyn Stepper<f64, D>,
        lattice: &Lattice<f64, D>,
    ) -> Result<(), String> {
        if let Some(why) = unsupported(how) {
            return Err(text(Failure::Unsupported { what: why }));
        }
        let eos: Eos<f64> = model.eos();
        let density = match how.density {
            RemeshDensityName::Pressure => NodeDensity::Pressure(eos),
            _ => NodeDensity::Mass,
        };
        let walls = match how.walls {
            RemeshWallsName::Mirror => AtWalls::Mirror,
            RemeshWallsName::Renormalise => AtWalls::Renormalise,
        };
        let rank = self.rank_mut()?;
        match how.kernel {
            RemeshKernelName::M4prime => rank.remesh::<M4Prime>(lattice, density, walls),
            RemeshKernelName::M4 => rank.remesh::<M4>(lattice, density, walls),
            _ => rank.remesh::<Lambda42>(lattice, density, walls),
        }
        .map_err(text)
    }
    fn diagnostics(&mut self, model: &dyn Stepper<f64, D>) -> Result<Diagnostics<f64, D>, String> {
        self.rank_mut()?.diagnostics(model).map_err(text)
    }
    fn whole(&mut self) -> Option<ModelParticles<f64, D>> {
        self.rank.as_ref()?.gather()
    }
    fn agree(&mut self, decision: bool) -> bool {
        let mut d = u8::from(decision);
        self.world.process_at_rank(0).broadcast_into(&mut d);
        d != 0
    }
    fn writes(&self) -> bool {
        self.world.rank() == 0
    }
}
