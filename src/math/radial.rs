//! Closed-form radial functions and the `const fn` algebra that turns a filter w into Δᵏw.
//!
//! Every filter here, every Laplacian of it and hence every approximate deconvolution filter
//! φ_n = Σ M̃_k/(2k)! Δᵏw is, piece by piece in q, an exact expression
//!
//! ```text
//! f(q) = E(q) · q^m · P(y),     y = q − c,  q²  or  u
//! ```
//!
//! with a fixed envelope E (1, (1 − q/R)^a, e^{−q²} or u^a with u = (4 − q²)/(4 + q²)), an
//! integer power m (negative only away from the origin) and a polynomial P evaluated by Horner's
//! rule. Factoring the envelope out keeps round-off small where f is small (near the support
//! edge, see `ARCHITECTURE.md`), and expanding each inner piece around its midpoint c keeps Horner's rule
//! well conditioned. Polynomial filters are stored with integer (dyadic) coefficients so that
//! the Laplacian is exact in `f64` and the q⁻¹ terms of a regular function cancel to an exact 0.
//!
//! # Panics
//!
//! The algebra is meant for `const` items (every filter's constants are built in them), where
//! combining pieces that do not fit (different envelopes, a derivative of an evaluation-only
//! form) is a compile error. Called at run time with such pieces, it panics.

// The algebra runs in the const evaluation that builds every filter constant, where a
// contradictory piece (a `panic!` below) is a compile error, not a run-time one.
#![allow(clippy::panic)]

use super::poly::Poly;
use super::real::{Real, powu};

/// Largest number of pieces (knot intervals) of a radial function.
pub const MAX_PIECES: usize = 3;

/// The variable a piece's polynomial is written in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Var {
    /// y = q − c: piecewise polynomials (splines, Wendland). `c = 0` on the piece at the origin.
    Q {
        /// Expansion centre c.
        center: f64,
    },
    /// y = q²: the Gaussian.
    S,
    /// y = u = (4 − q²)/(4 + q²): the rational filter, G_p = u^p. In u the Laplacian has
    /// polynomial coefficients and Horner's rule is well conditioned up to the support edge
    /// (u → 0), unlike in t = q²/4 where Δ⁸G₁₆ loses eight digits there.
    U,
    /// Evaluation-only form of [`Var::U`] near the centre: Chebyshev coefficients in x = 2u − 1
    /// summed by Reinsch's modification of Clenshaw's rule, driven by v = 1 − u = 2q²/(4 + q²).
    /// u itself carries only absolute precision near u = 1 (q → 0); v keeps full relative
    /// precision, which in `f32` is the difference between 70 ε and a few ε.
    UChebCore,
    /// Evaluation-only form of [`Var::U`] on the whole support: a polynomial in y = u − ¾,
    /// computed as (1 − 7q²/4)/(4 + q²) (exact constants, full relative precision near the
    /// centre). One Horner chain and no piece select, for the orders whose sum is well
    /// conditioned there (`filter::rational` decides, by a bound computed with the table).
    UCentred,
}

/// The expansion centre of [`Var::UCentred`] in u.
pub const U_CENTRE: f64 = 0.75;

/// The envelope factored out of a piece.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Env {
    /// No envelope.
    One,
    /// (1 − q/r)^a: polynomial filters at their support edge r.
    Edge {
        /// Support edge.
        r: f64,
        /// Exponent.
        a: u32,
    },
    /// e^{−q²}.
    Gauss,
    /// u^a, u = (4 − q²)/(4 + q²).
    UPow {
        /// Exponent.
        a: u32,
    },
}

/// One piece `[previous end, end)` of a radial function: `E(q) · q^qpow · P(y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Right end of the piece, in units of h.
    pub end: f64,
    /// Variable of `poly`.
    pub var: Var,
    /// Envelope.
    pub env: Env,
    /// Power of q multiplying the polynomial.
    pub qpow: i32,
    /// The polynomial.
    pub poly: Poly,
}

