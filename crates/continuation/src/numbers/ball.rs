//! Complex ball arithmetic (midpoint and radius, Rump's midpoint-radius arithmetic) with
//! rigorous rounding-error bounds, and jets of balls for Jacobians over a box: the numbers
//! of `certify`.
//!
//! A ball (m, r) stands for the disc {z : |z - m| <= r}. Each operation computes its midpoint
//! in round-to-nearest and adds to the radius a bound on that rounding error: a sum of two
//! doubles is off by at most u |sum| per part, a complex product by at most sqrt(5) u |x||y|
//! (Brent, Percival, Zimmermann 2007), u = 2^-53; here |.| is bounded above by the 1-norm
//! |re| + |im|, and the bound's factor by 3u. The radius itself is computed in
//! round-to-nearest from nonnegative terms (a few operations, each off by at most u
//! relative), then enlarged by the factor 1 + 16u and by the smallest normal number, which
//! covers those errors and underflow. A result that is not finite (overflow) has an infinite
//! radius, which no test passes.

use super::double_double::{ComplexDD, DoubleDouble};
use super::Ring;
use num_complex::Complex64 as C;
use std::ops::{Add, Mul, Neg, Sub};

const U: f64 = f64::EPSILON / 2.0;
const ROUNDING: f64 = 3.0 * U;

/// An upper bound of |c|.
#[inline(always)]
fn abs1(c: C) -> f64 {
    c.re.abs() + c.im.abs()
}

/// The radius r computed in round-to-nearest, enlarged to an upper bound of the exact value.
#[inline(always)]
fn upward(r: f64) -> f64 {
    let bound = r * (1.0 + 16.0 * U) + f64::MIN_POSITIVE;
    if bound.is_nan() {
        f64::INFINITY
    } else {
        bound
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    pub mid: C,
    pub rad: f64,
}

impl Ball {
    pub fn point(c: C) -> Self {
        Ball { mid: c, rad: 0.0 }
    }

    pub fn new(mid: C, rad: f64) -> Self {
        Ball { mid, rad }
    }

    /// An upper bound of |z| over the ball.
    pub fn mag(&self) -> f64 {
        upward(abs1(self.mid) + self.rad)
    }

    pub fn is_finite(&self) -> bool {
        self.mid.re.is_finite() && self.mid.im.is_finite() && self.rad.is_finite()
    }

    /// Whether the ball lies in the interior of the disc of radius r around c: every point
    /// z of it has |z - c| <= |m - c| + rad < r.
    pub fn strictly_inside(&self, c: C, r: f64) -> bool {
        let d = self.mid - c;
        // |d| <= |d|_1, and the subtraction's rounding is within u |d|_1 per part
        self.is_finite() && upward(abs1(d) * (1.0 + 2.0 * U) + self.rad) < r
    }
}

impl Add for Ball {
    type Output = Ball;
    #[inline(always)]
    fn add(self, o: Ball) -> Ball {
        let mid = self.mid + o.mid;
        Ball {
            mid,
            rad: upward(self.rad + o.rad + U * abs1(mid)),
        }
    }
}

impl Sub for Ball {
    type Output = Ball;
    #[inline(always)]
    fn sub(self, o: Ball) -> Ball {
        let mid = self.mid - o.mid;
        Ball {
            mid,
            rad: upward(self.rad + o.rad + U * abs1(mid)),
        }
    }
}

impl Neg for Ball {
    type Output = Ball;
    #[inline(always)]
    fn neg(self) -> Ball {
        Ball {
            mid: -self.mid,
            rad: self.rad,
        }
    }
}

impl Mul for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, o: Ball) -> Ball {
        let (a, b) = (abs1(self.mid), abs1(o.mid));
        Ball {
            mid: self.mid * o.mid,
            rad: upward(a * o.rad + b * self.rad + self.rad * o.rad + ROUNDING * a * b),
        }
    }
}

impl Mul<C> for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, c: C) -> Ball {
        let (a, b) = (abs1(self.mid), abs1(c));
        Ball {
            mid: self.mid * c,
            rad: upward(b * self.rad + ROUNDING * a * b),
        }
    }
}

impl Ring for Ball {
    fn constant(c: C) -> Self {
        Ball::point(c)
    }
    fn scale(self, c: C) -> Self {
        self * c
    }
}

