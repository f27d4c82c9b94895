use sphi::model::*;
use sphi::scene::TaylorGreen;
fn run<S: Scheme<f64> + Default, const N: usize>(
    label: &str,
    textbook: bool,
    cfl: f64,
    n: usize,
    hdx: f64,
    t_end: f64,
) {
    let tg = TaylorGreen::default();
    let mut p = tg.particles(n).unwrap();
    let params = Params {
        cfl,
        textbook,
        ..Params::default()
    };
    let mut m = Model::<sphi::WendlandC6, 2, N, f64, Euler, S>::new(
        hdx / n as f64,
        tg.eos(),
        Euler::default(),
        params,
        tg.domain(),
        sphi::Par::rayon(),
    )
    .unwrap();
    let d0 = m.diagnostics(&p);
    let e0 = d0.kinetic_energy + d0.internal_energy;
    let mut worst = 0.0f64;
    let mut res = String::new();
    while m.time() < t_end - 1e-12 {
        let dt = m.dt(&p).min(t_end - m.time());
        if let Err(e) = m.step(&mut p, dt) {
            res = format!("{e}");
            break;
        }
        let d = m.diagnostics(&p);
        worst = worst.max(((d.kinetic_energy + d.internal_energy) - e0).abs() / d0.kinetic_energy);
    }
    let d = m.diagnostics(&p);
    println!(
        "{label:30} cfl {cfl}: KE/KE0 {:.4} Eint/KE0 {:.2e} (E-E0)/KE0 {:+.3e} worst {:.3e} steps {} {res}",
        d.kinetic_energy / d0.kinetic_energy,
        d.internal_energy / d0.kinetic_energy,
        (d.kinetic_energy + d.internal_energy - e0) / d0.kinetic_energy,
        worst,
        m.steps()
    );
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(32, |s| s.parse().unwrap());
    let t: f64 = a.get(2).map_or(0.5, |s| s.parse().unwrap());
    for cfl in [0.25, 0.125] {
        run::<Paper, 0>("textbook", true, cfl, n, 3.0, t);
        run::<Paper, 0>("sphi n0 paper", false, cfl, n, 3.0, t);
        run::<Adjoint, 0>("sphi n0 adjoint", false, cfl, n, 3.0, t);
        run::<Paper, 1>("sphi n1 paper", false, cfl, n, 3.0, t);
        run::<Adjoint, 1>("sphi n1 adjoint", false, cfl, n, 3.0, t);
        run::<Paper, 3>("sphi n3 paper", false, cfl, n, 4.0, t);
        run::<Adjoint, 3>("sphi n3 adjoint", false, cfl, n, 4.0, t);
    }
}
