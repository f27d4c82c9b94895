//! The position-Verlet stepper for the SPH-i model.

use super::halo::{Column as HaloColumn, Halo, NoHalo};
use super::scheme::{Paper, Relaxation, Scheme};
use super::terms::{BodyForce, Diffusion, Physics, ShiftedViscous, Shifting, Tensile, Viscosity};
use super::{Eos, Integrator, ModelParticles, Params, Walls};
use crate::error::{Error, Quantity, Storage};
use crate::kernel::{Adf, Filter};
use crate::math::real::Real;
use crate::math::small::mat_vec;
use crate::neighbours::{CellList, Neighbours, OwnRows, VerletList};
#[cfg(feature = "alloc")]
use crate::ops::corrected::{Corrections, MAX_SIDE, Targets};
use crate::ops::defiltered::{
    divergence_term, gradient_term, laplacian_pair, laplacian_pair_less, stress_term,
};
use crate::ops::{FitForm, FluidOutputs, LaplacianInputs, Sph, Weights};
use crate::par::Par;
use crate::particles::{Column, DefaultModelStore, Domain, Fields, ModelStore, Store};
#[cfg(feature = "alloc")]
use alloc::vec::Vec;
use nalgebra::{SMatrix, SVector};

/// Relative enlargement of the neighbour radius, so that one rebuild per step covers both
/// stages (particles move far less than this in a CFL-limited step).
const SKIN: f64 = 0.1;

/// The largest time step [`Model::step`] accepts, in acoustic units h/c₀: above the measured
/// stability limit of both integrators (`docs/diagnosis.md`, section 1), so that a larger step
/// is a mistake rather than an experiment.
pub const MAX_CFL: f64 = 2.0;

/// Conserved and monitored quantities of the fluid particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<T: Real, const D: usize> {
    /// Σ m.
    pub mass: T,
    /// Σ m u.
    pub momentum: SVector<T, D>,
    /// Σ ½ m |u|².
    pub kinetic_energy: T,
    /// Σ m e(ρ), the weakly compressible internal energy of [`Eos::internal_energy`]: with the
    /// kinetic energy, the total energy (3.20) that an inviscid, unforced run conserves when its
    /// operators are adjoint. With [`Walls::Dynamic`] the walls' too, which are part of it.
    pub internal_energy: T,
    /// The walls' part of `internal_energy` (zero unless [`Walls::Dynamic`]).
    pub wall_energy: T,
    /// max |u|.
    pub max_speed: T,
}

/// The limits of the stable time step at one state; a limit is `None` where its term is off
/// (or its coefficient zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStepLimits<T> {
    /// C h/(c₀ + |u|max).
    pub acoustic: T,
    /// 2/(Λ ν) h² (see [`Model::time_step_limits`]).
    pub viscous: Option<T>,
    /// z/(Λ γα) h², z = 2 for [`Integrator::Midpoint`] and 4 for [`Integrator::Symplectic`].
    pub diffusion: Option<T>,
    /// 0.25 √(h/|b|).
    pub body: Option<T>,
}

impl<T: Real> TimeStepLimits<T> {
    /// The smallest limit: the step [`Model::dt`] takes.
    pub fn dt(&self) -> T {
        self.named().fold(self.acoustic, |m, (_, v)| m.min(v))
    }

    /// The name of the smallest limit (`"acoustic"`, `"viscous"`, `"diffusion"` or `"body"`).
    pub fn binding(&self) -> &'static str {
        self.named()
            .fold(
                ("acoustic", self.acoustic),
                |m, b| if b.1 < m.1 { b } else { m },
            )
            .0
    }

    fn named(&self) -> impl Iterator<Item = (&'static str, T)> {
        [
            ("viscous", self.viscous),
            ("diffusion", self.diffusion),
            ("body", self.body),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n, v)))
    }
}

/// Which update [`Model`]'s `advance` makes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// Half step: x with uⁿ; u, ρ, p with the rates.
    Half,
    /// Full step: x with (uⁿ + uⁿ⁺¹)/2; u, ρ, p with the rates.
    Full,
    /// Full step of u and x only.
    Kick,
}

/// What an evaluation of the right-hand side produces.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Want {
    /// dρ/dt, dp/dt and du/dt.
    All,
    /// dρ/dt and dp/dt only, for the last evaluation of [`Integrator::Symplectic`], whose
    /// du/dt no update reads: no momentum sums, no ⟨Q⟩ pass, no velocity gradient, no
    /// relaxation, du/dt left zero.
    Fields,
}

/// The right-hand side of the model at one state, per particle (zero for wall particles, except
/// the dρ/dt and dp/dt of [`Walls::Dynamic`]'s).
#[derive(Clone, Copy, Debug)]
pub struct Rates<'a, T, const D: usize> {
    /// dρ/dt.
    pub density: &'a [T],
    /// dp/dt.
    pub pressure: &'a [T],
    /// du/dt.
    pub velocity: &'a [SVector<T, D>],
}

/// The running sums of the momentum pass for one particle, with its own precomputed terms.
struct Pair<T: Real, const D: usize> {
    div: T,
    grad: SVector<T, D>,
    stress: SVector<T, D>,
    lap_u: SVector<T, D>,
    lap_p: T,
    lap_rho: T,
    /// Q_i of the adjoint momentum.
    q: SVector<T, D>,
    /// p_i/ρ_i.
    ai: T,
    /// ⟨ρ⟩_i.
    bi: T,
    /// u_i and ũ_i.
    ui: SVector<T, D>,
    ufi: SVector<T, D>,
    /// A wall's row: its continuity and Q alone are read, so it skips the other sums.
    wall: bool,
}

impl<T: Real, const D: usize> Default for Pair<T, D> {
    fn default() -> Self {
        Pair {
            div: T::zero(),
            grad: SVector::zeros(),
            stress: SVector::zeros(),
            lap_u: SVector::zeros(),
            lap_p: T::zero(),
            lap_rho: T::zero(),
            q: SVector::zeros(),
            ai: T::zero(),
            bi: T::zero(),
            ui: SVector::zeros(),
            ufi: SVector::zeros(),
            wall: false,
        }
    }
}

/// A per-particle column of the model's store.
type Col<M, E> = <<M as ModelStore>::Particles as Store>::Col<E>;

/// Per-step scratch, allocated once; the fields of terms that are off stay empty.
struct Work<T: Real, const D: usize, M: ModelStore> {
    x0: Col<M, SVector<T, D>>,
    /// The volume column at the start of the step (the stages rewrite it).
    vol0: Col<M, T>,
    u0: Col<M, SVector<T, D>>,
    rho0: Col<M, T>,
    p0: Col<M, T>,
    drho: Col<M, T>,
    dp: Col<M, T>,
    du: Col<M, SVector<T, D>>,
    /// p/ρ of each particle (with the pressure floor), once per evaluation instead of once
    /// per pair.
    p_over_rho: Col<M, T>,
    grad_u: Col<M, SMatrix<T, D, D>>,
    sigma: Col<M, SMatrix<T, D, D>>,
    kappa: Col<M, T>,
    kappa_f: Col<M, T>,
    inv_rho: Col<M, T>,
    inv_rho_f: Col<M, T>,
    wall_p: Col<M, T>,
    wall_u: Col<M, SVector<T, D>>,
    /// The free-slip mirror of the walls' velocity, for the FIT (see [`Model::walls`]).
    wall_slip: Col<M, SVector<T, D>>,
    shift: Col<M, SVector<T, D>>,
    /// Q of the adjoint momentum, and its FIT.
    q: Col<M, SVector<T, D>>,
    q_f: Col<M, SVector<T, D>>,
    /// The relaxation's iterates (I − S)^k u.
    relax: Col<M, SVector<T, D>>,
    relax_next: Col<M, SVector<T, D>>,
    /// ∇·r with w of each particle, to find supports truncated by a free surface
    /// (`SURFACE_ON_W`, `SURFACE_CORRECTED`; ν for a wall particle).
    near: Col<M, T>,
    /// The corrections of the truncated rows (`SURFACE_CORRECTED`), the least ∇·r within each
    /// support, and how many truncated rows the last evaluation left uncorrected.
    #[cfg(feature = "alloc")]
    surface: Option<Corrections<T, D>>,
    surface_reach: Col<M, T>,
    uncorrected: usize,
    /// The consistent rows' ∇·u and pressure (and stress) force (`SURFACE_CONSISTENT`).
    surface_div: Col<M, T>,
    surface_force: Col<M, SVector<T, D>>,
    /// w_ij V_j on the Verlet list's slots at this evaluation's positions and volumes, for
    /// every sum with w of the evaluation (the FITs, ⟨Q⟩, the relaxation).
    weights: Weights<T, M::Slots>,
    /// Under a distributed halo: which particles are ghosts (their Verlet rows hold only
    /// themselves), and a hash of the mask the Verlet list was last built with (`None`:
    /// unmasked).
    ghost: Col<M, bool>,
    ghost_built: Option<u64>,
}

