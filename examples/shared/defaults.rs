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
/// give one: on the dam break, with the hydrostatic diffusion ([`hydrostatic_diffusion`]), it
/// puts SPH-i n = 1's front closer to the experiments than textbook SPH's at N = 10, 20 and 40
/// and runs to T = 3.2 at each (`docs/dam_break.md`, section 7 and its notes).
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

/// Whether the diffusion takes the hydrostatic form (`sphi::model::HydrostaticDiffusion`) where
/// a run does not give its form: for SPH-i with dynamic walls on the dam break, with a diffusion
/// (δ > 0) and none of the variants the form is not offered with (`shifting`, the tensile
/// treatment `tensile`). There the thermal form, which acts on p alone, lets ρ and p part (at
/// N = 40 a droplet ahead of the tongue collapsed with it, ρ at 2 ρ₀ and p near the hydrostatic
/// scale), and without diffusion the resting tank is five times further from hydrostatic than
/// textbook SPH's; the hydrostatic form keeps ρ = ρ(p), runs to T = 3.2 at N = 10, 20 and 40 with
/// the front within 0.1 L of the experiments and the tank 1.07 times textbook SPH's mean error
/// (`docs/dam_break.md`, section 7 and its notes).
pub fn hydrostatic_diffusion(
    scene: &str,
    walls: sphi::model::Walls,
    delta: f64,
    shifting: f64,
    tensile: bool,
) -> bool {
    scene == "dam-break"
        && walls == sphi::model::Walls::Dynamic
        && delta > 0.0
        && shifting == 0.0
        && !tensile
}

/// The pressure cap that goes with `walls` (`sphi::model::Params::wall_cap`): [`WALL_CAP`] for
/// dynamic walls, none otherwise.
pub fn wall_cap(walls: sphi::model::Walls) -> Option<f64> {
    (walls == sphi::model::Walls::Dynamic).then_some(WALL_CAP)
}
