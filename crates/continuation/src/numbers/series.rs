//! Truncated power series with complex coefficients, and the ring operations that let one
//! polynomial formula be evaluated on numbers or on series.
//!
//! The tracker's predictor needs the Taylor coefficients of a solution path x(t). They
//! follow order by order from H(x(t), t) = 0: with x_0..x_{k-1} known, the coefficient of
//! h^k of H(x_0 + ... + x_{k-1} h^{k-1}, t + h) equals -H_x x_k. Evaluating a system's
//! formula on series gives those coefficients exactly (`expansion::SeriesExpansion`); on
//! series of two terms it gives Jacobian columns and parameter derivatives.

use super::Ring;
use num_complex::Complex64 as C;
use std::ops::{Add, Mul, Neg, Sub};

/// c_0 + c_1 h + ... + c_{K-1} h^{K-1}, products truncated after h^{K-1}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Series<const K: usize>(pub [C; K]);

impl<const K: usize> Series<K> {
    /// `c0 + c1 h`.
    pub fn linear(c0: C, c1: C) -> Self {
        let mut s = [C::new(0.0, 0.0); K];
        s[0] = c0;
        if K > 1 {
            s[1] = c1;
        }
        Series(s)
    }
}

impl<const K: usize> Add for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Series(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }
}

impl<const K: usize> Sub for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Series(std::array::from_fn(|k| self.0[k] - o.0[k]))
    }
}

impl<const K: usize> Neg for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Series(self.0.map(|c| -c))
    }
}

impl<const K: usize> Mul for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut out = [C::new(0.0, 0.0); K];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0[..K - i].iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Series(out)
    }
}

impl<const K: usize> Ring for Series<K> {
    #[inline(always)]
    fn constant(c: C) -> Self {
        Series::linear(c, C::new(0.0, 0.0))
    }
    #[inline(always)]
    fn scale(self, c: C) -> Self {
        Series(self.0.map(|v| v * c))
    }
}

/// A series times a constant (a parameter that does not move).
impl<const K: usize> Mul<C> for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, c: C) -> Self {
        Series(self.0.map(|v| v * c))
    }
}

/// c0 + c1 h: a parameter moving linearly in the series variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    pub c0: C,
    pub c1: C,
}

impl<const K: usize> Mul<Affine> for Series<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, p: Affine) -> Self {
        Series(std::array::from_fn(|k| {
            if k == 0 {
                self.0[0] * p.c0
            } else {
                self.0[k] * p.c0 + self.0[k - 1] * p.c1
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_matches_polynomial_multiplication() {
        // (1 + 2h + 3h^2)(4 - h + h^2 + 5h^3) = 4 + 7h + 11h^2 + 4h^3 + ... truncated at h^3.
        let a = Series([C::from(1.0), C::from(2.0), C::from(3.0), C::from(0.0)]);
        let b = Series([C::from(4.0), C::from(-1.0), C::from(1.0), C::from(5.0)]);
        let p = a * b;
        let expected = [4.0, 7.0, 11.0, 1.0 * 5.0 + 2.0 * 1.0 + -3.0];
        for k in 0..4 {
            assert_eq!(p.0[k], C::from(expected[k]));
        }
    }
}