/// v + sum_k d_k e_k with e_j e_k = 0 on balls (`Ball` or `BallDD`): a formula evaluated on
/// it encloses its value and its whole gradient over a box in one pass (2K + 1 ball
/// products per product, where K evaluations on one-direction duals would take 3K).
///
/// Most intermediate values of a model's formula depend on a few unknowns only (a cable's
/// length on the position and the quaternion, not on the other cables' tensions): the
/// derivatives that are exactly zero are marked so, and the operations skip them. Sums and
/// products with an exact zero are exact, so the enclosures are those of the full
/// computation, or tighter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<T, const K: usize> {
    pub v: T,
    /// d_k; exactly zero where bit k of `nonzero` is clear.
    pub d: [T; K],
    nonzero: u64,
}

/// The jets of double-precision balls.
pub type BallJet<const K: usize> = Jet<Ball, K>;

impl<T: Ring, const K: usize> Jet<T, K> {
    const FITS_THE_MASK: () = assert!(K <= 64, "`nonzero` has a bit for at most 64 derivatives");

    /// The ball around the k-th unknown: derivative e_k.
    pub fn variable(v: T, k: usize) -> Self {
        let () = Self::FITS_THE_MASK;
        Jet {
            v,
            d: std::array::from_fn(|j| T::constant(C::new(if j == k { 1.0 } else { 0.0 }, 0.0))),
            nonzero: 1 << k,
        }
    }

    #[inline(always)]
    fn has(&self, k: usize) -> bool {
        self.nonzero >> k & 1 == 1
    }
}

#[inline(always)]
fn zero<T: Ring>() -> T {
    T::constant(C::new(0.0, 0.0))
}

impl<T: Ring, const K: usize> Add for Jet<T, K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let d = std::array::from_fn(|k| match (self.has(k), o.has(k)) {
            (true, true) => self.d[k] + o.d[k],
            (true, false) => self.d[k],
            (false, true) => o.d[k],
            (false, false) => zero(),
        });
        Jet {
            v: self.v + o.v,
            d,
            nonzero: self.nonzero | o.nonzero,
        }
    }
}

impl<T: Ring, const K: usize> Sub for Jet<T, K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let d = std::array::from_fn(|k| match (self.has(k), o.has(k)) {
            (true, true) => self.d[k] - o.d[k],
            (true, false) => self.d[k],
            (false, true) => -o.d[k],
            (false, false) => zero(),
        });
        Jet {
            v: self.v - o.v,
            d,
            nonzero: self.nonzero | o.nonzero,
        }
    }
}

impl<T: Ring, const K: usize> Neg for Jet<T, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Jet {
            v: -self.v,
            d: self.d.map(|d| -d),
            nonzero: self.nonzero,
        }
    }
}

impl<T: Ring, const K: usize> Mul for Jet<T, K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let d = std::array::from_fn(|k| match (self.has(k), o.has(k)) {
            (true, true) => self.v * o.d[k] + self.d[k] * o.v,
            (true, false) => self.d[k] * o.v,
            (false, true) => self.v * o.d[k],
            (false, false) => zero(),
        });
        Jet {
            v: self.v * o.v,
            d,
            nonzero: self.nonzero | o.nonzero,
        }
    }
}

impl<T: Ring, const K: usize> Mul<C> for Jet<T, K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, c: C) -> Self {
        let d = std::array::from_fn(|k| if self.has(k) { self.d[k].scale(c) } else { zero() });
        Jet {
            v: self.v.scale(c),
            d,
            nonzero: self.nonzero,
        }
    }
}

impl<T: Ring, const K: usize> Ring for Jet<T, K> {
    fn constant(c: C) -> Self {
        Jet {
            v: T::constant(c),
            d: [zero(); K],
            nonzero: 0,
        }
    }
    fn scale(self, c: C) -> Self {
        self * c
    }
}

