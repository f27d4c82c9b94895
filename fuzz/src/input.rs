//! Turning fuzzer bytes into numbers that reach the regimes worth testing: raw bit patterns
//! (every float, NaN and the infinities included), log-uniform magnitudes over many decades,
//! and the exact special points (zero, a seam, a cell face).

use arbitrary::Unstructured;

/// A reader over the fuzzer's bytes; once they run out every draw returns zero, so that every
/// input, however short, is a valid case.
pub struct Input<'a>(Unstructured<'a>);

impl<'a> Input<'a> {
    /// Reads from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Input(Unstructured::new(data))
    }

    /// A byte.
    pub fn byte(&mut self) -> u8 {
        self.0.arbitrary().unwrap_or(0)
    }

    /// An integer in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        let v: u32 = self.0.arbitrary().unwrap_or(0);
        if n == 0 { 0 } else { v as usize % n }
    }

    /// A flag.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// A uniform number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        let v: u32 = self.0.arbitrary().unwrap_or(0);
        v as f64 / 4294967296.0
    }

    /// Any `f64` bit pattern.
    pub fn raw(&mut self) -> f64 {
        f64::from_bits(self.0.arbitrary().unwrap_or(0))
    }

    /// ±10^e with e uniform in [lo, hi].
    pub fn magnitude(&mut self, lo: f64, hi: f64) -> f64 {
        let e = lo + (hi - lo) * self.unit();
        let sign = if self.flag() { -1.0 } else { 1.0 };
        sign * 10f64.powf(e)
    }

    /// A value around `typical`: mostly ordinary (within a factor 10), sometimes extreme
    /// (10^±300 times it, a subnormal, zero, the largest float) or of the wrong sign, always
    /// finite.
    pub fn value(&mut self, typical: f64) -> f64 {
        match self.byte() % 16 {
            0 => 0.0,
            1 => -typical,
            2 => typical * self.magnitude(-300.0, 300.0).abs(),
            3 => f64::MAX,
            4 => 5e-324,
            5 => {
                let r = self.raw();
                if r.is_finite() { r } else { typical }
            }
            _ => typical * 10f64.powf(2.0 * self.unit() - 1.0),
        }
    }
}

/// Calls `run::<F, N>(args...)` for the fuzzer's choice of filter and order: entry
/// `entry % entries` of the list `sphi::filters!` passes, at its order `order % orders`.
///
/// `sphi::filters!(choose(entry, order, run(args...);): "name", ...)`.
#[macro_export]
macro_rules! choose {
    ($entry:expr, $order:expr, $run:ident $args:tt; $($name:literal => $f:ty: [$($n:literal)*];)*) => {{
        let entries = [$($name),*];
        let mut k = 0usize;
        $(
            if k == $entry % entries.len() {
                let orders = [$($n),*];
                match orders[$order % orders.len()] {
                    $($n => $run::<$f, $n> $args,)*
                    _ => unreachable!(),
                }
            }
            k += 1;
        )*
        let _ = k;
    }};
}
