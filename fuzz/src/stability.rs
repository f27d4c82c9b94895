//! Short runs of the model inside the limits that `docs/stability.md` claims, with the
//! perturbation, CFL number, filter, order and model configuration chosen by the fuzzer: a run
//! that goes unstable there (a sanity failure, or its energy passing 10 times its initial value
//! by t = 0.2) is a counter-example to the documented limits.
//!
//! The claims are read from `stability_limits.csv`, which `examples/stability.rs` writes beside
//! the page; the runs are the page's own (`examples/shared/runs.rs`). The claimed region is:
//! the resting 20 × 20 lattice, any velocity field whose components stay below Mach
//! min(0.01, 0.9 A) (A the page's largest decaying amplitude), at any CFL number up to 0.9 times
//! the page's largest stable one on that lattice.

#[path = "../../examples/shared/defaults.rs"]
mod defaults;
#[path = "../../examples/shared/runs.rs"]
#[allow(dead_code)]
mod runs;

use crate::choose;
use crate::input::Input;
use nalgebra::Vector2;
use runs::{RES, REST_MACH, T_REST, Variant, initial, run_variant};
use sphi::Filter;
use sphi::scene::TaylorGreen;

/// The limits the page claims, as `examples/stability.rs --limits` wrote them.
pub const LIMITS: &str = include_str!("../stability_limits.csv");

/// The page's (largest stable CFL on the resting lattice, largest decaying amplitude) of a
/// configuration, if it has a row.
pub fn claim(filter: &str, order: usize, model: &str) -> Option<(f64, f64)> {
    LIMITS.lines().skip(1).find_map(|line| {
        let f: Vec<&str> = line.split(',').collect();
        (f.len() == 7 && f[0] == filter && f[1].parse() == Ok(order) && f[2] == model)
            .then(|| Some((f[5].parse().ok()?, f[6].parse().ok()?)))
            .flatten()
    })
}

/// Checks one case drawn from `data` (panics on a broken promise).
pub fn check(data: &[u8]) {
    let mut u = Input::new(data);
    let entry = u.below(usize::MAX);
    let order = u.byte() as usize;
    let variant = match u.below(3) {
        0 => Variant::Textbook,
        1 => Variant::SphI,
        _ => Variant::Unremeshed,
    };
    sphi::filters!(choose(entry, if variant == Variant::Textbook { 0 } else { order }, run(&mut u, variant);): "wendland-c6", "quintic-spline", "rational-9");
}

fn run<F: Filter, const N: usize>(u: &mut Input, variant: Variant) {
    let Some((cfl_max, amplitude)) = claim(F::NAME, N, variant.name()) else {
        return; // no claim for this configuration
    };
    if cfl_max.is_nan() || cfl_max <= 0.0 {
        return; // the page claims no stable CFL here
    }
    let cfl = cfl_max * (0.25 + 0.65 * u.unit());
    let mach = REST_MACH.min(0.9 * amplitude) * u.unit().max(1e-3);
    let c0 = TaylorGreen::default().eos().c0;
    // The velocity field: any field the bytes spell, one Fourier mode, or the checkerboard.
    let mut p = initial(false, 0.0, 0);
    let shape = u.byte() % 3;
    let (m1, m2, phase) = (u.below(RES / 2 + 1), u.below(RES / 2 + 1), u.unit());
    {
        let c = p.columns_mut();
        for (k, (x, v)) in c.x.iter().zip(c.u.iter_mut()).enumerate() {
            let dir = match shape {
                0 => Vector2::new(2.0 * u.unit() - 1.0, 2.0 * u.unit() - 1.0),
                1 => {
                    let a =
                        2.0 * std::f64::consts::PI * (m1 as f64 * x.x + m2 as f64 * x.y + phase);
                    Vector2::new(a.cos(), (a + phase).sin())
                }
                _ => {
                    let (i, j) = (k % RES, k / RES);
                    Vector2::new(1.0, -1.0) * if (i + j) % 2 == 0 { 1.0 } else { -1.0 }
                }
            };
            *v = dir * (mach * c0);
        }
    }
    let hdx = defaults::default_hdx(F::NAME, N);
    assert!(
        run_variant::<F, N>(variant, hdx, cfl, p, T_REST).is_some(),
        "{} n={N} {}: unstable at C = {cfl} (claimed stable up to {cfl_max}), Mach {mach}, shape {shape} ({m1}, {m2})",
        F::NAME,
        variant.name()
    );
}
