//! Two vessels without gravity, viscosity or diffusion, for `docs/dam_break.md`'s energy
//! budget: a free drop (a free surface and no walls) and a closed box (free-slip walls and no
//! free surface). With nothing to dissipate or feed it, K + Σ m e(ρ) is what the semi-discrete
//! equations conserve, so each vessel isolates one of the dam break's two boundaries.

#![allow(dead_code)]

use nalgebra::SVector;
use sphi::model::{
    Diffusion, Eos, Integrator, LaplacianViscosity, Model, ModelParticles, NoShifting, Params,
    Scheme, Tag, Terms, ThermalDiffusion, UniformBody, Walls,
};
use sphi::particles::Domain;
use sphi::scene::wall_layers;
use sphi::{Error, Filter, FitForm, Par};
use std::f64::consts::PI;

/// Which boundary the fluid has.
#[derive(Clone, Copy, Debug)]
pub enum Vessel {
    /// The disc of radius 1 with u = (x, −y): it stretches into an ellipse (Monaghan's
    /// elliptic drop), a free surface all round.
    Drop,
    /// The square [−1, 1]² filled, u = (sin πX cos πY, −cos πX sin πY) with X, Y = (x + 1)/2,
    /// y likewise: no flow through the free-slip walls that close it.
    Box,
}

/// The energy change of a vessel's run.
pub struct Budget {
    /// The time reached.
    pub t: f64,
    /// (K + Σ m e(ρ) − its start) / K(0).
    pub change: f64,
    /// Σ m e(ρ) / K(0) at the end: the kinetic energy the run has turned into compression.
    pub internal: f64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<Error>,
}

/// The fluid (and, in the box, its wall layers) on a lattice of `nx` across, ρ₀ = 1000.
pub fn particles(
    vessel: Vessel,
    nx: usize,
    layers: usize,
) -> Result<ModelParticles<f64, 2>, Error> {
    let (dx, rho0) = (2.0 / nx as f64, 1000.0);
    let (n, k) = (nx as i64, layers as i64);
    let mut p = ModelParticles::<f64, 2>::default();
    let wall = Tag {
        wall: true,
        slip: true,
        ..Tag::default()
    };
    for i in -k..n + k {
        for j in -k..n + k {
            let x = SVector::from([-1.0 + (i as f64 + 0.5) * dx, -1.0 + (j as f64 + 0.5) * dx]);
            let inside = (0..n).contains(&i) && (0..n).contains(&j);
            let m = rho0 * dx * dx;
            match vessel {
                Vessel::Drop if inside && x.norm_squared() < 1.0 => {
                    p.push(x, SVector::from([x.x, -x.y]), m, rho0, 0.0)?;
                }
                Vessel::Box if inside => {
                    let (a, b) = (PI * (x.x + 1.0) / 2.0, PI * (x.y + 1.0) / 2.0);
                    let u = SVector::from([a.sin() * b.cos(), -a.cos() * b.sin()]);
                    p.push(x, u, m, rho0, 0.0)?;
                }
                Vessel::Box => {
                    p.push_with(x, SVector::zeros(), m, rho0, 0.0, wall)?;
                }
                Vessel::Drop => {}
            }
        }
    }
    Ok(p)
}

/// Runs `vessel` at `nx` across to `t_end` with the walls `walls` at the CFL number `cfl` (c₀ =
/// 10 U; textbook SPH with the midpoint rule, SPH-i with the symplectic integrator and the
/// difference FIT).
#[allow(clippy::too_many_arguments)]
pub fn run<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    vessel: Vessel,
    walls: Walls,
    textbook: bool,
    hdx: f64,
    nx: usize,
    t_end: f64,
    cfl: f64,
    par: Par,
) -> Result<Budget, Error> {
    let eos = Eos::new(1000.0, 10.0, 0.0)?;
    let layers = match vessel {
        Vessel::Drop => 0,
        Vessel::Box => wall_layers(hdx * F::SUPPORT)?,
    };
    let mut p = particles(vessel, nx, layers)?;
    let h = hdx * 2.0 / nx as f64;
    let physics = Terms::new(
        LaplacianViscosity { mu: 0.0 },
        ThermalDiffusion::from_delta(0.0, h, eos.c0, 1.4),
        UniformBody {
            b: SVector::zeros(),
        },
        NoShifting,
    );
    let (fit_form, integrator) = if textbook {
        (FitForm::Direct, Integrator::Midpoint)
    } else {
        (FitForm::Difference, Integrator::Symplectic)
    };
    let params = Params {
        cfl,
        textbook,
        fit_form,
        integrator,
        walls,
        ..Params::default()
    };
    let domain = Domain::new([-4.0; 2], [4.0; 2], [false; 2])?;
    let mut model = Model::<F, 2, N, f64, _, S>::new(h, eos, physics, params, domain, par)?;
    model.start_walls(&mut p)?;
    // K and Σ m e(ρ), the dynamic walls' e(ρ) included.
    let energies = |model: &Model<F, 2, N, f64, _, S>, p: &ModelParticles<f64, 2>| {
        model
            .diagnostics(p)
            .map(|d| (d.kinetic_energy, d.internal_energy))
    };
    let (k0, e0) = energies(&model, &p)?;
    let mut stopped = None;
    while model.time() < t_end * (1.0 - 1e-12) {
        let stepped = model
            .dt(&p)
            .and_then(|dt| model.step(&mut p, dt.min(t_end - model.time())));
        if let Err(e) = stepped {
            stopped = Some(e);
            break;
        }
    }
    let (k, e) = energies(&model, &p)?;
    Ok(Budget {
        t: model.time(),
        change: (k + e - k0 - e0) / k0,
        internal: e / k0,
        stopped,
    })
}
