use nalgebra::Vector2;
use sphi::model::*;
use sphi::scene::TaylorGreen;
fn rel(a: &[Vector2<f64>], b: &[Vector2<f64>]) -> f64 {
    let (mut e, mut n) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        e += (x - y).norm_squared();
        n += y.norm_squared();
    }
    (e / n).sqrt()
}
fn terms<F: sphi::Filter, P: Physics<f64, 2>, S: Scheme<f64> + Default, const N: usize>(
    label: &str,
    textbook: bool,
    n: usize,
    hdx: f64,
    phys: P,
    pressure: bool,
) {
    let tg = TaylorGreen::default();
    let mut p = tg.particles(n).unwrap();
    if !pressure {
        let c = p.columns_mut();
        let dx2 = 1.0 / (n * n) as f64;
        for ((pp, r), m) in c.p.iter_mut().zip(c.rho.iter_mut()).zip(c.m.iter_mut()) {
            *pp = 0.0;
            *r = 1.0;
            *m = dx2;
        }
    }
    let params = Params {
        textbook,
        ..Params::default()
    };
    let mut m = Model::<F, 2, N, f64, P, S>::new(
        hdx / n as f64,
        tg.eos(),
        phys,
        params,
        tg.domain(),
        sphi::Par::rayon(),
    )
    .unwrap();
    let r = m.rates(&mut p).unwrap();
    let du: Vec<Vector2<f64>> = r.velocity.to_vec();
    let drho: Vec<f64> = r.density.to_vec();
    let nu = tg.nu();
    let exact: Vec<Vector2<f64>> = p
        .x()
        .iter()
        .map(|x| {
            if pressure {
                let k = 4.0 * std::f64::consts::PI;
                let a = tg.rho0 * tg.u0 * tg.u0 / 4.0;
                Vector2::new(a * k * (k * x.x).sin(), a * k * (k * x.y).sin()) / p.rho()[0].max(1.0)
            } else {
                tg.velocity(x, 0.0) * (-8.0 * std::f64::consts::PI.powi(2) * nu)
            }
        })
        .collect();
    // with pressure: du = -∇p/ρ; exact computed with ρ≈ρ(x)
    let exact: Vec<Vector2<f64>> = if pressure {
        p.x()
            .iter()
            .zip(p.rho())
            .map(|(x, rho)| {
                let k = 4.0 * std::f64::consts::PI;
                let a = tg.rho0 * tg.u0 * tg.u0 / 4.0;
                Vector2::new(a * k * (k * x.x).sin(), a * k * (k * x.y).sin()) / *rho
            })
            .collect()
    } else {
        exact
    };
    let div = drho
        .iter()
        .zip(p.rho())
        .map(|(d, r)| (d / r).abs())
        .fold(0.0, f64::max)
        / (2.0 * std::f64::consts::PI);
    println!(
        "{} {label:24} h{hdx} N {n:4}: rel err {:.3e}  max|div|/(kU) {:.2e}",
        F::NAME,
        rel(&du, &exact),
        div
    );
}
fn each<F: sphi::Filter>(n: usize, hdx: f64) {
    let mu = TaylorGreen::default().nu();
    let lap = Terms::new(
        LaplacianViscosity { mu },
        NoDiffusion,
        NoBodyForce,
        NoShifting,
    );
    let st = Terms::new(Newtonian { mu }, NoDiffusion, NoBodyForce, NoShifting);
    terms::<F, Euler, Adjoint, 1>("G adjoint n1", false, n, hdx, Euler::default(), true);
    terms::<F, Euler, Adjoint, 2>("G adjoint n2", false, n, hdx, Euler::default(), true);
    terms::<F, _, Paper, 1>("lap phi n1", false, n, hdx, lap, false);
    terms::<F, _, Paper, 2>("lap phi n2", false, n, hdx, lap, false);
    terms::<F, _, Adjoint, 1>("stress adj n1", false, n, hdx, st, false);
    terms::<F, _, Adjoint, 2>("stress adj n2", false, n, hdx, st, false);
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(32, |s| s.parse().unwrap());
    let hdx: f64 = a.get(2).map_or(3.0, |s| s.parse().unwrap());
    each::<sphi::Rational<9>>(n, hdx);
    each::<sphi::WendlandC6>(n, hdx);
}
