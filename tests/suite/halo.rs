//! The seam of a domain decomposition (`Model::step_with`, `model::halo`) and the remeshing of a
//! part of the lattice (`remesh_nodes`): what a rank relies on, checked without MPI (the
//! `sphi-mpi` crate's tests run the ranks). A halo that holds no ghosts must leave the step
//! exactly the serial one, at the documented number of exchanges; what an exchange cannot
//! carry is refused with the particles untouched; the lattice remeshed in parts is the whole
//! remeshing, node for node and bit for bit.

use sphi::model::halo::Column;
use sphi::model::{
    Adjoint, Halo, Integrator, Lambda42, LaplacianViscosity, Lattice, Model, ModelParticles,
    NoBodyForce, NoDiffusion, NoShifting, NodeDensity, Params, Terms, Viscosity, Viscous,
    remesh_nodes, remesh_with,
};
use sphi::scene::TaylorGreen;
use sphi::{Error, Par, Rational};

/// A rank alone: distributed, no ghosts; counts the exchanges and the numbers per particle
/// each carries.
#[derive(Default)]
struct Alone {
    widths: Vec<usize>,
}

impl Halo<f64, 2> for Alone {
    fn distributed(&self) -> bool {
        true
    }
    fn is_ghost(&self, _: usize) -> bool {
        false
    }
    fn exchange(&mut self, columns: &mut [Column<'_, f64, 2>]) -> Result<(), Error> {
        self.widths.push(columns.iter().map(Column::width).sum());
        Ok(())
    }
}

type G9 = Rational<9>;

fn model(integrator: Integrator, reuse: bool) -> Model<G9, 2, 1, f64, Viscous<f64>, Adjoint> {
    let tg = TaylorGreen::default();
    let params = Params {
        integrator,
        reuse_neighbours: reuse,
        ..Params::default()
    };
    let physics = Terms::new(
        LaplacianViscosity::with_mu(0.01),
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    Model::new(3.0 / 16.0, tg.eos(), physics, params, tg.domain(), Par::Seq).unwrap()
}

fn bits(p: &ModelParticles<f64, 2>) -> Vec<u64> {
    (0..p.len())
        .flat_map(|i| {
            let (x, u) = (p.x()[i], p.u()[i]);
            [x.x, x.y, u.x, u.y, p.rho()[i], p.p()[i]]
        })
        .map(f64::to_bits)
        .collect()
}

#[test]
fn a_halo_without_ghosts_leaves_the_step_serial_at_the_documented_exchanges() {
    // Symplectic (the driver's default): walls and FIT per evaluation, Q in the two full
    // evaluations, the state after each of the three updates: 3 + 3 + 2 + 1 + 1 + 1 = 11.
    // Midpoint: two full evaluations and two updates: 8.
    for (integrator, expected) in [(Integrator::Symplectic, 11), (Integrator::Midpoint, 8)] {
        let (mut serial, mut ranked) = (model(integrator, false), model(integrator, false));
        let tg = TaylorGreen::default();
        let (mut a, mut b) = (tg.particles(16).unwrap(), tg.particles(16).unwrap());
        let mut halo = Alone::default();
        for _ in 0..3 {
            let dt = serial.dt(&a).unwrap();
            serial.step(&mut a, dt).unwrap();
            ranked.step_with(&mut b, dt, &mut halo).unwrap();
            assert_eq!(bits(&a), bits(&b));
        }
        assert_eq!(halo.widths.len(), 3 * expected, "{integrator:?}");
        // The first exchange of a step: the walls' p, ρ, u and their two velocities (1 + 1 + 3 × 2).
        assert_eq!(halo.widths[0], 8);
        // The FIT's ρ̃, p̃, ũ.
        assert_eq!(halo.widths[1], 4);
    }
}

#[test]
fn a_distributed_step_refuses_reused_neighbour_lists_and_leaves_the_particles() {
    let mut m = model(Integrator::Symplectic, true);
    let mut p = TaylorGreen::default().particles(16).unwrap();
    let before = bits(&p);
    let dt = m.dt(&p).unwrap();
    let e = m.step_with(&mut p, dt, &mut Alone::default()).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "halo", .. }),
        "{e}"
    );
    assert_eq!(bits(&p), before);
    assert_eq!(m.steps(), 0);
}

#[test]
fn the_lattice_remeshed_in_parts_is_the_whole_remeshing_to_the_bit() {
    let tg = TaylorGreen::default();
    let mut m = model(Integrator::Symplectic, false);
    let mut p = tg.particles(16).unwrap();
    for _ in 0..3 {
        let dt = m.dt(&p).unwrap();
        m.step(&mut p, dt).unwrap();
    }
    let lattice = Lattice::new(tg.domain(), 1.0 / 16.0).unwrap();
    let mut whole = p.clone();
    remesh_with::<Lambda42, f64, 2>(&mut whole, &lattice, NodeDensity::Mass).unwrap();
    // Three parts, not row-aligned: each node's sums do not depend on the others'.
    let cuts = [0, 37, 130, lattice.len()];
    let mut parts = Vec::new();
    for w in cuts.windows(2) {
        let mut q = p.clone();
        remesh_nodes::<Lambda42, f64, 2>(
            &mut q,
            &lattice,
            w[0]..w[1],
            NodeDensity::Mass,
            Default::default(),
        )
        .unwrap();
        assert_eq!(q.len(), w[1] - w[0]);
        parts.extend(bits(&q));
    }
    assert_eq!(parts, bits(&whole));
    // A part with the Shepard density (its mass offset is a sum over the whole lattice), and
    // a range beyond the lattice: refused, the particles as they were.
    let eos = tg.eos();
    let before = bits(&p);
    for (range, density) in [
        (0..100, NodeDensity::Shepard(eos)),
        (0..lattice.len() + 1, NodeDensity::Mass),
    ] {
        let e =
            remesh_nodes::<Lambda42, f64, 2>(&mut p, &lattice, range, density, Default::default())
                .unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { name: "nodes", .. }),
            "{e}"
        );
        assert_eq!(bits(&p), before);
    }
}