/// A ball with a double-double midpoint: for the residual at a centre refined beyond double
/// precision, where a double midpoint's own rounding (u |z|) would exceed the whole box.
///
/// Rounding bounds (Joldes, Muller, Popescu, "Tight and rigorous error bounds for basic
/// building blocks of double-word arithmetic", ACM TOMS 44, 2017): the double-double sum of
/// `double_double` (their algorithm 6) is within 3u^2 + 13u^3 of the exact sum relative,
/// its product (algorithm 10, the lo * lo term it drops included) within 7u^2 of the exact
/// product. So a complex sum is charged 4u^2 (|x|_1 + |y|_1), a complex product (two real
/// products and a sum per part) 12u^2 |x|_1 |y|_1, plus an absolute 1e-300 per operation
/// for underflow, far below any radius the test can use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallDD {
    pub mid: ComplexDD,
    pub rad: f64,
}

const DD_SUM: f64 = 4.0 * U * U;
const DD_PRODUCT: f64 = 12.0 * U * U;
const DD_UNDERFLOW: f64 = 1e-300;

/// An upper bound of |c|, c a complex double-double.
#[inline(always)]
fn abs1_dd(c: ComplexDD) -> f64 {
    let part = |d: DoubleDouble| d.hi.abs() + d.lo.abs();
    (part(c.re) + part(c.im)) * (1.0 + 4.0 * U)
}

impl BallDD {
    pub fn point(c: ComplexDD) -> Self {
        BallDD { mid: c, rad: 0.0 }
    }

    /// An upper bound of |z| over the ball.
    pub fn mag(&self) -> f64 {
        upward(abs1_dd(self.mid) + self.rad)
    }

    pub fn is_finite(&self) -> bool {
        let c = self.mid.to_c();
        c.re.is_finite() && c.im.is_finite() && self.rad.is_finite()
    }
}

impl Add for BallDD {
    type Output = BallDD;
    #[inline(always)]
    fn add(self, o: BallDD) -> BallDD {
        let rounding = DD_SUM * (abs1_dd(self.mid) + abs1_dd(o.mid)) + DD_UNDERFLOW;
        BallDD {
            mid: self.mid + o.mid,
            rad: upward(self.rad + o.rad + rounding),
        }
    }
}

impl Sub for BallDD {
    type Output = BallDD;
    #[inline(always)]
    fn sub(self, o: BallDD) -> BallDD {
        self + (-o)
    }
}

impl Neg for BallDD {
    type Output = BallDD;
    #[inline(always)]
    fn neg(self) -> BallDD {
        BallDD {
            mid: -self.mid,
            rad: self.rad,
        }
    }
}

impl Mul for BallDD {
    type Output = BallDD;
    #[inline(always)]
    fn mul(self, o: BallDD) -> BallDD {
        let (a, b) = (abs1_dd(self.mid), abs1_dd(o.mid));
        let rad = a * o.rad + b * self.rad + self.rad * o.rad + DD_PRODUCT * a * b + DD_UNDERFLOW;
        BallDD {
            mid: self.mid * o.mid,
            rad: upward(rad),
        }
    }
}

/// Parameters are doubles, exact as double-doubles.
impl Mul<C> for BallDD {
    type Output = BallDD;
    #[inline(always)]
    fn mul(self, c: C) -> BallDD {
        self * BallDD::point(ComplexDD::new(c))
    }
}

