//! From the run-time choice (filter, order, physical terms) to one monomorphised model: the
//! filters come from the library's catalogue, every (viscosity, diffusion, shifting) is its own
//! model type, so a term that is off is absent from the compiled step.
//!
//! Each model type costs about half a second of compilation on a 2-core machine, so the
//! default build compiles what the documented runs use (the filters `rational-9` and
//! `wendland-c6` at every order, Laplacian viscosity with or without shifting and diffusion, and
//! the dam break's free-surface set); `--features all-filters` adds every filter of the catalogue
//! and `--features all-terms` every physics bundle. A configuration that is not compiled in is
//! refused before the run with the feature that enables it.

use super::cli::{Config, DiffusionForm, SchemeName, TensileName, ViscousForm};
use super::report::{self, Summary};
use crate::backend::{Backend, Serial};
use sphi::Filter;
use sphi::model::{
    Adjoint, BodyForce, Diffusion, FickianShifting, LaplacianViscosity, NoDiffusion, NoShifting,
    NoTensileTreatment, Paper, Scheme, Shifting, Tensile, Terms, ThermalDiffusion, UniformBody,
    Viscosity,
};
use sphi::scene::wall_layers;

/// Adiabatic index γ of the thermal-diffusion terms.
pub const GAMMA: f64 = 1.4;

/// The filters the driver offers: names and highest orders, whether compiled in or not.
macro_rules! offered {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        /// The filters the driver offers (`--features all-filters` compiles every one).
        pub const FILTER_NAMES: &[&str] = &[$($name),*];

        /// The highest order the driver offers for `filter`.
        pub fn max_order(filter: &str) -> Option<usize> {
            match filter {
                $($name => Some(<$f as Filter>::MAX_ORDER),)*
                _ => None,
            }
        }
    };
}

// Every fixed filter, the Gaussian (cut at 4h) and one rational filter.
sphi::filters! {offered: "gaussian", "wendland-c2", "wendland-c4", "wendland-c6", "cubic-spline",
"quintic-spline", "polynomial-7", "rational-9"}

/// The filters compiled into this build: the dispatch to `physics::<F, N>`.
macro_rules! compiled {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        /// Runs the configuration with its monomorphised filter and order on `backend`.
        pub fn dispatch_on(cfg: &Config, backend: &mut dyn Backend<2>) -> Result<Summary, String> {
            match (cfg.filter.as_str(), cfg.order) {
                $($(($name, $n) => physics::<$f, $n>(cfg, backend),)*)*
                (f, _) => Err(format!(
                    "filter {f} is not compiled into this build of the driver: rebuild with --features all-filters"
                )),
            }
        }

        // Every compiled (filter, order) is admissible: the filter's tables are evaluated
        // here, at `cargo check` (so clippy with --all-features proves the whole catalogue
        // without compiling its models).
        const _: () = {$($(let _tables = sphi::Adf::<$f, 2, $n>::MOMENTS;)*)*};
    };
}

#[cfg(feature = "all-filters")]
sphi::filters! {compiled: "gaussian", "wendland-c2", "wendland-c4", "wendland-c6", "cubic-spline",
"quintic-spline", "polynomial-7", "rational-9"}
// The default SPH-i filter and the textbook baseline's, at every order.
#[cfg(not(feature = "all-filters"))]
sphi::filters! {compiled: "wendland-c6", "rational-9"}

/// Runs the configuration in this process.
pub fn dispatch(cfg: &Config) -> Result<Summary, String> {
    dispatch_on(cfg, &mut Serial::default())
}

fn physics<F: Filter, const N: usize>(
    cfg: &Config,
    backend: &mut dyn Backend<2>,
) -> Result<Summary, String> {
    // Textbook SPH has the same operators in both schemes: one monomorphisation serves.
    match (cfg.scheme, cfg.baseline) {
        (SchemeName::Adjoint, false) => terms::<F, N, Adjoint>(cfg, backend),
        _ => terms::<F, N, Paper>(cfg, backend),
    }
}

/// The message for a physics bundle that this build leaves out.
#[cfg_attr(feature = "all-terms", allow(dead_code))]
fn not_compiled(what: &str) -> String {
    format!(
        "{what} is not compiled into this build of the driver: rebuild with --features all-terms"
    )
}

