//! What the studies measure with: a wall-clock cost per call and the jitter of a perturbed
//! lattice, shared so that every page times and perturbs the same way.

use std::time::Instant;

/// Repeats `f` until it has run for `min` seconds (at least twice, after one warm-up call for
/// caches, page faults and the thread pool); seconds per call.
pub fn seconds_per_call(min: f64, mut f: impl FnMut()) -> f64 {
    f();
    let start = Instant::now();
    let mut calls = 0u32;
    while calls < 2 || start.elapsed().as_secs_f64() < min {
        f();
        calls += 1;
    }
    start.elapsed().as_secs_f64() / calls as f64
}

/// The next number in [0, 1) of a xorshift64 generator with state `s` (nonzero).
pub fn xorshift(s: &mut u64) -> f64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as f64 / (1u64 << 53) as f64
}
