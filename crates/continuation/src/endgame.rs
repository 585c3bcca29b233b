//! The end of a path at a special target: the Cauchy end game.
//!
//! At a generic target every path of a parameter homotopy from a complete start set ends at
//! a nonsingular solution. At a special member of the family (a symmetric or degenerate
//! design) paths may end at a singular solution, several at one, at infinity, or on a
//! positive-dimensional set, where the tracker's Newton corrector stalls. Near the target the
//! path is then a Puiseux series z(rho) = sum_k a_k rho^(k/c) in the distance rho to the
//! target along the parameter line, c the winding number: a loop of rho around 0 permutes c
//! paths cyclically, and the mean of z over the c loops' sample points is a_0 up to a term of
//! order |rho|^K (K sample points a loop): the end point, singular or not (the Cauchy
//! integral formula; Morgan, Sommese and Wampler, "Computing singular solutions to polynomial
//! systems", Adv. Appl. Math. 13, 1992). Estimates at radii shrinking geometrically are
//! compared until two agree. Everything is done in the projective coordinates w = (z s, s)
//! on the path's own patch, so that a path to infinity has a finite limit too (s = 0).
//!
//! The parameter line is P(rho) = target + rho (start - target): P is affine in rho, so a
//! chord between two points of a loop is an ordinary straight parameter homotopy.

use crate::parameter_homotopy::ParameterHomotopy;
use crate::precision::track_extended;
use crate::system::{Parameters, System};
use crate::tracker::{refine, track_pade, PathStatus, TrackerOptions};
use nalgebra::SVector;
use num_complex::Complex64 as C;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndgameOptions {
    /// |rho| of the first loop, relative to the distance |start - target| of the line.
    pub start_radius: f64,
    /// Each further loop at this fraction of the previous radius.
    pub ratio: f64,
    /// Sample points (chords) per loop.
    pub vertices: usize,
    /// Loops around the target before a path that does not come back counts as failed.
    pub max_winding: usize,
    /// Radii tried before the estimates count as not converging.
    pub max_radii: usize,
    /// The first radius (its index k in |rho0| ratio^k) with a loop: larger loops often
    /// enclose other points of the discriminant, where the path's branches meet too.
    pub first_loop: usize,
    /// Two successive estimates agree within this, relative to the point (on the patch).
    pub tolerance: f64,
}

impl Default for EndgameOptions {
    fn default() -> Self {
        EndgameOptions {
            start_radius: 0.02,
            ratio: 0.25,
            vertices: 8,
            max_winding: 24,
            max_radii: 13,
            first_loop: 2,
            tolerance: 1e-7,
        }
    }
}

/// A loop has come back to its start point when it is this close to it, relative to |w|:
/// the sheets of a cycle at radius r are about r^(1/c) apart, far more than the tracking's
/// rounding.
const CLOSED: f64 = 1e-7;
/// Near a singular point at infinity the loops drift (to 1e-6 of |w| on the square frame's
/// paths of winding number 2): a loop has also come back when it is this close to its start
/// and `SHEETS_APART` times closer than after any earlier winding.
const LOOSELY_CLOSED: f64 = 1e-4;
const SHEETS_APART: f64 = 1e-3;
/// Below this |s| / |w| a limit is at infinity: the double-precision end points of paths to
/// solutions that are merely huge (|z| up to ~1e9) lie above it.
const AT_INFINITY: f64 = 1e-10;
/// The relative size of a change of the parameters within their rounding (a hundred ulps:
/// the user's decimals rounded, then scaled).
const PARAMETER_ROUNDING: f64 = 1e-14;
/// A limit at infinity may be moved by the rounding of the parameters to this |s| / |w| at
/// most (1e6 times the size of the solutions that are not at infinity).
const ROUNDED_TO_INFINITY: f64 = 1e-6;