fn terms<F: Filter, const N: usize, S: Scheme<f64> + Default>(
    cfg: &Config,
    backend: &mut dyn Backend<2>,
) -> Result<Summary, String> {
    type L = LaplacianViscosity<f64>;
    type H = ThermalDiffusion<f64>;
    type Fs = FickianShifting<f64>;
    type Nt = NoTensileTreatment;
    macro_rules! with_terms {
        ($v:ty) => {
            match (cfg.diffusion > 0.0, cfg.shifting > 0.0) {
                (true, true) => run::<F, N, S, $v, H, Fs, Nt>(cfg, backend),
                (true, false) => run::<F, N, S, $v, H, NoShifting, Nt>(cfg, backend),
                (false, true) => run::<F, N, S, $v, NoDiffusion, Fs, Nt>(cfg, backend),
                (false, false) => run::<F, N, S, $v, NoDiffusion, NoShifting, Nt>(cfg, backend),
            }
        };
    }
    if cfg.scene.scene(cfg.mach, cfg.tensile).info().free_surface {
        // A free surface: Laplacian (artificial) viscosity; the plain set first (the diffusion
        // left out at δ = 0; its hydrostatic form SPH-i's default with dynamic walls), then the
        // variants, with the thermal diffusion type always (δ = 0 is α = 0 there).
        let plain = cfg.shifting == 0.0 && cfg.tensile == TensileName::None;
        if plain {
            return match (cfg.diffusion_form, cfg.diffusion == 0.0) {
                #[cfg(feature = "all-terms")]
                (DiffusionForm::Barotropic, _) => {
                    use sphi::model::BarotropicDiffusion as Hb;
                    run::<F, N, S, L, Hb<f64>, NoShifting, Nt>(cfg, backend)
                }
                (DiffusionForm::Hydrostatic, _) => {
                    use sphi::model::HydrostaticDiffusion as Hh;
                    run::<F, N, S, L, Hh<f64>, NoShifting, Nt>(cfg, backend)
                }
                #[cfg(not(feature = "all-terms"))]
                (DiffusionForm::Barotropic, _) => Err(not_compiled("--diffusion-form barotropic")),
                (DiffusionForm::Thermal, true) => {
                    run::<F, N, S, L, NoDiffusion, NoShifting, Nt>(cfg, backend)
                }
                (DiffusionForm::Thermal, false) => {
                    run::<F, N, S, L, H, NoShifting, Nt>(cfg, backend)
                }
            };
        }
        // `cli::config` refuses the other forms with the variants already (for `--dry-run`).
        if cfg.diffusion_form != DiffusionForm::Thermal {
            return Err(cfg.diffusion_form.refused_with_variants());
        }
        #[cfg(feature = "all-terms")]
        {
            use sphi::model::{PressureFloor, SurfaceShifting};
            type Sh = SurfaceShifting<f64>;
            return match (cfg.shifting > 0.0, cfg.tensile) {
                (true, TensileName::Floor) => run::<F, N, S, L, H, Sh, PressureFloor>(cfg, backend),
                (true, TensileName::None) => run::<F, N, S, L, H, Sh, Nt>(cfg, backend),
                (false, _) => run::<F, N, S, L, H, NoShifting, PressureFloor>(cfg, backend),
            };
        }
        #[cfg(not(feature = "all-terms"))]
        return Err(not_compiled(if cfg.shifting > 0.0 {
            "--shifting on a free surface"
        } else {
            "--tensile floor"
        }));
    }
    match cfg.viscosity {
        ViscousForm::Laplacian => with_terms!(L),
        #[cfg(feature = "all-terms")]
        ViscousForm::Stress => with_terms!(sphi::model::Newtonian<f64>),
        #[cfg(not(feature = "all-terms"))]
        ViscousForm::Stress => Err(not_compiled("--viscosity stress")),
    }
}

/// Builds the scene and its physics. Every scene gets the same body-force type (zero where a
/// scene has none) to halve the number of monomorphisations; the library's `NoBodyForce`
/// removes the term entirely (see `benches/steps.rs`).
fn run<F, const N: usize, Sc, V, H, S, W>(
    cfg: &Config,
    backend: &mut dyn Backend<2>,
) -> Result<Summary, String>
where
    F: Filter,
    Sc: Scheme<f64> + Default,
    V: Viscosity<f64>,
    H: Diffusion<f64>,
    S: Shifting<f64>,
    W: Tensile + Default,
{
    let scene = cfg.scene.scene(cfg.mach, cfg.tensile);
    let layers = wall_layers(cfg.hdx * F::SUPPORT).map_err(|e| e.to_string())?;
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
    report::run::<F, N, _, Sc>(cfg, &*scene, setup, layers, physics, backend)
}
