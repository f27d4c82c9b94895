//! Remeshing: interpolate the particles back onto a lattice, so that the operators keep seeing
//! the ordered particles on which their order is measured (`docs/accuracy.md`).
//!
//! This is the remeshed-particle idea of vortex methods and of remeshed SPH (Chaniotis,
//! Poulikakos & Koumoutsakos, J. Comput. Phys. 182 (2002) 67–90): every `k` steps the particles'
//! mass, momentum and pressure (as p V) are scattered to the lattice nodes with a tensor-product
//! interpolation kernel and the nodes become the new particles. Because the kernels are
//! partitions of unity, mass and momentum are conserved to round-off. [`remesh_with`] can give
//! the nodes the density of their remeshed pressure instead ([`NodeDensity::Pressure`]), which
//! keeps ρ and p consistent at the price of exact mass conservation, or of their pressure
//! interpolated with volume-normalised weights, the total mass restored
//! ([`NodeDensity::Shepard`]). [`remesh_at_walls`] chooses how the stencil meets a wall
//! ([`AtWalls`]).
//!
//! The kernel sets the order of the remeshing: with particles displaced by d from the nodes, a
//! kernel that reproduces polynomials of degree q interpolates with an error of order
//! d Δx^q f^{(q+1)}, so the error accumulated over a run is O(Δx^q) whatever the remeshing
//! frequency (the number of remeshings grows as the displacement per remeshing shrinks).
//! [`M4Prime`] (q = 2) therefore caps the scheme at second order, [`Lambda42`] (q = 4) at
//! fourth.

// f64 maths through `libm` when there is no `std` (the inherent methods need `std`).
#[cfg(not(feature = "std"))]
use num_traits::Float;

use super::{Eos, ModelParticles, Tag};
use crate::error::Storage;
use crate::error::{Error, Quantity};
use crate::math::real::Real;
use crate::neighbours::{CellList, PointNeighbours};
use crate::particles::{Column, Domain, Particles, Store, layout_count, layout_size};
use core::ops::Range;
use nalgebra::SVector;

/// A one-dimensional interpolation kernel of the lattice spacing, used as a tensor product.
pub trait RemeshKernel: Copy + Default + Send + Sync {
    /// The kernel vanishes from |x| = `SUPPORT` lattice spacings on.
    const SUPPORT: usize;
    /// Degree of the polynomials it reproduces exactly.
    const DEGREE: usize;
    /// Name on command lines.
    const NAME: &'static str;
    /// The weight at x (in lattice spacings).
    fn weight(x: f64) -> f64;
}

/// Monaghan's M4′ (J. Comput. Phys. 60 (1985) 253–261): C¹, interpolating, reproduces
/// quadratics; support 2Δx.
#[derive(Clone, Copy, Debug, Default)]
pub struct M4Prime;

impl RemeshKernel for M4Prime {
    const SUPPORT: usize = 2;
    const DEGREE: usize = 2;
    const NAME: &'static str = "m4prime";
    fn weight(x: f64) -> f64 {
        let x = x.abs();
        if x < 1.0 {
            1.0 - x * x * (2.5 - 1.5 * x)
        } else if x < 2.0 {
            0.5 * (2.0 - x) * (2.0 - x) * (1.0 - x)
        } else {
            0.0
        }
    }
}

/// The cubic B-spline M4 (Monaghan 1985): C², non-negative, reproduces only linear functions
/// and does not interpolate (a particle on a node spreads over its neighbours); support 2Δx.
/// Non-negative weights make the remeshed velocity a mass-weighted mean, so with the
/// mass-conserving remeshing K can only fall (Jensen's inequality): a sink at the lattice scale,
/// at the price of smoothing every field by its second moment Δx²/3 per remeshing.
#[derive(Clone, Copy, Debug, Default)]
pub struct M4;

