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
    #[test]
    fn chebyshev_conversion() {
        // u² = ((1 + x)/2)² = ¼ + ½x + ¼x² = ⅜T₀ + ½T₁ + ⅛T₂
        let p = DdPoly::from_i128(&[0, 0, 1], 3).to_chebyshev(0.0, 1.0);
        assert_eq!(&p.c[..p.len], &[0.375, 0.5, 0.125]);
    }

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

/// A polynomial with double-double coefficients (only what the ADF assembly needs).
#[derive(Clone, Copy, Debug)]
pub(crate) struct DdPoly {
    pub c: [Dd; super::poly::CAP],
    pub len: usize,
}

impl DdPoly {
    pub const ZERO: DdPoly = DdPoly {
        c: [Dd::ZERO; super::poly::CAP],
        len: 0,
    };

    /// Exact conversion of integer coefficients (|c| < 2¹⁰⁶).
    pub const fn from_i128(c: &[i128], len: usize) -> DdPoly {
        let mut p = DdPoly::ZERO;
        let mut i = 0;
        while i < len {
            let hi = c[i] as f64;
            let lo = (c[i] - hi as i128) as f64;
            p.c[i] = Dd { hi, lo };
            i += 1;
        }
        p.len = len;
        p
    }

    pub const fn add(self, o: &DdPoly) -> DdPoly {
        let mut p = self;
        let n = if self.len > o.len { self.len } else { o.len };
        let mut i = 0;
        while i < n {
            p.c[i] = self.c[i].add(o.c[i]);
            i += 1;
        }
        p.len = n;
        p
    }

    pub const fn scale(self, s: Dd) -> DdPoly {
        let mut p = self;
        let mut i = 0;
        while i < p.len {
            p.c[i] = p.c[i].mul(s);
            i += 1;
        }
        p
    }

    /// `self · yᵏ`.
    pub const fn shift(self, k: usize) -> DdPoly {
        assert!(
            self.len + k <= super::poly::CAP,
            "polynomial capacity exceeded"
        );
        let mut p = DdPoly::ZERO;
        let mut i = 0;
        while i < self.len {
            p.c[i + k] = self.c[i];
            i += 1;
        }
        p.len = self.len + k;
        p
    }

    /// `self · (c0 + c1 y + c2 y²)` with small exact coefficients.
    pub const fn mul_quadratic(self, c0: f64, c1: f64, c2: f64) -> DdPoly {
        self.scale(Dd::new(c0))
            .add(&self.shift(1).scale(Dd::new(c1)))
            .add(&self.shift(2).scale(Dd::new(c2)))
    }

    pub const fn deriv(self) -> DdPoly {
        let mut p = DdPoly::ZERO;
        let mut i = 1;
        while i < self.len {
            p.c[i - 1] = self.c[i].mul_f(i as f64);
            i += 1;
        }
        p.len = if self.len > 0 { self.len - 1 } else { 0 };
        p
    }

    /// The coefficients of `self(y + c)` in y (Horner's rule with the linear factor y + c).
    pub const fn taylor_shift(self, c: f64) -> DdPoly {
        let mut out = DdPoly::ZERO;
        let mut k = self.len;
        while k > 0 {
            k -= 1;
            // out ← out · (y + c) + c_k
            let mut next = DdPoly::ZERO;
            let mut j = 0;
            while j < out.len {
                next.c[j + 1] = next.c[j + 1].add(out.c[j]);
                next.c[j] = next.c[j].add(out.c[j].mul_f(c));
                j += 1;
            }
            next.len = if out.len > 0 { out.len + 1 } else { 1 };
            next.c[0] = next.c[0].add(self.c[k]);
            out = next;
        }
        out
    }

    /// Rounds the coefficients to `f64`.
    pub const fn to_poly(self) -> super::poly::Poly {
        let mut p = super::poly::Poly::ZERO;
        let mut i = 0;
        while i < self.len {
            p.c[i] = self.c[i].to_f64();
            i += 1;
        }
        p.len = self.len;
        p.trim()
    }

    /// Chebyshev coefficients of `self(u)` on lo ≤ u ≤ hi, in x = (2u − lo − hi)/(hi − lo),
    /// rounded to `f64`.
    ///
    /// Horner's rule run in the Chebyshev algebra: u·Σ a_j T_j = α Σ a_j T_j + β Σ a_j x T_j
    /// (α, β the interval's centre and half-width), x T₀ = T₁, x T_j = ½(T_{j+1} + T_{j−1}).
    /// Done in double-double, so the rounding happens once, after the cancellation between the
    /// monomial coefficients.
    pub const fn to_chebyshev(self, lo: f64, hi: f64) -> super::poly::Poly {
        let alpha = Dd::new(lo).add(Dd::new(hi)).mul_f(0.5);
        let beta = Dd::new(hi).sub(Dd::new(lo)).mul_f(0.5);
        let mut a = [Dd::ZERO; super::poly::CAP];
        let mut n = 0; // number of Chebyshev coefficients in use
        let mut k = self.len;
        while k > 0 {
            k -= 1;
            // a ← u·a
            let mut xa = [Dd::ZERO; super::poly::CAP];
            let mut j = 0;
            while j < n {
                if j == 0 {
                    xa[1] = xa[1].add(a[0]);
                } else {
                    xa[j + 1] = xa[j + 1].add(a[j].mul_f(0.5));
                    xa[j - 1] = xa[j - 1].add(a[j].mul_f(0.5));
                }
                j += 1;
            }
            let m = if n > 0 { n + 1 } else { 0 };
            assert!(m <= super::poly::CAP, "polynomial capacity exceeded");
            let mut j = 0;
            while j < m {
                a[j] = a[j].mul(alpha).add(xa[j].mul(beta));
                j += 1;
            }
            n = m;
            // a ← a + c_k T₀
            a[0] = a[0].add(self.c[k]);
            if n == 0 {
                n = 1;
            }
        }
        let mut p = super::poly::Poly::ZERO;
        let mut j = 0;
        while j < n {
            p.c[j] = a[j].to_f64();
            j += 1;
        }
        p.len = n;
        p.trim()
    }
}
