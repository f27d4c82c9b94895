//! Defaults shared by the driver (`drivers/src/sph2d`) and the studies built on its configurations.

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
