//! Coefficient-parameter homotopy F(z; p(t)) = 0 between two parameter points, tracked in
//! projective coordinates, and what becomes of a path at its end.
//!
//! p(t) = p0 + s(t) (p1 - p0) with the gamma trick s(t) = gamma t / (1 + (gamma - 1) t).
//! For a complex gamma the path leaves the real segment, so it avoids the (real
//! codimension-2) discriminant locus with probability one; gamma = 1 gives the straight
//! segment, which is already generic when one end point is a random complex parameter.
//! Paths are tracked on w = (z s, s) on the fixed affine patch through the start point, so
//! that paths passing near solutions at infinity stay bounded.

use crate::endpoints::Symmetry;
use crate::linalg::{Layout, Lu};
use crate::numbers::double_double::ComplexDD;
use crate::numbers::series::Affine;
use crate::precision::{polish_extended, track_extended, ExtendedSystem, EXTENDED_MAX_STEPS};
use crate::system::{
    extended_parameter_derivative, extended_residual, extended_residual_and_jacobian, Parameters, System,
    SystemExpansion,
};
use crate::tracker::{
    refine, refine_extended, track_pade, Homotopy, PathResult, PathStatus, TaylorHomotopy, TrackerOptions,
};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;

/// The homotopy from `start` towards `start + direction` on a patch.
pub struct ParameterHomotopy<'a, S: System<N, N1>, const N: usize, const N1: usize> {
    pub system: &'a S,
    start: S::Params,
    direction: S::Params,
    gamma: C,
    pub patch: SVector<C, N1>,
}

impl<'a, S: System<N, N1>, const N: usize, const N1: usize> ParameterHomotopy<'a, S, N, N1> {
    /// The homotopy from `from` to `to` on the patch through the affine start point z0,
    /// with z0's homogeneous coordinates.
    pub fn through(
        system: &'a S,
        from: &S::Params,
        to: &S::Params,
        gamma: C,
        z0: &SVector<C, N>,
    ) -> (Self, SVector<C, N1>) {
        assert_eq!(N1, N + 1, "the homogeneous coordinates are the unknowns and s");
        let w0 = SVector::<C, N1>::from_fn(|i, _| if i < N { z0[i] } else { C::from(1.0) });
        let patch = w0.map(|c| c.conj()) * C::from(1.0 / w0.norm_squared());
        (
            ParameterHomotopy {
                system,
                start: from.clone(),
                direction: from.delta(to),
                gamma,
                patch,
            },
            w0,
        )
    }

    /// The homotopy from `from` to `to` on a given patch (the legs of an end game, which
    /// keep the patch of the path they continue).
    pub fn on_patch(system: &'a S, from: &S::Params, to: &S::Params, gamma: C, patch: SVector<C, N1>) -> Self {
        ParameterHomotopy {
            system,
            start: from.clone(),
            direction: from.delta(to),
            gamma,
            patch,
        }
    }

    fn s(&self, t: f64) -> C {
        gamma_trick(self.gamma, t)
    }

    fn ds_dt(&self, t: f64) -> C {
        let den = C::from(1.0) + (self.gamma - 1.0) * t;
        self.gamma / (den * den)
    }

    /// Parameters at path time t.
    pub fn params_at(&self, t: f64) -> S::Params {
        self.start.shifted(&self.direction, self.s(t))
    }

    /// The parameters at t, moving with s: p(t) + (s - s(t)) dp.
    fn moving(&self, t: f64) -> S::Coefficients<Affine> {
        self.system
            .coefficients(&self.params_at(t), &self.direction, |c0, c1| Affine { c0, c1 })
    }
}

impl<'a, S: System<N, N1>, const N: usize, const N1: usize> Homotopy<N1> for ParameterHomotopy<'a, S, N, N1> {
    fn residual_and_jacobian(&self, w: &SVector<C, N1>, t: f64) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
        self.system
            .homogeneous_residual_and_jacobian(w, &self.params_at(t), &self.patch)
    }

    fn residual_and_jacobian_into(
        &self,
        w: &SVector<C, N1>,
        t: f64,
        f: &mut SVector<C, N1>,
        jac: &mut SMatrix<C, N1, N1>,
    ) {
        self.system
            .homogeneous_residual_and_jacobian_into(w, &self.params_at(t), &self.patch, f, jac)
    }

    fn jacobian_layout(&self) -> Layout<N1> {
        self.system.jacobian_layout()
    }

    fn factorise_jacobian(&self, lu: &mut Lu<N1>) -> bool {
        self.system.factorise_jacobian(lu)
    }

    fn t_derivative(&self, w: &SVector<C, N1>, t: f64) -> SVector<C, N1> {
        self.system
            .homogeneous_parameter_derivative(w, &self.params_at(t), &self.direction)
            * self.ds_dt(t)
    }

    /// The same formula on double-double numbers (the parameters at t stay doubles).
    fn extended_residual(&self, w: &SVector<C, N1>, t: f64) -> Option<SVector<C, N1>> {
        Some(extended_residual(self.system, w, &self.params_at(t), &self.patch))
    }
}

