//! Links `sphi` into a `#![no_std]` static library with its own panic handler and no
//! allocator, and exports C symbols so that the kernels are really monomorphised and kept.
#![no_std]

use nalgebra::Vector2;
use sphi::{Adf, Gaussian, Moments, Rational, WendlandC4, WendlandC6};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// φ₂ of Wendland C4 in 2D at q, in f32.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_phi_c4_2d(q: f32) -> f32 {
    Adf::<WendlandC4, 2, 2>::phi(q)
}

/// ∇φ₃ of Wendland C6 in 2D at separation (x, y) for h, in f64; x-component (NaN on bad h).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_grad_c6_2d(x: f64, y: f64, h: f64) -> f64 {
    match Adf::<WendlandC6, 2, 3>::scaled(h) {
        Ok(k) => k.gradient(&Vector2::new(x, y)).x,
        Err(_) => f64::NAN,
    }
}

/// dφ₄/dq of the rational filter G₉ in 3D, and the Gaussian's φ₃ in 1D (f64).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_rational_gauss(q: f64) -> f64 {
    Adf::<Rational<9>, 3, 4>::dphi(q) + Adf::<Gaussian<4>, 1, 3>::phi(q)
}

/// A moment table entry, read at run time.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_mt(k: usize) -> f64 {
    Moments::<WendlandC6, 3>::SQUARE
        .get(k)
        .copied()
        .unwrap_or(f64::NAN)
}

/// A fixed-capacity particle set, cell list and FIT + D(u|φ) on a 4 × 4 lattice: the whole
/// particle pipeline without an allocator. Returns the mean ⟨ρ⟩ (NaN on any error).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_fixed_pipeline() -> f64 {
    use sphi::ops::FluidOutputs;
    use sphi::particles::Fixed;
    use sphi::{CellList, Domain, FitForm, Par, Particles, Sph};
    let run = || -> Result<f64, sphi::Error> {
        let mut p = Particles::<f64, 2, Fixed<16>>::default();
        for k in 0..16 {
            let x = Vector2::new((k % 4) as f64 * 0.25 + 0.125, (k / 4) as f64 * 0.25 + 0.125);
            p.push(x, Vector2::new(0.1, 0.0), 1.0 / 16.0, 1.0, 0.0)?;
        }
        let sph = Sph::<WendlandC4, 2, 1, f64>::new(0.12)?;
        let mut cells = CellList::<f64, 2, Fixed<16>, Fixed<32>>::default();
        cells.rebuild(&mut p, &Domain::unit_periodic(), sph.radius())?;
        let mut rho = [0.0; 16];
        let mut pr = [0.0; 16];
        let mut u = [Vector2::zeros(); 16];
        let out = FluidOutputs {
            rho: &mut rho,
            p: &mut pr,
            u: &mut u,
        };
        sph.fit(Par::Seq, &cells, FitForm::Direct, &p.fields(), out)?;
        let mut div = [0.0; 16];
        sph.divergence(Par::Seq, &cells, &p.fields(), &mut div)?;
        Ok(rho.iter().sum::<f64>() / 16.0 + div[0] * 0.0)
    };
    run().unwrap_or(f64::NAN)
}

/// One time step of the SPH-i model (G₉ n = 1 at h/Δx 1.5, Laplacian viscosity, remeshed) on a periodic
/// 8 × 8 lattice over fixed-capacity stores: the model without an allocator. Returns the
/// kinetic energy after the step (NaN on any error).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_fixed_model_step() -> f64 {
    use sphi::model::{
        Eos, Lambda42, LaplacianViscosity, Lattice, ModelParticles, Params, SphI, Terms, Viscous,
        remesh,
    };
    use sphi::particles::Capacity;
    use sphi::{Domain, Par};
    type Store = Capacity<65, 16, 8192>;
    let run = || -> Result<f64, sphi::Error> {
        let dx = 1.0 / 8.0;
        let mut p = ModelParticles::<f64, 2, sphi::particles::Fixed<65>>::default();
        for k in 0..64 {
            let x = Vector2::new((k % 8) as f64 + 0.5, (k / 8) as f64 + 0.5) * dx;
            let u = Vector2::new(x.y - 0.5, 0.5 - x.x) * 0.1;
            p.push(x, u, dx * dx, 1.0, 0.0)?;
        }
        let physics: Viscous<f64> = Terms::new(
            LaplacianViscosity { mu: 0.01 },
            Default::default(),
            Default::default(),
            Default::default(),
        );
        let domain = Domain::unit_periodic();
        let eos = Eos::new(1.0, 10.0, 0.0)?;
        let mut model =
            SphI::<Rational<9>, 2, 1, f64, Viscous<f64>, sphi::model::Adjoint, Store>::new(
                1.5 * dx,
                eos,
                physics,
                Params::default(),
                domain,
                Par::Seq,
            )?;
        let dt = model.dt(&p)?;
        model.step(&mut p, dt)?;
        remesh::<Lambda42, f64, 2>(&mut p, &Lattice::new(domain, dx)?)?;
        Ok(model.diagnostics(&p)?.kinetic_energy)
    };
    run().unwrap_or(f64::NAN)
}
