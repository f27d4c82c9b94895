//! The computation the device runs and the host repeats: every result goes to a [`Sink`] under
//! a label, as the bits of an `f32`.

use nalgebra::Vector2;
use sphi::ops::{FluidOutputs, LaplacianInputs};
use sphi::particles::Fixed;
use sphi::{
    Adf, CellList, Domain, Error, Filter, FitForm, Neighbours, Par, Particles, Rational, Sph,
    WendlandC6,
};

/// Lattice points per axis: 16 × 16 = 256 particles.
pub const SIDE: usize = 16;
/// Particles.
pub const COUNT: usize = SIDE * SIDE;

/// Where the results go.
pub trait Sink {
    /// One result: `label`, index `i` within it, value `v`.
    fn value(&mut self, label: &str, i: usize, v: f32);
    /// A message (an expected error, a measurement).
    fn note(&mut self, key: &str, text: core::fmt::Arguments<'_>);
}

/// A timer for the operator passes (the device's SysTick; nothing on the host).
pub trait Clock {
    /// A monotone tick count.
    fn now(&mut self) -> u64;
}

/// The probe radii q of the kernel values.
const Q: [f32; 6] = [0.0, 0.3, 0.7, 1.1, 1.6, 1.95];

fn kernels<F: Filter, const N: usize>(sink: &mut impl Sink, name: &str) -> Result<(), Error> {
    let k = Adf::<F, 2, N>::scaled(0.2f32)?;
    for (i, q) in Q.iter().enumerate() {
        sink.value(name, 3 * i, Adf::<F, 2, N>::phi(*q));
        let g = k.gradient(&Vector2::new(0.2 * q * 0.6, 0.2 * q * 0.8));
        sink.value(name, 3 * i + 1, g.x);
        sink.value(name, 3 * i + 2, g.y);
    }
    Ok(())
}

/// Runs everything; the labels are fixed, so the host can compare line by line.
pub fn run(sink: &mut impl Sink, clock: &mut impl Clock) -> Result<(), Error> {
    // φ_n and ∇φ_n: Wendland C6 n = 0..3, the rational filter G₉ n = 0..4.
    kernels::<WendlandC6, 0>(sink, "phi_w6_0")?;
    kernels::<WendlandC6, 1>(sink, "phi_w6_1")?;
    kernels::<WendlandC6, 2>(sink, "phi_w6_2")?;
    kernels::<WendlandC6, 3>(sink, "phi_w6_3")?;
    kernels::<Rational<9>, 0>(sink, "phi_g9_0")?;
    kernels::<Rational<9>, 2>(sink, "phi_g9_2")?;
    kernels::<Rational<9>, 4>(sink, "phi_g9_4")?;

    // A periodic 16 × 16 lattice with smooth fields, in fixed-capacity storage.
    let mut p = Particles::<f32, 2, Fixed<COUNT>>::default();
    let dx = 1.0 / SIDE as f32;
    let tau = 2.0 * core::f32::consts::PI;
    for k in 0..COUNT {
        let x = Vector2::new((k % SIDE) as f32 + 0.5, (k / SIDE) as f32 + 0.5) * dx;
        let (s, c) = (libm::sinf(tau * x.x), libm::cosf(tau * x.y));
        let u = Vector2::new(s * c, -c * s * 0.5);
        p.push(x, u, dx * dx * (1.0 + 0.05 * s), 1.0 + 0.05 * s, s * c)?;
    }
    let sph = Sph::<WendlandC6, 2, 1, f32>::new(3.0 * dx)?;
    let mut cells = CellList::<f32, 2, Fixed<COUNT>, Fixed<64>>::default();
    cells.rebuild(&mut p, &Domain::unit_periodic(), sph.radius())?;
    let mut pairs = 0usize;
    for i in 0..COUNT {
        cells.for_each(p.x(), i, |_, _, _| pairs += 1)?;
    }
    sink.note("pairs", format_args!("{pairs}"));

    // FIT, DIT, D(u|φ), G(p|φ), L(κ, p|φ).
    let (mut rf, mut pf, mut uf) = ([0.0f32; COUNT], [0.0f32; COUNT], [Vector2::zeros(); COUNT]);
    let t0 = clock.now();
    sph.fit(
        Par::Seq,
        &cells,
        FitForm::Direct,
        &p.fields(),
        FluidOutputs {
            rho: &mut rf,
            p: &mut pf,
            u: &mut uf,
        },
    )?;
    let t1 = clock.now();
    let mut back = [0.0f32; COUNT];
    sph.dit(Par::Seq, &cells, p.x(), p.vol(), &pf, &mut back)?;
    let f = sphi::Fields {
        rho_f: &rf,
        p_f: &pf,
        u_f: &uf,
        ..p.fields()
    };
    let mut div = [0.0f32; COUNT];
    sph.divergence(Par::Seq, &cells, &f, &mut div)?;
    let t2 = clock.now();
    let mut grad = [Vector2::zeros(); COUNT];
    sph.gradient(Par::Seq, &cells, &f, &mut grad)?;
    let t3 = clock.now();
    let kappa = [1.0f32; COUNT];
    let l = LaplacianInputs {
        kappa: &kappa,
        kappa_f: &kappa,
        p: p.p(),
        p_f: &pf,
    };
    let mut lap = [0.0f32; COUNT];
    sph.laplacian(Par::Seq, &cells, p.x(), p.vol(), &l, &mut lap)?;
    sink.note("ticks_fit", format_args!("{}", t1 - t0));
    sink.note("ticks_gradient", format_args!("{}", t3 - t2));
    for i in 0..COUNT {
        sink.value("fit_rho", i, rf[i]);
        sink.value("fit_p", i, pf[i]);
        sink.value("fit_u", 2 * i, uf[i].x);
        sink.value("fit_u", 2 * i + 1, uf[i].y);
        sink.value("dit_p", i, back[i]);
        sink.value("div_u", i, div[i]);
        sink.value("grad_p", 2 * i, grad[i].x);
        sink.value("grad_p", 2 * i + 1, grad[i].y);
        sink.value("lap_p", i, lap[i]);
    }

    // Refusals on the device are typed errors with their messages, not panics.
    match Sph::<WendlandC6, 2, 1, f32>::new(-1.0) {
        Err(e) => sink.note("refused", format_args!("{e}")),
        Ok(_) => sink.note(
            "refused",
            format_args!("nothing (a bug: h = -1 was accepted)"),
        ),
    }
    let full = p.push(Vector2::new(0.5, 0.5), Vector2::zeros(), 1.0, 1.0, 0.0);
    match full {
        Err(e) => sink.note("refused", format_args!("{e}")),
        Ok(_) => sink.note(
            "refused",
            format_args!("nothing (a bug: particle 257 was stored)"),
        ),
    }
    Ok(())
}