/// A radial function of q = r/h, zero from the end of its last piece on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radial {
    /// Pieces in increasing q; entries at `count..` are unused.
    pub pieces: [Piece; MAX_PIECES],
    /// Number of pieces in use (at least 1).
    pub count: usize,
    /// Set when an operation produced a non-function (a q⁻¹ singularity at the origin or a
    /// layer at the support edge): the Laplacian of a function that is not smooth enough.
    pub singular: bool,
}

const EMPTY: Piece = Piece {
    end: 0.0,
    var: Var::S,
    env: Env::One,
    qpow: 0,
    poly: Poly::ZERO,
};

/// Relative size below which a q⁻ᵏ coefficient of the origin piece counts as round-off.
const ORIGIN_TOL: f64 = 1e-11;

impl Piece {
    /// Expansion centre of a `Var::Q` piece (0 otherwise).
    const fn center(&self) -> f64 {
        match self.var {
            Var::Q { center } => center,
            _ => 0.0,
        }
    }

    /// q itself as a polynomial in z = q − c.
    const fn q_as_poly(&self) -> Poly {
        Poly::linear(self.center(), 1.0)
    }

    /// Removes exact (and round-off) low-order zeros of the origin piece, raising `qpow`.
    const fn normalize_origin(mut self) -> (Piece, bool) {
        let is_origin = matches!(self.var, Var::Q { center } if center == 0.0);
        if !is_origin {
            return (self, false);
        }
        let scale = self.poly.max_abs();
        while self.poly.len > 0 && self.qpow < 0 && self.poly.c[0].abs() <= ORIGIN_TOL * scale {
            self.poly.c[0] = 0.0;
            self.poly = self.poly.div_y();
            self.qpow += 1;
        }
        while self.poly.len > 0 && self.poly.c[0] == 0.0 {
            self.poly = self.poly.div_y();
            self.qpow += 1;
        }
        if self.poly.len == 0 {
            self.qpow = 0;
        }
        let singular = self.qpow < 0;
        (self, singular)
    }

    /// `(qpow, P) → (qpow − 1, P₁)` with d/dq (q^qpow P) = q^{qpow−1} P₁ (`Var::Q` only).
    const fn q_deriv(&self, qpow: i32, p: Poly) -> (i32, Poly) {
        let qz = self.q_as_poly();
        (qpow - 1, p.scale(qpow as f64).add(qz.mul(p.deriv())))
    }

    /// Δ(q^qpow P) = q^{qpow−2} [(qpow + ν − 2) P₁ + q P₁'] (`Var::Q` only).
    const fn q_laplacian(&self, d: usize, qpow: i32, p: Poly) -> Poly {
        let (_, p1) = self.q_deriv(qpow, p);
        p1.scale((qpow + d as i32 - 2) as f64)
            .add(self.q_as_poly().mul(p1.deriv()))
    }

    /// u = 1 − q/r as a polynomial in z.
    const fn edge_poly(&self, r: f64) -> Poly {
        Poly::linear(1.0 - self.center() / r, -1.0 / r)
    }

    /// Exponent a of a `Var::U` piece u^a R(u) (which carries no q factor before d/dq).
    const fn u_exponent(&self) -> u32 {
        assert!(
            self.qpow == 0,
            "operating on a rational piece with a q factor"
        );
        match self.env {
            Env::UPow { a } => a,
            _ => panic!("a Var::U piece carries a u^a envelope"),
        }
    }

    /// Edge exponent and radius of a `Var::Q` piece (a = 0 for no envelope).
    const fn edge(&self) -> (f64, u32) {
        match self.env {
            Env::One => (1.0, 0),
            Env::Edge { r, a } => (r, a),
            _ => panic!("a Var::Q piece carries an edge envelope or none"),
        }
    }

