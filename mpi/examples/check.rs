//! The decomposition's check program (run by `tests/ranks.rs`): the Taylor–Green vortex, 2D or
//! 3D, with the drivers' SPH-i default (rational-9, n = 1, adjoint, symplectic, h/Δx 3, remeshed
//! with Λ₄,₂ every step), serial (`--serial`, no MPI) or over the ranks it is started on.
//! Prints a line per step (step, time, kinetic energy, every digit) and a hash of every bit of
//! the final state, or the error that stopped the run. `--poison i` gives particle i of the
//! initial set a speed above the model's Mach limit, so that its rank fails at the step's last
//! check; `--poison-pressure i` a pressure of 1e300, so that its neighbours are thrown beyond
//! their cells within the step (its rank and its neighbours' fail there); `--stats` writes
//! every rank's measurements (`ranks.csv`'s columns) to stderr.
//!
//! ```text
//! cargo run --release -p sphi-mpi --example check -- --serial --dim 2 --n 32 --steps 10
//! mpirun -n 3 target/release/examples/check --dim 2 --n 32 --steps 10
//! ```

use sphi::model::{
    Adjoint, AtWalls, BodyForce, Integrator, Lambda42, LaplacianViscosity, Model, ModelParticles,
    NoBodyForce, NoDiffusion, NoShifting, NodeDensity, Params, Stepper, Terms, UniformBody,
    Viscosity, remesh_with,
};
use sphi::scene::{Scene, Setup, TaylorGreen, TaylorGreen3d};
use sphi::{Par, Rational};

type G9 = Rational<9>;

struct Args {
    serial: bool,
    dim: usize,
    n: usize,
    steps: usize,
    poison: Option<usize>,
    pressure: Option<usize>,
    stats: bool,
}

fn args() -> Result<Args, String> {
    let a: Vec<String> = std::env::args().collect();
    let value = |name: &str, default: usize| -> Result<usize, String> {
        match a.iter().position(|x| x == name) {
            Some(k) => a
                .get(k + 1)
                .and_then(|v| v.parse().ok())
                .ok_or(format!("{name} takes a whole number")),
            None => Ok(default),
        }
    };
    let given = |name: &str| -> Result<Option<usize>, String> {
        match a.iter().any(|x| x == name) {
            true => Ok(Some(value(name, 0)?)),
            false => Ok(None),
        }
    };
    let (poison, pressure) = (given("--poison")?, given("--poison-pressure")?);
    Ok(Args {
        serial: a.iter().any(|x| x == "--serial"),
        stats: a.iter().any(|x| x == "--stats"),
        dim: value("--dim", 2)?,
        n: value("--n", 32)?,
        steps: value("--steps", 10)?,
        poison,
        pressure,
    })
}

fn params() -> Params<f64> {
    Params {
        integrator: Integrator::Symplectic,
        ..Params::default()
    }
}

/// FNV-1a over every bit of x, u, ρ, p and m, in order.
fn hash<const D: usize>(p: &ModelParticles<f64, D>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for i in 0..p.len() {
        let scalars = [p.rho()[i], p.p()[i], p.m()[i]];
        for v in p.x()[i].iter().chain(p.u()[i].iter()).chain(scalars.iter()) {
            h ^= v.to_bits();
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn run<const D: usize>(
    a: &Args,
    mut setup: Setup<D>,
    model: &mut dyn Stepper<f64, D>,
) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(i) = a.poison {
        let c0 = model.eos().c0;
        setup.particles.columns_mut().u[i][0] = 0.6 * c0;
    }
    if let Some(i) = a.pressure {
        setup.particles.columns_mut().p[i] = 1e300;
    }
    let line =
        |m: &dyn Stepper<f64, D>, p: &ModelParticles<f64, D>| -> Result<String, sphi::Error> {
            let e = m.diagnostics(p)?.kinetic_energy;
            Ok(format!("{} {:e} {:e}", m.steps(), m.time(), e))
        };
    if a.serial {
        let mut p = setup.particles.clone();
        for _ in 0..a.steps {
            let dt = model.dt(&p)?;
            if let Err(e) = model.step(&mut p, dt) {
                println!("error {e}");
                return Ok(());
            }
            remesh_with::<Lambda42, f64, D>(&mut p, &setup.lattice, NodeDensity::Mass)?;
            println!("{}", line(model, &p)?);
        }
        println!("hash {:016x}", hash(&p));
        return Ok(());
    }
    let universe = mpi::initialize().ok_or("MPI did not start")?;
    let world = universe.world();
    let mut rank = sphi_mpi::Rank::new(&world, model, &setup.particles)?;
    for _ in 0..a.steps {
        let dt = rank.dt(model)?;
        if let Err(e) = rank.step(model, dt) {
            // Every rank has the same failure: rank 0 prints it.
            if rank.gather().is_some() {
                println!("error {}", text(e));
            }
            return Ok(());
        }
        rank.remesh::<Lambda42>(&setup.lattice, NodeDensity::Mass, AtWalls::Renormalise)?;
        if let Some(p) = rank.gather() {
            println!("{}", line(model, &p)?);
        }
    }
    if let Some(p) = rank.gather() {
        println!("hash {:016x}", hash(&p));
    }
    let table = rank.gather_stats();
    if a.stats && !table.is_empty() {
        // To stderr: stdout is compared with the serial run's.
        let path = std::env::temp_dir().join(format!("sphi-check-{}.csv", std::process::id()));
        sphi_mpi::write_ranks(&path, &table)?;
        eprint!("{}", std::fs::read_to_string(&path)?);
        std::fs::remove_file(&path)?;
    }
    Ok(())
}

/// The serial run's text for the same failure.
fn text(f: sphi_mpi::Failure) -> String {
    match f {
        sphi_mpi::Failure::Model { error, .. } => error.to_string(),
        f => f.to_string(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    if a.dim == 3 {
        let setup = TaylorGreen3d::default().setup(a.n)?;
        let physics = Terms::new(
            LaplacianViscosity::with_mu(setup.mu),
            NoDiffusion,
            NoBodyForce,
            NoShifting,
        );
        let h = 3.0 * setup.dx;
        let mut model = Model::<G9, 3, 1, f64, _, Adjoint>::new(
            h,
            setup.eos,
            physics,
            params(),
            setup.domain,
            Par::Seq,
        )?;
        run(&a, setup, &mut model)
    } else {
        let setup = TaylorGreen::default().setup(a.n, 0)?;
        let physics = Terms::new(
            LaplacianViscosity::with_mu(setup.mu),
            NoDiffusion,
            UniformBody::with_acceleration(setup.body),
            NoShifting,
        );
        let h = 3.0 * setup.dx;
        let mut model = Model::<G9, 2, 1, f64, _, Adjoint>::new(
            h,
            setup.eos,
            physics,
            params(),
            setup.domain,
            Par::Seq,
        )?;
        run(&a, setup, &mut model)
    }
}
