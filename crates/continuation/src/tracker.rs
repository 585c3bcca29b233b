//! Predictor-corrector path tracker for square homotopies H(z, t) = 0, t in [0, 1].
//!
//! Predictors: a Pade approximant built from the path's power series (`track_pade`, for
//! homotopies that evaluate on series: the parameter homotopies of `parameter_homotopy`), or classical
//! Runge-Kutta 4 on the Davidenko equation dz/dt = -H_z^{-1} H_t (`track`, any homotopy).
//! Corrector: at most a few Newton iterations that must contract; a step whose corrector
//! does not converge, or whose predictor error is too large, is rejected and halved; the
//! next step size follows the predictor error. The tracker is generic over the homotopy and
//! works on fixed-size nalgebra vectors, so the small dense systems (N <= 14) stay on the stack.

use crate::linalg::{self, Layout, Lu};
use crate::newton::{newton, Code, Measure, Rules};
use crate::progress::interrupted;
// The path expansion is part of a problem's definition (`system`); the tracker only drives it.
pub use crate::system::PathExpansion;
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;

/// A square homotopy in N unknowns.
pub trait Homotopy<const N: usize>: Sync {
    /// H(z, t) and its Jacobian with respect to z.
    fn residual_and_jacobian(&self, z: &SVector<C, N>, t: f64) -> (SVector<C, N>, SMatrix<C, N, N>);
    /// The same written into `f` and `jac`, which an implementation may fill in place; the
    /// Jacobian is stored as `jacobian_layout` says.
    fn residual_and_jacobian_into(&self, z: &SVector<C, N>, t: f64, f: &mut SVector<C, N>, jac: &mut SMatrix<C, N, N>) {
        (*f, *jac) = self.residual_and_jacobian(z, t);
    }
    /// The order of the Jacobian's entries in `residual_and_jacobian_into`, with the block
    /// of structural zeros that its LU may skip.
    fn jacobian_layout(&self) -> Layout<N> {
        Layout::dense()
    }
    /// Factorise a Jacobian written by `residual_and_jacobian_into` into `lu`'s matrix.
    fn factorise_jacobian(&self, lu: &mut Lu<N>) -> bool {
        lu.factorise_in_place()
    }
    /// dH/dt at (z, t).
    fn t_derivative(&self, z: &SVector<C, N>, t: f64) -> SVector<C, N>;
    /// H(z, t) evaluated in extended precision (then rounded), where the homotopy offers it.
    fn extended_residual(&self, _z: &SVector<C, N>, _t: f64) -> Option<SVector<C, N>> {
        None
    }
}

/// A homotopy whose paths can be expanded in power series, for the Pade predictor. The
/// expansion variable u is the homotopy's own (a parameter homotopy moves its parameters
/// linearly in it, which keeps the series arithmetic cheap).
pub trait TaylorHomotopy<const N: usize>: Homotopy<N> {
    type Expansion: PathExpansion<N>;
    /// An expansion for `expand_at`; one serves every step of a path.
    fn new_expansion(&self) -> Self::Expansion;
    /// Start `expansion` on the path through (z, t), with x_0 = z known.
    fn expand_at(&self, expansion: &mut Self::Expansion, z: &SVector<C, N>, t: f64);
    /// u(t + dt) - u(t).
    fn local_step(&self, t: f64, dt: f64) -> C;
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerOptions {
    pub initial_step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// Newton iterations allowed per corrector call.
    pub max_corrector_iterations: usize,
    /// Relative size of the last Newton update that counts as converged.
    pub corrector_tolerance: f64,
    pub max_steps: usize,
    /// Relative predictor error the step size aims at.
    pub target_predictor_error: f64,
    /// A step whose predictor error exceeds this is rejected.
    pub max_predictor_error: f64,
    /// A path whose unknowns grow past this norm (times that of its start, when above 1) is
    /// declared diverging.
    pub divergence_norm: f64,
    /// Where double precision fails, track the rest of the path in double-double arithmetic
    /// (`precision::track_extended`): the last resort of the paths that failed twice.
    pub extended_finish: bool,
    /// A path time whose crossing is recorded (`PathResult::before_checkpoint`): the end
    /// game starts where a first round's paths passed, at no cost to the paths.
    pub checkpoint: Option<f64>,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions {
            initial_step: 0.05,
            min_step: 1e-9,
            max_step: 0.5,
            max_corrector_iterations: 3,
            corrector_tolerance: 1e-7,
            max_steps: 20_000,
            target_predictor_error: 1e-3,
            max_predictor_error: 1e-2,
            divergence_norm: 1e8,
            extended_finish: false,
            checkpoint: None,
        }
    }
}

