//! `sphi-mpi`: the SPH-i model of [`sphi`] decomposed over MPI ranks.
//!
//! The domain is cut into slabs of whole cell rows of the model's cell list along the last axis
//! ([`Slabs`]); each rank steps its own particles and copies of the rows either side (ghosts)
//! through [`sphi::model::Model::step_with`], whose halo ([`MpiHalo`]) overwrites the ghosts'
//! values after every pass that a later pass reads from a neighbour. The particles of a rank
//! are kept in the serial step's order, so that every sum adds the same terms in the same
//! order: a distributed run is the serial run, **bit for bit** ([`Rank`] says why; the tests
//! compare 1, 2 and 3 ranks with the serial model).
//!
//! ```no_run
//! use sphi::model::{
//!     Adjoint, AtWalls, BodyForce, Integrator, Lambda42, LaplacianViscosity, Model, NoDiffusion,
//!     NoShifting, NodeDensity, Params, Terms, UniformBody, Viscosity,
//! };
//! use sphi::scene::{Scene, TaylorGreen};
//!
//! let universe = mpi::initialize().ok_or("MPI did not start")?;
//! let world = universe.world();
//! let setup = TaylorGreen::default().setup(32, 0)?;
//! let physics = Terms::new(
//!     LaplacianViscosity::with_mu(setup.mu),
//!     NoDiffusion,
//!     UniformBody::with_acceleration(setup.body),
//!     NoShifting,
//! );
//! let params = Params { integrator: Integrator::Symplectic, ..Params::default() };
//! let mut model = Model::<sphi::Rational<9>, 2, 1, f64, _, Adjoint>::new(
//!     3.0 * setup.dx, setup.eos, physics, params, setup.domain, sphi::Par::Seq,
//! )?;
//! // Every rank builds the same initial set and keeps its slab of it.
//! let mut rank = sphi_mpi::Rank::new(&world, &model, &setup.particles)?;
//! for _ in 0..10 {
//!     let dt = rank.dt(&model)?;
//!     rank.step(&mut model, dt)?;
//!     rank.remesh::<Lambda42>(&setup.lattice, NodeDensity::Mass, AtWalls::Renormalise)?;
//! }
//! if let Some(all) = rank.gather() {
//!     // Rank 0: the whole set in the serial order.
//!     println!("kinetic energy {}", model.diagnostics(&all)?.kinetic_energy);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Walls and free surfaces are decomposed like the fluid (a wall particle is a ghost like any
//! other, with its tag). Not covered yet: the corrected free-surface schemes and reused
//! neighbour lists (refused by the model under a halo), the Shepard remeshing density and the
//! bounded remeshing kernel (sums over the whole lattice; [`unsupported`]).

mod agree;
mod driver;
mod exchange;
mod rank;
mod slabs;

pub use driver::{Driver, Ranks, main, unsupported};
pub use exchange::MpiHalo;
pub use rank::Rank;
pub use slabs::Slabs;

use std::fmt;

/// Why a distributed call failed: the same value on every rank.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The ranks outnumber the cell rows along the last axis: a slab would be thinner than the
    /// neighbour radius.
    Decomposition {
        /// Ranks asked for.
        ranks: usize,
        /// The most this run's cells allow.
        limit: usize,
        /// Thickness of the thinnest slab the cells allow (as many cell rows as the cell list's
        /// stencil reaches: the neighbour radius or a little more).
        row_width: f64,
    },
    /// Something the decomposition does not carry.
    Unsupported {
        /// What.
        what: &'static str,
    },
    /// The model's error on `rank`, its particle index in the serial order of the whole set.
    Model {
        /// The rank that failed (the lowest particle index among several).
        rank: usize,
        /// Its error.
        error: sphi::Error,
    },
    /// Another rank's failure whose fields do not cross the wire: its text, as that rank shows
    /// it.
    Remote {
        /// The rank.
        rank: usize,
        /// Its message.
        message: String,
    },
    /// A rank's cell list came out with another grid than the whole set's (the grid's size
    /// cap per particle bound on a small share), so its order is not the serial one.
    Grid {
        /// The rank.
        rank: usize,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Decomposition {
                ranks,
                limit,
                row_width,
            } => write!(
                f,
                "{ranks} ranks leave a rank a slab thinner than the neighbour radius: this run's \
                 cells ({row_width} thick) allow at most {limit} ranks"
            ),
            Failure::Unsupported { what } => {
                write!(f, "not supported by the decomposition: {what}")
            }
            Failure::Model { rank, error } => write!(f, "rank {rank}: {error}"),
            // The failing rank's own text (which names it).
            Failure::Remote { message, .. } => f.write_str(message),
            Failure::Grid { rank } => write!(
                f,
                "rank {rank}: its cell list has another grid than the whole set's (too few particles on the rank)"
            ),
        }
    }
}

impl std::error::Error for Failure {}

impl From<sphi::Error> for Failure {
    fn from(error: sphi::Error) -> Self {
        Failure::Model { rank: 0, error }
    }
}

/// Writes `ranks.csv`: per rank its own particles at the end and what it measured
/// ([`Rank::gather_stats`]), the bytes it sent per step, and the share of its step time spent
/// in the exchanges.
pub fn write_ranks(path: &std::path::Path, table: &[(usize, Stats)]) -> std::io::Result<()> {
    let mut out = String::from(
        "rank,particles,ghosts,steps,exchanges_per_step,bytes_sent_per_step,exchange_seconds,step_seconds,exchange_share\n",
    );
    for (r, (own, s)) in table.iter().enumerate() {
        let steps = s.steps.max(1) as f64;
        out += &format!(
            "{r},{own},{},{},{},{},{:e},{:e},{:e}\n",
            s.ghosts,
            s.steps,
            s.exchanges as f64 / steps,
            8.0 * s.numbers_sent as f64 / steps,
            s.exchange_seconds,
            s.step_seconds,
            s.exchange_seconds / s.step_seconds.max(1e-300),
        );
    }
    std::fs::write(path, out)
}

/// What a rank measured.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Steps taken.
    pub steps: usize,
    /// Ghosts held in the last step.
    pub ghosts: usize,
    /// Halo exchanges, all steps.
    pub exchanges: usize,
    /// Numbers (f64) this rank sent in them.
    pub numbers_sent: usize,
    /// Wall time in the exchanges and the migration.
    pub exchange_seconds: f64,
    /// Wall time of the steps, exchanges included.
    pub step_seconds: f64,
}
