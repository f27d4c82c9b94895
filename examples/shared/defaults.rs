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

/// SPH-i's walls in the scene named `scene` (its `SceneInfo::name`) at order `order`, with the
/// adjoint scheme: the adjoint pairing (`Walls::Adjoint`) at n ≥ 1 on the dam break and the
/// Poiseuille channel, where it was measured to win (`docs/dam_break.md`, section 6, for the
/// surge; `docs/boundaries.md`, Poiseuille); Adami's mirrored walls elsewhere (at n = 0 either is
/// stable; the cavity is not measured with them). `Walls::Dynamic` holds the resting tank but
/// holds the dam break's surge back (section 7), so it is no scene's default.
pub fn sph_i_walls(scene: &str, order: usize) -> sphi::model::Walls {
    if order >= 1 && matches!(scene, "dam-break" | "poiseuille") {
        sphi::model::Walls::Adjoint
    } else {
        sphi::model::Walls::Mirrored
    }
}
