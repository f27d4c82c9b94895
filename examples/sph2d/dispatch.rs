//! From the run-time choice (filter, order, physical terms) to one monomorphised model: the
//! filters come from the library's catalogue, every (viscosity, diffusion, shifting) is its own
//! model type, so a term that is off is absent from the compiled step.

use crate::cli::{Config, SchemeName, TensileName, ViscousForm};
use crate::report;
use sphi::Filter;
use sphi::model::{
    Adjoint, BodyForce, Diffusion, FickianShifting, LaplacianViscosity, Newtonian, NoDiffusion,
    NoShifting, NoTensileTreatment, Paper, PressureFloor, Scheme, Shifting, SurfaceShifting,
    Tensile, Terms, ThermalDiffusion, UniformBody, Viscosity,
};
use sphi::scene::wall_layers;

/// Adiabatic index γ of the thermal-diffusion terms.
pub const GAMMA: f64 = 1.4;

/// The filter table: names, highest order, and the dispatch to `physics::<F, N>`.
macro_rules! table {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        /// The filters the driver offers.
        pub const FILTER_NAMES: &[&str] = &[$($name),*];

        /// The highest order the driver runs for `filter`.
        pub fn max_order(filter: &str) -> Option<usize> {
            match filter {
                $($name => [$($n),*].last().copied(),)*
                _ => None,
            }
        }

        /// Runs the configuration with its monomorphised filter and order.
        pub fn dispatch(cfg: &Config) -> Result<String, String> {
            match (cfg.filter.as_str(), cfg.order) {
                $($(($name, $n) => physics::<$f, $n>(cfg),)*)*
                (f, n) => Err(format!("order {n} is not admissible for {f}")),
            }
        }
    };
}

// Every fixed filter, the Gaussian (cut at 4h) and one rational filter: the build time of the
// driver grows with each (filter, order) it compiles.
sphi::filters! {table: "gaussian", "wendland-c2", "wendland-c4", "wendland-c6", "cubic-spline",
"quintic-spline", "polynomial-7", "rational-9"}

fn physics<F: Filter, const N: usize>(cfg: &Config) -> Result<String, String> {
    // Textbook SPH has the same operators in both schemes: one monomorphisation serves.
    match (cfg.scheme, cfg.baseline) {
        (SchemeName::Adjoint, false) => terms::<F, N, Adjoint>(cfg),
        _ => terms::<F, N, Paper>(cfg),
    }
}

fn terms<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    cfg: &Config,
) -> Result<String, String> {
    macro_rules! with_terms {
        ($v:ty) => {
            match (cfg.diffusion > 0.0, cfg.shifting > 0.0) {
                (true, true) => run::<
                    F,
                    N,
                    S,
                    $v,
                    ThermalDiffusion<f64>,
                    FickianShifting<f64>,
                    NoTensileTreatment,
                >(cfg),
                (true, false) => {
                    run::<F, N, S, $v, ThermalDiffusion<f64>, NoShifting, NoTensileTreatment>(cfg)
                }
                (false, true) => {
                    run::<F, N, S, $v, NoDiffusion, FickianShifting<f64>, NoTensileTreatment>(cfg)
                }
                (false, false) => {
                    run::<F, N, S, $v, NoDiffusion, NoShifting, NoTensileTreatment>(cfg)
                }
            }
        };
    }
    if cfg.scene.scene(cfg.mach, cfg.tensile).info().free_surface {
        // A free surface: Laplacian (artificial) viscosity, the diffusion type always (δ = 0 is
        // α = 0), shifting projected at the surface, the chosen tensile treatment: four models
        // per (filter, order, scheme) instead of sixteen.
        type L = LaplacianViscosity<f64>;
        type H = ThermalDiffusion<f64>;
        type Sh = SurfaceShifting<f64>;
        return match (cfg.shifting > 0.0, cfg.tensile) {
            (true, TensileName::Floor) => run::<F, N, S, L, H, Sh, PressureFloor>(cfg),
            (true, TensileName::None) => run::<F, N, S, L, H, Sh, NoTensileTreatment>(cfg),
            (false, TensileName::Floor) => run::<F, N, S, L, H, NoShifting, PressureFloor>(cfg),
            (false, TensileName::None) => run::<F, N, S, L, H, NoShifting, NoTensileTreatment>(cfg),
        };
    }
    match cfg.viscosity {
        ViscousForm::Laplacian => with_terms!(LaplacianViscosity<f64>),
        ViscousForm::Stress => with_terms!(Newtonian<f64>),
    }
}

/// Builds the scene and its physics. Every scene gets the same body-force type (zero where a
/// scene has none) to halve the number of monomorphisations; the library's `NoBodyForce`
/// removes the term entirely (see `benches/steps.rs`).
fn run<F, const N: usize, Sc, V, H, S, W>(cfg: &Config) -> Result<String, String>
where
    F: Filter,
    Sc: Scheme<f64> + Default,
    V: Viscosity<f64>,
    H: Diffusion<f64>,
    S: Shifting<f64>,
    W: Tensile + Default,
{
    let scene = cfg.scene.scene(cfg.mach, cfg.tensile);
    let layers = wall_layers(cfg.hdx * F::SUPPORT);
    let setup = scene
        .setup(cfg.resolution, layers)
        .map_err(|e| e.to_string())?;
    let h = cfg.hdx * setup.dx;
    let physics = Terms::new(
        V::with_mu(setup.mu),
        H::from_delta(cfg.diffusion, h, setup.eos.c0, GAMMA),
        UniformBody::with_acceleration(setup.body),
        S::with_coefficient(cfg.shifting),
    )
    .with_tensile(W::default());
    report::run::<F, N, _, Sc>(cfg, &*scene, setup, layers, physics)
}