/// The system in double-double arithmetic throughout, by dual numbers on the same formula.
impl<'a, S: System<N, N1>, const N: usize, const N1: usize> ExtendedSystem<N1> for ParameterHomotopy<'a, S, N, N1> {
    fn extended_system(&self, w: &[ComplexDD; N1], t: f64) -> ([ComplexDD; N1], [[ComplexDD; N1]; N1]) {
        extended_residual_and_jacobian(self.system, w, &self.params_at(t), &self.patch)
    }

    fn extended_t_derivative(&self, w: &[ComplexDD; N1], t: f64) -> [ComplexDD; N1] {
        let ds_dt = ComplexDD::new(self.ds_dt(t));
        extended_parameter_derivative(self.system, w, &self.params_at(t), &self.direction).map(|c| c * ds_dt)
    }
}

/// Paths are expanded in s, in which the parameters move linearly.
impl<'a, S: System<N, N1>, const N: usize, const N1: usize> TaylorHomotopy<N1> for ParameterHomotopy<'a, S, N, N1> {
    type Expansion = S::Expansion<'a>;

    fn new_expansion(&self) -> S::Expansion<'a> {
        self.system.expansion(&self.patch, self.moving(0.0))
    }

    fn expand_at(&self, expansion: &mut S::Expansion<'a>, w: &SVector<C, N1>, t: f64) {
        expansion.restart(w, self.moving(t));
    }

    fn local_step(&self, t: f64, dt: f64) -> C {
        self.s(t + dt) - self.s(t)
    }
}

/// s(t) = gamma t / (1 + (gamma - 1) t).
fn gamma_trick(gamma: C, t: f64) -> C {
    gamma * t / (C::from(1.0) + (gamma - 1.0) * t)
}

/// 1 - s(t): where the homotopy's parameters are at time t on the line from its target
/// towards its start, target + rho (start - target).
pub fn distance_from_target(gamma: C, t: f64) -> C {
    C::from(1.0) - gamma_trick(gamma, t)
}

/// The time t at which |1 - s(t)| = r (0 < r < 1), to rounding: it falls from 1 at t = 0
/// to 0 at t = 1.
pub fn time_at_distance(gamma: C, r: f64) -> f64 {
    let (mut below, mut above) = (0.0, 1.0);
    for _ in 0..60 {
        let t = 0.5 * (below + above);
        if distance_from_target(gamma, t).norm() > r {
            below = t;
        } else {
            above = t;
        }
    }
    above
}

/// The affine system at one parameter point, for Newton's method there.
pub struct AtParameters<'a, S: System<N, N1>, const N: usize, const N1: usize> {
    pub system: &'a S,
    pub params: &'a S::Params,
}

impl<'a, S: System<N, N1>, const N: usize, const N1: usize> Homotopy<N> for AtParameters<'a, S, N, N1> {
    fn residual_and_jacobian(&self, z: &SVector<C, N>, _t: f64) -> (SVector<C, N>, SMatrix<C, N, N>) {
        self.system.residual_and_jacobian(z, self.params)
    }

    fn t_derivative(&self, _z: &SVector<C, N>, _t: f64) -> SVector<C, N> {
        SVector::zeros()
    }
}

/// Below this |s| / |w| an end point is at infinity.
const AT_INFINITY: f64 = 1e-10;
/// Below this |s| / |w| (|z| over a thousand times the size of the start point's) a finite
/// end point is polished in double-double arithmetic.
const NEAR_INFINITY: f64 = 1e-3;

/// A path that fails this close to its end may be finished by Newton's method at t = 1:
/// near an ill-conditioned end point the corrector cannot meet the tracking tolerance, but
/// the end point itself is still a regular solution.
const FINISH_BY_NEWTON_AFTER: f64 = 0.9;

/// First step of a path's double-double continuation, from where double precision stopped.
const EXTENDED_FIRST_STEP: f64 = 1e-6;

