//! The number types one polynomial formula is evaluated on: complex doubles (values),
//! truncated power series (Jacobians, parameter derivatives and the predictor's Taylor
//! coefficients) and double-double numbers (residuals and Newton steps where double
//! precision runs out).

pub mod ball;
pub mod double_double;
pub mod series;

use num_complex::Complex64 as C;
use std::ops::{Add, Mul, Neg, Sub};

/// Numbers a polynomial formula can be evaluated on.
pub trait Ring: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self> {
    fn constant(c: C) -> Self;
    fn scale(self, c: C) -> Self;
}

impl Ring for C {
    #[inline(always)]
    fn constant(c: C) -> Self {
        c
    }
    #[inline(always)]
    fn scale(self, c: C) -> Self {
        self * c
    }
}
