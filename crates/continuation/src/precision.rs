//! Newton's method in double-double arithmetic throughout: residual, Jacobian and solve.
//!
//! Some solutions are huge (|z| ~ 1e4 to 1e5, s / |w| ~ 1e-5 in projective coordinates) and
//! so close to the solutions at infinity that the Jacobian's condition number reaches 1e16
//! to 1e19. There a double-precision factorisation is noise:
//! two paths ending at the same such solution stop up to 1e-5 apart, farther than the
//! deduplication's 1e-6, and were counted twice (217 of 216). With the Jacobian and its
//! solve in double-double arithmetic too, Newton's method converges quadratically at these
//! points (updates 8e-13, 1e-20 at a condition number of 2e18), so end points near infinity
//! are polished this way before they are compared, as are finite end points whose residual
//! double-precision Newton cannot bring to rounding level (condition numbers of 1e15 next
//! to a degenerate member of the family). A Jacobian costs N evaluations of the
//! residual on dual numbers and a solve O(N^3) double-double operations, about a
//! millisecond for the rare points that need it.

use crate::numbers::double_double::{solve_dd, ComplexDD};
use nalgebra::SVector;
use num_complex::Complex64 as C;

/// A square homotopy evaluated in double-double arithmetic.
pub trait ExtendedSystem<const N: usize> {
    /// H(w, t) and its Jacobian in w (column-major).
    fn extended_system(&self, w: &[ComplexDD; N], t: f64) -> ([ComplexDD; N], [[ComplexDD; N]; N]);
}

/// Relative Newton update that counts as converged: far below double precision, far above
/// the double-double noise floor at condition numbers of 1e19.
const TOLERANCE: f64 = 1e-14;
const MAX_ITERATIONS: usize = 8;
/// A first update larger than this (relative) starts too far from a solution.
const MAX_FIRST_UPDATE: f64 = 1e-3;

fn norm<const N: usize>(v: &[ComplexDD; N]) -> f64 {
    v.iter().map(|c| c.to_c().norm_sqr()).sum::<f64>().sqrt()
}

/// Newton's method on H(., t) = 0 from z, requiring contraction at every iteration; the
/// converged point rounded to doubles, or None.
pub fn polish_extended<H: ExtendedSystem<N>, const N: usize>(h: &H, z: &SVector<C, N>, t: f64) -> Option<SVector<C, N>> {
    let mut w: [ComplexDD; N] = std::array::from_fn(|i| ComplexDD::new(z[i]));
    let mut previous = f64::INFINITY;
    for k in 1..=MAX_ITERATIONS {
        let (f, jac) = h.extended_system(&w, t);
        let dw = solve_dd(jac, f.map(|c| -c))?;
        w = std::array::from_fn(|i| w[i] + dw[i]);
        let size = norm(&dw) / norm(&w);
        if !size.is_finite() || (k == 1 && size > MAX_FIRST_UPDATE) || (k > 1 && size > 0.25 * previous) {
            return None;
        }
        if size < TOLERANCE || (k > 1 && size * size * size < TOLERANCE * previous * previous) {
            return Some(SVector::from_fn(|i, _| w[i].to_c()));
        }
        previous = size;
    }
    None
}
