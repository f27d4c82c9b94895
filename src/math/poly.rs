//! Dense polynomials of fixed capacity with `const fn` arithmetic.
//!
//! Stable Rust cannot allocate or call trait methods in const context, so every closed form in
//! this crate (filters, their Laplacians, the deconvolution filters) is built from this one small
//! value type. Capacity overflow is a `const` panic, i.e. a compile error, never a run-time one.

/// Largest number of coefficients a [`Poly`] holds.
///
/// The richest closed form is the rational filter's φ₈ (p = 16), of degree 4n + 2 in t.
pub const CAP: usize = 40;

/// A polynomial `Σ c[i] yⁱ` with at most [`CAP`] coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly {
    /// Coefficients, lowest power first; entries at `len..` are zero.
    pub c: [f64; CAP],
    /// Number of coefficients in use (degree + 1); `0` is the zero polynomial.
    pub len: usize,
}

impl Poly {
    /// The zero polynomial.
    pub const ZERO: Poly = Poly {
        c: [0.0; CAP],
        len: 0,
    };

    /// The constant `a`.
    pub const fn constant(a: f64) -> Poly {
        let mut p = Poly::ZERO;
        p.c[0] = a;
        p.len = 1;
        p.trim()
    }

    /// `c0 + c1 y`.
    pub const fn linear(c0: f64, c1: f64) -> Poly {
        let mut p = Poly::ZERO;
        p.c[0] = c0;
        p.c[1] = c1;
        p.len = 2;
        p.trim()
    }

    /// The polynomial with the given coefficients (lowest power first).
    pub const fn from_slice(c: &[f64]) -> Poly {
        assert!(c.len() <= CAP, "polynomial capacity exceeded");
        let mut p = Poly::ZERO;
        let mut i = 0;
        while i < c.len() {
            p.c[i] = c[i];
            i += 1;
        }
        p.len = c.len();
        p.trim()
    }

    /// Drops trailing zero coefficients.
    pub const fn trim(mut self) -> Poly {
        while self.len > 0 && self.c[self.len - 1] == 0.0 {
            self.len -= 1;
        }
        self
    }

    /// `self + other`.
    pub const fn add(self, other: Poly) -> Poly {
        let n = if self.len > other.len {
            self.len
        } else {
            other.len
        };
        let mut p = Poly::ZERO;
        let mut i = 0;
        while i < n {
            p.c[i] = self.c[i] + other.c[i];
            i += 1;
        }
        p.len = n;
        p.trim()
    }

    /// `s · self`.
    pub const fn scale(self, s: f64) -> Poly {
        let mut p = self;
        let mut i = 0;
        while i < p.len {
            p.c[i] *= s;
            i += 1;
        }
        p.trim()
    }

    /// `self · other`.
    pub const fn mul(self, other: Poly) -> Poly {
        if self.len == 0 || other.len == 0 {
            return Poly::ZERO;
        }
        let n = self.len + other.len - 1;
        assert!(n <= CAP, "polynomial capacity exceeded");
        let mut p = Poly::ZERO;
        let mut i = 0;
        while i < self.len {
            let mut j = 0;
            while j < other.len {
                p.c[i + j] += self.c[i] * other.c[j];
                j += 1;
            }
            i += 1;
        }
        p.len = n;
        p.trim()
    }

    /// `self · otherᵏ`.
    pub const fn mul_pow(self, other: Poly, k: u32) -> Poly {
        let mut p = self;
        let mut i = 0;
        while i < k {
            p = p.mul(other);
            i += 1;
        }
        p
    }

    /// `d/dy self`.
    pub const fn deriv(self) -> Poly {
        if self.len <= 1 {
            return Poly::ZERO;
        }
        let mut p = Poly::ZERO;
        let mut i = 1;
        while i < self.len {
            p.c[i - 1] = self.c[i] * i as f64;
            i += 1;
        }
        p.len = self.len - 1;
        p.trim()
    }