    /// The radial Laplacian of this piece in `d` dimensions; the flag reports a singularity.
    pub const fn laplacian(&self, d: usize) -> (Piece, bool) {
        let mut out = *self;
        let mut singular = false;
        match self.var {
            Var::Q { .. } => {
                // Δ(u^a L) = u^{a−2} [u² ΔL − (2a/r) u L' − (ν−1)(a/r) u L/q + a(a−1)/r² L]
                let (r, a) = self.edge();
                let af = a as f64;
                let lo = self.qpow;
                let t2 = self.q_laplacian(d, lo, self.poly);
                let (_, dp) = self.q_deriv(lo, self.poly);
                let t1 = dp
                    .scale(-2.0 * af / r)
                    .add(self.poly.scale(-((d - 1) as f64) * af / r));
                let t0 = self.poly.scale(af * (af - 1.0) / r / r);
                let u = self.edge_poly(r);
                let q = self.q_as_poly();
                // Common power q^{lo−2}: multiply the q^{lo−1} term by q and the q^{lo} term by q².
                let poly = if a >= 2 {
                    out.env = Env::Edge { r, a: a - 2 };
                    u.mul(u).mul(t2).add(u.mul(t1).mul(q)).add(t0.mul(q).mul(q))
                } else if a == 1 {
                    singular = true; // a kink at the edge: Δ has a layer there
                    out.env = Env::Edge { r, a: 0 };
                    u.mul(t2).add(t1.mul(q))
                } else {
                    if let Env::Edge { .. } = self.env {
                        singular = true; // a jump at the edge
                    }
                    t2
                };
                out.qpow = lo - 2;
                out.poly = poly;
            }
            Var::S => {
                // Δ(e^{−s}P) = e^{−s} [4s(P'' − 2P' + P) + 2ν(P' − P)]
                assert!(
                    self.qpow == 0,
                    "Laplacian of a Gaussian piece with a q factor"
                );
                let p = self.poly;
                let p1 = p.deriv();
                let p2 = p1.deriv();
                let inner = p2.add(p1.scale(-2.0)).add(p);
                out.poly = Poly::linear(0.0, 4.0)
                    .mul(inner)
                    .add(p1.add(p.scale(-1.0)).scale(2.0 * d as f64));
            }
            Var::UChebCore | Var::UCentred => {
                panic!("Var::UChebCore and UCentred are evaluation-only forms")
            }
            Var::U => {
                let a = self.u_exponent();
                if a < 2 {
                    singular = true;
                }
                out.poly = upow_laplacian_bracket(self.poly, a, d).scale(0.25);
                out.env = Env::UPow {
                    a: a.saturating_sub(2),
                };
            }
        }
        let (out, origin_singular) = out.normalize_origin();
        (out, singular || origin_singular)
    }

    /// d/dq of this piece.
    pub const fn deriv(&self) -> Piece {
        let mut out = *self;
        match self.var {
            Var::Q { .. } => {
                let (r, a) = self.edge();
                let (lo, dp) = self.q_deriv(self.qpow, self.poly);
                out.qpow = lo;
                out.poly = if a >= 1 {
                    // u^{a−1} [u L' − (a/r) L], with L = q^lo P written at power lo − 1
                    out.env = Env::Edge { r, a: a - 1 };
                    let u = self.edge_poly(r);
                    u.mul(dp)
                        .add(self.q_as_poly().mul(self.poly).scale(-(a as f64) / r))
                } else {
                    dp
                };
            }
            Var::S => {
                assert!(
                    self.qpow == 0,
                    "derivative of a Gaussian piece with a q factor"
                );
                // d/dq = 2q d/ds
                out.qpow = 1;
                out.poly = self.poly.deriv().add(self.poly.scale(-1.0)).scale(2.0);
            }
            Var::UChebCore | Var::UCentred => {
                panic!("Var::UChebCore and UCentred are evaluation-only forms")
            }
            Var::U => {
                let a = self.u_exponent();
                // du/dq = −(q/4)(1 + u)², d/du (u^a R) = u^{a−1}(aR + uR') (a ≥ 1) or u⁰R'.
                let one_plus_u = Poly::linear(1.0, 1.0);
                let inner = if a == 0 {
                    self.poly.deriv()
                } else {
                    self.poly
                        .scale(a as f64)
                        .add(Poly::linear(0.0, 1.0).mul(self.poly.deriv()))
                };
                out.qpow = 1;
                out.poly = one_plus_u.mul(one_plus_u).mul(inner).scale(-0.25);
                out.env = Env::UPow {
                    a: a.saturating_sub(1),
                };
            }
        }
        out.normalize_origin().0
    }