impl RemeshKernel for M4 {
    const SUPPORT: usize = 2;
    const DEGREE: usize = 1;
    const NAME: &'static str = "m4";
    fn weight(x: f64) -> f64 {
        let x = x.abs();
        if x < 1.0 {
            2.0 / 3.0 - x * x * (1.0 - 0.5 * x)
        } else if x < 2.0 {
            let y = 2.0 - x;
            y * y * y / 6.0
        } else {
            0.0
        }
    }
}

/// Λ₄,₂ of Cottet, Etancelin, Perignon & Picard (ESAIM: M2AN 48 (2014) 1029–1060): C²,
/// interpolating, reproduces polynomials up to degree 4 (the degree-4 moment vanishes by
/// symmetry of the construction); support 3Δx.
#[derive(Clone, Copy, Debug, Default)]
pub struct Lambda42;

impl RemeshKernel for Lambda42 {
    const SUPPORT: usize = 3;
    const DEGREE: usize = 4;
    const NAME: &'static str = "lambda42";
    fn weight(x: f64) -> f64 {
        let x = x.abs();
        // Horner forms of the three pieces.
        if x < 1.0 {
            1.0 + x * x * (-5.0 / 4.0 + x * (-35.0 / 12.0 + x * (21.0 / 4.0 - 25.0 / 12.0 * x)))
        } else if x < 2.0 {
            -4.0 + x
                * (75.0 / 4.0
                    + x * (-245.0 / 8.0 + x * (545.0 / 24.0 + x * (-63.0 / 8.0 + 25.0 / 24.0 * x))))
        } else if x < 3.0 {
            18.0 + x
                * (-153.0 / 4.0
                    + x * (255.0 / 8.0 + x * (-313.0 / 24.0 + x * (21.0 / 8.0 - 5.0 / 24.0 * x))))
        } else {
            0.0
        }
    }
}

/// The lattice of the fluid: `counts[a]` nodes on axis a at lo_a + (k + ½)Δx filling the fluid
/// box [lo, hi], with one spacing Δx on every axis, inside the simulation `domain` (which also
/// holds the walls on the non-periodic axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice<T: Real, const D: usize> {
    domain: Domain<T, D>,
    lo: [T; D],
    spacing: T,
    counts: [usize; D],
}

impl<T: Real, const D: usize> Lattice<T, D> {
    /// The lattice filling the whole of a `domain` periodic on every axis.
    pub fn new(domain: Domain<T, D>, spacing: T) -> Result<Self, Error> {
        Self::in_box(domain, domain.lo(), domain.hi(), spacing)
    }

    /// The lattice filling the fluid box [`lo`, `hi`] of `domain`: on a periodic axis the box
    /// must be the domain's extent; on the others it lies inside. Each extent must be a whole
    /// number of spacings (to 1e-9 relative).
    pub fn in_box(domain: Domain<T, D>, lo: [T; D], hi: [T; D], spacing: T) -> Result<Self, Error> {
        let bad = |requirement| Error::InvalidParameter {
            name: "spacing",
            value: spacing.as_f64(),
            requirement,
        };
        if !(spacing.is_finite() && spacing > T::zero()) {
            return Err(bad("finite and positive"));
        }
        let mut counts = [0; D];
        for a in 0..D {
            let inside = lo[a] >= domain.lo()[a] && hi[a] <= domain.hi()[a] && lo[a] < hi[a];
            let whole =
                !domain.periodic()[a] || (lo[a] == domain.lo()[a] && hi[a] == domain.hi()[a]);
            if !(inside && whole) {
                return Err(Error::InvalidDomain { axis: a });
            }
            let n = ((hi[a] - lo[a]) / spacing).as_f64();
            if (n - n.round()).abs() > 1e-9 * n || n.round() < 1.0 {
                return Err(bad("a whole fraction of every axis of the fluid box"));
            }
            counts[a] = layout_count("spacing", spacing.as_f64(), n.round())?;
        }
        // The node count, checked (`len` multiplies the counts).
        let nodes = counts.iter().try_fold(1usize, |p, &c| p.checked_mul(c));
        layout_size("spacing", spacing.as_f64(), nodes)?;
        Ok(Lattice {
            domain,
            lo,
            spacing,
            counts,
        })
    }