/// Below this |s| / |w| a limit of winding number c is at infinity. A cycle of c paths to
/// infinity has s ~ rho^(j/c), j >= 1, along the parameter line: a change of the target
/// within its rounding (|rho| ~ `PARAMETER_ROUNDING`) puts its limit at |s| up to about
/// `PARAMETER_ROUNDING`^(1/c), a finite point 1e7 times the robot's size away for c = 2. The
/// similar hexagons' paths to infinity end so (winding number 2, |s| 2e-9 to 2e-8 on
/// their patches): their limits at infinity in exact data are huge solutions of the rounded data.
fn at_infinity(winding: usize) -> f64 {
    let rounded = PARAMETER_ROUNDING.powf(1.0 / winding.max(1) as f64);
    AT_INFINITY.max(rounded.min(ROUNDED_TO_INFINITY))
}

/// The limit of a path at the target, in projective coordinates on its patch.
#[derive(Clone, Debug)]
pub enum Limit<const N1: usize> {
    /// A finite limit (s != 0), with the path's winding number.
    Finite { w: SVector<C, N1>, winding: usize },
    /// A limit on the hyperplane at infinity: `confirmed` when the Cauchy estimates
    /// converged there, else judged by the path's growth alone (`diverging`), with winding
    /// number 0 (not measured).
    AtInfinity {
        w: SVector<C, N1>,
        winding: usize,
        confirmed: bool,
    },
    /// The path could not be finished: why.
    Failed(String),
}

/// The parameter line through the target and the paths' leg homotopies on it.
pub struct ApproachLine<'a, S: System<N, N1>, const N: usize, const N1: usize> {
    pub system: &'a S,
    target: S::Params,
    direction: S::Params,
    tracker: TrackerOptions,
}

impl<'a, S: System<N, N1>, const N: usize, const N1: usize> ApproachLine<'a, S, N, N1> {
    /// The line through `target` towards `from` (a generic point: the line then meets the
    /// family's discriminant at isolated points, rho = 0 possibly among them).
    pub fn new(system: &'a S, target: &S::Params, from: &S::Params, tracker: TrackerOptions) -> Self {
        ApproachLine {
            system,
            target: target.clone(),
            direction: target.delta(from),
            tracker,
        }
    }

    /// P(rho).
    pub fn at(&self, rho: C) -> S::Params {
        self.target.shifted(&self.direction, rho)
    }

    /// Track w from P(a) to P(b) along the chord, on the patch; the end point refined by
    /// Newton's method there. None when the tracker fails.
    pub fn leg(&self, a: C, b: C, w: &SVector<C, N1>, patch: &SVector<C, N1>) -> Option<SVector<C, N1>> {
        self.leg_with(a, b, w, patch, false)
    }