/// Largest relative residual accepted for an end point that Newton's method finished after
/// the tracker stalled.
const END_RESIDUAL: f64 = 1e-9;
/// The same for an end point the tracker reached: that path cannot have left its solution,
/// so only rounding limits the residual, which is ~1e-9 at huge, ill-conditioned solutions
/// (|z| ~ 1e4).
pub const TRACKED_END_RESIDUAL: f64 = 1e-8;
/// Relative residual that Newton's method in double precision reaches at a well-conditioned
/// solution (the residuals seen there are 1e-16 to 1e-15).
const ROUNDING_RESIDUAL: f64 = 1e-13;

/// How one leg of a path ended.
#[derive(Clone, Debug)]
pub enum LegEnd<const N: usize> {
    /// A finite end point, Newton-refined in affine coordinates.
    Finite(SVector<C, N>),
    /// The path reached (or stalled next to) the hyperplane at infinity: |s| / |w| at its end.
    AtInfinity(f64),
    /// The tracker stopped at time t, or the end point failed the residual test; with |s| / |w|
    /// where it stopped.
    Failed {
        t: f64,
        status: PathStatus,
        residual: f64,
        at_infinity: f64,
    },
}

/// Track z0 from `from` to `to` in projective coordinates on the patch through z0.
pub fn track_leg<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    from: &S::Params,
    to: &S::Params,
    gamma: C,
    z0: &SVector<C, N>,
    opts: &TrackerOptions,
) -> LegEnd<N> {
    track_leg_crossing(system, from, to, gamma, z0, opts).0
}

/// Where a path crossed `TrackerOptions::checkpoint`: its last accepted point before it, in
/// affine coordinates, at the parameters p0 + s (p1 - p0) of its homotopy.
#[derive(Clone, Debug)]
pub struct Crossing<const N: usize> {
    pub s: C,
    pub z: SVector<C, N>,
}

/// `track_leg`, with the path's crossing of `opts.checkpoint` when it got there.
fn track_leg_crossing<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    from: &S::Params,
    to: &S::Params,
    gamma: C,
    z0: &SVector<C, N>,
    opts: &TrackerOptions,
) -> (LegEnd<N>, Option<Crossing<N>>) {
    let (h, w0) = ParameterHomotopy::through(system, from, to, gamma, z0);
    let res = track_pade(&h, w0, opts);
    let crossing = res.before_checkpoint.map(|(w, t)| Crossing {
        s: h.s(t),
        z: SVector::<C, N>::from_fn(|i, _| w[i] / w[N]),
    });
    (leg_end(system, &h, res, to, opts), crossing)
}

