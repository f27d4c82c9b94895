//! Defaults shared by the driver (`drivers/src/sph2d`) and the studies built on its configurations.

// Each includer reads what it needs.
#![allow(dead_code)]

/// Default h/Δx per order: order 0 at the usual 1.5; order n ≥ 1 where its operators leave the
/// lattice-sum floor (`docs/accuracy.md`, `docs/diagnosis.md` section 3): 3 for n ≤ 2 (2 for
/// the Gaussian), 4 above. Below these, the deconvolved kernels alias on the lattice and lose.
pub fn default_hdx(filter: &str, order: usize) -> f64 {
    match (filter, order) {
        (_, 0) => 1.5,
        ("gaussian", _) => 2.0,
        (_, 1 | 2) => 3.0,
        _ => 4.0,
    }
}

/// The CFL number of the acoustic limit where a run does not give one: 0.25, and 0.2 on the
/// dam break, whose runs the thermal diffusion's former limit held at 0.208 h/c₀
/// (`docs/dam_break.md`, its notes): at 0.25 textbook SPH at h/Δx 2 and SPH-i n = 0 stop at
/// T = 3.15 at N = 40 (a particle past Mach 0.5), where at 0.2 they reach T = 3.2.
pub fn default_cfl(scene: &str) -> f64 {
    if scene == "dam-break" { 0.2 } else { 0.25 }
}

/// The dynamic walls' pressure cap κ (`sphi::model::Params::wall_cap`) where a run does not
/// give one: on the dam break, without the thermal diffusion ([`diffusion`]), it puts SPH-i
/// n = 1's front closer to the experiments than textbook SPH's at N = 20 and 40 and runs to
/// T = 3.2 at N = 10, 20 and 40 (with δ = 0.1 it stops at T = 2.70 at N = 40:
/// `docs/dam_break.md`, section 7 and its notes).
pub const WALL_CAP: f64 = 2.0;

/// SPH-i's walls in the scene named `scene` (its `SceneInfo::name`) at order `order`, with the
/// adjoint scheme, where they were measured to win: at n ≥ 1 dynamic walls (`Walls::Dynamic`,
/// with [`WALL_CAP`]) on the dam break (`docs/dam_break.md`, section 7: the front closer to the
/// experiments than textbook SPH's, and the resting tank 14 times closer to hydrostatic than
/// with the adjoint walls) and the adjoint pairing (`Walls::Adjoint`) on
/// the Poiseuille channel (`docs/boundaries.md`, Poiseuille); Adami's mirrored walls elsewhere
/// (at n = 0 either is stable; in the remeshed cavity dynamic walls are further from Ghia,
/// `docs/boundaries.md`).
pub fn sph_i_walls(scene: &str, order: usize) -> sphi::model::Walls {
    match (scene, order) {
        (_, 0) => sphi::model::Walls::Mirrored,
        ("dam-break", _) => sphi::model::Walls::Dynamic,
        ("poiseuille", _) => sphi::model::Walls::Adjoint,
        _ => sphi::model::Walls::Mirrored,
    }
}

/// The thermal diffusion δ where a run does not give one: the scene's own (`SceneInfo::diffusion`),
/// except for SPH-i with dynamic walls on the dam break, where it is 0. There the diffusion acts
/// on p alone and lets ρ and p part; at N = 40 a droplet of six particles ahead of the tongue
/// then collapses, ρ rising to 2 ρ₀ while p stays near the hydrostatic scale, and the run stops
/// at T = 2.70. With δ = 0, ρ = ρ(p) to round-off and the runs reach T = 3.2 at N = 10, 20 and
/// 40 with the front closer to the experiments and the resting tank closer to hydrostatic
/// (`docs/dam_break.md`, section 7 and its notes).
pub fn diffusion(scene: &str, walls: sphi::model::Walls, scene_default: f64) -> f64 {
    if scene == "dam-break" && walls == sphi::model::Walls::Dynamic {
        0.0
    } else {
        scene_default
    }
}

/// The pressure cap that goes with `walls` (`sphi::model::Params::wall_cap`): [`WALL_CAP`] for
/// dynamic walls, none otherwise.
pub fn wall_cap(walls: sphi::model::Walls) -> Option<f64> {
    (walls == sphi::model::Walls::Dynamic).then_some(WALL_CAP)
}