    /// The integer node coordinate on axis `a` nearest below x (may lie outside the lattice).
    fn floor_index(&self, a: usize, x: T) -> i64 {
        ((x - self.lo[a]) / self.spacing - T::of(0.5))
            .floor()
            .as_f64() as i64
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }

    /// Whether the lattice has no node (never, for a valid lattice).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The upper bound of the fluid box on axis `a`.
    fn hi(&self, a: usize) -> T {
        self.lo[a] + T::of(self.counts[a] as f64) * self.spacing
    }

    /// The integer coordinates of node `k` (axis 0 fastest).
    fn index(&self, mut k: usize) -> [usize; D] {
        let mut i = [0; D];
        for a in 0..D {
            i[a] = k % self.counts[a];
            k /= self.counts[a];
        }
        i
    }

    /// Position of node `k` (axis 0 fastest).
    pub fn node(&self, mut k: usize) -> SVector<T, D> {
        let mut x = SVector::<T, D>::zeros();
        for a in 0..D {
            let i = k % self.counts[a];
            k /= self.counts[a];
            x[a] = self.lo[a] + (T::of(i as f64) + T::of(0.5)) * self.spacing;
        }
        x
    }
}

/// What a remeshed node's density is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NodeDensity<T> {
    /// Its remeshed mass over the cell volume: mass and momentum conserved to round-off, but the
    /// node's ρ and its remeshed p are interpolated separately and drift apart under grid-scale
    /// motion (`docs/stability.md`; in 3D the drift grows until a density hole ends the run,
    /// `docs/turbulence.md`).
    Mass,
    /// ρ(p) of its remeshed pressure by this equation of state, and the mass ρ(p) times the cell
    /// volume: ρ and p agree at every node and the remeshing's mass noise is dropped instead of
    /// being fed into p. The velocity is the remeshed one, so total mass and momentum are no
    /// longer exact: they change by what the pressure and the mass disagreed on.
    Pressure(Eos<T>),
    /// The pressure interpolated with weights normalised by the particle volume each node
    /// receives, p_k = Σ W p_j V_j / Σ W V_j (a Shepard interpolation: where the particles'
    /// volumes do not tile the space around a node, Σ W V_j ≠ V, the other two variants put
    /// that into ρ or p), the density ρ(p_k), and the total mass restored by one uniform density
    /// offset, the pressure following it. ρ and p agree at every node, total mass is exact, and
    /// a uniform pressure is reproduced on any particle set. The velocity is the remeshed one,
    /// so total momentum changes by Σ_k (ρ_k V − m_k) u_k, m_k the node's remeshed mass. With
    /// it the lid-driven cavity can be remeshed (`docs/boundaries.md`).
    Shepard(Eos<T>),
}

/// What the remeshing does where a particle's stencil reaches past a non-periodic side of the
/// fluid box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AtWalls {
    /// Renormalise the particle's weights over the nodes inside: mass and momentum exact, the
    /// kernel's order lost in the last `SUPPORT` layers. (In the lid-driven cavity either wall
    /// treatment fails with [`NodeDensity::Mass`] and runs with [`NodeDensity::Shepard`],
    /// `docs/boundaries.md`.)
    #[default]
    Renormalise,
    /// Image nodes (the method of images of remeshed vortex methods): the stencil's nodes past a
    /// wall are folded back onto their mirror images inside, mass and p V evenly (mass exact,
    /// a zero normal gradient at the wall), the velocity oddly about the wall's own velocity
    /// (no-slip: u ↦ 2u_wall − u; free-slip: only the normal component reversed), so that the
    /// kernel keeps its order up to the wall for fields with those symmetries. The wall's
    /// velocity and slip are read from the wall particles beyond that side (`Tag`), which must
    /// agree ([`Error::MixedWall`] otherwise); a side with no wall particles beyond it (a free
    /// surface) is renormalised. At a corner the reflections compose in axis order.
    Mirror,
}