/// How the leg of `h` whose tracking gave `res` ends (see `LegEnd`).
fn leg_end<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    h: &ParameterHomotopy<S, N, N1>,
    mut res: PathResult<N1>,
    to: &S::Params,
    opts: &TrackerOptions,
) -> LegEnd<N> {
    if res.status != PathStatus::Success && opts.extended_finish {
        // Double precision ran out: the rest of the path in double-double arithmetic, from
        // where it stopped, else (a point too inaccurate for Newton's method to converge
        // from) from the last point before its corrector first stagnated.
        let steps = opts.max_steps.min(EXTENDED_MAX_STEPS);
        let dd = track_extended(h, &res.z, res.t, EXTENDED_FIRST_STEP, steps).or_else(|| {
            (res.healthy.1 < res.t)
                .then(|| track_extended(h, &res.healthy.0, res.healthy.1, EXTENDED_FIRST_STEP, steps))
                .flatten()
        });
        if let Some(w) = dd {
            (res.z, res.t, res.status, res.extended) = (w, 1.0, PathStatus::Success, true);
        }
    }
    let finished = res.status == PathStatus::Success || res.t >= FINISH_BY_NEWTON_AFTER;
    let at_infinity = res.z[N].norm() / res.z.norm();
    if !finished {
        return LegEnd::Failed {
            t: res.t,
            status: res.status,
            residual: f64::NAN,
            at_infinity,
        };
    }
    if at_infinity < AT_INFINITY {
        return LegEnd::AtInfinity(at_infinity);
    }
    let affine = |w: &SVector<C, N1>| SVector::<C, N>::from_fn(|i, _| w[i] / w[N]);
    // p(1) as the tracker saw it (start + 1 * direction, which may round differently from `to`)
    let end_params = h.params_at(1.0);
    let at_target = AtParameters {
        system,
        params: &end_params,
    };
    // Near infinity the Jacobian may be too ill-conditioned for double precision (see
    // `precision`): the end point is polished with double-double Newton steps and kept as
    // it is, since affine Newton steps in double precision would move it by rounding; its
    // double-precision residual is only rounding-limited.
    let near_infinity = res.extended || at_infinity < NEAR_INFINITY;
    let polished = if near_infinity {
        polish_extended(h, &res.z, 1.0)
    } else {
        None
    };
    let (mut refined, bound) = match polished {
        // Newton's method converged quadratically in double-double arithmetic: a root is
        // there. At |z| ~ 1e6 the residual in doubles is only the rounding of terms of size
        // |z|^2 that cancel (1e-7), so it is no test.
        Some(w) => (affine(&w), f64::INFINITY),
        // Double precision ran out on the way: extended residuals at least.
        None if res.extended => (affine(&refine_extended(h, res.z, 1.0, 30).0), TRACKED_END_RESIDUAL),
        None => {
            // A path that stalled is finished by Newton's method at t = 1, first on the
            // projective system (well conditioned near infinity, where such paths end), then
            // on the affine one.
            let tracked = res.status == PathStatus::Success;
            let w = if tracked { res.z } else { refine(h, res.z, 1.0, 30).0 };
            let iterations = if tracked { 4 } else { 30 };
            (
                refine(&at_target, affine(&w), 1.0, iterations).0,
                if tracked { TRACKED_END_RESIDUAL } else { END_RESIDUAL },
            )
        }
    };
    let mut residual = system.relative_residual(&refined, to);
    if residual > ROUNDING_RESIDUAL && polished.is_none() {
        // A finite end point that Newton's method in double precision could not bring to
        // rounding level is ill-conditioned (condition numbers of 1e15 next to a degenerate
        // member of the family): its double-precision steps are noise, which left a real
        // solution with an imaginary part of 1e-9, taken for complex, or two end points of
        // one solution too far apart to be merged. Double-double Newton steps polish it
        // where they converge, as near infinity; elsewhere the point is kept as it was
        // (rejecting it lost such a real solution in some solves, when every path to it
        // stopped outside the region where the double-double steps contract).
        let w = SVector::<C, N1>::from_fn(|i, _| if i < N { refined[i] } else { C::from(1.0) });
        let on_patch = w / h.patch.dot(&w); // on the patch: patch . w = 1
        if let Some(w) = polish_extended(h, &on_patch, 1.0) {
            refined = affine(&w);
            residual = system.relative_residual(&refined, to);
        }
    }
    if residual > bound {
        return LegEnd::Failed {
            t: res.t,
            status: res.status,
            residual,
            at_infinity,
        };
    }
    LegEnd::Finite(refined)
}

/// Track a solution z0 at `chain[0]` through the chain of parameter points (and the
/// system's waypoints between two of them) and return the end point at the last one,
/// Newton-refined in affine coordinates, canonical. None when a leg fails or ends at infinity.
pub fn track_through<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    chain: &[&S::Params],
    gamma: C,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
) -> Option<SVector<C, N>> {
    let mut z = z0;
    for segment in chain.windows(2) {
        let waypoints = system.waypoints(segment[0], segment[1]);
        let points: Vec<&S::Params> = std::iter::once(segment[0])
            .chain(waypoints.iter())
            .chain(std::iter::once(segment[1]))
            .collect();
        for leg in points.windows(2) {
            match track_leg(system, leg[0], leg[1], gamma, &z, opts) {
                LegEnd::Finite(end) => z = end,
                _ => return None,
            }
        }
    }
    Some(S::Symmetry::canonical(&z))
}

/// `track_through` from `from` to `to`, with the path's crossing of `opts.checkpoint` when
/// the system puts no waypoints between them (none otherwise: the checkpoint is a time of
/// the straight homotopy).
pub fn track_crossing<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    from: &S::Params,
    to: &S::Params,
    gamma: C,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
) -> (Option<SVector<C, N>>, Option<Crossing<N>>) {
    if !system.waypoints(from, to).is_empty() {
        let plain = TrackerOptions {
            checkpoint: None,
            ..*opts
        };
        return (track_through(system, &[from, to], gamma, z0, &plain), None);
    }
    match track_leg_crossing(system, from, to, gamma, &z0, opts) {
        (LegEnd::Finite(end), crossing) => (Some(S::Symmetry::canonical(&end)), crossing),
        (_, crossing) => (None, crossing),
    }
}