    /// This piece divided by q.
    pub const fn div_q(&self) -> Piece {
        let mut out = *self;
        out.qpow -= 1;
        out.normalize_origin().0
    }

    /// `s · self`.
    pub const fn scale(&self, s: f64) -> Piece {
        let mut out = *self;
        out.poly = out.poly.scale(s);
        out
    }

    /// Rewrites the polynomial for a smaller envelope exponent / larger q power.
    const fn lowered(&self, env: Env, qpow: i32) -> Poly {
        let mut p = self.poly;
        match (self.env, env) {
            (Env::One, Env::One) | (Env::Gauss, Env::Gauss) => {}
            (Env::One, Env::Edge { r, a }) => {
                assert!(a == 0, "cannot lower an envelope below its exponent");
                let _ = r;
            }
            (Env::Edge { r, a: a1 }, Env::Edge { a, .. }) => {
                p = p.mul_pow(self.edge_poly(r), a1 - a);
            }
            (Env::UPow { a: a1 }, Env::UPow { a }) => {
                p = p.mul_pow(Poly::linear(0.0, 1.0), a1 - a);
            }
            _ => panic!("adding pieces with different envelopes"),
        }
        let dq = self.qpow - qpow;
        assert!(dq >= 0, "cannot lower a q power");
        if dq > 0 {
            assert!(
                matches!(self.var, Var::Q { .. }),
                "q powers differ between Gaussian or rational pieces"
            );
            p = p.mul_pow(self.q_as_poly(), dq as u32);
        }
        p
    }

    /// `self + other` on the same interval and in the same variable.
    pub const fn add(&self, other: &Piece) -> Piece {
        assert!(
            self.end == other.end,
            "adding pieces on different intervals"
        );
        assert!(
            self.center() == other.center(),
            "adding pieces with different centres"
        );
        let env = match (self.env, other.env) {
            (Env::One, Env::One) => Env::One,
            (Env::Gauss, Env::Gauss) => Env::Gauss,
            (Env::Edge { r, a: a1 }, Env::Edge { a: a2, .. }) => Env::Edge {
                r,
                a: if a1 < a2 { a1 } else { a2 },
            },
            (Env::One, Env::Edge { r, .. }) | (Env::Edge { r, .. }, Env::One) => {
                Env::Edge { r, a: 0 }
            }
            (Env::UPow { a: a1 }, Env::UPow { a: a2 }) => Env::UPow {
                a: if a1 < a2 { a1 } else { a2 },
            },
            _ => panic!("adding pieces with different envelopes"),
        };
        let qpow = if self.qpow < other.qpow {
            self.qpow
        } else {
            other.qpow
        };
        let mut out = *self;
        out.env = env;
        out.qpow = qpow;
        out.poly = self.lowered(env, qpow).add(other.lowered(env, qpow));
        out.normalize_origin().0
    }

