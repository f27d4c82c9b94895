//! The drivers' steps on the ranks: [`Ranks`] is `sph2d`'s and `sph3d`'s [`Backend`] over a
//! [`Rank`], so that `sph2d-mpi` and `sph3d-mpi` run the drivers' own loops, outputs and
//! summaries, written by rank 0 from the gathered set.

use crate::{Failure, Rank};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sphi::model::{Diagnostics, Lambda42, Lattice, M4, M4Prime, ModelParticles, Stepper};
use sphi_drivers::backend::{Backend, Remeshing};
use sphi_drivers::sph2d::cli::{RemeshDensityName, RemeshKernelName, RemeshWallsName};
use sphi_drivers::{sph2d, sph3d};
use std::path::Path;
use std::process::ExitCode;

/// A serial driver that `main` runs on the ranks: its command line, its checked
/// configuration and its run on a backend.
pub trait Driver<const D: usize>: Sized {
    /// The executable's name in messages.
    const NAME: &'static str;
    /// The command line.
    type Cli: clap::Parser;
    /// The driver's check of the command line.
    fn config(cli: Self::Cli) -> Result<Self, String>;
    /// No progress bar and no estimate (every rank but 0).
    fn quiet(&mut self);
    /// The remeshing the run does, if any.
    fn remeshing(&self) -> Option<Remeshing>;
    /// Where `ranks.csv` goes (`None`: a run that writes nothing).
    fn out(&self) -> Option<&Path>;
    /// The run on `ranks`: its summary line (empty where the driver prints none).
    fn run(&self, ranks: &mut Ranks<'_, D>) -> Result<String, String>;
}

impl Driver<2> for sph2d::Config {
    const NAME: &'static str = "sph2d-mpi";
    type Cli = sph2d::cli::Cli;
    fn config(cli: Self::Cli) -> Result<Self, String> {
        sph2d::cli::config(cli)
    }
    fn quiet(&mut self) {
        self.quiet = true;
    }
    fn remeshing(&self) -> Option<Remeshing> {
        (self.remesh > 0).then_some(Remeshing {
            kernel: self.remesh_kernel,
            density: self.remesh_density,
            walls: self.remesh_walls,
        })
    }
    fn out(&self) -> Option<&Path> {
        (!self.dry_run).then_some(self.out.as_path())
    }
    fn run(&self, ranks: &mut Ranks<'_, 2>) -> Result<String, String> {
        sph2d::run_on(self, ranks).map(|s| s.line)
    }
}

impl Driver<3> for sph3d::Config {
    const NAME: &'static str = "sph3d-mpi";
    type Cli = sph3d::Cli;
    fn config(cli: Self::Cli) -> Result<Self, String> {
        sph3d::config(cli)
    }
    fn quiet(&mut self) {
        self.cli.quiet = true;
    }
    fn remeshing(&self) -> Option<Remeshing> {
        (self.remesh > 0).then_some(Remeshing {
            kernel: self.cli.remesh_kernel,
            density: self.cli.remesh_density,
            // The 3D vortex is periodic: no walls to mirror.
            walls: RemeshWallsName::Renormalise,
        })
    }
    fn out(&self) -> Option<&Path> {
        Some(self.out.as_path())
    }
    fn run(&self, ranks: &mut Ranks<'_, 3>) -> Result<String, String> {
        sph3d::run_on(self, ranks).map(|s| s.line)
    }
}

/// The `main` of a driver on the MPI ranks it is started on: the driver's command line, one
/// progress bar (rank 0's), a remeshing the decomposition cannot carry refused before the run,
/// `ranks.csv` beside the outputs, and the summary line or the refusal printed by rank 0.
pub fn main<C: Driver<D>, const D: usize>() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("{}: MPI did not initialise", C::NAME);
        return ExitCode::FAILURE;
    };
    let world = universe.world();
    let root = world.rank() == 0;
    let parsed = match <C::Cli as clap::Parser>::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if root {
                let _ = e.print();
            }
            return if e.use_stderr() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = C::config(parsed).and_then(|mut cfg| {
        if !root {
            cfg.quiet();
        }
        if let Some(why) = cfg.remeshing().and_then(unsupported) {
            return Err(format!("not supported by the decomposition: {why}"));
        }
        let mut ranks = Ranks::<D>::new(&world);
        let line = cfg.run(&mut ranks)?;
        if let Some(rank) = ranks.rank() {
            let table = rank.gather_stats();
            if let (true, Some(out)) = (root, cfg.out()) {
                crate::write_ranks(&out.join("ranks.csv"), &table)
                    .map_err(|e| format!("ranks.csv: {e}"))?;
            }
        }
        Ok(line)
    });
    match result {
        Ok(line) => {
            if root && !line.is_empty() {
                println!("{line}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            if root {
                eprintln!("{}: {e}", C::NAME);
            }
            ExitCode::FAILURE
        }
    }
}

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
        let (density, walls) = (how.density(model.eos()), how.walls());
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
