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
//!
//! Still larger solutions (|z| ~ 1e6 to 1e7, condition numbers 1e20 and more) stop the
//! double-precision tracker itself before t = 1: its corrector cannot converge there.
//! `track_extended` continues such a path in double-double arithmetic throughout (tangent
//! and corrector), at a millisecond a step; the harvest uses it as the last resort for the
//! paths that failed twice.

use crate::newton::{newton, Measure, Rules};
use crate::numbers::double_double::{solve_dd, ComplexDD};
use crate::progress::interrupted;
use nalgebra::SVector;
use num_complex::Complex64 as C;

/// A square homotopy evaluated in double-double arithmetic.
pub trait ExtendedSystem<const N: usize> {
    /// H(w, t) and its Jacobian in w (column-major).
    fn extended_system(&self, w: &[ComplexDD; N], t: f64) -> ([ComplexDD; N], [[ComplexDD; N]; N]);
    /// dH/dt at (w, t).
    fn extended_t_derivative(&self, w: &[ComplexDD; N], t: f64) -> [ComplexDD; N];
}

/// Relative Newton update that counts as converged: far below double precision, far above
/// the double-double noise floor at condition numbers of 1e19.
const TOLERANCE: f64 = 1e-14;
const MAX_ITERATIONS: usize = 8;
/// A first update larger than this (relative) starts too far from a solution.
const MAX_FIRST_UPDATE: f64 = 1e-3;

/// Newton's method on H(., t) = 0 from z, requiring contraction at every iteration; the
/// converged point rounded to doubles, or None.
pub fn polish_extended<H: ExtendedSystem<N>, const N: usize>(
    h: &H,
    z: &SVector<C, N>,
    t: f64,
) -> Option<SVector<C, N>> {
    let rules = Rules {
        quadratic_stop: Some(TOLERANCE),
        max_first_update: MAX_FIRST_UPDATE,
        contraction: Some(0.25),
        ..Rules::plain(MAX_ITERATIONS, TOLERANCE, Measure::Relative)
    };
    let w = newton(to_dd(z), &rules, |w| extended_update(h, w, t)).converged_point()?;
    Some(to_doubles(&w))
}

/// The Newton update at (w, t): -H_w^-1 H, all in double-double arithmetic.
fn extended_update<H: ExtendedSystem<N>, const N: usize>(h: &H, w: &[ComplexDD; N], t: f64) -> Option<[ComplexDD; N]> {
    let (f, jac) = h.extended_system(w, t);
    solve_dd(jac, f.map(|c| -c))
}

/// Steps allowed to a path tracked in double-double arithmetic (at most the tracker's own
/// `max_steps`): such paths are the few that double precision could not finish, and each
/// step costs about a millisecond.
pub const EXTENDED_MAX_STEPS: usize = 10000;
/// Relative size of the first Newton update (the predictor error) that the step size aims
/// at, and above which a step is rejected.
const EXTENDED_TARGET_ERROR: f64 = 1e-6;
const EXTENDED_MAX_ERROR: f64 = 1e-4;
/// Relative Newton update that counts as converged during the tracking: well below double
/// precision, where the double-precision corrector of these paths stagnated.
const EXTENDED_CORRECTOR_TOLERANCE: f64 = 1e-18;
/// Below this relative size, double-double Newton updates that stop contracting are the
/// evaluation's rounding noise.
const EXTENDED_NOISE_FLOOR: f64 = 1e-7;

fn to_dd<const N: usize>(z: &SVector<C, N>) -> [ComplexDD; N] {
    std::array::from_fn(|i| ComplexDD::new(z[i]))
}

fn to_doubles<const N: usize>(w: &[ComplexDD; N]) -> SVector<C, N> {
    SVector::from_fn(|i, _| w[i].to_c())
}

/// Newton's method at fixed t in double-double arithmetic, contracting at every iteration:
/// the converged point and the relative size of its first update.
fn correct_extended<H: ExtendedSystem<N>, const N: usize>(
    h: &H,
    w: [ComplexDD; N],
    t: f64,
) -> Option<([ComplexDD; N], f64)> {
    // Updates that stop contracting below the noise floor are the noise of the evaluation
    // (condition numbers beyond 1e20, at |z| ~ 1e6): converged as far as it can. The second
    // update need not contract: at an ill-conditioned point (nearly parallel cables,
    // condition ~1e8) it is as large as the first, then the iteration converges
    // quadratically (2e-8, 2e-8, 5e-15, 3e-21); judged on the second update, such points
    // were rejected above the noise floor, and taken unconverged below it.
    let rules = Rules {
        quadratic_stop: Some(EXTENDED_CORRECTOR_TOLERANCE),
        contraction: Some(0.25),
        contraction_from: 3,
        noise_floor: EXTENDED_NOISE_FLOOR,
        ..Rules::plain(5, EXTENDED_CORRECTOR_TOLERANCE, Measure::Mixed)
    };
    let outcome = newton(w, &rules, |w| extended_update(h, w, t));
    let first = outcome.first_update;
    Some((outcome.converged_point()?, first))
}

/// dw/dt = -H_w^{-1} H_t at (w, t). Both in double-double arithmetic: where H_w's condition
/// number is 1e18, the rounding errors of an H_t in doubles would be amplified into the
/// tangent's leading digits.
fn extended_tangent<H: ExtendedSystem<N>, const N: usize>(h: &H, w: &[ComplexDD; N], t: f64) -> Option<[ComplexDD; N]> {
    let (_, jac) = h.extended_system(w, t);
    solve_dd(jac, h.extended_t_derivative(w, t).map(|c| -c))
}