/// Replaces the fluid particles by the lattice nodes, carrying mass, momentum and p V with the
/// kernel `K` (see the [module docs](self)); wall particles are kept as they are.
/// [`remesh_with`] with [`NodeDensity::Mass`].
///
/// Where a particle's stencil reaches past a non-periodic side of the fluid box (next to a
/// wall) its weights are renormalised over the nodes inside, so that mass and momentum are
/// still conserved exactly, at the price of the kernel's order in the last `SUPPORT` layers
/// (the one-sided kernels that would keep it are not implemented). On error the particles are
/// left as they were.
pub fn remesh<K: RemeshKernel, T: Real, const D: usize>(
    particles: &mut ModelParticles<T, D, impl Store>,
    lattice: &Lattice<T, D>,
) -> Result<(), Error> {
    remesh_with::<K, T, D>(particles, lattice, NodeDensity::Mass)
}

/// [`remesh`] with the nodes' density chosen by `density`.
pub fn remesh_with<K: RemeshKernel, T: Real, const D: usize>(
    particles: &mut ModelParticles<T, D, impl Store>,
    lattice: &Lattice<T, D>,
    density: NodeDensity<T>,
) -> Result<(), Error> {
    remesh_at_walls::<K, T, D>(particles, lattice, density, AtWalls::Renormalise)
}

/// A wall the mirror folds the stencil across: its velocity and whether it is free-slip.
#[derive(Clone, Copy, PartialEq)]
struct Face<T: Real, const D: usize> {
    u: SVector<T, D>,
    slip: bool,
}

/// The walls beyond each side (lo, hi) of each axis of the fluid box, from the wall particles'
/// tags; `None` on a periodic axis and on a side with no wall particle beyond it.
fn faces<T: Real, const D: usize, S: Store>(
    particles: &ModelParticles<T, D, S>,
    lattice: &Lattice<T, D>,
) -> Result<[[Option<Face<T, D>>; 2]; D], Error> {
    let mut faces = [[None; 2]; D];
    for (i, (x, t)) in particles.x().iter().zip(particles.extra()).enumerate() {
        if !t.wall {
            continue;
        }
        // Beyond exactly one side: a corner particle belongs to no one face.
        let mut side = None;
        let mut outside = 0;
        for a in 0..D {
            if lattice.domain.periodic()[a] {
                continue;
            }
            if x[a] < lattice.lo[a] {
                (side, outside) = (Some((a, 0)), outside + 1);
            } else if x[a] > lattice.hi(a) {
                (side, outside) = (Some((a, 1)), outside + 1);
            }
        }
        let Some((a, s)) = side.filter(|_| outside == 1) else {
            continue;
        };
        let face = Face {
            u: t.wall_velocity,
            slip: t.slip,
        };
        match faces[a][s] {
            None => faces[a][s] = Some(face),
            Some(f) if f == face => {}
            Some(_) => {
                return Err(Error::MixedWall {
                    axis: a,
                    side: s,
                    index: i,
                });
            }
        }
    }
    Ok(faces)
}

/// [`remesh_with`], with the treatment of the stencil at the walls chosen by `walls`. With
/// [`AtWalls::Renormalise`] it is [`remesh_with`]; at the nodes farther than twice the kernel's
/// support from every wall both give the same values to the bit (but for the global offset of
/// [`NodeDensity::Shepard`]).
pub fn remesh_at_walls<K: RemeshKernel, T: Real, const D: usize>(
    particles: &mut ModelParticles<T, D, impl Store>,
    lattice: &Lattice<T, D>,
    density: NodeDensity<T>,
    walls: AtWalls,
) -> Result<(), Error> {
    remesh_nodes::<K, T, D>(particles, lattice, 0..lattice.len(), density, walls)
}