    /// The straight homotopy from P(a) to P(b) on the patch.
    fn chord(&self, a: C, b: C, patch: &SVector<C, N1>) -> ParameterHomotopy<'a, S, N, N1> {
        ParameterHomotopy::on_patch(self.system, &self.at(a), &self.at(b), C::from(1.0), *patch)
    }

    /// `leg` with the tracker's ordinary steps, at most `PLAIN_LEG_STEPS` of them: the
    /// straight leg of a path that may end at a well-conditioned point (3 to 5 steps from
    /// the end game's start point), whose failure sends the path to the Cauchy end game
    /// anyway. A path to a singular limit or to infinity took 80 to 100 steps to fail, and
    /// as many again with careful steps: 1 to 2 ms a path thrown away.
    pub fn plain_leg(&self, a: C, b: C, w: &SVector<C, N1>, patch: &SVector<C, N1>) -> Option<SVector<C, N1>> {
        let h = self.chord(a, b, patch);
        let tracker = TrackerOptions {
            max_steps: PLAIN_LEG_STEPS,
            ..self.tracker
        };
        let result = track_pade(&h, *w, &tracker);
        (result.status == PathStatus::Success).then(|| refine(&h, result.z, 1.0, 3).0)
    }

    /// `leg`, finished in double-double arithmetic where double precision runs out when
    /// `extended` (the legs along the ray: a failed loop only moves the loops inwards, a
    /// failed leg along the ray ends the path).
    fn leg_with(
        &self,
        a: C,
        b: C,
        w: &SVector<C, N1>,
        patch: &SVector<C, N1>,
        extended: bool,
    ) -> Option<SVector<C, N1>> {
        let h = self.chord(a, b, patch);
        let mut result = track_pade(&h, *w, &self.tracker);
        if result.status != PathStatus::Success {
            // careful steps before giving up: a chord can pass close to a point of the
            // discriminant, where the paths of two sheets come close
            result = track_pade(&h, *w, &self.tracker.cautious());
        }
        if result.status != PathStatus::Success && extended {
            // double precision ran out next to a singular limit: the rest of the leg in
            // double-double arithmetic, from where it stopped
            if let Some(end) = track_extended(&h, &result.z, result.t, 1e-6, EXTENDED_LEG_STEPS) {
                (result.z, result.status) = (end, PathStatus::Success);
            }
        }
        (result.status == PathStatus::Success).then(|| refine(&h, result.z, 1.0, 3).0)
    }

    /// The path through w at P(rho) continued by loops around the target: the mean of its
    /// sample points over the loops it takes to come back (its winding number). None when a chord fails or the path does not come back.
    fn cauchy_loop(
        &self,
        rho: C,
        w: &SVector<C, N1>,
        patch: &SVector<C, N1>,
        opts: &EndgameOptions,
    ) -> Option<(SVector<C, N1>, usize)> {
        let k = opts.vertices;
        let vertex = |j: usize| {
            if j.is_multiple_of(k) {
                rho
            } else {
                rho * C::from_polar(1.0, std::f64::consts::TAU * j as f64 / k as f64)
            }
        };
        let (mut sum, mut current) = (SVector::<C, N1>::zeros(), *w);
        let mut nearest_sheet = 0.0f64;
        for winding in 1..=opts.max_winding {
            for j in 0..k {
                current = self.leg(vertex(j), vertex(j + 1), &current, patch)?;
                sum += current;
            }
            let gap = (current - w).norm();
            let loosely = gap <= LOOSELY_CLOSED * w.norm() && gap <= SHEETS_APART * nearest_sheet;
            if gap <= CLOSED * w.norm() || loosely {
                let samples = (winding * k) as f64;
                return Some((sum / C::from(samples), winding));
            }
            nearest_sheet = if winding == 1 { gap } else { nearest_sheet.min(gap) };
        }
        None
    }

    /// The limit when a loop's estimate agrees with the previous loop's, with the same
    /// winding number, and so does its s to its own size: a limit merely near infinity
    /// keeps shrinking s until it reaches rounding.
    fn agreed(
        previous: &Option<(SVector<C, N1>, usize)>,
        (estimate, winding): &(SVector<C, N1>, usize),
        opts: &EndgameOptions,
    ) -> Option<Limit<N1>> {
        let (before, before_winding) = previous.as_ref()?;
        let tolerance = opts.tolerance * estimate.norm();
        if winding != before_winding || (estimate - before).norm() > tolerance {
            return None;
        }
        let (s, ds) = (estimate[N].norm(), (estimate[N] - before[N]).norm());
        if s <= at_infinity(*winding) * estimate.norm() {
            return Some(Limit::AtInfinity {
                w: *estimate,
                winding: *winding,
                confirmed: true,
            });
        }
        (ds <= 1e-3 * s).then_some(Limit::Finite {
            w: *estimate,
            winding: *winding,
        })
    }

    /// A limit at infinity confirmed by one loop: its estimate has s at infinity and its
    /// winding number c explains the path's growth, the exponent of |s| ~ rho^v settled
    /// near a multiple m / c (Puiseux: the exponents of a cycle of c paths are multiples of
    /// 1 / c). Two independent measures of one expansion agree, so the second loop is spared
    /// (near a singular point at infinity double precision follows the loops down to a
    /// radius or two only).
    fn explained_growth((estimate, winding): &(SVector<C, N1>, usize), valuations: &[f64]) -> Option<Limit<N1>> {
        let at_infinity = estimate[N].norm() <= at_infinity(*winding) * estimate.norm();
        (at_infinity && explains(*winding, valuations)).then_some(Limit::AtInfinity {
            w: *estimate,
            winding: *winding,
            confirmed: true,
        })
    }

    /// The limit at the target of the path through w at P(rho0), followed inwards along the
    /// ray to the target at radii |rho0| ratio^k. At infinity when the path's valuation
    /// settles: |s| / |w| shrinking by the same power of the ratio at each of the last
    /// radii (s ~ rho^(m/c); at a finite limit, huge or not, s tends to a nonzero value).
    /// Otherwise, from the radius `first_loop`, Cauchy loops until two successive estimates
    /// agree with the same winding number, or one puts the limit at infinity with a winding
    /// number that explains the growth (`explained_growth`).
    pub fn limit(&self, rho0: C, w0: &SVector<C, N1>, patch: &SVector<C, N1>, opts: &EndgameOptions) -> Limit<N1> {
        let (mut rho, mut w) = (rho0, *w0);
        let mut previous: Option<(SVector<C, N1>, usize)> = None;
        let mut failed_loops = 0;
        // the last two loops had the same winding number: their estimates converge
        let mut converging = false;
        let mut valuations: Vec<f64> = Vec::new();
        let mut s_before = w[N].norm() / w.norm();
        for k in 0..opts.max_radii {
            if k >= opts.first_loop {
                match self.cauchy_loop(rho, &w, patch, opts) {
                    Some(loop_end) => {
                        failed_loops = 0;
                        converging = previous.as_ref().is_some_and(|(_, c)| *c == loop_end.1);
                        if let Some(limit) = Self::agreed(&previous, &loop_end, opts)
                            .or_else(|| Self::explained_growth(&loop_end, &valuations))
                        {
                            return limit;
                        }
                        previous = Some(loop_end);
                    }
                    // a chord that passed too close to another point of the discriminant,
                    // or a loop that does not close in time: the next, smaller radius
                    None => {
                        // the previous loop's estimate, judged again with the exponent of
                        // one more radius: it may have settled since
                        if let Some(limit) = previous.as_ref().and_then(|p| Self::explained_growth(p, &valuations)) {
                            return limit;
                        }
                        failed_loops += 1;
                        converging = false;
                        previous = None;
                        if failed_loops >= MAX_FAILED_LOOPS {
                            if growing(&valuations, s_before) {
                                return Limit::AtInfinity {
                                    w,
                                    winding: 0,
                                    confirmed: false,
                                };
                            }
                            return Limit::Failed(format!(
                                "loops around the target down to radius {:.1e} failed or did not close",
                                rho.norm()
                            ));
                        }
                    }
                }
            }
            let next = rho * opts.ratio;
            match self.leg_with(rho, next, &w, patch, true) {
                Some(closer) => (rho, w) = (next, closer),
                None if growing(&valuations, s_before) => {
                    return Limit::AtInfinity {
                        w,
                        winding: 0,
                        confirmed: false,
                    }
                }
                None => return Limit::Failed(format!("the path failed on its way to radius {:.1e}", next.norm())),
            }
            let s = w[N].norm() / w.norm();
            valuations.push((s / s_before).ln() / opts.ratio.ln());
            s_before = s;
            // judged by growth once the loops had their chance to confirm the limit
            if diverging(&valuations, s) && (k >= opts.first_loop + 2 || failed_loops > 0) && !converging {
                return Limit::AtInfinity {
                    w,
                    winding: 0,
                    confirmed: false,
                };
            }
        }
        // loops that kept their winding number without agreeing, on a path that grows
        if growing(&valuations, s_before) {
            return Limit::AtInfinity {
                w,
                winding: 0,
                confirmed: false,
            };
        }
        Limit::Failed(format!(
            "the end game's estimates did not converge down to radius {:.1e}",
            rho.norm()
        ))
    }
}