    /// Value at `q` in `f64`, in const context (the Gaussian envelope is not available there).
    pub const fn eval_const(&self, q: f64) -> f64 {
        let y = match self.var {
            Var::Q { center } => q - center,
            Var::S => q * q,
            Var::U | Var::UChebCore | Var::UCentred => (2.0 - q) * (2.0 + q) / (4.0 + q * q),
        };
        let mut v = match self.var {
            Var::UCentred => self.poly.eval(y - U_CENTRE),
            Var::UChebCore => clenshaw(&self.poly, 2.0 * y - 1.0),
            _ => self.poly.eval(y),
        };
        match self.env {
            Env::One => {}
            Env::Edge { r, a } => v *= const_powu(1.0 - q / r, a),
            Env::Gauss => panic!("the Gaussian envelope cannot be evaluated in const context"),
            Env::UPow { a } => v *= const_powu(y, a),
        }
        if self.qpow >= 0 {
            v * const_powu(q, self.qpow as u32)
        } else {
            v / const_powu(q, (-self.qpow) as u32)
        }
    }

    /// Value at `q` (inside this piece's interval).
    #[inline(always)]
    pub fn value<T: Real>(&self, q: T) -> T {
        if let Var::UCentred = self.var {
            return self.centred(q);
        }
        // y: the polynomial's variable (u for the u-families); v = 1 − u where needed.
        let (y, v) = match self.var {
            Var::Q { center } => {
                if center == 0.0 {
                    (q, T::zero())
                } else {
                    (q - T::of(center), T::zero())
                }
            }
            Var::S => (q * q, T::zero()),
            Var::U => {
                let two = T::of(2.0);
                // (2 − q)(2 + q) keeps relative precision near the edge, unlike 4 − q².
                ((two - q) * (two + q) / (T::of(4.0) + q * q), T::zero())
            }
            Var::UChebCore => {
                let q2 = q * q;
                let v = (q2 + q2) / (T::of(4.0) + q2);
                (T::one() - v, v)
            }
            // Returned above.
            Var::UCentred => (q, T::zero()),
        };
        let c = &self.poly.c;
        let n = self.poly.len;
        if n == 0 {
            return T::zero();
        }
        let mut acc = match self.var {
            // σ = +1: Reinsch's form, stable towards the centre (x → 1), driven by v.
            Var::UChebCore => clenshaw_difference(c, n, -T::of(4.0) * v, T::one()),
            _ => horner(&self.poly, y),
        };
        match self.env {
            Env::One => {}
            Env::Edge { r, a } => acc *= powu(T::one() - q * T::of(1.0 / r), a),
            Env::Gauss => acc *= (-(q * q)).exp(),
            Env::UPow { a } => acc *= powu(y, a),
        }
        self.times_qpow(acc, q)
    }

    /// [`Var::UCentred`]: one reciprocal shared by y = u − ¾ and the envelope's u, one Horner
    /// chain.
    #[inline(always)]
    fn centred<T: Real>(&self, q: T) -> T {
        let two = T::of(2.0);
        let q2 = q * q;
        let inv = (T::of(4.0) + q2).recip();
        let y = (T::one() - T::of(1.0 + U_CENTRE) * q2) * inv;
        let mut acc = horner(&self.poly, y);
        if let Env::UPow { a } = self.env {
            acc *= powu((two - q) * (two + q) * inv, a);
        }
        self.times_qpow(acc, q)
    }

    #[inline(always)]
    fn times_qpow<T: Real>(&self, acc: T, q: T) -> T {
        if self.qpow > 0 {
            acc * powu(q, self.qpow as u32)
        } else if self.qpow < 0 {
            acc * powu(q.recip(), (-self.qpow) as u32)
        } else {
            acc
        }
    }
}

/// Σ c_k yᵏ by Horner's rule (zero for an empty polynomial).
#[inline(always)]
fn horner<T: Real>(p: &Poly, y: T) -> T {
    let (c, n) = (&p.c, p.len);
    if n == 0 {
        return T::zero();
    }
    let mut acc = T::of(c[n - 1]);
    let mut i = n - 1;
    while i > 0 {
        i -= 1;
        acc = acc * y + T::of(c[i]);
    }
    acc
}