impl TrackerOptions {
    /// Smaller, more careful steps: used when re-tracking paths that failed or jumped.
    pub fn cautious(&self) -> Self {
        TrackerOptions {
            initial_step: self.initial_step * 0.2,
            max_step: self.max_step * 0.1,
            corrector_tolerance: self.corrector_tolerance * 1e-2,
            target_predictor_error: self.target_predictor_error * 1e-2,
            max_predictor_error: self.max_predictor_error * 1e-2,
            max_steps: self.max_steps * 5,
            ..*self
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathStatus {
    Success,
    StepSizeTooSmall,
    TooManySteps,
    Diverged,
    /// Stopped by a cancel of its solve (`progress::interrupted`).
    Interrupted,
    SingularJacobian,
}

#[derive(Clone, Debug)]
pub struct PathResult<const N: usize> {
    pub z: SVector<C, N>,
    pub t: f64,
    pub status: PathStatus,
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    /// The corrector switched to extended-precision residuals on the way.
    pub extended: bool,
    /// The last accepted point (z, t) before the corrector first stagnated (double
    /// precision running out), or the last accepted point when it never did: where a
    /// continuation in higher precision starts.
    pub healthy: (SVector<C, N>, f64),
    /// The last accepted point (z, t) before `TrackerOptions::checkpoint`, when an accepted
    /// step crossed it.
    pub before_checkpoint: Option<(SVector<C, N>, f64)>,
}

fn rel_norm<const N: usize>(dz: &SVector<C, N>, z: &SVector<C, N>) -> f64 {
    dz.norm() / (1.0 + z.norm())
}

/// Tangent dz/dt at (z, t); None where H_z is singular.
fn tangent<H: Homotopy<N>, const N: usize>(h: &H, z: &SVector<C, N>, t: f64) -> Option<SVector<C, N>> {
    let (_, jac) = h.residual_and_jacobian(z, t);
    let rhs = -h.t_derivative(z, t);
    linalg::solve(jac, &rhs)
}

/// Below this relative size, a Newton update that shrinks by less than a factor 4 is rounding
/// noise: Newton's quadratic convergence would have taken it far lower. The updates of most
/// solutions level off at 1e-15 to 1e-12, so a test against 1e-15 alone iterates on noise.
pub const ROUNDING_UPDATE: f64 = 1e-11;

/// Below this relative size, Newton updates that stop contracting are rounding noise: the
/// residual's accuracy, not the step, limits the corrector there. A path switches to
/// extended-precision residuals when that happens this many times without an accepted step
/// in between (the step halved each time): a single stagnation is often only a step too
/// long, which costs less to halve than to track on in double-double arithmetic.
const NOISE_FLOOR: f64 = 1e-5;
const STAGNATIONS_BEFORE_EXTENDED: usize = 3;
/// Accepted steps after which an extended path tries double precision again.
const EXTENDED_STEPS: usize = 8;

enum Correction<const N: usize> {
    /// The converged point and the relative size of the first Newton update (the predictor
    /// error).
    Converged(SVector<C, N>, f64),
    /// Newton's updates stagnated below NOISE_FLOOR.
    Stagnated,
    Failed,
}

/// Newton's method at fixed t, requiring contraction at every iteration, with residuals in
/// extended precision when `extended`. `lu` is left with the factorised Jacobian of the last
/// iteration, reused for the next tangent.
fn correct<H: Homotopy<N>, const N: usize>(
    h: &H,
    mut z: SVector<C, N>,
    t: f64,
    opts: &TrackerOptions,
    extended: bool,
    lu: &mut Lu<N>,
) -> Correction<N> {
    let mut previous = f64::INFINITY;
    let mut first = 0.0;
    let mut f = SVector::<C, N>::zeros();
    for k in 1..=opts.max_corrector_iterations {
        h.residual_and_jacobian_into(&z, t, &mut f, lu.matrix_mut());
        if extended {
            f = h.extended_residual(&z, t).unwrap_or(f);
        }
        if !h.factorise_jacobian(lu) {
            return Correction::Failed;
        }
        let dz = lu.solve(&(-f));
        z += dz;
        let size = rel_norm(&dz, &z);
        if k == 1 {
            first = size;
        }
        if !size.is_finite() {
            return Correction::Failed;
        }
        if k > 1 && size > 0.25 * previous {
            return if previous < NOISE_FLOOR {
                Correction::Stagnated
            } else {
                Correction::Failed
            };
        }
        // Converged when this update is below the tolerance, or when Newton's quadratic
        // convergence (next update ~ size^2 / previous^2 * size) puts the error of the
        // updated point below it: that saves the iteration that would only confirm it.
        let tolerance = opts.corrector_tolerance;
        if size < tolerance || (k > 1 && size * size * size < tolerance * previous * previous) {
            return Correction::Converged(z, first);
        }
        previous = size;
    }
    Correction::Failed
}

fn runge_kutta<H: Homotopy<N>, const N: usize>(
    h: &H,
    z: &SVector<C, N>,
    dz: &SVector<C, N>,
    t: f64,
    t_next: f64,
) -> Option<SVector<C, N>> {
    let dt = t_next - t;
    let half = C::from(0.5 * dt);
    let k2 = tangent(h, &(z + dz * half), t + 0.5 * dt)?;
    let k3 = tangent(h, &(z + k2 * half), t + 0.5 * dt)?;
    let k4 = tangent(h, &(z + k3 * C::from(dt)), t_next)?;
    Some(z + (dz + k2 * C::from(2.0) + k3 * C::from(2.0) + k4) * C::from(dt / 6.0))
}

/// The predictor-corrector loop shared by both predictors. `prepare` derives, at each
/// accepted point (z, t) and from the Jacobian factorisation left there, what the predictor
/// needs; `predict` then proposes the point at t_next (None where H_z is singular), and a
/// rejected step retries from the same prepared data; `first_step` chooses the first step
/// from the data prepared at the start.
///
/// Step control: the first Newton update measures the predictor error e, which grows like
/// h^5 for both predictors, so the next step is h (target / e)^(1/5), limited to [h/2, 2h].
/// A step whose predictor error exceeds the acceptance bound is rejected even when Newton
/// would converge, which keeps the corrector in the basin of the path being followed.
fn track_with<H: Homotopy<N>, S, const N: usize>(
    h: &H,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
    mut prepare: impl FnMut(&SVector<C, N>, f64, &Lu<N>) -> S,
    predict: impl Fn(&S, &SVector<C, N>, f64, f64) -> Option<SVector<C, N>>,
    first_step: impl Fn(&S) -> f64,
) -> PathResult<N> {
    let (mut accepted, mut rejected) = (0usize, 0usize);
    // residuals in extended precision while double precision runs out (see NOISE_FLOOR)
    let mut extended = false;
    let (mut stagnations, mut extended_steps, mut ever_extended) = (0usize, 0usize, false);
    let mut healthy: Option<(SVector<C, N>, f64)> = None;
    let mut before_checkpoint = None;
    let finish = |z, t, status, a, r, extended, healthy: Option<(SVector<C, N>, f64)>, before_checkpoint| PathResult {
        z,
        t,
        status,
        accepted_steps: a,
        rejected_steps: r,
        extended,
        healthy: healthy.unwrap_or((z, t)),
        before_checkpoint,
    };
    let mut lu = Lu::workspace(h.jacobian_layout());
    h.residual_and_jacobian_into(&z0, 0.0, &mut SVector::zeros(), lu.matrix_mut());
    if !h.factorise_jacobian(&mut lu) {
        return finish(z0, 0.0, PathStatus::SingularJacobian, 0, 0, false, None, None);
    }
    let (mut t, mut z) = (0.0, z0);
    // On the patch through the start, |w| >= |w0|: the path diverges when it grows that much
    // beyond where it started (a leg that starts at a solution of size 1e8 does not).
    let divergence = opts.divergence_norm * z0.norm().max(1.0);
    let mut prepared = prepare(&z, t, &lu);
    let mut step = first_step(&prepared);

    while t < 1.0 {
        if interrupted() {
            return finish(
                z,
                t,
                PathStatus::Interrupted,
                accepted,
                rejected,
                ever_extended,
                healthy,
                before_checkpoint,
            );
        }
        if accepted + rejected >= opts.max_steps {
            return finish(
                z,
                t,
                PathStatus::TooManySteps,
                accepted,
                rejected,
                ever_extended,
                healthy,
                before_checkpoint,
            );
        }
        let t_next = if step >= 1.0 - t { 1.0 } else { t + step };
        let dt = t_next - t;
        let predicted = predict(&prepared, &z, t, t_next);
        let outcome = match predicted {
            Some(zp) => correct(h, zp, t_next, opts, extended, &mut lu),
            None => Correction::Failed,
        };
        match outcome {
            Correction::Stagnated
                if !extended
                    && stagnations + 1 >= STAGNATIONS_BEFORE_EXTENDED
                    && h.extended_residual(&z, t).is_some() =>
            {
                // the same step again, with accurate residuals
                rejected += 1;
                (extended, ever_extended) = (true, true);
            }
            Correction::Converged(zc, error) if error <= opts.max_predictor_error => {
                stagnations = 0;
                if extended {
                    extended_steps += 1;
                    if extended_steps >= EXTENDED_STEPS {
                        // back to double precision: it comes back when needed
                        (extended, extended_steps) = (false, 0);
                    }
                }
                if zc.norm() > divergence {
                    return finish(
                        zc,
                        t_next,
                        PathStatus::Diverged,
                        accepted + 1,
                        rejected,
                        ever_extended,
                        healthy,
                        before_checkpoint,
                    );
                }
                if opts.checkpoint.is_some_and(|c| t < c && c <= t_next) {
                    before_checkpoint = Some((z, t));
                }
                prepared = prepare(&zc, t_next, &lu);
                (t, z) = (t_next, zc);
                accepted += 1;
                let factor = (opts.target_predictor_error / error.max(1e-300)).powf(0.2);
                step = (dt * factor.clamp(0.5, 2.0)).min(opts.max_step);
            }
            failed => {
                if matches!(failed, Correction::Stagnated) {
                    stagnations += 1;
                    healthy.get_or_insert((z, t));
                }
                rejected += 1;
                step = dt * 0.5;
                if step < opts.min_step {
                    let status = if predicted.is_none() {
                        PathStatus::SingularJacobian
                    } else {
                        PathStatus::StepSizeTooSmall
                    };
                    return finish(
                        z,
                        t,
                        status,
                        accepted,
                        rejected,
                        ever_extended,
                        healthy,
                        before_checkpoint,
                    );
                }
            }
        }
    }
    finish(
        z,
        t,
        PathStatus::Success,
        accepted,
        rejected,
        ever_extended,
        healthy,
        before_checkpoint,
    )
}

/// Track the solution `z0` of H(., 0) = 0 to t = 1 with a Runge-Kutta 4 predictor, whose
/// first stage is the tangent from the corrector's last factorisation (a cubic Hermite
/// extrapolation through the last two points, which needs no extra factorisation, took 3 to
/// 5 times as many steps and was slower). Works for any homotopy.
pub fn track<H: Homotopy<N>, const N: usize>(h: &H, z0: SVector<C, N>, opts: &TrackerOptions) -> PathResult<N> {
    let tangent_at = |z: &SVector<C, N>, t: f64, lu: &Lu<N>| lu.solve(&(-h.t_derivative(z, t)));
    track_with(
        h,
        z0,
        opts,
        tangent_at,
        |dz, z, t, t_next| runge_kutta(h, z, dz, t, t_next),
        |_| opts.initial_step,
    )
}

/// Taylor coefficients x_0 = z, x_1, .., x_4 of the path through (z, t) in the homotopy's
/// variable u, from the factorised H_z there:
/// x_k = -H_z^{-1} [coefficient of u^k in H(x_0 + .. + x_{k-1} u^{k-1})].
pub fn taylor_coefficients<H: TaylorHomotopy<N>, const N: usize>(
    h: &H,
    expansion: &mut H::Expansion,
    z: &SVector<C, N>,
    t: f64,
    lu: &Lu<N>,
) -> [SVector<C, N>; 5] {
    h.expand_at(expansion, z, t);
    let mut x = [*z; 5];
    for k in 1..5 {
        x[k] = lu.solve(&-expansion.next_residual());
        if k < 4 {
            expansion.push(&x[k]);
        }
    }
    x
}

/// The Pade approximant of type (3, 1) of each coordinate at u: it matches the Taylor
/// polynomial of degree 4 and, with its pole, follows a path towards a nearby singularity
/// further than the polynomial does. A coordinate whose x_3 is negligible uses the
/// polynomial.
pub fn pade_prediction<const N: usize>(x: &[SVector<C, N>; 5], u: C) -> SVector<C, N> {
    SVector::from_fn(|i, _| {
        let (x0, x1, x2, x3, x4) = (x[0][i], x[1][i], x[2][i], x[3][i], x[4][i]);
        if x3.norm_sqr() > 1e-16 * (x4 * u).norm_sqr() && x3.norm_sqr() > 1e-28 * (1.0 + x0.norm_sqr()) {
            let b = -x4 / x3;
            (x0 + ((x1 + b * x0) + ((x2 + b * x1) + (x3 + b * x2) * u) * u) * u) / (b * u + 1.0)
        } else {
            x0 + (x1 + (x2 + (x3 + x4 * u) * u) * u) * u
        }
    })
}

/// Track the solution `z0` of H(., 0) = 0 to t = 1 with a Pade predictor.
///
/// The predictor's coefficients come from evaluating H on power series at the last
/// accepted point, with the Jacobian factorisation the corrector left there: one
/// factorisation per step instead of the three of Runge-Kutta's extra stages, and a rejected
/// step retries from the same coefficients. With the same tolerances it takes about a third
/// fewer steps than Runge-Kutta 4 on the parameter homotopies it was measured on (10 to 14 unknowns).
pub fn track_pade<H: TaylorHomotopy<N>, const N: usize>(
    h: &H,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
) -> PathResult<N> {
    let mut expansion = h.new_expansion();
    let expand = |z: &SVector<C, N>, t: f64, lu: &Lu<N>| taylor_coefficients(h, &mut expansion, z, t, lu);
    let predict = |x: &[SVector<C, N>; 5], _: &SVector<C, N>, t, t_next: f64| {
        Some(pade_prediction(x, h.local_step(t, t_next - t)))
    };
    track_with(h, z0, opts, expand, predict, |x| taylor_first_step(h, x, opts))
}

/// The first step of a Pade-tracked path: where the Taylor polynomial's last term reaches the
/// target predictor error, |x_4| |u|^4 = target (1 + |z|), converted from u to t, within
/// [initial_step, max_step]. A fixed first step would spend three or four steps doubling up
/// to the size a smooth path allows; a path that needs smaller steps starts as before.
fn taylor_first_step<H: TaylorHomotopy<N>, const N: usize>(
    h: &H,
    x: &[SVector<C, N>; 5],
    opts: &TrackerOptions,
) -> f64 {
    let probe = opts.initial_step;
    let speed = h.local_step(0.0, probe).norm() / probe;
    let u = (opts.target_predictor_error * (1.0 + x[0].norm()) / x[4].norm()).powf(0.25);
    let step = u / speed;
    if step.is_nan() {
        return opts.initial_step;
    }
    step.clamp(opts.initial_step, opts.max_step)
}

/// Newton refinement of a point of H(., t) = 0 to (near) machine precision. Keeps the
/// iterate of smallest residual, so an ill-conditioned point is never made worse.
/// Returns the refined point and its residual norm.
pub fn refine<H: Homotopy<N>, const N: usize>(
    h: &H,
    z: SVector<C, N>,
    t: f64,
    iterations: usize,
) -> (SVector<C, N>, f64) {
    refine_with(h, z, t, iterations, false)
}

/// `refine` with the residuals in extended precision where the homotopy offers it: for end
/// points where double-precision residuals are mostly rounding (see `extended`).
pub fn refine_extended<H: Homotopy<N>, const N: usize>(
    h: &H,
    z: SVector<C, N>,
    t: f64,
    iterations: usize,
) -> (SVector<C, N>, f64) {
    refine_with(h, z, t, iterations, true)
}

fn refine_with<H: Homotopy<N>, const N: usize>(
    h: &H,
    z: SVector<C, N>,
    t: f64,
    iterations: usize,
    extended: bool,
) -> (SVector<C, N>, f64) {
    let evaluate = |z: &SVector<C, N>| {
        let (f, jac) = h.residual_and_jacobian(z, t);
        let f = if extended {
            h.extended_residual(z, t).unwrap_or(f)
        } else {
            f
        };
        (f, jac)
    };
    // The last update: it reached rounding, or Newton's quadratic convergence (next update
    // ~ size^3 / previous^2) would only move the point by rounding, or updates stopped
    // contracting at rounding. The point kept is the iterate of least residual.
    let rules = Rules {
        quadratic_stop: Some(1e-16),
        noise_floor: ROUNDING_UPDATE,
        ..Rules::plain(iterations, 1e-15, Measure::Mixed)
    };
    let (mut best, mut best_residual) = (z, f64::INFINITY);
    let mut record = |z: &SVector<C, N>, residual: f64| {
        if residual < best_residual {
            (best, best_residual) = (*z, residual);
        }
    };
    let outcome = newton(z, &rules, |z| {
        let (f, jac) = evaluate(z);
        let residual = f.norm();
        if !residual.is_finite() {
            return None;
        }
        record(z, residual);
        linalg::solve(jac, &(-f))
    });
    if !matches!(outcome.code, Code::Singular | Code::NotFinite) {
        // the last iterate, not evaluated by the iteration
        let residual = evaluate(&outcome.point).0.norm();
        if residual.is_finite() {
            record(&outcome.point, residual);
        }
    }
    (best, best_residual)
}

/// Infinity-norm condition number of a square matrix (infinite when singular).
pub fn condition_number<const N: usize>(jac: &SMatrix<C, N, N>) -> f64 {
    let inf_norm = |m: &SMatrix<C, N, N>| {
        // |c| as sqrt(re^2 + im^2): Complex::norm's overflow-safe hypot is several times slower
        (0..N)
            .map(|i| (0..N).map(|j| m[(i, j)].norm_sqr().sqrt()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    match Lu::new(*jac) {
        Some(lu) => inf_norm(jac) * inf_norm(&lu.inverse()),
        None => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// (z - 1)^k (z + 1) = 0 in one unknown, counting its evaluations.
    struct Counted {
        multiplicity: i32,
        evaluations: AtomicUsize,
    }

    impl Homotopy<1> for Counted {
        fn residual_and_jacobian(&self, z: &SVector<C, 1>, _t: f64) -> (SVector<C, 1>, SMatrix<C, 1, 1>) {
            self.evaluations.fetch_add(1, Ordering::Relaxed);
            let (u, k) = (z[0] - 1.0, self.multiplicity);
            let f = u.powi(k) * (z[0] + 1.0);
            let df = u.powi(k - 1) * (z[0] + 1.0) * k as f64 + u.powi(k);
            (SVector::from([f]), SMatrix::from([[df]]))
        }
        fn t_derivative(&self, _z: &SVector<C, 1>, _t: f64) -> SVector<C, 1> {
            SVector::zeros()
        }
    }

    #[test]
    fn refine_stops_where_the_updates_reach_rounding() {
        // a simple root 1e-8 away: two updates reach it, the third evaluation only confirms
        let simple = Counted {
            multiplicity: 1,
            evaluations: AtomicUsize::new(0),
        };
        let (z, residual) = refine(&simple, SVector::from([C::new(1.0 + 1e-8, 1e-8)]), 1.0, 30);
        assert!((z[0] - 1.0).norm() < 1e-15 && residual < 1e-15);
        assert!(
            simple.evaluations.load(Ordering::Relaxed) <= 3,
            "{} evaluations",
            simple.evaluations.load(Ordering::Relaxed)
        );
        // a double root: Newton halves the error at each update, and the loop ends at the
        // first update below ROUNDING_UPDATE (24 updates) instead of going on to 1e-15 (36)
        let double = Counted {
            multiplicity: 2,
            evaluations: AtomicUsize::new(0),
        };
        let (z, _) = refine(&double, SVector::from([C::new(1.0 + 1e-4, 0.0)]), 1.0, 200);
        assert!((z[0] - 1.0).norm() < 1e-10);
        let used = double.evaluations.load(Ordering::Relaxed);
        assert!(used <= 26, "{used} evaluations");
    }
}
