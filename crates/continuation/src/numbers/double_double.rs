//! Double-double arithmetic (about 32 significant digits) for residuals, with dual numbers
//! and a linear solve on it for the Newton steps of `precision`.
//!
//! Near some end points (huge solutions, close to the hyperplane at infinity) the residual
//! evaluated in double precision is dominated by rounding: Newton's updates then stagnate at
//! ~1e-6 of the point instead of converging, and the tracker stalls. Evaluating the residual
//! alone more accurately, with the Jacobian and its factorisation still in double precision,
//! restores Newton's convergence (mixed-precision iterative refinement) as long as the
//! condition number stays well below 1e16 (beyond, `precision` takes over). Each number is an unevaluated sum hi + lo with
//! |lo| <= ulp(hi) / 2; the error-free products use Dekker's splitting, so no fused
//! multiply-add is needed.

use super::series::Affine;
use super::Ring;
use num_complex::Complex64 as C;
use std::ops::{Add, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleDouble {
    pub hi: f64,
    pub lo: f64,
}

/// a + b = s + e exactly.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// a + b = s + e exactly, for |a| >= |b|.
#[inline(always)]
fn quick_two_sum(a: f64, b: f64) -> DoubleDouble {
    let s = a + b;
    DoubleDouble { hi: s, lo: b - (s - a) }
}

/// a = hi + lo with both halves of 26 significant bits.
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// a b = p + e exactly.
#[inline(always)]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl DoubleDouble {
    pub fn new(x: f64) -> Self {
        DoubleDouble { hi: x, lo: 0.0 }
    }

    /// The nearest double.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

impl Add for DoubleDouble {
    type Output = DoubleDouble;
    #[inline(always)]
    fn add(self, o: DoubleDouble) -> DoubleDouble {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }
}

impl Neg for DoubleDouble {
    type Output = DoubleDouble;
    #[inline(always)]
    fn neg(self) -> DoubleDouble {
        DoubleDouble {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for DoubleDouble {
    type Output = DoubleDouble;
    #[inline(always)]
    fn sub(self, o: DoubleDouble) -> DoubleDouble {
        self + (-o)
    }
}

impl Mul for DoubleDouble {
    type Output = DoubleDouble;
    #[inline(always)]
    fn mul(self, o: DoubleDouble) -> DoubleDouble {
        let (p, e) = two_product(self.hi, o.hi);
        quick_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi))
    }
}

impl std::ops::Div for DoubleDouble {
    type Output = DoubleDouble;
    /// Long division: three quotient digits, each from the remainder of the previous ones.
    fn div(self, o: DoubleDouble) -> DoubleDouble {
        let q1 = self.hi / o.hi;
        let r = self - o * DoubleDouble::new(q1);
        let q2 = r.hi / o.hi;
        let r = r - o * DoubleDouble::new(q2);
        let q3 = r.hi / o.hi;
        quick_two_sum(q1, q2) + DoubleDouble::new(q3)
    }
}

/// A complex number with double-double parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplexDD {
    pub re: DoubleDouble,
    pub im: DoubleDouble,
}

impl ComplexDD {
    pub fn new(c: C) -> Self {
        ComplexDD {
            re: DoubleDouble::new(c.re),
            im: DoubleDouble::new(c.im),
        }
    }

    /// The nearest complex double.
    pub fn to_c(self) -> C {
        C::new(self.re.to_f64(), self.im.to_f64())
    }

    pub fn norm_sqr(self) -> DoubleDouble {
        self.re * self.re + self.im * self.im
    }

    pub fn inv(self) -> ComplexDD {
        let d = self.norm_sqr();
        ComplexDD {
            re: self.re / d,
            im: -(self.im / d),
        }
    }
}

impl Add for ComplexDD {
    type Output = ComplexDD;
    #[inline(always)]
    fn add(self, o: ComplexDD) -> ComplexDD {
        ComplexDD {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
}

impl Sub for ComplexDD {
    type Output = ComplexDD;
    #[inline(always)]
    fn sub(self, o: ComplexDD) -> ComplexDD {
        ComplexDD {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
}

impl Neg for ComplexDD {
    type Output = ComplexDD;
    #[inline(always)]
    fn neg(self) -> ComplexDD {
        ComplexDD {
            re: -self.re,
            im: -self.im,
        }
    }
}

impl Mul for ComplexDD {
    type Output = ComplexDD;
    #[inline(always)]
    fn mul(self, o: ComplexDD) -> ComplexDD {
        ComplexDD {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

/// Parameters stay in double precision: the problem is the one at those parameters, and
/// only its evaluation is made more accurate.
impl Mul<C> for ComplexDD {
    type Output = ComplexDD;
    #[inline(always)]
    fn mul(self, o: C) -> ComplexDD {
        self * ComplexDD::new(o)
    }
}

impl Ring for ComplexDD {
    fn constant(c: C) -> Self {
        ComplexDD::new(c)
    }
    fn scale(self, c: C) -> Self {
        self * ComplexDD::new(c)
    }
}

/// v + d e with e^2 = 0, on double-double parts: evaluating a formula on it gives its value
/// and one directional derivative, in extended precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualDD {
    pub v: ComplexDD,
    pub d: ComplexDD,
}

impl Add for DualDD {
    type Output = DualDD;
    #[inline(always)]
    fn add(self, o: DualDD) -> DualDD {
        DualDD {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for DualDD {
    type Output = DualDD;
    #[inline(always)]
    fn sub(self, o: DualDD) -> DualDD {
        DualDD {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Neg for DualDD {
    type Output = DualDD;
    #[inline(always)]
    fn neg(self) -> DualDD {
        DualDD { v: -self.v, d: -self.d }
    }
}

impl Mul for DualDD {
    type Output = DualDD;
    #[inline(always)]
    fn mul(self, o: DualDD) -> DualDD {
        DualDD {
            v: self.v * o.v,
            d: self.v * o.d + self.d * o.v,
        }
    }
}

/// A parameter c0 + c1 e (its value and its derivative along the same direction).
impl Mul<Affine> for DualDD {
    type Output = DualDD;
    #[inline(always)]
    fn mul(self, p: Affine) -> DualDD {
        DualDD {
            v: self.v * p.c0,
            d: self.d * p.c0 + self.v * p.c1,
        }
    }
}

impl Ring for DualDD {
    fn constant(c: C) -> Self {
        DualDD {
            v: ComplexDD::new(c),
            d: ComplexDD::new(C::new(0.0, 0.0)),
        }
    }
    fn scale(self, c: C) -> Self {
        DualDD {
            v: self.v * c,
            d: self.d * c,
        }
    }
}

/// Solve A x = b in double-double arithmetic by Gaussian elimination with partial
/// pivoting (A column-major: `a[j][i]` is entry (i, j)); None when a pivot vanishes.
pub fn solve_dd<const N: usize>(a: [[ComplexDD; N]; N], b: [ComplexDD; N]) -> Option<[ComplexDD; N]> {
    Some(solve_dd_columns(a, [b])?[0])
}

/// Solve A X = B for the K columns of B with one elimination (the inverse of A for B = I),
/// as `solve_dd` does for each.
pub fn solve_dd_columns<const N: usize, const K: usize>(
    mut a: [[ComplexDD; N]; N],
    mut b: [[ComplexDD; N]; K],
) -> Option<[[ComplexDD; N]; K]> {
    for k in 0..N {
        let p = (k..N).max_by(|&i, &j| a[k][i].to_c().norm_sqr().total_cmp(&a[k][j].to_c().norm_sqr()))?;
        let pivot = a[k][p].to_c().norm_sqr();
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        for column in a.iter_mut().chain(b.iter_mut()) {
            column.swap(k, p);
        }
        let inv = a[k][k].inv();
        for i in k + 1..N {
            let l = a[k][i] * inv;
            for j in k + 1..N {
                a[j][i] = a[j][i] - l * a[j][k];
            }
            for column in b.iter_mut() {
                column[i] = column[i] - l * column[k];
            }
        }
    }
    for column in b.iter_mut() {
        for k in (0..N).rev() {
            let mut v = column[k];
            for j in k + 1..N {
                v = v - a[j][k] * column[j];
            }
            column[k] = v * a[k][k].inv();
        }
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_and_products_keep_what_doubles_lose() {
        let one = DoubleDouble::new(1.0);
        let tiny = DoubleDouble::new(1e-20);
        assert_eq!(((one + tiny) - one).to_f64(), 1e-20);
        // (2^30 + 1)(2^30 + 3) needs 61 bits: exact in double-double, not in a double
        let (a, b) = ((1u64 << 30) + 1, (1u64 << 30) + 3);
        let p = DoubleDouble::new(a as f64) * DoubleDouble::new(b as f64);
        assert_eq!(p.hi as u128 as i128 + p.lo as i128, (a as u128 * b as u128) as i128);
        assert_ne!((a as f64 * b as f64) as u128, a as u128 * b as u128);
    }

    #[test]
    fn division_and_solve_keep_double_double_accuracy() {
        let (a, b) = (DoubleDouble::new(1.0), DoubleDouble::new(3.0));
        let third = a / b;
        let back = third * b - a;
        assert!(back.to_f64().abs() < 1e-31, "{:e}", back.to_f64());
        // a 2 x 2 system whose determinant is 1e-20 relative: hopeless in doubles
        let e = 1e-10;
        let m = |x: f64| ComplexDD::new(C::new(x, 0.0));
        let a = [[m(1.0), m(1.0)], [m(1.0), m(1.0) + m(e) * m(e)]]; // columns
        let x = solve_dd(a, [m(2.0), m(2.0) + m(e) * m(e)]).unwrap();
        assert!(
            (x[0].to_c() - C::new(1.0, 0.0)).norm() < 1e-10 && (x[1].to_c() - C::new(1.0, 0.0)).norm() < 1e-10,
            "{x:?}"
        );
    }

    #[test]
    fn complex_product_matches_doubles_to_their_precision() {
        let (u, v) = (C::new(0.3, -1.7), C::new(2.5, 0.9));
        let w = (ComplexDD::new(u) * ComplexDD::new(v)).to_c();
        assert!((w - u * v).norm() < 1e-15 * (u * v).norm());
    }
}