/// Steps (accepted and rejected) of a `plain_leg`.
const PLAIN_LEG_STEPS: usize = 24;

/// Steps of a leg's double-double continuation (about a millisecond each).
const EXTENDED_LEG_STEPS: usize = 1_000;

/// Loops in a row that may fail before the path does.
const MAX_FAILED_LOOPS: usize = 3;

/// The valuation test of a path to infinity: the last three estimates of the exponent v of
/// |s| ~ rho^v are within 15 % of their mean and v >= 0.2 (winding numbers up to 5 for
/// m = 1), with |s| / |w| already below 1e-4. A path to a huge finite solution shrinks s
/// too until it nears its limit, so this judgement is reported as such, not as a proof.
fn diverging(valuations: &[f64], s: f64) -> bool {
    settled(valuations, 3, 0.15) && s <= 1e-4
}

/// The last `count` estimates of the exponent within `spread` (relative) of their mean, and
/// that mean at least 0.2.
fn settled(valuations: &[f64], count: usize, spread: f64) -> bool {
    let Some(last) = valuations.len().checked_sub(count).map(|k| &valuations[k..]) else {
        return false;
    };
    let mean = last.iter().sum::<f64>() / count as f64;
    mean >= 0.2 && last.iter().all(|v| (v - mean).abs() <= spread * mean)
}