/// [`remesh_at_walls`] onto the nodes `nodes` of the lattice only (in the lattice's order,
/// axis 0 fastest): what one rank of a domain decomposition does with its own particles and
/// its ghosts, which must cover the kernel's reach around those nodes. Each node gathers the
/// same particles in the same order as in the whole lattice's remeshing, so its values are
/// the same to the bit; a node's index in an error is its index in the lattice. Refused with
/// [`Error::InvalidParameter`] (`"nodes"`) for a range outside the lattice, or a part of it
/// with [`NodeDensity::Shepard`] (whose mass offset is a sum over the whole lattice).
pub fn remesh_nodes<K: RemeshKernel, T: Real, const D: usize>(
    particles: &mut ModelParticles<T, D, impl Store>,
    lattice: &Lattice<T, D>,
    nodes: Range<usize>,
    density: NodeDensity<T>,
    walls: AtWalls,
) -> Result<(), Error> {
    let whole = nodes == (0..lattice.len());
    if nodes.start > nodes.end
        || nodes.end > lattice.len()
        || (!whole && matches!(density, NodeDensity::Shepard(_)))
    {
        return Err(Error::InvalidParameter {
            name: "nodes",
            value: nodes.end as f64,
            requirement: "a range of the lattice's nodes (all of them for the Shepard density)",
        });
    }
    let faces = walls_of(particles, lattice, walls, K::SUPPORT)?;
    let sums = gather::<K, T, D, _>(particles, lattice, &faces, nodes.clone())?;
    let nodes = finish(particles, lattice, density, &sums, nodes.start)?;
    replace(particles, &nodes)
}

/// [`remesh_at_walls`] with the interpolating kernel `K` blended towards the non-negative `P`
/// just enough that the remeshing does not raise the kinetic energy: the nodes get the sums of
/// the per-particle weights (1 − s) W_P + s W_K with the largest s in [0, 1] (found by
/// bisection to round-off) for which the nodes' kinetic energy ½ Σ_k m_k |u_k|² does not exceed
/// the particles' ½ Σ_j m_j |u_j|² (and every node is valid).
/// Returns s (1: the plain `K` remeshing, to the bit).
///
/// Why: with negative lobes (`K` = [`Lambda42`], [`M4Prime`]) a remeshing can feed kinetic
/// energy into an under-resolved field, and the energy-conserving SPH-i operators have nothing
/// to take it out (`docs/turbulence.md`); a non-negative `P` ([`M4`]) can only lower it
/// (Jensen's inequality) but smooths every field. Each particle's blended weights still sum to
/// one, so mass and momentum stay exact; the blend is one number for the whole lattice, so the
/// smoothing acts where `P` and `K` differ, i.e. where the field has lattice-scale content.
///
/// The bound is on the nodes as they come out, with the masses `density` gives them. With
/// [`NodeDensity::Mass`] on a periodic lattice s = 0 always meets it (the node velocity is then
/// a mean with non-negative weights); with the other densities, which move mass between nodes,
/// and across mirrored walls, whose images carry reflected velocities, it may not, and then
/// s = 0 is taken. On error the particles are left as they were.
pub fn remesh_bounded<K: RemeshKernel, P: RemeshKernel, T: Real, const D: usize>(
    particles: &mut ModelParticles<T, D, impl Store>,
    lattice: &Lattice<T, D>,
    density: NodeDensity<T>,
    walls: AtWalls,
) -> Result<T, Error> {
    // One wall scan for both kernels, checked against the wider stencil.
    let faces = walls_of(particles, lattice, walls, K::SUPPORT.max(P::SUPPORT))?;
    let all = 0..lattice.len();
    let by_k = gather::<K, T, D, _>(particles, lattice, &faces, all.clone())?;
    let before = particles
        .m()
        .iter()
        .zip(particles.u())
        .zip(particles.extra())
        .filter(|(_, t)| !t.wall)
        .fold(T::zero(), |e, ((&m, u), _)| e + m * u.dot(u));
    // The nodes from the sums if they carry no more kinetic energy than the particles did.
    let within = |sums: &[Sums<T, D>]| {
        let nodes = finish(particles, lattice, density, sums, 0).ok()?;
        let after = nodes
            .iter()
            .fold(T::zero(), |e, (_, u, m, ..)| e + *m * u.dot(u));
        (after <= before).then_some(nodes)
    };
    if let Some(nodes) = within(&by_k) {
        replace(particles, &nodes)?;
        return Ok(T::one());
    }
    let by_p = gather::<P, T, D, _>(particles, lattice, &faces, all)?;
    let blend = |s: T| {
        let mut out = by_p.clone();
        for (o, k) in out.iter_mut().zip(by_k.iter()) {
            let p = *o;
            *o = Sums {
                m: p.m + s * (k.m - p.m),
                mom: p.mom + (k.mom - p.mom) * s,
                pv: p.pv + s * (k.pv - p.pv),
                vw: p.vw + s * (k.vw - p.vw),
            };
        }
        out
    };
    // Bisection with `lo` within the bound and `hi` not (s = 0 is within wherever Jensen's
    // inequality applies; where it is not, s = 0 is taken).
    let (mut lo, mut hi) = (T::zero(), T::one());
    let mut nodes = within(&blend(lo));
    if nodes.is_some() {
        for _ in 0..60 {
            let mid = T::of(0.5) * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            match within(&blend(mid)) {
                Some(n) => (lo, nodes) = (mid, Some(n)),
                None => hi = mid,
            }
        }
    }
    let nodes = match nodes {
        Some(n) => n,
        None => finish(particles, lattice, density, &blend(lo), 0)?,
    };
    replace(particles, &nodes)?;
    Ok(lo)
}