impl<T: Real, const D: usize, M: ModelStore> Default for Work<T, D, M> {
    fn default() -> Self {
        Work {
            x0: Default::default(),
            vol0: Default::default(),
            u0: Default::default(),
            rho0: Default::default(),
            p0: Default::default(),
            drho: Default::default(),
            p_over_rho: Default::default(),
            dp: Default::default(),
            du: Default::default(),
            grad_u: Default::default(),
            sigma: Default::default(),
            kappa: Default::default(),
            kappa_f: Default::default(),
            inv_rho: Default::default(),
            inv_rho_f: Default::default(),
            wall_p: Default::default(),
            wall_u: Default::default(),
            wall_slip: Default::default(),
            shift: Default::default(),
            q: Default::default(),
            q_f: Default::default(),
            relax: Default::default(),
            relax_next: Default::default(),
            near: Default::default(),
            #[cfg(feature = "alloc")]
            surface: None,
            surface_reach: Default::default(),
            uncorrected: 0,
            surface_div: Default::default(),
            surface_force: Default::default(),
            weights: Default::default(),
            ghost: Default::default(),
            ghost_built: None,
        }
    }
}

/// The SPH-i model with filter `F`, order `N` in `D` dimensions, scalar `T` and the physics
/// bundle `P` (viscosity, thermal diffusion, body force, shifting; see [`Physics`]), the
/// discretisation `S` ([`Scheme`]) and the storage `M` ([`ModelStore`]: growable, or fixed at
/// compile time for a run without an allocator).
pub struct Model<
    F,
    const D: usize,
    const N: usize,
    T: Real,
    P = ShiftedViscous<T>,
    S = Paper,
    M: ModelStore = DefaultModelStore,
> {
    sph: Sph<F, D, N, T>,
    eos: Eos<T>,
    physics: P,
    scheme: S,
    params: Params<T>,
    domain: Domain<T, D>,
    par: Par,
    cells: CellList<T, D, M::Particles, M::Cells>,
    /// The cell list's candidates, replayed by every pass of a step.
    pairs: VerletList<T, D, M::Particles, M::Slots>,
    work: Work<T, D, M>,
    /// Λ: the bound on the dissipative sums' spectral radius per unit diffusivity (see
    /// [`Model::time_step_limits`]).
    laplacian_radius: T,
    time: T,
    steps: usize,
    builds: usize,
}

/// Λh² of [`Model::time_step_limits`]: 1.5 Γ per half of the dissipative sums, of the kernel
/// they read (w or φ_n); textbook SPH's two halves are one (f̃ = f), so it counts twice.
fn laplacian_radius<F: Filter, const D: usize, const N: usize>(textbook: bool, on_w: bool) -> f64 {
    let gamma = if textbook || on_w {
        Adf::<F, D, 0>::abs_gradient_integral()
    } else {
        Adf::<F, D, N>::abs_gradient_integral()
    };
    1.5 * gamma * if textbook { 2.0 } else { 1.0 }
}

/// Euclidean length, scaled by the largest component so that it overflows only where the
/// length itself does (`nalgebra`'s `norm` wants `ComplexField`, which `Real` avoids).
fn norm<T: Real, const D: usize>(v: &SVector<T, D>) -> T {
    let d = v.dot(v);
    if d.is_finite() {
        return d.sqrt();
    }
    let big = v.iter().fold(T::zero(), |m, x| m.max(x.abs()));
    if big == T::zero() || !big.is_finite() {
        return big;
    }
    let s = v / big;
    s.dot(&s).sqrt() * big
}

/// A scratch column sized to `n`, or the capacity it lacks.
/// FNV-1a of a ghost mask (`None` for none): whether a kept Verlet list was built with it.
fn mask_hash(ghost: &[bool]) -> Option<u64> {
    (!ghost.is_empty()).then(|| {
        ghost.iter().fold(0xcbf2_9ce4_8422_2325, |h: u64, &g| {
            (h ^ u64::from(g)).wrapping_mul(0x0100_0000_01b3)
        })
    })
}

fn fit<E: Copy + Send + Sync>(col: &mut impl Column<E>, n: usize, e: E) -> Result<(), Error> {
    col.resize_in(Storage::Particles, n, e)
}

fn bad<T: Real>(name: &'static str, value: T, requirement: &'static str) -> Error {
    Error::InvalidParameter {
        name,
        value: value.as_f64(),
        requirement,
    }
}

/// SPH-i at order `N` (the paper's model with its FIT), with the physics bundle `P`.
pub type SphI<
    F,
    const D: usize,
    const N: usize,
    T,
    P = ShiftedViscous<T>,
    S = Paper,
    M = DefaultModelStore,
> = Model<F, D, N, T, P, S, M>;

/// Textbook weakly compressible SPH: order 0, built with [`Params::textbook`] (the FIT skipped).
pub type Wcsph<F, const D: usize, T, P = ShiftedViscous<T>, M = DefaultModelStore> =
    Model<F, D, 0, T, P, Paper, M>;

impl<F, const D: usize, const N: usize, T, P, S, M> Model<F, D, N, T, P, S, M>
where
    F: Filter,
    T: Real,
    P: Physics<T, D>,
    S: Scheme<T> + Default,
    M: ModelStore,
{
    /// A model at smoothing length `h` with the scheme's default (see
    /// [`Model::with_scheme`]); every parameter is checked here, before any run.
    pub fn new(
        h: T,
        eos: Eos<T>,
        physics: P,
        params: Params<T>,
        domain: Domain<T, D>,
        par: Par,
    ) -> Result<Self, Error> {
        Self::with_scheme(h, eos, physics, S::default(), params, domain, par)
    }
}