impl Ring for BallDD {
    fn constant(c: C) -> Self {
        BallDD::point(ComplexDD::new(c))
    }
    fn scale(self, c: C) -> Self {
        self * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the ball contains c.
    fn contains(b: &Ball, c: C) -> bool {
        (b.mid - c).norm() <= b.rad
    }

    #[test]
    fn products_and_sums_enclose_every_combination_of_their_arguments() {
        let x = Ball::new(C::new(0.3, -0.7), 1e-3);
        let y = Ball::new(C::new(-1.1, 0.4), 2e-3);
        let (p, s) = (x * y, x + y - y * x);
        for k in 0..16 {
            let angle = k as f64 * 0.4;
            let a = x.mid + C::from_polar(x.rad, angle);
            let b = y.mid + C::from_polar(y.rad, 1.7 * angle);
            assert!(contains(&p, a * b));
            assert!(contains(&s, a + b - b * a));
        }
    }

    #[test]
    fn rounding_is_enclosed() {
        // 0.1 + 0.2: the exact sum of the two doubles is not the rounded one
        let s = Ball::point(C::from(0.1)) + Ball::point(C::from(0.2));
        assert!(s.rad > 0.0);
        // (1/3) * 3 is 1 in rounding, the exact product of the doubles is 1 - 2^-54
        let p = Ball::point(C::from(1.0 / 3.0)) * C::from(3.0);
        assert!(p.rad >= 2f64.powi(-54));
        let overflow = Ball::point(C::from(1e308)) * Ball::point(C::from(10.0));
        assert!(!overflow.is_finite());
    }

    #[test]
    fn double_double_balls_enclose_what_double_balls_round_away() {
        // (1 + 2^-60)^2 - 1 = 2^-59 + 2^-120: lost in doubles, kept (and enclosed) here
        let one = ComplexDD::new(C::new(1.0, 0.0));
        let x = BallDD::point(
            one + ComplexDD {
                re: DoubleDouble {
                    hi: 2f64.powi(-60),
                    lo: 0.0,
                },
                im: DoubleDouble::new(0.0),
            },
        );
        let y = x * x - BallDD::point(one);
        let exact = DoubleDouble {
            hi: 2f64.powi(-59),
            lo: 2f64.powi(-120),
        };
        assert!((y.mid.re - exact).to_f64().abs() <= y.rad && y.rad < 1e-30, "{y:?}");
        let doubles = Ball::point(C::new(1.0 + 2f64.powi(-60), 0.0));
        assert_eq!(
            (doubles * doubles - Ball::point(C::new(1.0, 0.0))).mid.re,
            0.0,
            "the double midpoint loses it"
        );
        // a radius carries through products like the double balls' does
        let z = BallDD {
            mid: ComplexDD::new(C::new(0.5, 0.25)),
            rad: 1e-20,
        } * BallDD::point(ComplexDD::new(C::new(-2.0, 1.0)));
        assert!(z.rad >= 1e-20 * 2.0 && z.rad < 1e-19);
    }

    #[test]
    fn a_jet_encloses_value_and_gradient() {
        // f(z, w) = z^2 w over balls around (z, w): value and both partial derivatives
        let (z, w) = (C::new(0.5, 0.25), C::new(-0.3, 0.8));
        let x = BallJet::<2>::variable(Ball::new(z, 1e-6), 0);
        let y = BallJet::<2>::variable(Ball::new(w, 1e-6), 1);
        let f = x * x * y;
        for k in 0..8 {
            let (a, b) = (
                z + C::from_polar(1e-6, k as f64),
                w + C::from_polar(1e-6, 2.0 * k as f64),
            );
            assert!(contains(&f.v, a * a * b));
            assert!(contains(&f.d[0], a * b * 2.0));
            assert!(contains(&f.d[1], a * a));
        }
    }

    #[test]
    fn derivatives_marked_zero_are_skipped_and_the_others_match_the_dense_formula() {
        // g = (z w - 3 z) / 2 - w over K = 4: d_2 and d_3 stay exactly zero, d_0 and d_1
        // are those of the dense product rule (v e + d v) with its zero terms
        let (z, w) = (C::new(0.5, 0.25), C::new(-0.3, 0.8));
        let x = BallJet::<4>::variable(Ball::new(z, 1e-9), 0);
        let y = BallJet::<4>::variable(Ball::new(w, 1e-9), 1);
        let g = (x * y - x * C::new(3.0, 0.0)).scale(C::new(0.5, 0.0)) - y;
        for k in 2..4 {
            assert_eq!(g.d[k], Ball::point(C::new(0.0, 0.0)));
        }
        for k in 0..8 {
            let (a, b) = (
                z + C::from_polar(1e-9, k as f64),
                w + C::from_polar(1e-9, 2.0 * k as f64),
            );
            assert!(contains(&g.v, (a * b - a * 3.0) * 0.5 - b));
            assert!(contains(&g.d[0], (b - 3.0) * 0.5));
            assert!(contains(&g.d[1], a * 0.5 - 1.0));
        }
        let dense_d0 = (x.v * y.d[0] + x.d[0] * y.v - x.d[0].scale(C::new(3.0, 0.0))).scale(C::new(0.5, 0.0));
        assert!(g.d[0].rad <= dense_d0.rad && (g.d[0].mid - dense_d0.mid).norm() <= 1e-15);
    }
}