/// The walls `walls` folds a stencil of `support` spacings across (none when it renormalises),
/// checked against the lattice.
fn walls_of<T: Real, const D: usize, S: Store>(
    particles: &ModelParticles<T, D, S>,
    lattice: &Lattice<T, D>,
    walls: AtWalls,
    support: usize,
) -> Result<[[Option<Face<T, D>>; 2]; D], Error> {
    let faces = match walls {
        AtWalls::Renormalise => [[None; 2]; D],
        AtWalls::Mirror => faces(particles, lattice)?,
    };
    for a in 0..D {
        if faces[a].iter().any(Option::is_some) && lattice.counts[a] < support {
            return Err(Error::InvalidParameter {
                name: "lattice",
                value: lattice.counts[a] as f64,
                requirement: "at least the remeshing kernel's support in nodes across a mirrored axis",
            });
        }
    }
    Ok(faces)
}

/// What a node gathers from the particles: mass, momentum, p V and volume.
#[derive(Clone, Copy)]
struct Sums<T: Real, const D: usize> {
    m: T,
    mom: SVector<T, D>,
    pv: T,
    vw: T,
}

/// The sums of the nodes `nodes` with the kernel `K`, its stencil folded across `faces`.
fn gather<K: RemeshKernel, T: Real, const D: usize, S: Store>(
    particles: &ModelParticles<T, D, S>,
    lattice: &Lattice<T, D>,
    faces: &[[Option<Face<T, D>>; 2]; D],
    nodes: Range<usize>,
) -> Result<S::Col<Sums<T, D>>, Error> {
    let dx = lattice.spacing;
    let inv = dx.recip();
    let support = K::SUPPORT as i64;
    // The per-particle sum of the weights over the nodes that exist: 1 away from walls.
    let mut norm = S::Col::<T>::default();
    for (x, t) in particles.x().iter().zip(particles.extra()) {
        if t.wall {
            put(&mut norm, T::one())?;
            continue;
        }
        let mut s = 1.0;
        for a in 0..D {
            if lattice.domain.periodic()[a] {
                continue;
            }
            let base = lattice.floor_index(a, x[a]);
            let mut sa = 0.0;
            let n = lattice.counts[a] as i64;
            let (lo_in, hi_in) = (faces[a][0].is_some(), faces[a][1].is_some());
            for k in base - support + 1..=base + support {
                if (k >= 0 || lo_in) && (k < n || hi_in) {
                    let node = lattice.lo[a] + (T::of(k as f64) + T::of(0.5)) * dx;
                    sa += K::weight(((x[a] - node) * inv).as_f64());
                }
            }
            s *= sa;
        }
        if !(s > 0.0 && s.is_finite()) {
            return Err(Error::OutsideDomain {
                index: norm.len(),
                axis: 0,
                coordinate: x[0].as_f64(),
            });
        }
        put(&mut norm, T::of(s))?;
    }
    let radius = dx * T::of(K::SUPPORT as f64 * (D as f64).sqrt() + 1e-6);
    // The fluid particles, each with its weights' normalisation (the cell list reorders them).
    let mut fluid = Particles::<T, D, S, T>::default();
    for i in 0..particles.len() {
        if !particles.extra()[i].wall {
            let (m, rho) = (particles.m()[i], particles.rho()[i]);
            fluid.push_with(
                particles.x()[i],
                particles.u()[i],
                m,
                rho,
                particles.p()[i],
                norm[i],
            )?;
        }
    }
    // Cells of edge ≥ K::SUPPORT √D Δx / 2 (two per radius in 3D) > Δx: fewer than the nodes,
    // so the particle store holds them.
    let mut cells = CellList::<T, D, S, S>::default();
    cells.rebuild(&mut fluid, &lattice.domain, radius)?;
    let mut sums = S::Col::<Sums<T, D>>::default();
    for k in nodes {
        let xk = lattice.node(k);
        let (mut m, mut mom, mut pv) = (T::zero(), SVector::<T, D>::zeros(), T::zero());
        let mut vw = T::zero();
        // The node itself, then its images across the mirrored walls within the kernel's reach:
        // each image gathers the particles whose mirror images reach the node.
        let index = lattice.index(k);
        // Per axis: (coordinate, side crossed; 2 for none).
        let mut images = [[(T::zero(), 2usize); 3]; D];
        let mut ways = [1usize; D];
        for a in 0..D {
            images[a][0] = (xk[a], 2);
            let i = index[a] as i64;
            let n = lattice.counts[a] as i64;
            let sides = [
                (0, i < support, lattice.lo[a]),
                (1, i >= n - support, lattice.hi(a)),
            ];
            for (s, near, plane) in sides {
                if near && faces[a][s].is_some() {
                    images[a][ways[a]] = (plane + plane - xk[a], s);
                    ways[a] += 1;
                }
            }
        }
        let combinations: usize = ways.iter().product();
        for c in 0..combinations {
            let (mut xg, mut sign, mut shift) = (xk, [T::one(); D], SVector::<T, D>::zeros());
            let mut rest = c;
            for a in 0..D {
                let (coordinate, s) = images[a][rest % ways[a]];
                rest /= ways[a];
                xg[a] = coordinate;
                // Only a side with a wall has images (s = 2: the node's own coordinate).
                let Some(face) = faces[a].get(s).copied().flatten() else {
                    continue;
                };
                // u ↦ 2u_wall − u (no-slip) or the normal component reversed (free-slip),
                // composed with what the earlier axes made of u: sign∘u + shift.
                if face.slip {
                    sign[a] = -sign[a];
                    shift[a] = -shift[a];
                } else {
                    for b in 0..D {
                        sign[b] = -sign[b];
                        shift[b] = face.u[b] + face.u[b] - shift[b];
                    }
                }
            }
            let (mut mi, mut momi, mut pvi) = (T::zero(), SVector::<T, D>::zeros(), T::zero());
            let mut vwi = T::zero();
            cells.for_each_near(fluid.x(), &xg, |j, r, _| {
                let w = (0..D).fold(1.0, |w, a| w * K::weight((r[a] * inv).as_f64()));
                if w != 0.0 {
                    let w = T::of(w) / fluid.extra()[j];
                    let mj = fluid.m()[j] * w;
                    mi += mj;
                    momi += fluid.u()[j] * mj;
                    pvi += fluid.p()[j] * fluid.vol()[j] * w;
                    vwi += fluid.vol()[j] * w;
                }
            })?;
            if c == 0 {
                (m, mom, pv, vw) = (mi, momi, pvi, vwi);
            } else {
                m += mi;
                for b in 0..D {
                    mom[b] += sign[b] * momi[b] + shift[b] * mi;
                }
                pv += pvi;
                vw += vwi;
            }
        }
        put(&mut sums, Sums { m, mom, pv, vw })?;
    }
    Ok(sums)
}