fn axpy<const N: usize>(w: &[ComplexDD; N], v: &[ComplexDD; N], a: f64) -> [ComplexDD; N] {
    let a = ComplexDD::new(C::from(a));
    std::array::from_fn(|i| w[i] + v[i] * a)
}

/// Classical Runge-Kutta 4 from (w, t) to t + dt, k1 the tangent at (w, t): the first
/// step's predictor, before a second point of the path is known.
fn runge_kutta_extended<H: ExtendedSystem<N>, const N: usize>(
    h: &H,
    w: &[ComplexDD; N],
    k1: &[ComplexDD; N],
    t: f64,
    dt: f64,
) -> Option<[ComplexDD; N]> {
    let k2 = extended_tangent(h, &axpy(w, k1, 0.5 * dt), t + 0.5 * dt)?;
    let k3 = extended_tangent(h, &axpy(w, &k2, 0.5 * dt), t + 0.5 * dt)?;
    let k4 = extended_tangent(h, &axpy(w, &k3, dt), t + dt)?;
    let sum: [ComplexDD; N] = std::array::from_fn(|i| k1[i] + (k2[i] + k3[i]) * ComplexDD::new(C::from(2.0)) + k4[i]);
    Some(axpy(w, &sum, dt / 6.0))
}

/// A point of the path with its tangent.
#[derive(Clone, Copy)]
struct PathPoint<const N: usize> {
    w: [ComplexDD; N],
    t: f64,
    tangent: [ComplexDD; N],
}

/// The cubic through two points of the path with their tangents (Hermite), extrapolated to
/// t: a predictor from values on the path only. Runge-Kutta's stages evaluate the tangent
/// field off the path, and next to a huge solution (condition numbers of 1e20 and more) that
/// field turns within a distance far below the path's own scale of variation: its steps
/// there were a thousand times shorter than the path needs.
fn hermite_extended<const N: usize>(a: &PathPoint<N>, b: &PathPoint<N>, t: f64) -> [ComplexDD; N] {
    let span = b.t - a.t;
    let u = (t - a.t) / span;
    let (u2, u3) = (u * u, u * u * u);
    let dd = |x: f64| ComplexDD::new(C::from(x));
    let (wa, ta) = (dd(2.0 * u3 - 3.0 * u2 + 1.0), dd((u3 - 2.0 * u2 + u) * span));
    let (wb, tb) = (dd(3.0 * u2 - 2.0 * u3), dd((u3 - u2) * span));
    std::array::from_fn(|i| a.w[i] * wa + a.tangent[i] * ta + b.w[i] * wb + b.tangent[i] * tb)
}

/// Track the path of H through (z, t0) to t = 1 with residual, Jacobian and linear solves
/// in double-double arithmetic throughout: for the paths on which double precision runs
/// out before the end (towards huge solutions, |z| ~ 1e6, whose Jacobian's condition number
/// reaches 1e18 to 1e25, where a double-precision factorisation is noise and the corrector
/// cannot converge). Hermite predictor from the last two points (Runge-Kutta 4 for the
/// first step), double-double Newton corrector; the step follows the first update, whose
/// size grows like the step's fourth power. Returns the point at t = 1 rounded to doubles,
/// or None when the `max_steps` steps (accepted and rejected) run out or shrink below 1e-15.
pub fn track_extended<H: ExtendedSystem<N>, const N: usize>(
    h: &H,
    z: &SVector<C, N>,
    t0: f64,
    initial_step: f64,
    max_steps: usize,
) -> Option<SVector<C, N>> {
    // the point where double precision stopped is only as accurate as its corrector was
    let w0 = correct_extended(h, to_dd(z), t0)?.0;
    let mut here = PathPoint {
        w: w0,
        t: t0,
        tangent: extended_tangent(h, &w0, t0)?,
    };
    let mut before: Option<PathPoint<N>> = None;
    let mut step = initial_step.min(1.0 - t0);
    let mut steps = 0;
    while here.t < 1.0 {
        loop {
            steps += 1;
            if steps > max_steps || interrupted() {
                return None;
            }
            let t_next = if step >= 1.0 - here.t { 1.0 } else { here.t + step };
            let dt = t_next - here.t;
            let predicted = match &before {
                Some(before) => Some(hermite_extended(before, &here, t_next)),
                None => runge_kutta_extended(h, &here.w, &here.tangent, here.t, dt),
            };
            match predicted.and_then(|p| correct_extended(h, p, t_next)) {
                Some((corrected, error)) if error <= EXTENDED_MAX_ERROR => {
                    let order = if before.is_some() { 0.25 } else { 0.2 };
                    let factor = (EXTENDED_TARGET_ERROR / error.max(1e-300)).powf(order).clamp(0.5, 2.0);
                    step = dt * factor;
                    let tangent = extended_tangent(h, &corrected, t_next)?;
                    before = Some(here);
                    here = PathPoint {
                        w: corrected,
                        t: t_next,
                        tangent,
                    };
                    break;
                }
                _ => {
                    step = 0.5 * dt;
                    if step < 1e-15 {
                        return None;
                    }
                }
            }
        }
    }
    Some(to_doubles(&here.w))
}