    /// `self / y`, for a polynomial whose constant term is zero.
    pub const fn div_y(self) -> Poly {
        assert!(
            self.c[0] == 0.0,
            "division by y of a polynomial with a constant term"
        );
        if self.len <= 1 {
            return Poly::ZERO;
        }
        let mut p = Poly::ZERO;
        let mut i = 1;
        while i < self.len {
            p.c[i - 1] = self.c[i];
            i += 1;
        }
        p.len = self.len - 1;
        p
    }

    /// `self / (1 − y)`, for a polynomial with a root at `y = 1` (synthetic division).
    pub const fn div_one_minus_y(self) -> Poly {
        if self.len == 0 {
            return Poly::ZERO;
        }
        // self = (1 − y) r  ⇔  r_i = Σ_{j ≤ i} c_j; the remainder Σ c_j must vanish.
        let mut p = Poly::ZERO;
        let mut acc = 0.0;
        let mut i = 0;
        while i + 1 < self.len {
            acc += self.c[i];
            p.c[i] = acc;
            i += 1;
        }
        let rem = acc + self.c[self.len - 1];
        assert!(
            rem.abs() <= 1e-9 * (1.0 + self.max_abs()),
            "division by (1 - y) of a polynomial without a root at 1"
        );
        p.len = self.len - 1;
        p.trim()
    }

    /// Largest coefficient magnitude.
    pub const fn max_abs(&self) -> f64 {
        let mut m = 0.0;
        let mut i = 0;
        while i < self.len {
            let a = self.c[i].abs();
            if a > m {
                m = a;
            }
            i += 1;
        }
        m
    }

    /// Value at `y` (Horner).
    pub const fn eval(&self, y: f64) -> f64 {
        let mut acc = 0.0;
        let mut i = self.len;
        while i > 0 {
            i -= 1;
            acc = acc * y + self.c[i];
        }
        acc
    }

    /// Re-expands `self(y)` around `y = y0`: returns `r` with `r(z) = self(z + y0)`.
    pub const fn shift(self, y0: f64) -> Poly {
        // Repeated synthetic division by (y − y0) (Taylor coefficients).
        let mut work = self;
        let mut r = Poly::ZERO;
        let mut k = 0;
        while k < self.len {
            // Horner pass: the remainder is the k-th Taylor coefficient.
            let n = self.len - k;
            let mut i = n - 1;
            let mut acc = work.c[i];
            while i > 0 {
                i -= 1;
                let next = work.c[i] + acc * y0;
                work.c[i] = acc;
                acc = next;
            }
            // work.c[..n - 1] now holds the quotient, acc the remainder.
            r.c[k] = acc;
            work.c[n - 1] = 0.0;
            k += 1;
        }
        r.len = self.len;
        r.trim()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_matches_hand_expansion() {
        // (1 + y)² = 1 + 2y + y²
        let p = Poly::linear(1.0, 1.0).mul(Poly::linear(1.0, 1.0));
        assert_eq!(&p.c[..p.len], &[1.0, 2.0, 1.0]);
        assert_eq!(p.deriv().c[..2], [2.0, 2.0]);
        assert_eq!(p.eval(3.0), 16.0);
        let q = p.add(Poly::constant(-1.0)).div_y();
        assert_eq!(&q.c[..q.len], &[2.0, 1.0]);
    }

    #[test]
    fn shift_is_taylor_expansion() {
        // y³ around 2: (z + 2)³ = 8 + 12 z + 6 z² + z³
        let p = Poly::from_slice(&[0.0, 0.0, 0.0, 1.0]).shift(2.0);
        assert_eq!(&p.c[..p.len], &[8.0, 12.0, 6.0, 1.0]);
    }

    #[test]
    fn synthetic_division_by_one_minus_y() {
        // (1 − y)(3 + 2y) = 3 − y − 2y²
        let p = Poly::from_slice(&[3.0, -1.0, -2.0]).div_one_minus_y();
        assert_eq!(&p.c[..p.len], &[3.0, 2.0]);
    }
}