/// For F = u^a R(u): 4ΔF = u^{a−2} B with
/// B = (1 + u)² [(1 − u²)(a(a−1)R + 2a u R' + u²R'') + u(2 − ν − 2u)(aR + uR')],
/// from Δ = ¼(1 + u)² [(1 − u²)∂²_u + (2 − ν − 2u)∂_u]. For a < 2, B has the factor u^{2−a},
/// which is divided out (the result then has envelope u⁰). Mirrored in integers by
/// `filter::rational::laplacian_power`, which is exact.
const fn upow_laplacian_bracket(r: Poly, a: u32, d: usize) -> Poly {
    let af = a as f64;
    let u = Poly::linear(0.0, 1.0);
    let r1 = r.deriv();
    let r2 = r1.deriv();
    let second = r
        .scale(af * (af - 1.0))
        .add(u.mul(r1).scale(2.0 * af))
        .add(u.mul(u).mul(r2));
    let first = r.scale(af).add(u.mul(r1));
    let one_plus_u = Poly::linear(1.0, 1.0);
    let mut b = Poly::from_slice(&[1.0, 0.0, -1.0])
        .mul(second)
        .add(u.mul(Poly::linear(2.0 - d as f64, -2.0)).mul(first));
    let mut i = a;
    while i < 2 {
        b = b.div_y();
        i += 1;
    }
    one_plus_u.mul(one_plus_u).mul(b)
}

/// Σ_{k<n} a_k T_k(x) by Clenshaw's recurrence in difference form, given d = 2(x − σ):
/// Δ_k = a_k + d b_{k+1} + σ Δ_{k+1}, b_k = Δ_k + σ b_{k+1}, f = a₀ + (d/2) b₁ + σ Δ₁.
///
/// σ = +1 is Reinsch's modification (stable for x near 1), σ = −1 its mirror (x near −1);
/// both avoid forming x itself when the small quantity d is known more precisely.
#[inline(always)]
fn clenshaw_difference<T: Real>(c: &[f64], n: usize, d: T, sigma: T) -> T {
    let (mut b, mut delta) = (T::zero(), T::zero());
    let mut k = n;
    while k > 1 {
        k -= 1;
        delta = T::of(c[k]) + d * b + sigma * delta;
        b = delta + sigma * b;
    }
    T::of(c[0]) + d * T::of(0.5) * b + sigma * delta
}