impl<F, const D: usize, const N: usize, T, P, S, M> Model<F, D, N, T, P, S, M>
where
    F: Filter,
    T: Real,
    P: Physics<T, D>,
    S: Scheme<T>,
    M: ModelStore,
{
    /// A model at smoothing length `h` with the discretisation `scheme`; every parameter is
    /// checked here, before any run.
    pub fn with_scheme(
        h: T,
        eos: Eos<T>,
        physics: P,
        scheme: S,
        params: Params<T>,
        domain: Domain<T, D>,
        par: Par,
    ) -> Result<Self, Error> {
        const {
            assert!(
                S::SURFACE_CORRECTED.is_none() || S::ADJOINT,
                "a corrected surface pairs with the adjoint scheme's momentum"
            )
        };
        #[cfg(not(feature = "alloc"))]
        const {
            assert!(
                S::SURFACE_CORRECTED.is_none(),
                "a corrected surface needs the `alloc` feature (its per-row solves)"
            )
        };
        let sph = Sph::new(h)?;
        eos.check()?;
        // The neighbour search of every step covers the support and its skin.
        domain.check_radius(sph.radius() * T::of(1.0 + SKIN))?;
        if !(params.cfl > T::zero() && params.cfl <= T::one()) {
            return Err(bad("cfl", params.cfl, "in (0, 1]"));
        }
        if params.textbook && N != 0 {
            return Err(bad("order", T::of(N as f64), "0 for textbook SPH"));
        }
        if params.walls != Walls::Mirrored && !S::ADJOINT {
            return Err(bad(
                "walls",
                T::one(),
                "Walls::Mirrored unless the scheme is adjoint",
            ));
        }
        if let Some(kappa) = params.wall_cap {
            if params.walls != Walls::Dynamic {
                return Err(bad(
                    "wall_cap",
                    kappa,
                    "None unless the walls are Walls::Dynamic",
                ));
            }
            if !(kappa >= T::one() && kappa.is_finite()) {
                return Err(bad("wall_cap", kappa, "finite and at least 1"));
            }
        }
        let (lo, hi) = params.density_band;
        if !(lo > T::zero() && lo < T::one() && hi > T::one() && hi.is_finite()) {
            return Err(bad("density_band", lo, "0 < low < 1 < high"));
        }
        if !(params.max_mach > T::zero() && params.max_mach.is_finite()) {
            return Err(bad("max_mach", params.max_mach, "finite and positive"));
        }
        let mu = physics.viscosity().mu();
        if !(mu.is_finite() && mu >= T::zero()) {
            return Err(bad("mu", mu, "finite and non-negative"));
        }
        let (alpha, gamma) = (physics.diffusion().alpha(), physics.diffusion().gamma());
        if !(alpha.is_finite() && alpha >= T::zero()) {
            return Err(bad("alpha", alpha, "finite and non-negative"));
        }
        if !(gamma.is_finite() && gamma > T::zero()) {
            return Err(bad("gamma", gamma, "finite and positive"));
        }
        let a = physics.shifting().coefficient();
        if !(a.is_finite() && a >= T::zero()) {
            return Err(bad("shifting", a, "finite and non-negative"));
        }
        if physics.body().acceleration().iter().any(|b| !b.is_finite()) {
            return Err(bad("body", T::nan(), "finite"));
        }
        let chi = scheme.relaxation().chi();
        if !(chi.is_finite() && chi >= T::zero()) {
            return Err(bad("chi", chi, "finite and non-negative"));
        }
        Ok(Model {
            sph,
            eos,
            physics,
            scheme,
            params,
            domain,
            par,
            cells: Default::default(),
            pairs: Default::default(),
            work: Work::default(),
            laplacian_radius: T::of(laplacian_radius::<F, D, N>(
                params.textbook,
                S::DISSIPATION_ON_W,
            )) / (h * h),
            time: T::zero(),
            steps: 0,
            builds: 0,
        })
    }

    /// The search radius of the step's cell and Verlet lists: the support with a skin of 10 %.
    pub fn neighbour_radius(&self) -> T {
        self.sph.radius() * T::of(1.0 + SKIN)
    }

    /// The kernels.
    pub fn sph(&self) -> &Sph<F, D, N, T> {
        &self.sph
    }
    /// The run-time parameters it was built with.
    pub fn params(&self) -> &Params<T> {
        &self.params
    }
    /// The equation of state.
    pub fn eos(&self) -> &Eos<T> {
        &self.eos
    }
    /// Simulated time.
    pub fn time(&self) -> T {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// Neighbour structures built at the start of a step or for [`Model::rates`] (one per step
    /// unless [`Params::reuse_neighbours`] kept them).
    pub fn neighbour_builds(&self) -> usize {
        self.builds
    }
    /// Candidate pairs in the Verlet list of the last step (the cell list's at the support
    /// and its skin): what the `SLOTS` of a fixed [`Capacity`](crate::particles::Capacity)
    /// must hold for a run like it.
    pub fn neighbour_slots(&self) -> usize {
        self.pairs.pairs()
    }
    /// The domain.
    pub fn domain(&self) -> &Domain<T, D> {
        &self.domain
    }
    /// The neighbour structure of the last step (valid for the particle order it left).
    pub fn cells(&self) -> &CellList<T, D, M::Particles, M::Cells> {
        &self.cells
    }

    /// How many particles of the last evaluation had a truncated support but neighbours that
    /// do not determine the correction of a corrected surface ([`CorrectedSurface`],
    /// [`ConsistentSurface`]): fewer than the basis has functions, or all on a line (an isolated
    /// drop). They keep the plain kernels. Zero for every other scheme.
    ///
    /// [`CorrectedSurface`]: crate::model::CorrectedSurface
    /// [`ConsistentSurface`]: crate::model::ConsistentSurface
    pub fn uncorrected(&self) -> usize {
        self.work.uncorrected
    }

    /// The stable time step: min(C h/(c₀ + |u|max), 2/(Λν), z/(Λγα), 0.25 √(h/|b|)), the
    /// smallest of [`Model::time_step_limits`]. Refused (with [`Error::NonPositive`] for
    /// [`Quantity::TimeStep`], naming the fastest particle) when it is not a finite positive
    /// number, e.g. for speeds near the largest `T`.
    pub fn dt(&self, particles: &ModelParticles<T, D, M::Particles>) -> Result<T, Error> {
        self.time_step_limits(particles).map(|l| l.dt())
    }

    /// Every limit of the stable time step at the particles' state.
    ///
    /// The viscous and diffusive limits bound the spectral radius of the dissipative pair sums:
    /// μΔu/ρ and the γα L(κ_s, p|φ) of (4.7) both read Σ_j [(f_i − f_j) + (f̃_i − f̃_j)] g_ij V_j
    /// times a diffusivity (ν, or γα for p: the −α L(1/ρ, ρ|φ) term is driven by ρ, which the
    /// thermal diffusion does not move; (γ − 1)α in the barotropic forms, whose one term is
    /// L(κ_s, p|φ)). The first half's radius scales with
    /// Γ/h² ([`Adf::abs_gradient_integral`](crate::Adf::abs_gradient_integral), of ∇φ_n, or of ∇w
    /// for the sums on w), whose Gershgorin bound is 2Γ/h²; the second half reads f̃ = ⟨f⟩,
    /// filtered by w, which barely moves at the grid scale where the radius sits, except in
    /// textbook SPH, where f̃ = f doubles the first. The largest eigenvalue of the discrete
    /// operators, measured by power iteration on the periodic lattice and on a lattice jittered
    /// by ±¼Δx (Wendland C6 and G₉, n = 0..2, h/Δx 1.5 to 3, 2D and 3D), is 0.75–1.33 Γ/h² per
    /// half, the most on the jittered sets; the limits take Λ = 1.5 Γ/h² per half (3Γ/h² for
    /// textbook SPH) and are 2/(Λν) and z/(Λγα), z = 2 or 4 by the integrator (see
    /// [`TimeStepLimits`]). The former 0.125 h²/ν, blind to φ_n's sharper Laplacian (Γ is 3.2
    /// times w's for Wendland C6 at n = 1, 8.3 times at n = 2), let the ∇φ_n sums run away at
    /// n ≥ 1 and G₉'s textbook ones (`tests/suite/model.rs`).
    pub fn time_step_limits(
        &self,
        particles: &ModelParticles<T, D, M::Particles>,
    ) -> Result<TimeStepLimits<T>, Error> {
        let (fastest, umax) = (0..particles.len())
            .filter(|&i| !particles.extra()[i].wall)
            .map(|i| (i, norm(&particles.u()[i])))
            .fold((0, T::zero()), |a, b| if b.1 > a.1 { b } else { a });
        let limits = self.limits_at(umax);
        let dt = limits.dt();
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(Error::NonPositive {
                quantity: Quantity::TimeStep,
                index: fastest,
                value: dt.as_f64(),
            });
        }
        Ok(limits)
    }

    /// The limits of a run's smallest possible step: at the fastest speed a step accepts,
    /// [`Params::max_mach`] c₀. Every [`Model::dt`] of a run is at least their minimum, so
    /// t / that minimum (plus one step per output time a driver stops at) bounds the number of
    /// steps to time t.
    pub fn worst_time_step_limits(&self) -> TimeStepLimits<T> {
        self.limits_at(self.params.max_mach * self.eos.c0)
    }

    fn limits_at(&self, umax: T) -> TimeStepLimits<T> {
        let h = self.sph.h();
        let mut limits = TimeStepLimits {
            acoustic: self.params.cfl * h / (self.eos.c0 + umax),
            viscous: None,
            diffusion: None,
            body: None,
        };
        // Both integrators advance u by 1 − z + z²/2 under u' = −λu (z = λΔt): stable for
        // z ≤ 2. The symplectic one drifts p twice by (1 − z/2) from the same rates: z ≤ 4.
        let two = T::of(2.0);
        if P::Viscosity::ON && self.physics.viscosity().mu() > T::zero() {
            let nu = self.physics.viscosity().mu() / self.eos.rho0;
            limits.viscous = Some(two / (self.laplacian_radius * nu));
        }
        if P::Diffusion::ON {
            let (alpha, gamma) = (
                self.physics.diffusion().alpha(),
                self.physics.diffusion().gamma(),
            );
            if alpha > T::zero() {
                let z = match self.params.integrator {
                    Integrator::Midpoint => two,
                    Integrator::Symplectic => two * two,
                };
                // p's own diffusivity: γα in the thermal form, (γ − 1)α in the barotropic ones.
                let own = if P::Diffusion::BAROTROPIC {
                    gamma - T::one()
                } else {
                    gamma
                };
                limits.diffusion = Some(z / (self.laplacian_radius * own * alpha));
            }
        }
        if P::Body::ON {
            let b = norm(&self.physics.body().acceleration());
            if b > T::zero() {
                limits.body = Some(T::of(0.25) * (h / b).sqrt());
            }
        }
        limits
    }

    /// Mass, momentum, kinetic and internal energy and peak speed of the fluid particles (with
    /// [`Walls::Dynamic`], the internal energy of the walls too: it is part of what the scheme
    /// conserves).
    /// Refused with [`Error::NonFinite`] naming the sum ([`Quantity::Mass`],
    /// [`Quantity::Momentum`], [`Quantity::KineticEnergy`], [`Quantity::InternalEnergy`]) and
    /// the first particle after which it overflowed, for a state of finite but huge values
    /// (speeds near 1e154 in `f64`: ½ m |u|² passes `T::MAX`).
    pub fn diagnostics(
        &self,
        particles: &ModelParticles<T, D, M::Particles>,
    ) -> Result<Diagnostics<T, D>, Error> {
        let mut d = Diagnostics {
            mass: T::zero(),
            momentum: SVector::zeros(),
            kinetic_energy: T::zero(),
            internal_energy: T::zero(),
            wall_energy: T::zero(),
            max_speed: T::zero(),
        };
        let dynamic = self.params.walls == Walls::Dynamic;
        for i in 0..particles.len() {
            if particles.extra()[i].wall {
                if dynamic {
                    let e = particles.m()[i] * self.eos.internal_energy(particles.rho()[i]);
                    d.internal_energy += e;
                    d.wall_energy += e;
                    if !d.internal_energy.is_finite() {
                        return Err(Error::NonFinite {
                            quantity: Quantity::InternalEnergy,
                            index: i,
                        });
                    }
                }
                continue;
            }
            let (m, u) = (particles.m()[i], particles.u()[i]);
            d.mass += m;
            d.momentum += u * m;
            d.kinetic_energy += T::of(0.5) * m * u.dot(&u);
            d.internal_energy += m * self.eos.internal_energy(particles.rho()[i]);
            d.max_speed = d.max_speed.max(norm(&u));
            let overflow = |ok: bool, quantity| {
                if ok {
                    Ok(())
                } else {
                    Err(Error::NonFinite { quantity, index: i })
                }
            };
            overflow(d.mass.is_finite(), Quantity::Mass)?;
            overflow(d.momentum.iter().all(|v| v.is_finite()), Quantity::Momentum)?;
            overflow(d.kinetic_energy.is_finite(), Quantity::KineticEnergy)?;
            overflow(d.internal_energy.is_finite(), Quantity::InternalEnergy)?;
            overflow(d.max_speed.is_finite(), Quantity::Velocity)?;
        }
        Ok(d)
    }

    /// The right-hand side dρ/dt, dp/dt, du/dt at the particles' current state, without
    /// advancing (for a linear stability analysis, an energy balance or an implicit integrator).
    /// Like [`Model::step`] it first rebuilds the neighbour structure, which reorders the
    /// particles by cell, and sets the wall particles' extrapolated fields.
    pub fn rates(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<Rates<'_, T, D>, Error> {
        self.work.ghost.clear();
        self.rebuild_neighbours(particles)?;
        self.resize(particles.len())?;
        self.evaluate(particles, Want::All, &mut NoHalo)?;
        Ok(Rates {
            density: &self.work.drho,
            pressure: &self.work.dp,
            velocity: &self.work.du,
        })
    }

    /// Sets the wall particles' pressure and density to Adami's extrapolation from the fluid
    /// (what [`Walls::Mirrored`] and [`Walls::Adjoint`] do at every evaluation): the start of
    /// [`Walls::Dynamic`]'s walls, which then evolve their own. Like [`Model::rates`] it first
    /// rebuilds the neighbour structure, which reorders the particles by cell.
    pub fn extrapolate_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error> {
        self.work.ghost.clear();
        self.rebuild_neighbours(particles)?;
        self.resize(particles.len())?;
        self.refresh_pairs(particles.x())?;
        self.walls(particles, &mut NoHalo, true)
    }

    /// Readies the walls of `particles` for the first step: [`Walls::Dynamic`]'s walls start
    /// from the fluid's state ([`Model::extrapolate_walls`]) and keep their own from then on;
    /// the other walls are extrapolated at every evaluation, so they need nothing, and their
    /// particles keep their order.
    pub fn start_walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error> {
        if self.params.walls == Walls::Dynamic {
            self.extrapolate_walls(particles)?;
        }
        Ok(())
    }

    /// Sets the de-filtered pressure from the density with the equation of state.
    pub fn init_pressure(&self, particles: &mut ModelParticles<T, D, M::Particles>) {
        let c = particles.columns_mut();
        for (p, &rho) in c.p.iter_mut().zip(c.rho.iter()) {
            *p = self.eos.pressure(rho);
        }
    }

    /// Advances the particles by `dt`. The particle set is reordered by cell at the start of
    /// the step (see [`CellList::rebuild`]). An unstable step (a non-finite value, a density
    /// outside [`Params::density_band`], a speed above [`Params::max_mach`] c₀, a particle
    /// leaving a non-periodic domain) is reported
    /// with its step number, time, particle and quantity, and leaves positions, volumes,
    /// velocities, densities and pressures as they were at the start of the step (in cell
    /// order; the filtered columns are scratch). `dt` must be positive and at most
    /// [`MAX_CFL`] h/c₀, beyond the stability limit of either integrator
    /// (`docs/diagnosis.md`: at most 1.7). The cell list is rebuilt once per step with a skin
    /// of 10 % of the support radius, and its candidates are kept as a [`VerletList`] that every
    /// pass of the step replays (rebuilt within the step if a particle moves more than half the
    /// skin; not rebuilt at all when the step starts from the positions it was built at, as a
    /// remeshed run does): the same pairs in the same order, so the sums are those of the cell
    /// list, bit for bit. A step in which a particle moves farther than its cell allows (far
    /// beyond a stable step) is refused with [`Error::MovedSinceRebuild`].
    pub fn step(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
    ) -> Result<(), Error> {
        self.step_with(particles, dt, &mut NoHalo)
    }

    /// [`Model::step`] on one rank of a domain decomposition: `particles` are the rank's own
    /// and its ghosts (copies of other ranks' particles, [`Halo::is_ghost`]), and `halo`
    /// overwrites the ghosts' entries of every column a later pass reads from a neighbour,
    /// after the pass that wrote it ([`Halo::exchange`]; see the [halo module](super::halo)).
    /// A step exchanges after the wall pass and the FIT of every evaluation, after the
    /// momentum pass's Q where the adjoint needs ⟨Q⟩, after every other pass whose output a
    /// neighbour sum reads (σ, the diffusion's FITs, the relaxation's sweeps, the shifting) and
    /// after every update of the state: 11 exchanges for the default symplectic adjoint step.
    /// The particles must already be in the order the step's cell list sorts them into (the
    /// rebuild is then the identity and the ghosts stay where the halo put them). The ghosts'
    /// rows of the Verlet list hold only themselves: the passes compute the rank's own
    /// particles, and the exchanges fill in the ghosts. Refused with
    /// [`Error::InvalidParameter`] (`"halo"`) for what an exchange cannot carry: the corrected
    /// free-surface schemes and [`Params::reuse_neighbours`].
    pub fn step_with(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        if halo.distributed() && (S::SURFACE_CORRECTED.is_some() || self.params.reuse_neighbours) {
            return Err(Error::InvalidParameter {
                name: "halo",
                value: 1.0,
                requirement: "a distributed step without corrected surfaces or reused neighbours",
            });
        }
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(bad("dt", dt, "finite and positive"));
        }
        if dt > T::of(MAX_CFL) * self.sph.h() / self.eos.c0 {
            return Err(bad(
                "dt",
                dt,
                "at most MAX_CFL = 2 acoustic time units h/c0",
            ));
        }
        // The ghosts' rows are cut from the Verlet list: the particles are already in the
        // order the cell list keeps (see above), so the halo's indices are those of the list.
        self.work.ghost.clear();
        if halo.distributed() {
            fit(&mut self.work.ghost, particles.len(), false)?;
            for (i, g) in self.work.ghost.iter_mut().enumerate() {
                *g = halo.is_ghost(i);
            }
        }
        let reused = self.keep_or_rebuild_neighbours(particles)?;
        self.resize(particles.len())?;
        {
            let c = particles.columns_mut();
            self.work.x0.copy_from_slice(c.x);
            self.work.vol0.copy_from_slice(c.vol);
            self.work.u0.copy_from_slice(c.u);
            self.work.rho0.copy_from_slice(c.rho);
            self.work.p0.copy_from_slice(c.p);
        }
        let mut outcome = self.stages(particles, dt, halo);
        if reused && matches!(outcome, Err(Error::MovedSinceRebuild { .. })) {
            // The kept lists did not cover this step's moves: the step again, from its start,
            // with lists built for it (what a step without reuse would have done).
            self.restore(particles);
            self.rebuild_neighbours(particles)?;
            outcome = self.stages(particles, dt, halo);
        }
        if let Err(e) = outcome {
            // An operator that wrote a non-finite value is the run going unstable.
            let e = match e {
                Error::NonFinite {
                    quantity: Quantity::Output,
                    index,
                } => Error::Unstable {
                    step: self.steps,
                    time: self.time.as_f64(),
                    index,
                    quantity: Quantity::Output,
                    value: f64::NAN,
                },
                e => e,
            };
            // Leave the caller the state the step started from (in cell order).
            self.restore(particles);
            return Err(e);
        }
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// The particles' state at the start of the step, from the copies `step` made.
    fn restore(&self, particles: &mut ModelParticles<T, D, M::Particles>) {
        let c = particles.columns_mut();
        c.x.copy_from_slice(&self.work.x0);
        c.vol.copy_from_slice(&self.work.vol0);
        c.u.copy_from_slice(&self.work.u0);
        c.rho.copy_from_slice(&self.work.rho0);
        c.p.copy_from_slice(&self.work.p0);
    }

    fn stages(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        dt: T,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        let half = dt * T::of(0.5);
        match self.params.integrator {
            Integrator::Midpoint => {
                self.evaluate(particles, Want::All, halo)?;
                self.advance(particles, half, Stage::Half, halo)?;
                self.evaluate(particles, Want::All, halo)?;
                self.advance(particles, dt, Stage::Full, halo)?;
            }
            Integrator::Symplectic => {
                // (x, ρ, p) drift half a step, u kicks with the rates there, (x, ρ, p) drift
                // again with the new u: Störmer–Verlet for the acoustic pair as well. The
                // second drift reads dρ/dt and dp/dt only.
                self.evaluate(particles, Want::All, halo)?;
                self.advance(particles, half, Stage::Half, halo)?;
                self.evaluate(particles, Want::All, halo)?;
                self.advance(particles, dt, Stage::Kick, halo)?;
                self.evaluate(particles, Want::Fields, halo)?;
                self.drift_fields(particles, half, halo)?;
            }
        }
        if P::Shifting::ON {
            self.shift(particles, halo)?;
        }
        self.check(particles, halo)
    }

    /// The cell list of the support and its skin (which sorts the particles by cell), and the
    /// Verlet list of its candidates that the step's passes replay: kept when the sorted
    /// positions are those it was built at (a remeshed run's lattice), where a rebuild would
    /// store the same candidates.
    fn rebuild_neighbours(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<(), Error> {
        self.builds += 1;
        let radius = self.neighbour_radius();
        self.cells.rebuild(particles, &self.domain, radius)?;
        let mask = mask_hash(&self.work.ghost);
        let same_mask = mask == self.work.ghost_built;
        if same_mask && self.pairs.built_at(particles.x()) {
            return Ok(());
        }
        self.build_pairs(particles.x(), None)?;
        self.work.ghost_built = mask;
        Ok(())
    }

    /// The Verlet list from the cell list, at the cell list's radius or at `within`, with the
    /// ghosts' rows cut to the particle itself under a distributed halo.
    fn build_pairs(&mut self, x: &[SVector<T, D>], within: Option<T>) -> Result<(), Error> {
        let (par, domain) = (self.par, &self.domain);
        let radius = within.unwrap_or_else(|| self.cells.radius());
        if self.work.ghost.is_empty() {
            self.pairs
                .rebuild_within(par, &self.cells, x, domain, radius)
        } else {
            let own = OwnRows {
                inner: &self.cells,
                ghost: &self.work.ghost,
            };
            self.pairs.rebuild_within(par, &own, x, domain, radius)
        }
    }

    /// With [`Params::reuse_neighbours`], keeps the cell list and the Verlet list of an earlier
    /// step while no particle has moved more than half of what their skin allows since they
    /// were built (a quarter of the skin), so that the step's own moves are covered with the
    /// other half; else rebuilds both ([`Model::rebuild_neighbours`]). Returns whether they
    /// were kept. Kept lists hold the particles in the order of the earlier build, where a
    /// rebuild would have sorted those that changed cells: the pair sums are the same terms,
    /// added in that order.
    fn keep_or_rebuild_neighbours(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
    ) -> Result<bool, Error> {
        let support = self.sph.radius();
        let x = particles.x();
        let halfway = |radius: T| (radius + support) * T::of(0.5);
        if self.params.reuse_neighbours
            && self.pairs.built_for() == x.len()
            && self.cells.built_for() == x.len()
            && self
                .pairs
                .check_positions(x, halfway(self.pairs.radius()))
                .is_ok()
            && self
                .cells
                .check_positions(x, halfway(self.cells.radius()))
                .is_ok()
        {
            return Ok(true);
        }
        self.rebuild_neighbours(particles)?;
        Ok(false)
    }

    /// Rebuilds the Verlet list from the cell list if a particle has moved more than half the
    /// skin since the start of the step: at the cell list's radius if its cells still answer
    /// for it, else at the support alone (valid for this evaluation's positions; what the cell
    /// list itself allowed before the Verlet list). If the cell list cannot answer for the
    /// support either, its refusal is the step's. The pairs inside the support and their order
    /// are the cell list's: the sums do not change.
    fn refresh_pairs(&mut self, x: &[SVector<T, D>]) -> Result<(), Error> {
        let support = self.sph.radius();
        if self.pairs.check_positions(x, support).is_ok() {
            return Ok(());
        }
        match self.build_pairs(x, None) {
            Err(Error::MovedSinceRebuild { .. }) => self.build_pairs(x, Some(support)),
            other => other,
        }
    }

    /// Sizes the scratch columns of the terms that are on for `n` particles. A fixed store
    /// holds as many as the particle set it shares, so this fails only where a growable one
    /// cannot allocate.
    fn resize(&mut self, n: usize) -> Result<(), Error> {
        let w = &mut self.work;
        let z = SVector::<T, D>::zeros();
        let zt = T::zero();
        fit(&mut w.x0, n, z)?;
        fit(&mut w.vol0, n, zt)?;
        fit(&mut w.u0, n, z)?;
        fit(&mut w.rho0, n, zt)?;
        fit(&mut w.p0, n, zt)?;
        fit(&mut w.drho, n, zt)?;
        fit(&mut w.dp, n, zt)?;
        fit(&mut w.du, n, z)?;
        fit(&mut w.p_over_rho, n, zt)?;
        fit(&mut w.wall_p, n, zt)?;
        fit(&mut w.wall_u, n, z)?;
        fit(&mut w.wall_slip, n, z)?;
        if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
            fit(&mut w.grad_u, n, SMatrix::zeros())?;
            fit(&mut w.sigma, n, SMatrix::zeros())?;
        }
        if P::Diffusion::ON {
            fit(&mut w.kappa, n, zt)?;
            fit(&mut w.kappa_f, n, zt)?;
        }
        if P::Diffusion::ON && !P::Diffusion::BAROTROPIC {
            fit(&mut w.inv_rho, n, zt)?;
            fit(&mut w.inv_rho_f, n, zt)?;
        }
        if P::Shifting::ON {
            fit(&mut w.shift, n, z)?;
        }
        // The momentum pass writes Q whatever the scheme (zero for the paper's).
        fit(&mut w.q, n, z)?;
        if S::ADJOINT {
            fit(&mut w.q_f, n, z)?;
        }
        if <S::Relaxation as Relaxation<T>>::ON {
            fit(&mut w.relax, n, z)?;
            fit(&mut w.relax_next, n, z)?;
        }
        if S::SURFACE_ON_W || S::SURFACE_CORRECTED.is_some() {
            fit(&mut w.near, n, zt)?;
        }
        if S::SURFACE_CORRECTED.is_some() {
            fit(&mut w.surface_reach, n, zt)?;
        }
        if S::SURFACE_CONSISTENT {
            fit(&mut w.surface_div, n, zt)?;
            fit(&mut w.surface_force, n, z)?;
        }
        Ok(())
    }

    /// Wall particles: Adami's extrapolated pressure and density, and the mirrored velocity
    /// 2u_wall − ū (ū the Shepard average of the fluid's) that the continuity and momentum
    /// equations see. For a free-slip wall the FIT sees instead ū with only its normal part
    /// mirrored (the normal along −Σ_f ρ_f r_wf w_wf, towards the fluid): the full mirror would
    /// drag the filtered velocity ũ of the fluid beside the wall towards zero. (The full mirror
    /// stays in the continuity equation: textbook SPH, which has no FIT, goes unstable in the dam
    /// break at N = 40 with the normal mirror there.) With [`Walls::Adjoint`] the FIT and the
    /// continuity equation see the wall's own velocity instead, and only the viscous term's
    /// u_i − u_j the mirror. [`Walls::Dynamic`] keeps the walls' own p and ρ unless `extrapolate`.
    fn walls(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        halo: &mut dyn Halo<T, D>,
        extrapolate: bool,
    ) -> Result<(), Error> {
        let b = self.physics.body().acceleration();
        let sph = &self.sph;
        let nb = &self.pairs;
        let eos = self.eos;
        let (x, p, rho, u, tag) = (
            particles.x(),
            particles.p(),
            particles.rho(),
            particles.u(),
            particles.extra(),
        );
        let zero = SVector::<T, D>::zeros();
        let two = T::of(2.0);
        let adjoint_walls = self.params.walls != Walls::Mirrored;
        let extrapolate = extrapolate || self.params.walls != Walls::Dynamic;
        // w only for the fluid neighbours: a kernel evaluated by the traversal would also run
        // for the wall-wall pairs this pass discards.
        let op = sph.sum_skipping(
            |i| (!tag[i].wall).then_some((T::zero(), zero, zero)),
            |_| (T::zero(), T::zero(), zero, zero),
            move |(sw, sp, su, sr), _, j, rij, r| {
                if !tag[j].wall {
                    let wv = sph.w(r);
                    *sw += wv;
                    *sp += p[j] * wv;
                    *su += u[j] * wv;
                    *sr += rij * (rho[j] * wv);
                }
            },
            move |i, (sw, sp, su, sr)| {
                let own = tag[i].wall_velocity;
                if sw > T::zero() {
                    let fluid = su / sw;
                    let full = own * two - fluid;
                    let len = norm(&sr);
                    let slip = if adjoint_walls {
                        own
                    } else if tag[i].slip && len > T::zero() {
                        let n = sr / len;
                        fluid - n * (two * (fluid - own).dot(&n))
                    } else {
                        full
                    };
                    ((sp + b.dot(&sr)) / sw, full, slip)
                } else {
                    (eos.p_background, own, own)
                }
            },
        );
        let w = &mut self.work;
        let outs = (&mut w.wall_p[..], &mut w.wall_u[..], &mut w.wall_slip[..]);
        sph.gather(self.par, nb, x, &op, outs)?;
        let c = particles.columns_mut();
        for i in 0..c.x.len() {
            if c.extra[i].wall {
                if extrapolate {
                    c.p[i] = w.wall_p[i];
                    c.rho[i] = eos.density(w.wall_p[i]).max(eos.rho0 * T::of(0.1));
                }
                c.u[i] = w.wall_u[i];
            }
        }
        // A wall ghost's sums saw a cut support: its owner's values (and the slip velocity the
        // FIT reads).
        halo.exchange(&mut [
            HaloColumn::Scalar(c.p),
            HaloColumn::Scalar(c.rho),
            HaloColumn::Vector(c.u),
            HaloColumn::Vector(&mut w.wall_u),
            HaloColumn::Vector(&mut w.wall_slip),
        ])
    }

    /// Rates dρ/dt, dp/dt, du/dt of every fluid particle at the current state.
    /// The rates at the particles' state into the work columns, all of them or only dρ/dt and
    /// dp/dt ([`Want`]); those two come from the same sums, term for term, either way. (A run-time
    /// test, not a const parameter: the per-pair tests cost nothing measurable in instructions,
    /// and a second instance of this function costs about a quarter more build time.)
    fn evaluate(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        want: Want,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        let momentum = want == Want::All;
        // The walls' own velocity in the FIT and the continuity (`Walls`).
        let adjoint_walls = self.params.walls != Walls::Mirrored;
        // Walls with a continuity equation (and energy) of their own.
        let dynamic = self.params.walls == Walls::Dynamic;
        self.refresh_pairs(particles.x())?;
        self.walls(particles, halo, false)?;
        {
            let c = particles.columns_mut();
            for ((v, &m), &rho) in c.vol.iter_mut().zip(c.m.iter()).zip(c.rho.iter()) {
                *v = m / rho;
            }
        }
        let (sph, nb, par) = (&self.sph, &self.pairs, self.par);
        let c2 = self.eos.c0 * self.eos.c0;
        // The weights of every sum with w below: one pass of kernel evaluations for all of them.
        let relax = <S::Relaxation as Relaxation<T>>::ON && momentum;
        if !self.params.textbook || relax {
            sph.weigh(
                par,
                nb,
                particles.x(),
                particles.vol(),
                &mut self.work.weights,
            )?;
        }
        // FIT (or its textbook replacement).
        {
            let c = particles.columns_mut();
            // The walls' velocity in the FIT and the continuity equation (`walls`).
            if self.params.textbook {
                c.rho_f.copy_from_slice(c.rho);
                c.p_f.copy_from_slice(c.p);
                c.u_f.copy_from_slice(c.u);
                if adjoint_walls {
                    for i in 0..c.x.len() {
                        if c.extra[i].wall {
                            c.u_f[i] = self.work.wall_slip[i];
                        }
                    }
                }
            } else {
                let slip = adjoint_walls || c.extra.iter().any(|t| t.wall && t.slip);
                if slip {
                    for i in 0..c.x.len() {
                        if c.extra[i].wall {
                            c.u[i] = self.work.wall_slip[i];
                        }
                    }
                }
                let f = Fields::textbook(c.x, c.vol, c.rho, c.p, c.u);
                let out = FluidOutputs {
                    rho: c.rho_f,
                    p: c.p_f,
                    u: c.u_f,
                };
                let form = self.params.fit_form;
                sph.fit_weighted(par, nb, &self.work.weights, form, &f, out)?;
                if slip {
                    let seen = if adjoint_walls {
                        &self.work.wall_slip
                    } else {
                        &self.work.wall_u
                    };
                    for i in 0..c.x.len() {
                        if c.extra[i].wall {
                            c.u[i] = self.work.wall_u[i];
                            // A dynamic wall keeps the FIT's ũ, as a fluid particle does.
                            if !dynamic {
                                c.u_f[i] = seen[i];
                            }
                        }
                    }
                }
                halo.exchange(&mut [
                    HaloColumn::Scalar(c.rho_f),
                    HaloColumn::Scalar(c.p_f),
                    HaloColumn::Vector(c.u_f),
                ])?;
            }
        }
        let bound = T::of(0.95 * D as f64);
        if S::SURFACE_ON_W || S::SURFACE_CORRECTED.is_some() {
            // ∇·r with w: below 0.95 ν the support is truncated by a free surface.
            let (x, vol, tag) = (particles.x(), particles.vol(), particles.extra());
            let op = sph.sum_kernel_skipping(
                |i| tag[i].wall.then_some(T::of(D as f64)),
                |_| T::zero(),
                |r| sph.grad_factor_w(r),
                move |d, _, j, _, r, g| {
                    if r > T::zero() {
                        *d -= g * vol[j] * r * r;
                    }
                },
                |_, d| d,
            );
            sph.gather(par, nb, x, &op, &mut self.work.near[..])?;
            halo.exchange(&mut [HaloColumn::Scalar(&mut self.work.near)])?;
        }
        #[cfg(feature = "alloc")]
        if let Some(degree) = S::SURFACE_CORRECTED {
            let (x, vol, tag) = (particles.x(), particles.vol(), particles.extra());
            {
                // The least ∇·r within the support: φ_n's rows are cut wherever a neighbour's
                // support is.
                let near = &self.work.near;
                let op = sph
                    .sum_skipping(
                        |i| tag[i].wall.then_some(T::of(D as f64)),
                        |i| near[i],
                        move |m, _, j, _, _| {
                            if !tag[j].wall {
                                *m = m.min(near[j]);
                            }
                        },
                        |_, m| m,
                    )
                    // A minimum, not a kernel sum: it reads every candidate.
                    .every_pair();
                sph.gather(par, nb, x, &op, &mut self.work.surface_reach[..])?;
            }
            let near = &self.work.surface_reach;
            let truncated = |i: usize| !tag[i].wall && near[i] < bound;
            let (c, uncorrected) = sph.corrections_where(
                par,
                nb,
                x,
                vol,
                degree,
                if S::SURFACE_CONSISTENT {
                    Targets::Identity
                } else {
                    Targets::Kernels
                },
                truncated,
            )?;
            self.work.surface = Some(c);
            self.work.uncorrected = uncorrected;
        }
        let w = &mut self.work;
        let fields = particles.fields();
        if P::Diffusion::ON {
            // The barotropic forms need κ_s alone: their net term is L(κ_s, p|φ) (`Diffusion`).
            let thermal = !P::Diffusion::BAROTROPIC;
            for i in 0..fields.len() {
                w.kappa[i] = (fields.rho[i] * c2).recip();
                if thermal {
                    w.inv_rho[i] = fields.rho[i].recip();
                }
            }
            if self.params.textbook {
                w.kappa_f.copy_from_slice(&w.kappa);
                w.inv_rho_f.copy_from_slice(&w.inv_rho);
            } else {
                let form = self.params.fit_form;
                let ws = &w.weights;
                sph.fit_scalar_weighted(par, nb, ws, form, &w.kappa, &mut w.kappa_f)?;
                if thermal {
                    sph.fit_scalar_weighted(par, nb, ws, form, &w.inv_rho, &mut w.inv_rho_f)?;
                }
                let mut columns = [
                    HaloColumn::Scalar(&mut w.kappa_f),
                    HaloColumn::Scalar(&mut w.inv_rho_f),
                ];
                halo.exchange(&mut columns[..if thermal { 2 } else { 1 }])?;
            }
        }
        if P::Viscosity::ON && !P::Viscosity::LAPLACIAN && momentum {
            sph.velocity_gradient(par, nb, &fields, &mut w.grad_u)?;
            let mu = self.physics.viscosity().mu();
            let third = T::of(2.0 / D as f64);
            for (s, g) in w.sigma.iter_mut().zip(w.grad_u.iter()) {
                *s = (g + g.transpose() - SMatrix::identity() * (g.trace() * third)) * mu;
            }
            halo.exchange(&mut [HaloColumn::Matrix(&mut w.sigma)])?;
        }
        let tag = particles.extra();
        let mu = self.physics.viscosity().mu();
        let b = self.physics.body().acceleration();
        let (alpha, gamma) = (
            self.physics.diffusion().alpha(),
            self.physics.diffusion().gamma(),
        );
        let half = T::of(0.5);
        let Fields {
            x,
            vol,
            rho,
            p,
            u,
            rho_f,
            p_f,
            u_f,
        } = fields;
        for (a, (&pi, &ri)) in w.p_over_rho.iter_mut().zip(p.iter().zip(rho)) {
            let pm = if <P::Tensile as Tensile>::ON {
                pi.max(T::zero())
            } else {
                pi
            };
            *a = pm / ri;
        }
        let a_col = &w.p_over_rho;
        // A wall's own velocity (`walls`).
        let own_u = &w.wall_slip;
        // Read per pair only where a wall is free-slip.
        let any_slip = tag.iter().any(|t| t.slip);
        let sigma = &w.sigma;
        let near = &w.near;
        let reach = &w.surface_reach;
        // A fluid particle whose support, or a neighbour's, is truncated: φ_n's rows are cut
        // wherever a neighbour's support is (`reach` is the least ∇·r within the support).
        let corrected_row =
            move |i: usize| S::SURFACE_CORRECTED.is_some() && !tag[i].wall && reach[i] < bound;
        // A consistent row (ConsistentSurface) takes its ∇·u and pressure force from the
        // surface pass below instead of this one.
        let consistent_row = move |i: usize| S::SURFACE_CONSISTENT && corrected_row(i);
        // L(κ_s, p|φ) and L(1/ρ, ρ|φ) of (4.7).
        let l_p = LaplacianInputs {
            kappa: &w.kappa,
            kappa_f: &w.kappa_f,
            p,
            p_f,
        };
        let l_rho = LaplacianInputs {
            kappa: &w.inv_rho,
            kappa_f: &w.inv_rho_f,
            p: rho,
            p_f: rho_f,
        };
        // ρ₀ b, read by `Diffusion::HYDROSTATIC` alone.
        let rho_b = b * self.eos.rho0;
        let zero = SVector::<T, D>::zeros();
        let adjoint = S::ADJOINT;
        let on_w = S::DISSIPATION_ON_W;
        // Walls::Adjoint: the walls have no energy, so no Q of theirs (`Walls`).
        let cut_walls = self.params.walls == Walls::Adjoint;
        let wall_q = move |j: usize| !(cut_walls && tag[j].wall);
        // The pressure the momentum equation sees: max(p, 0) under the pressure floor (read by
        // the consistent rows only).
        #[cfg(feature = "alloc")]
        let pm = move |i: usize| {
            if <P::Tensile as Tensile>::ON {
                p[i].max(T::zero())
            } else {
                p[i]
            }
        };
        // The corrected kernels of this pass (CorrectedSurface; the consistent rows of
        // ConsistentSurface have their own pass below).
        #[cfg(feature = "alloc")]
        let surface = if S::SURFACE_CORRECTED.is_some() && !S::SURFACE_CONSISTENT {
            w.surface.as_ref()
        } else {
            None
        };
        // t = T/ρ with T = −pI + σ: the adjoint momentum of both terms in one tensor.
        let t_of = move |i: usize| {
            let pt = SMatrix::<T, D, D>::identity() * -a_col[i];
            if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                pt + sigma[i] / rho[i]
            } else {
                pt
            }
        };
        let op = sph.sum_kernel_skipping(
            // The adjoint's momentum needs Q of mirrored walls too, and dynamic walls their rates.
            move |i| {
                (tag[i].wall && !dynamic && !(adjoint && momentum))
                    .then(|| (T::zero(), T::zero(), zero, zero))
            },
            // A dynamic wall's continuity sees its own velocity, not the mirror.
            move |i| Pair {
                ai: a_col[i],
                bi: rho_f[i],
                ui: if dynamic && tag[i].wall {
                    own_u[i]
                } else {
                    u[i]
                },
                ufi: u_f[i],
                wall: tag[i].wall,
                ..Pair::default()
            },
            // ∇φ_N's factor, evaluated over a batch of candidates by a Verlet list.
            |r| sph.grad_factor(r),
            move |s, i, j, rij, r, g_phi| {
                // The dissipative pair sums, with gd = ∇-factor × V_j (none in a wall's rates).
                let dissipate = |s: &mut Pair<T, D>, gd: T| {
                    if s.wall {
                        return;
                    }
                    // A free-slip wall exerts no viscous force (Adami et al. 2012).
                    if P::Viscosity::ON
                        && P::Viscosity::LAPLACIAN
                        && momentum
                        && !(any_slip && tag[j].slip)
                    {
                        // constant μ: ⟨μ⟩ = μ, so the pair term is 2μ[(u_i−u_j) + (ũ_i−ũ_j)]/2
                        // A dynamic wall's ũ is a FIT; its no-slip is its own velocity.
                        let ufj = if dynamic && tag[j].wall {
                            own_u[j]
                        } else {
                            u_f[j]
                        };
                        s.lap_u += ((s.ui - u[j]) + (s.ufi - ufj)) * gd;
                    }
                    if P::Diffusion::ON && P::Diffusion::HYDROSTATIC {
                        // Less the resting column's pair difference ρ₀ b·r_ij.
                        s.lap_p += laplacian_pair_less(&l_p, i, j, rho_b.dot(rij)) * gd;
                    } else if P::Diffusion::ON {
                        s.lap_p += laplacian_pair(&l_p, i, j) * gd;
                        if !P::Diffusion::BAROTROPIC {
                            s.lap_rho += laplacian_pair(&l_rho, i, j) * gd;
                        }
                    }
                };
                #[cfg(feature = "alloc")]
                if let Some(c) = surface {
                    let (ci, cj) = (corrected_row(i), corrected_row(j));
                    if ci || cj {
                        // Row i's kernel ∇φ_ij V_j for its D and first term; for Q, the
                        // transposed kernel −∇φ_ji V_j, each with its own row's correction.
                        // Scratch on the stack: the accumulator stays plain data for every
                        // other pair.
                        let mut buf = [T::zero(); MAX_SIDE];
                        let plain = if r > T::zero() {
                            rij * (g_phi * vol[j])
                        } else {
                            zero
                        };
                        let gi = if ci {
                            sph.corrected_gradient::<true>(c, i, rij, r, &mut buf) * vol[j]
                        } else {
                            plain
                        };
                        let gj = if cj {
                            -sph.corrected_gradient::<true>(c, j, &-*rij, r, &mut buf) * vol[j]
                        } else {
                            plain
                        };
                        s.div += (s.ui - u_f[j]).dot(&gi) * rho_f[j];
                        s.grad += gi * rho_f[j];
                        if !wall_q(j) {
                            // A wall's Q is not summed (`Walls::Adjoint`).
                        } else if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                            s.q -= mat_vec(&t_of(j), &gj);
                        } else {
                            s.q += gj * a_col[j];
                        }
                        if r > T::zero() {
                            let gd = if on_w {
                                sph.grad_factor_w(r) * vol[j]
                            } else {
                                g_phi * vol[j]
                            };
                            dissipate(s, gd);
                        }
                        return;
                    }
                }
                if r > T::zero() {
                    let truncated = S::SURFACE_ON_W && (near[i] < bound || near[j] < bound);
                    let gv = if truncated {
                        sph.grad_factor_w(r) * vol[j]
                    } else {
                        g_phi * vol[j]
                    };
                    // The dissipative pair sums' kernel.
                    let gd = if on_w && !truncated {
                        sph.grad_factor_w(r) * vol[j]
                    } else {
                        gv
                    };
                    s.div += divergence_term(s.ui, u_f[j], rho_f[j], rij, gv);
                    if !momentum {
                        // dρ/dt and dp/dt only.
                    } else if adjoint {
                        if !s.wall {
                            s.grad += rij * (gv * rho_f[j]);
                        }
                        if !wall_q(j) {
                            // A wall's Q is not summed (`Walls::Adjoint`).
                        } else if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                            s.q -= mat_vec(&t_of(j), &(rij * gv));
                        } else {
                            s.q += rij * (gv * a_col[j]);
                        }
                    } else if !s.wall {
                        s.grad += gradient_term(s.ai, s.bi, a_col[j], rho_f[j], rij, gv);
                        if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                            s.stress += stress_term(
                                &(sigma[i] / rho[i]),
                                s.bi,
                                &sigma[j],
                                rho[j],
                                rho_f[j],
                                rij,
                                gv,
                            );
                        }
                    }
                    dissipate(s, gd);
                }
            },
            move |i, s| {
                if tag[i].wall && !dynamic {
                    return (
                        T::zero(),
                        T::zero(),
                        zero,
                        if wall_q(i) { s.q } else { zero },
                    );
                }
                let div = if consistent_row(i) {
                    T::zero()
                } else {
                    -s.div / rho[i]
                };
                let mut pr = -div;
                // A (dynamic) wall's own rates carry no diffusion: its support is cut by the
                // wall's outer side, where the diffusion of its hydrostatic density has nothing to
                // balance it, and a resting tank moves (`docs/dam_break.md`, section 7).
                if P::Diffusion::ON && !tag[i].wall {
                    pr += if P::Diffusion::BAROTROPIC {
                        (gamma - T::one()) * alpha * half * s.lap_p
                    } else {
                        gamma * alpha * half * s.lap_p - alpha * half * s.lap_rho
                    };
                }
                let drho = if P::Diffusion::BAROTROPIC {
                    rho[i] * pr
                } else {
                    -rho[i] * div
                };
                let dp = rho[i] * c2 * pr;
                if tag[i].wall {
                    // Its ũ is a FIT of its neighbours' u, so its Q is in ⟨Q⟩.
                    return (drho, dp, zero, s.q);
                }
                let mut a = if !momentum {
                    zero
                } else if adjoint {
                    // D'(T)/ρ without its −⟨Q⟩ part, which the next pass subtracts.
                    let first = if consistent_row(i) {
                        zero
                    } else if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                        mat_vec(&t_of(i), &s.grad)
                    } else {
                        s.grad * (-s.ai)
                    };
                    let visc = if P::Viscosity::ON && P::Viscosity::LAPLACIAN {
                        s.lap_u * mu
                    } else {
                        zero
                    };
                    (first + visc) / rho[i]
                } else {
                    let visc = if P::Viscosity::LAPLACIAN {
                        s.lap_u * mu
                    } else {
                        s.stress
                    };
                    (visc - s.grad) / rho[i]
                };
                if P::Body::ON {
                    a += b;
                }
                (drho, dp, a, s.q)
            },
        );
        let outs = (&mut w.drho[..], &mut w.dp[..], &mut w.du[..], &mut w.q[..]);
        sph.gather(par, nb, x, &op, outs)?;
        if S::ADJOINT && momentum && !self.params.textbook {
            halo.exchange(&mut [HaloColumn::Vector(&mut w.q)])?;
        }
        if S::ADJOINT && momentum {
            // du −= ⟨Q⟩ (the FIT of Q; Q itself for textbook SPH).
            let (q, du) = (&w.q, &mut w.du);
            if self.params.textbook {
                for (i, (d, qi)) in du.iter_mut().zip(q.iter()).enumerate() {
                    if !tag[i].wall && !consistent_row(i) {
                        *d -= qi;
                    }
                }
            } else {
                if self.params.fit_form == FitForm::Difference {
                    // With the difference FIT, ⟨ρ⟩ũ = Σ_j w_ij m_j u_j + (1 − s_i)ρ_i u_i
                    // (s_i = Σ_j w_ij V_j), so the adjoint takes Q in the same form:
                    // ⟨Q⟩_i = Q_i − Σ_j (Q_i − Q_j) w_ij V_j.
                    let op = sph.weighted(
                        move |i| tag[i].wall.then_some(zero),
                        |_| zero,
                        move |s, i, j, wv| *s += (q[j] - q[i]) * wv,
                        move |i, s| q[i] + s,
                    );
                    sph.replay(par, nb, &w.weights, &op, &mut w.q_f[..])?;
                } else {
                    let op = sph.weighted(
                        move |i| tag[i].wall.then_some(zero),
                        |_| zero,
                        move |s, _, j, wv| *s += q[j] * wv,
                        |_, s| s,
                    );
                    sph.replay(par, nb, &w.weights, &op, &mut w.q_f[..])?;
                }
                for (i, (d, qf)) in du.iter_mut().zip(w.q_f.iter()).enumerate() {
                    if !tag[i].wall && !consistent_row(i) {
                        *d -= qf;
                    }
                }
            }
        }
        #[cfg(feature = "alloc")]
        if let (true, Some(c)) = (S::SURFACE_CONSISTENT, &w.surface) {
            // The consistent rows in difference form with ∇̃w corrected towards ∇δ.
            let k = c.basis().len();
            let sigma = &w.sigma;
            let op = sph.sum_skipping(
                move |i| (!consistent_row(i)).then_some((T::zero(), zero)),
                |_| (T::zero(), zero, alloc::vec![T::zero(); k]),
                move |(div, force, buf): &mut (T, SVector<T, D>, Vec<T>), i, j, rij, r| {
                    let g = sph.corrected_gradient::<false>(c, i, rij, r, buf) * vol[j];
                    *div += (u[j] - u[i]).dot(&g);
                    *force -= g * (pm(j) - pm(i));
                    if P::Viscosity::ON && !P::Viscosity::LAPLACIAN {
                        *force += mat_vec(&(sigma[j] - sigma[i]), &g);
                    }
                },
                |_, (div, force, _)| (div, force),
            );
            let outs = (&mut w.surface_div[..], &mut w.surface_force[..]);
            sph.gather(par, nb, x, &op, outs)?;
            for i in 0..x.len() {
                if consistent_row(i) {
                    let div = w.surface_div[i];
                    w.drho[i] -= rho[i] * div;
                    w.dp[i] -= rho[i] * c2 * div;
                    w.du[i] += w.surface_force[i] / rho[i];
                }
            }
        }
        if relax {
            // v = (I − S)^{N+1} u by N + 1 Shepard passes, then du −= χ v.
            let chi = self.scheme.relaxation().chi();
            w.relax.copy_from_slice(u);
            for _ in 0..=N {
                {
                    let v = &w.relax;
                    let op = sph.weighted(
                        |_| None,
                        |_| (zero, T::zero()),
                        move |(s, d), _, j, wv| {
                            *s += v[j] * wv;
                            *d += wv;
                        },
                        move |i, (s, d)| v[i] - s / d,
                    );
                    sph.replay(par, nb, &w.weights, &op, &mut w.relax_next[..])?;
                }
                halo.exchange(&mut [HaloColumn::Vector(&mut w.relax_next)])?;
                core::mem::swap(&mut w.relax, &mut w.relax_next);
            }
            for ((d, v), t) in w.du.iter_mut().zip(w.relax.iter()).zip(tag) {
                if !t.wall {
                    *d -= v * chi;
                }
            }
        }
        Ok(())
    }

    /// y = y⁰ + h·k for the fluid particles. [`Stage::Half`] moves positions with uⁿ;
    /// [`Stage::Full`] with (uⁿ + uⁿ⁺¹)/2, which makes the scheme position Verlet: its step
    /// matrix for an undamped oscillation has determinant 1 and is stable for ωΔt < 2. (The
    /// explicit midpoint rule, xⁿ⁺¹ = xⁿ + Δt u^{n+½}, amplifies every oscillation by
    /// √(1 + (ωΔt)⁴/4) per step, which the acoustic modes of weakly compressible SPH do not
    /// survive.) [`Stage::Kick`] is the full step of u and x only: the kick of
    /// [`Integrator::Symplectic`], whose ρ and p keep their half-step values for the second drift.
    fn advance(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        h: T,
        stage: Stage,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        let w = &self.work;
        let c = particles.columns_mut();
        let half = T::of(0.5);
        let dynamic = self.params.walls == Walls::Dynamic;
        for i in 0..c.x.len() {
            if c.extra[i].wall {
                if dynamic && stage != Stage::Kick {
                    c.rho[i] = w.rho0[i] + w.drho[i] * h;
                    c.p[i] = w.p0[i] + w.dp[i] * h;
                    if let Some(kappa) = self.params.wall_cap {
                        self.eos
                            .cap_wall(kappa, w.wall_p[i], &mut c.rho[i], &mut c.p[i]);
                    }
                }
                continue;
            }
            let u_new = w.u0[i] + w.du[i] * h;
            c.x[i] = if stage == Stage::Half {
                w.x0[i] + w.u0[i] * h
            } else {
                w.x0[i] + (w.u0[i] + u_new) * (h * half)
            };
            c.u[i] = u_new;
            if stage != Stage::Kick {
                c.rho[i] = w.rho0[i] + w.drho[i] * h;
                c.p[i] = w.p0[i] + w.dp[i] * h;
            }
        }
        halo.exchange(&mut [
            HaloColumn::Vector(c.x),
            HaloColumn::Vector(c.u),
            HaloColumn::Scalar(c.rho),
            HaloColumn::Scalar(c.p),
        ])
    }

    /// The second drift of [`Integrator::Symplectic`]: ρ and p by half a step with the rates at
    /// (xⁿ⁺¹, uⁿ⁺¹).
    fn drift_fields(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        h: T,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        let w = &self.work;
        let c = particles.columns_mut();
        let dynamic = self.params.walls == Walls::Dynamic;
        for i in 0..c.x.len() {
            if c.extra[i].wall && !dynamic {
                continue;
            }
            c.rho[i] += w.drho[i] * h;
            c.p[i] += w.dp[i] * h;
            if let (true, Some(kappa)) = (c.extra[i].wall, self.params.wall_cap) {
                self.eos
                    .cap_wall(kappa, w.wall_p[i], &mut c.rho[i], &mut c.p[i]);
            }
        }
        halo.exchange(&mut [HaloColumn::Scalar(c.rho), HaloColumn::Scalar(c.p)])
    }

    /// Fickian shifting δr = −A h² ∇C, ∇C_i = Σ_j V_j ∇w_ij, capped at 0.1 h; with
    /// [`Shifting::SURFACE`], projected onto the tangent where ∇·r_i = −Σ_j V_j r_ij·∇w_ij is
    /// below the threshold (the same pass computes both sums).
    fn shift(
        &mut self,
        particles: &mut ModelParticles<T, D, M::Particles>,
        halo: &mut dyn Halo<T, D>,
    ) -> Result<(), Error> {
        self.refresh_pairs(particles.x())?;
        let h = self.sph.h();
        let a = self.physics.shifting().coefficient() * h * h;
        let threshold = self.physics.shifting().surface_threshold();
        let cap = T::of(0.1) * h;
        let (x, vol, tag) = (particles.x(), particles.vol(), particles.extra());
        let sph = &self.sph;
        let op = sph.sum_kernel_skipping(
            |i| tag[i].wall.then(SVector::<T, D>::zeros),
            |_| (SVector::<T, D>::zeros(), T::zero()),
            |r| sph.grad_factor_w(r),
            move |(g, div), _, j, rij, r, gw| {
                if r > T::zero() {
                    let gv = gw * vol[j];
                    *g += rij * gv;
                    if P::Shifting::SURFACE {
                        *div -= gv * r * r;
                    }
                }
            },
            move |_, (g, div)| {
                let mut d = g * (-a);
                if P::Shifting::SURFACE && div < threshold {
                    let len = norm(&g);
                    if len > T::zero() {
                        let n = g / len;
                        d -= n * n.dot(&d);
                    }
                }
                let len = norm(&d);
                if len > cap {
                    d *= cap / len;
                }
                d
            },
        );
        sph.gather(self.par, &self.pairs, x, &op, &mut self.work.shift[..])?;
        let c = particles.columns_mut();
        for (x, d) in c.x.iter_mut().zip(self.work.shift.iter()) {
            *x += d;
        }
        halo.exchange(&mut [HaloColumn::Vector(c.x)])
    }

    /// The first fluid particle (or dynamic wall) with a non-finite field, a density outside the band, a speed
    /// above the Mach limit or a position outside a non-periodic domain.
    fn check(
        &self,
        particles: &ModelParticles<T, D, M::Particles>,
        halo: &dyn Halo<T, D>,
    ) -> Result<(), Error> {
        let (lo, hi) = (
            self.params.density_band.0 * self.eos.rho0,
            self.params.density_band.1 * self.eos.rho0,
        );
        let max_speed2 = {
            let v = self.params.max_mach * self.eos.c0;
            v * v
        };
        let unstable = |index, quantity, value: T| Error::Unstable {
            step: self.steps,
            time: self.time.as_f64(),
            index,
            quantity,
            value: value.as_f64(),
        };
        let dynamic = self.params.walls == Walls::Dynamic;
        for i in 0..particles.len() {
            if halo.is_ghost(i) {
                continue;
            }
            if particles.extra()[i].wall {
                // A dynamic wall's own ρ and p, the rest prescribed.
                let (rho, p) = (particles.rho()[i], particles.p()[i]);
                if dynamic && !(rho >= lo && rho <= hi) {
                    return Err(unstable(i, Quantity::Density, rho));
                }
                if dynamic && !p.is_finite() {
                    return Err(unstable(i, Quantity::Pressure, p));
                }
                continue;
            }
            let x = particles.x()[i];
            if let Some(v) = x.iter().find(|v| !v.is_finite()) {
                return Err(unstable(i, Quantity::Position, *v));
            }
            if let Err(Error::OutsideDomain { coordinate, .. }) = self.domain.check(i, &x) {
                return Err(unstable(i, Quantity::Position, T::of(coordinate)));
            }
            let u = particles.u()[i];
            if let Some(v) = u.iter().find(|v| !v.is_finite()) {
                return Err(unstable(i, Quantity::Velocity, *v));
            }
            let speed2 = u.dot(&u);
            if speed2 > max_speed2 {
                return Err(unstable(i, Quantity::Velocity, speed2.sqrt()));
            }
            let rho = particles.rho()[i];
            if !(rho >= lo && rho <= hi) {
                return Err(unstable(i, Quantity::Density, rho));
            }
            let p = particles.p()[i];
            if !p.is_finite() {
                return Err(unstable(i, Quantity::Pressure, p));
            }
        }
        Ok(())
    }
}
