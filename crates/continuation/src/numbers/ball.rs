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
    if bound.is_nan() { f64::INFINITY } else { bound }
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
        Ball { mid, rad: upward(self.rad + o.rad + U * abs1(mid)) }
    }
}

impl Sub for Ball {
    type Output = Ball;
    #[inline(always)]
    fn sub(self, o: Ball) -> Ball {
        let mid = self.mid - o.mid;
        Ball { mid, rad: upward(self.rad + o.rad + U * abs1(mid)) }
    }
}

impl Neg for Ball {
    type Output = Ball;
    #[inline(always)]
    fn neg(self) -> Ball {
        Ball { mid: -self.mid, rad: self.rad }
    }
}

impl Mul for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, o: Ball) -> Ball {
        let (a, b) = (abs1(self.mid), abs1(o.mid));
        Ball { mid: self.mid * o.mid, rad: upward(a * o.rad + b * self.rad + self.rad * o.rad + ROUNDING * a * b) }
    }
}

impl Mul<C> for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, c: C) -> Ball {
        let (a, b) = (abs1(self.mid), abs1(c));
        Ball { mid: self.mid * c, rad: upward(b * self.rad + ROUNDING * a * b) }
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

/// v + sum_k d_k e_k with e_j e_k = 0 on balls: a formula evaluated on it encloses its value
/// and its whole gradient over a box in one pass (2K + 1 ball products per product, where K
/// evaluations on one-direction duals would take 3K).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallJet<const K: usize> {
    pub v: Ball,
    pub d: [Ball; K],
}

impl<const K: usize> BallJet<K> {
    /// The ball around the k-th unknown: derivative e_k.
    pub fn variable(v: Ball, k: usize) -> Self {
        BallJet { v, d: std::array::from_fn(|j| Ball::point(C::new(if j == k { 1.0 } else { 0.0 }, 0.0))) }
    }
}

impl<const K: usize> Add for BallJet<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        BallJet { v: self.v + o.v, d: std::array::from_fn(|k| self.d[k] + o.d[k]) }
    }
}

impl<const K: usize> Sub for BallJet<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        BallJet { v: self.v - o.v, d: std::array::from_fn(|k| self.d[k] - o.d[k]) }
    }
}

impl<const K: usize> Neg for BallJet<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        BallJet { v: -self.v, d: self.d.map(|d| -d) }
    }
}

impl<const K: usize> Mul for BallJet<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        BallJet { v: self.v * o.v, d: std::array::from_fn(|k| self.v * o.d[k] + self.d[k] * o.v) }
    }
}

impl<const K: usize> Mul<C> for BallJet<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, c: C) -> Self {
        BallJet { v: self.v * c, d: self.d.map(|d| d * c) }
    }
}

impl<const K: usize> Ring for BallJet<K> {
    fn constant(c: C) -> Self {
        BallJet { v: Ball::point(c), d: [Ball::point(C::new(0.0, 0.0)); K] }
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
    fn a_jet_encloses_value_and_gradient() {
        // f(z, w) = z^2 w over balls around (z, w): value and both partial derivatives
        let (z, w) = (C::new(0.5, 0.25), C::new(-0.3, 0.8));
        let x = BallJet::<2>::variable(Ball::new(z, 1e-6), 0);
        let y = BallJet::<2>::variable(Ball::new(w, 1e-6), 1);
        let f = x * x * y;
        for k in 0..8 {
            let (a, b) = (z + C::from_polar(1e-6, k as f64), w + C::from_polar(1e-6, 2.0 * k as f64));
            assert!(contains(&f.v, a * a * b));
            assert!(contains(&f.d[0], a * b * 2.0));
            assert!(contains(&f.d[1], a * a));
        }
    }
}