/// Σ a_j T_j(x) by Clenshaw's rule, in const context.
const fn clenshaw(a: &Poly, x: f64) -> f64 {
    if a.len == 0 {
        return 0.0;
    }
    let (mut b1, mut b2) = (0.0, 0.0);
    let mut i = a.len;
    while i > 1 {
        i -= 1;
        let b0 = a.c[i] + 2.0 * x * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.c[0] + x * b1 - b2
}

/// `xⁿ` in const context.
pub const fn const_powu(x: f64, n: u32) -> f64 {
    let mut r = 1.0;
    let mut i = 0;
    while i < n {
        r *= x;
        i += 1;
    }
    r
}

/// Applies a `const fn` of a piece to every piece (closures are not callable in const fn).
macro_rules! map_pieces {
    ($self:ident, |$p:ident| $e:expr) => {{
        let mut out = *$self;
        let mut i = 0;
        while i < $self.count {
            let $p = &$self.pieces[i];
            out.pieces[i] = $e;
            i += 1;
        }
        out
    }};
}

impl Radial {
    /// A function of one piece.
    pub const fn single(piece: Piece) -> Radial {
        let mut pieces = [EMPTY; MAX_PIECES];
        pieces[0] = piece;
        Radial {
            pieces,
            count: 1,
            singular: false,
        }
    }

    /// Appends a piece (for piecewise functions built left to right).
    pub const fn push(mut self, piece: Piece) -> Radial {
        assert!(self.count < MAX_PIECES, "too many pieces");
        self.pieces[self.count] = piece;
        self.count += 1;
        self
    }

    /// An empty function, to be filled with [`Radial::push`].
    pub const fn empty() -> Radial {
        Radial {
            pieces: [EMPTY; MAX_PIECES],
            count: 0,
            singular: false,
        }
    }

    /// Support radius (end of the last piece).
    pub const fn support(&self) -> f64 {
        self.pieces[self.count - 1].end
    }

    /// Start of piece `i`.
    pub const fn start(&self, i: usize) -> f64 {
        if i == 0 { 0.0 } else { self.pieces[i - 1].end }
    }

    /// The radial Laplacian in `d` dimensions (away from knots; see [`Radial::singular`]).
    pub const fn laplacian(&self, d: usize) -> Radial {
        let mut out = *self;
        let mut i = 0;
        while i < self.count {
            let (p, s) = self.pieces[i].laplacian(d);
            out.pieces[i] = p;
            // Only the origin piece can hold a q⁻ᵏ singularity, only the last an edge layer.
            if s && (i == 0 || i + 1 == self.count) {
                out.singular = true;
            }
            i += 1;
        }
        out
    }

    /// d/dq.
    pub const fn deriv(&self) -> Radial {
        map_pieces!(self, |p| p.deriv())
    }

    /// f(q)/q.
    pub const fn div_q(&self) -> Radial {
        map_pieces!(self, |p| p.div_q())
    }

    /// `s · self`.
    pub const fn scale(&self, s: f64) -> Radial {
        map_pieces!(self, |p| p.scale(s))
    }

    /// `self + other` (same knots).
    pub const fn add(&self, other: &Radial) -> Radial {
        assert!(
            self.count == other.count,
            "adding functions with different knots"
        );
        let mut out = *self;
        let mut i = 0;
        while i < self.count {
            out.pieces[i] = self.pieces[i].add(&other.pieces[i]);
            i += 1;
        }
        out.singular = self.singular || other.singular;
        out
    }

    /// Value at the distance |q|: exactly zero from the support radius on; NaN propagates.
    ///
    /// Every radial function of the crate takes a distance, so a negative argument is read as
    /// its absolute value (f(−q) = f(q), and for the derivative tables f'(−q) = f'(|q|), the
    /// derivative with respect to the distance): one contract for [`Adf::phi`](crate::Adf::phi),
    /// [`Scaled::value`](crate::Scaled::value) and [`Sph::w`](crate::Sph::w) alike. (The
    /// polynomials themselves are not even: evaluated at q < 0 they are meaningless.)
    #[inline(always)]
    pub fn value<T: Real>(&self, q: T) -> T {
        let q = q.abs();
        let last = self.count - 1;
        let end = T::of(self.pieces[last].end);
        // One closed form on the whole support: evaluated everywhere (finite beyond the support
        // for every family) and cut by a select, not a branch, so that a loop over a batch of
        // distances vectorises (a branch around the rational family's division stops it).
        if last == 0 || matches!(self.pieces[0].var, Var::UChebCore) {
            let v = if last == 0 {
                self.pieces[0].value(q)
            } else {
                self.chebyshev_pair(q)
            };
            return if q >= end { T::zero() } else { v };
        }
        if q >= end {
            return T::zero();
        }
        let mut i = 0;
        while i < last {
            if q < T::of(self.pieces[i].end) {
                return self.pieces[i].value(q);
            }
            i += 1;
        }
        self.pieces[last].value(q)
    }

    /// The rational family's two pieces without a branch between them: the core as a
    /// Chebyshev series by Reinsch's recurrence ([`Var::UChebCore`]), the rest as a plain
    /// polynomial in u ([`Var::U`], condition number ≤ 0.5 of the peak there).
    ///
    /// Both are computed (two independent dependency chains) and blended with a 0/1 weight made
    /// by `max`/`min`: a piece branch is unpredictable in a neighbour loop, and baseline x86-64
    /// has no floating-point select, so LLVM lowers selects to branches.
    #[inline(always)]
    fn chebyshev_pair<T: Real>(&self, q: T) -> T {
        let (core, outer) = (&self.pieces[0], &self.pieces[1]);
        let two = T::of(2.0);
        let q2 = q * q;
        let inv = (T::of(4.0) + q2).recip();
        let u = (two - q) * (two + q) * inv;
        let v = (q2 + q2) * inv;
        let inner = clenshaw_difference(&core.poly.c, core.poly.len, -T::of(4.0) * v, T::one());
        let oc = &outer.poly.c;
        let mut rest = T::of(oc[outer.poly.len - 1]);
        let mut k = outer.poly.len - 1;
        while k > 0 {
            k -= 1;
            rest = rest * u + T::of(oc[k]);
        }
        // m = 0 in the core, 1 beyond it (q − end is finite here: q < support).
        let m = ((q - T::of(core.end)) * T::of(1e30))
            .max(T::zero())
            .min(T::one());
        let mut f = inner + m * (rest - inner);
        if let Env::UPow { a } = core.env {
            f *= powu(u, a);
        }
        if core.qpow > 0 {
            f *= powu(q, core.qpow as u32);
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q_piece(end: f64, env: Env, coeffs: &[f64]) -> Piece {
        Piece {
            end,
            var: Var::Q { center: 0.0 },
            env,
            qpow: 0,
            poly: Poly::from_slice(coeffs),
        }
    }

    #[test]
    fn laplacian_of_monomials() {
        // Δ q⁴ = 4(4 + ν − 2) q² in ν dimensions.
        for d in 1..=3 {
            let (p, s) = q_piece(1.0, Env::One, &[0.0, 0.0, 0.0, 0.0, 1.0]).laplacian(d);
            assert!(!s);
            let v = p.eval_const(0.5);
            let want = 4.0 * (2.0 + d as f64) * 0.25;
            assert!((v - want).abs() < 1e-15, "{v} {want}");
        }
        // Δ q = (ν − 1)/q is singular at the origin for ν ≥ 2 only.
        assert!(q_piece(1.0, Env::One, &[0.0, 1.0]).laplacian(2).1);
        assert!(!q_piece(1.0, Env::One, &[0.0, 1.0]).laplacian(1).1);
    }

    #[test]
    fn edge_envelope_laplacian_matches_expanded_polynomial() {
        // (1 − q/2)⁴ (1 + 2q) against the same function expanded in monomials.
        let f = q_piece(2.0, Env::Edge { r: 2.0, a: 4 }, &[1.0, 2.0]);
        let mut expanded = Poly::from_slice(&[1.0, 2.0]);
        expanded = expanded.mul_pow(Poly::linear(1.0, -0.5), 4);
        let g = Piece {
            poly: expanded,
            env: Env::One,
            ..f
        };
        for d in 1..=3 {
            let (lf, _) = f.laplacian(d);
            let (lg, _) = g.laplacian(d);
            for &q in &[0.1, 0.7, 1.3, 1.9] {
                let (a, b) = (lf.eval_const(q), lg.eval_const(q));
                assert!(
                    (a - b).abs() < 1e-12 * (1.0 + b.abs()),
                    "d={d} q={q}: {a} {b}"
                );
            }
        }
    }
}

/// A radial function with the two derivatives a kernel needs: f, f' = df/dq and f'/q, each a
/// closed form evaluated by Horner's rule (f'/q without a division).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedForm {
    /// f(q).
    pub value: Radial,
    /// df/dq.
    pub deriv: Radial,
    /// (df/dq)/q.
    pub deriv_over_q: Radial,
}

impl ClosedForm {
    /// f with f' and f'/q derived exactly from it.
    pub const fn of(value: Radial) -> ClosedForm {
        let deriv = value.deriv();
        ClosedForm {
            value,
            deriv,
            deriv_over_q: deriv.div_q(),
        }
    }
}