/// The exponent of |s| ~ rho^v settled at the last two radii (within 15 %) near a multiple
/// m / c, m >= 1, of 1 / c (within 30 % of their spacing 1 / c).
fn explains(winding: usize, valuations: &[f64]) -> bool {
    let [.., a, b] = valuations else { return false };
    let (v, c) = ((a + b) / 2.0, winding.max(1) as f64);
    let m = (v * c).round();
    settled(valuations, 2, 0.15) && m >= 1.0 && (v - m / c).abs() <= 0.3 / c
}

/// Where the end game fails (chords near a singular point at infinity, which double
/// precision cannot follow), a path that still grows: |s| / |w| below 1e-3 and shrinking
/// with an exponent of at least 0.1 at each of the last three radii; or below 1e-2 with
/// the exponent settled at the last four radii (within 5 % of their mean, at least 0.2). A
/// path with a fractional exponent (s ~ rho^(1/3), winding number 3: the mirror triangle's
/// paths to infinity) shrinks s slowly, to only 1e-3 at radius 1e-11, where double
/// precision ends the loops; at a finite limit the exponent falls towards 0 instead of
/// settling.
fn growing(valuations: &[f64], s: f64) -> bool {
    let [.., a, b, c] = valuations else { return false };
    ([a, b, c].iter().all(|v| **v >= 0.1) && s <= 1e-3) || (settled(valuations, 4, 0.05) && s <= 1e-2)
}

#[cfg(test)]
mod tests {
    use super::{explains, growing};

    /// The valuations of a path of the square frame's group 4-1234 to a singular point at
    /// infinity (s ~ rho^(3/2), winding number 2) and of one levelling off at a finite limit.
    #[test]
    fn a_winding_number_explains_the_exponents_that_are_its_multiples() {
        let three_halves = [1.621, 1.557, 1.527];
        assert!(explains(2, &three_halves));
        assert!(!explains(1, &three_halves), "1.54 is no integer");
        assert!(!explains(3, &three_halves), "nor near a multiple of 1/3");
        assert!(explains(1, &[1.02, 1.006]));
        assert!(!explains(2, &[0.3, 0.05]), "a falling exponent has not settled");
        assert!(!explains(4, &[0.05, 0.052]), "below 1 / c: no multiple");
    }

    /// The valuations of |s| along the radii of a path with s ~ rho^(1/3) (winding number
    /// 3), as the mirror triangle's paths to infinity give them, and of a path that levels
    /// off at a finite limit (s tends to a nonzero value: the exponent falls towards 0).
    #[test]
    fn a_settled_fractional_exponent_is_growth_and_a_falling_one_is_not() {
        let third = [0.18, 0.2, 0.25, 0.31, 0.332, 0.3336, 0.3331, 0.3334];
        assert!(growing(&third, 1.2e-3), "s ~ rho^(1/3) at 1e-3");
        assert!(!growing(&third, 5e-2), "s still large: not yet judged");
        let levelling = [0.33, 0.3, 0.22, 0.12, 0.05];
        assert!(!growing(&levelling, 1.2e-3));
        let unsettled = [0.2, 0.33, 0.25, 0.4];
        assert!(
            !growing(&unsettled, 5e-3),
            "an exponent that has not settled, s above 1e-3"
        );
        assert!(growing(&unsettled, 5e-4), "the former rule still holds below 1e-3");
    }
}
