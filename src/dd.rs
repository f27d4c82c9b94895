//! Double-double arithmetic in `const fn` (about 32 significant digits).
//!
//! Inverting the convolution series (M_k) and squaring it (M̃_k) amplifies the rounding of c_k
//! by roughly 5ᵏ: in plain `f64` the Gaussian's M₁₂ comes out 1.6e-11 off its closed form.
//! Computing the tables as unevaluated sums hi + lo (Dekker, Knuth) and rounding once at the
//! end makes every table entry accurate to about one ulp.

/// hi + lo with |lo| ≤ ulp(hi)/2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dd {
    pub hi: f64,
    pub lo: f64,
}

/// Dekker's splitter 2²⁷ + 1 (no fused multiply–add in const context).
const SPLIT: f64 = 134_217_729.0;

const fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

const fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

const fn split(a: f64) -> (f64, f64) {
    let t = SPLIT * a;
    let hi = t - (t - a);
    (hi, a - hi)
}

const fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };
    /// π to double-double precision.
    pub const PI: Dd = Dd {
        hi: core::f64::consts::PI,
        lo: 1.224_646_799_147_353_2e-16,
    };

    /// √π, by Newton's iteration on π.
    pub const SQRT_PI: Dd = Dd::PI.sqrt();

    /// √self for self > 0 (Newton's iteration; no square root in const context).
    pub const fn sqrt(self) -> Dd {
        let mut y = Dd::new(if self.hi > 1.0 { self.hi } else { 1.0 });
        let mut i = 0;
        while i < 100 {
            y = y.add(self.div(y)).mul_f(0.5);
            i += 1;
        }
        y
    }

    pub const fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    pub const fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    pub const fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }

    pub const fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    pub const fn sub(self, b: Dd) -> Dd {
        self.add(b.neg())
    }

    pub const fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        let (hi, lo) = quick_two_sum(p, e + (self.hi * b.lo + self.lo * b.hi));
        Dd { hi, lo }
    }

    pub const fn div(self, b: Dd) -> Dd {
        // Two Newton-like correction steps on the quotient.
        let q1 = self.hi / b.hi;
        let r = self.sub(b.mul(Dd::new(q1)));
        let q2 = r.hi / b.hi;
        let r = r.sub(b.mul(Dd::new(q2)));
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo }.add(Dd::new(q3))
    }

    pub const fn mul_f(self, b: f64) -> Dd {
        self.mul(Dd::new(b))
    }

    pub const fn div_f(self, b: f64) -> Dd {
        self.div(Dd::new(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_third_to_double_double_precision() {
        let third = Dd::ONE.div_f(3.0);
        let back = third.mul_f(3.0).sub(Dd::ONE);
        assert!(back.to_f64().abs() < 1e-31);
        // 1/3 = 0.333…: hi is the rounded f64, lo its rounding error.
        assert_eq!(third.hi, 1.0 / 3.0);
        assert!((third.lo - (1.0 / 3.0 - third.hi)).abs() <= 1e-32 || third.lo.abs() < 2e-17);
    }

    #[test]
    fn product_is_exact_to_the_low_word() {
        let a = Dd::new(1.0 + f64::EPSILON);
        let p = a.mul(a); // 1 + 2ε + ε², the ε² survives in the low word
        assert_eq!(p.hi, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(p.lo, f64::EPSILON * f64::EPSILON);
    }
}