/// The nodes (position, velocity, mass, density, pressure) from their sums, with the density
/// chosen by `density`; checked.
/// A remeshed node: position, velocity, mass, density, pressure.
type Node<T, const D: usize> = (SVector<T, D>, SVector<T, D>, T, T, T);

/// Appends to a scratch column of the particle store, or names the capacity it lacks.
fn put<E: Copy + Send + Sync>(col: &mut impl Column<E>, e: E) -> Result<(), Error> {
    col.push_in(Storage::Particles, e)
}

fn finish<T: Real, const D: usize, S: Store>(
    particles: &ModelParticles<T, D, S>,
    lattice: &Lattice<T, D>,
    density: NodeDensity<T>,
    sums: &[Sums<T, D>],
    first: usize,
) -> Result<S::Col<Node<T, D>>, Error> {
    let dx = lattice.spacing;
    let cell_volume = (0..D).fold(T::one(), |v, _| v * dx);
    let mut nodes = S::Col::<Node<T, D>>::default();
    for (k, &Sums { m, mom, pv, vw }) in sums.iter().enumerate() {
        let k = first + k;
        let xk = lattice.node(k);
        if !(m.is_finite() && m > T::zero()) {
            return Err(Error::NonPositive {
                quantity: Quantity::Mass,
                index: k,
                value: m.as_f64(),
            });
        }
        if !(vw.is_finite() && vw > T::zero()) {
            return Err(Error::NonPositive {
                quantity: Quantity::Volume,
                index: k,
                value: vw.as_f64(),
            });
        }
        let (mass, rho, p) = match density {
            NodeDensity::Mass => (m, m / cell_volume, pv / cell_volume),
            NodeDensity::Pressure(eos) => {
                let p = pv / cell_volume;
                let rho = eos.density(p);
                (rho * cell_volume, rho, p)
            }
            NodeDensity::Shepard(eos) => {
                let p = pv / vw;
                let rho = eos.density(p);
                (rho * cell_volume, rho, p)
            }
        };
        if !(rho.is_finite() && rho > T::zero()) {
            return Err(Error::NonPositive {
                quantity: Quantity::Density,
                index: k,
                value: rho.as_f64(),
            });
        }
        put(&mut nodes, (xk, mom / m, mass, rho, p))?;
    }
    if let NodeDensity::Shepard(eos) = density {
        // The total mass restored by one uniform density offset (no grid-scale part).
        let before = particles
            .m()
            .iter()
            .zip(particles.extra())
            .filter(|(_, t)| !t.wall)
            .fold(T::zero(), |s, (&m, _)| s + m);
        let after = nodes.iter().fold(T::zero(), |s, n| s + n.2);
        let offset = (before - after) / (T::of(nodes.len() as f64) * cell_volume);
        for n in nodes.iter_mut() {
            n.3 += offset;
            n.4 = eos.pressure(n.3);
            n.2 = n.3 * cell_volume;
        }
    }
    Ok(nodes)
}

/// The fluid particles replaced by the nodes, the wall particles kept after them.
fn replace<T: Real, const D: usize, S: Store>(
    particles: &mut ModelParticles<T, D, S>,
    nodes: &[Node<T, D>],
) -> Result<(), Error> {
    let mut out = ModelParticles::<T, D, S>::default();
    for &(x, u, m, rho, p) in nodes {
        out.push_with(x, u, m, rho, p, Tag::default())?;
    }
    for i in 0..particles.len() {
        if particles.extra()[i].wall {
            let t = particles.extra()[i];
            out.push_with(
                particles.x()[i],
                particles.u()[i],
                particles.m()[i],
                particles.rho()[i],
                particles.p()[i],
                t,
            )?;
        }
    }
    *particles = out;
    Ok(())
}
