//! Solving at a target parameter point from a complete solution set at a start point:
//! parameter homotopy with re-tracking rounds and conjugate completion.

use crate::endpoints::{same_solution, shared_points, SolutionSet, Symmetry};
use crate::parameter_homotopy::{
    distance_from_target, time_at_distance, track_crossing, track_through, AtParameters, Crossing, TRACKED_END_RESIDUAL,
};
use crate::progress::{cancelled, track_each, Progress};
use crate::system::System;
use crate::tracker::{refine, TrackerOptions};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Distinct end points gathered over the rounds.
pub struct Harvest<const N: usize, S: Symmetry<N>> {
    pub points: SolutionSet<N, S>,
    /// Where the first round's paths crossed the end game's start point, when asked for
    /// (`HarvestOptions::crossings_at`).
    pub crossings: Option<Crossings<N>>,
}

impl<const N: usize, S: Symmetry<N>> Default for Harvest<N, S> {
    fn default() -> Self {
        Harvest {
            points: SolutionSet::default(),
            crossings: None,
        }
    }
}

/// The first round's paths where they crossed the point P(rho0) = target + rho0 (start -
/// target) of the parameter line, at |rho0| = the end game's start radius: a group that
/// turns out special starts its end game there (`solve::solve_to_the_end`), each path a
/// short leg on from its crossing, instead of tracking the start set again.
#[derive(Clone, Debug)]
pub struct Crossings<const N: usize> {
    pub rho0: C,
    /// Per start solution, in their order: None for a path that failed before P(rho0).
    pub points: Vec<Option<Crossing<N>>>,
    /// Per start solution, the first round's end point at the target (None: failed).
    pub ends: Vec<Option<SVector<C, N>>>,
}

impl<const N: usize, Sym: Symmetry<N>> Harvest<N, Sym> {
    pub fn add(&mut self, z: SVector<C, N>) {
        self.points.insert(z);
    }

    /// At a real parameter point the complex conjugate of a solution is a solution: add the
    /// conjugates that no path reached (typically of huge, ill-conditioned solutions whose
    /// partner path failed), each Newton-refined and checked.
    pub fn add_conjugates<S, const N1: usize>(&mut self, system: &S, target: &S::Params)
    where
        S: System<N, N1, Symmetry = Sym>,
    {
        let at_target = AtParameters { system, params: target };
        let originals: Vec<SVector<C, N>> = self.points.points().to_vec();
        for z in originals {
            let w = z.map(|c| c.conj());
            if self.points.find(&w).is_some() {
                continue;
            }
            // The conjugate's residual is the conjugate of the solution's, so it is accepted
            // whenever the solution was: by the tracked end points' bound, or by its own
            // residual when that is larger (a huge solution polished in double-double
            // arithmetic, whose double-precision residual is rounding-limited). Refinement
            // only polishes it, and must not carry an ill-conditioned point away (Newton
            // steps there are as large as cond * residual).
            let bound = TRACKED_END_RESIDUAL.max(1.5 * system.relative_residual(&z, target));
            let (refined, _) = refine(&at_target, w, 1.0, 8);
            if system.relative_residual(&refined, target) <= bound && same_solution::<Sym, N>(&refined, &w) {
                self.add(Sym::canonical(&refined));
            } else if system.relative_residual(&w, target) <= bound {
                self.add(Sym::canonical(&w));
            }
        }
    }
}

/// Work counters of a solve.
#[derive(Clone, Copy, Debug, Default)]
pub struct Effort {
    pub paths: usize,
    pub rounds: usize,
    /// The solve was cancelled (`Progress::cancel`) before it tracked every path it planned:
    /// solutions may be missing whatever the counts say.
    pub cancelled: bool,
}

#[derive(Clone, Debug)]
pub struct HarvestOptions {
    pub tracker: TrackerOptions,
    /// Rounds through a random intermediate point, after the first round and the
    /// re-tracking of its suspect paths, while solutions are missing.
    pub retries: usize,
    /// The target's parameters are real, so the conjugates of solutions are solutions.
    pub real_target: bool,
    /// Path counts and cancel flag shared with a watching thread.
    pub progress: Option<Arc<Progress>>,
    /// Whether, and when, paths are finished in double-double arithmetic.
    pub extended: Extended,
    /// Only the first round and the re-tracking of its suspect paths: no rounds through
    /// random points, no last resort (a caller that first looks at what the ends are).
    pub first_rounds_only: bool,
    /// Record where the first round's paths cross the parameter point at this distance
    /// from the target (`Harvest::crossings`).
    pub crossings_at: Option<f64>,
}

/// When a harvest finishes paths in double-double arithmetic
/// (`TrackerOptions::extended_finish`), a millisecond a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extended {
    Never,
    /// When solutions are still missing after the rounds, the paths that failed twice.
    LastResort,
    /// Already in the careful re-tracking of the first round's suspect paths, where double
    /// precision stops, and no last resort: for targets where that re-tracking would fail
    /// on the same last stretch as the first round (ill-conditioned solutions on every
    /// path), and where a path or two is all that fails (the end game's generic start
    /// point: one path in double-double arithmetic instead of a round of every path through
    /// a random point).
    InRetracking,
}

/// A first round with more than 1 / `MANY_SUSPECTS` of its paths failed or sharing an end
/// point shows a special target, not paths that jumped: a caller that only looks at what
/// the ends are (`HarvestOptions::first_rounds_only`) gets them without the careful
/// re-tracking (the similar hexagons' 39 of 40 suspects took longer to re-track than a
/// generic robot takes to solve).
const MANY_SUSPECTS: usize = 8;

pub fn random_gamma(rng: &mut ChaCha8Rng) -> C {
    C::from_polar(1.0, rng.gen_range(0.0..std::f64::consts::TAU))
}

/// Gamma of the first round: close to 1. The start point is complex, so the straight
/// segment is already generic; a gamma of large angle swings the path s(t) far out into
/// the complex plane (through infinity for gamma = -1), which made paths up to twice as long.
fn first_gamma(rng: &mut ChaCha8Rng) -> C {
    C::from_polar(1.0, rng.gen_range(-0.5..0.5))
}

/// Track the start solutions `indices` along the chain of parameter points, counted in the
/// effort; a path skipped after a cancel marks it cancelled.
#[allow(clippy::too_many_arguments)]
fn track_all<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    chain: &[&S::Params],
    gamma: C,
    starts: &[SVector<C, N>],
    indices: &[usize],
    tracker: &TrackerOptions,
    progress: Option<&Progress>,
    effort: &mut Effort,
) -> Vec<Option<SVector<C, N>>> {
    let (ends, skipped) = track_each(progress, indices, |&i| {
        track_through(system, chain, gamma, starts[i], tracker)
    });
    effort.paths += indices.len() - skipped;
    effort.cancelled |= skipped > 0;
    ends
}

/// Track a complete solution set `starts` at `start` to the target, with the recovery
/// rounds: round 1 tracks every path; round 2 re-tracks, with careful steps, the paths that
/// failed or share an end point with another (path jumping); further rounds track every
/// path through a random complex intermediate point with a new gamma, while fewer than
/// `expected` solutions are known (no such rounds when the count is unknown). After each
/// round the conjugates of the solutions found are added at a real target. A cancel through
/// `opts.progress` ends it after the paths running then, with `effort.cancelled` set.
#[allow(clippy::too_many_arguments)]
pub fn harvest_from<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    start: &S::Params,
    starts: &[SVector<C, N>],
    target: &S::Params,
    expected: Option<usize>,
    opts: &HarvestOptions,
    rng: &mut ChaCha8Rng,
    harvest: &mut Harvest<N, S::Symmetry>,
    effort: &mut Effort,
) {
    let missing = |harvest: &Harvest<N, S::Symmetry>| expected.is_none_or(|e| harvest.points.len() < e);
    let complete = |harvest: &mut Harvest<N, S::Symmetry>| {
        if opts.real_target {
            harvest.add_conjugates(system, target);
        }
    };
    let progress = opts.progress.as_deref();
    let all: Vec<usize> = (0..starts.len()).collect();
    let gamma = first_gamma(rng);
    let ends = match opts.crossings_at {
        None => track_all(
            system,
            &[start, target],
            gamma,
            starts,
            &all,
            &opts.tracker,
            progress,
            effort,
        ),
        Some(radius) => {
            let checkpoint = time_at_distance(gamma, radius);
            let tracker = TrackerOptions {
                checkpoint: Some(checkpoint),
                ..opts.tracker
            };
            let (tracked, skipped) = track_each(progress, &all, |&i| {
                Some(track_crossing(system, start, target, gamma, starts[i], &tracker))
            });
            effort.paths += all.len() - skipped;
            effort.cancelled |= skipped > 0;
            let (ends, points): (Vec<_>, _) = tracked.into_iter().map(|t| t.unwrap_or((None, None))).unzip();
            harvest.crossings = Some(Crossings {
                rho0: distance_from_target(gamma, checkpoint),
                points,
                ends: ends.clone(),
            });
            ends
        }
    };
    effort.rounds += 1;
    let points: Vec<SVector<C, N>> = ends.iter().flatten().copied().collect();
    let shared = shared_points::<S::Symmetry, N>(&points);
    let mut suspects = Vec::new();
    let mut k = 0;
    for (i, end) in ends.iter().enumerate() {
        match end {
            None => suspects.push(i),
            Some(_) => {
                if shared[k] {
                    suspects.push(i);
                }
                k += 1;
            }
        }
    }
    points.into_iter().for_each(|z| harvest.add(z));
    complete(harvest);
    let first_round = effort.rounds;
    let mut failed_twice = Vec::new();
    if opts.first_rounds_only && suspects.len() * MANY_SUSPECTS > starts.len() {
        return;
    }
    if missing(harvest) && !suspects.is_empty() && opts.retries > 0 {
        let again = track_all(
            system,
            &[start, target],
            gamma,
            starts,
            &suspects,
            &TrackerOptions {
                extended_finish: opts.extended == Extended::InRetracking,
                ..opts.tracker.cautious()
            },
            progress,
            effort,
        );
        effort.rounds += 1;
        failed_twice = suspects
            .iter()
            .zip(&again)
            .filter(|(_, end)| end.is_none())
            .map(|(&i, _)| i)
            .collect();
        again.into_iter().flatten().for_each(|z| harvest.add(z));
        complete(harvest);
    }
    if opts.first_rounds_only {
        return;
    }
    while expected.is_some() && missing(harvest) && effort.rounds - first_round < opts.retries {
        if cancelled(progress) {
            effort.cancelled = true; // a round it would have tracked
            break;
        }
        let via = system.random_point(rng);
        let gamma = random_gamma(rng);
        let ends = track_all(
            system,
            &[start, &via, target],
            gamma,
            starts,
            &all,
            &opts.tracker.cautious(),
            progress,
            effort,
        );
        effort.rounds += 1;
        ends.into_iter().flatten().for_each(|z| harvest.add(z));
        complete(harvest);
    }
    if opts.extended == Extended::LastResort
        && expected.is_some()
        && missing(harvest)
        && !failed_twice.is_empty()
        && !cancelled(progress)
    {
        // The last resort: paths that double precision cannot finish (towards huge
        // solutions, condition numbers of 1e18 to 1e21) finished in double-double
        // arithmetic, at a millisecond a step: only the paths that failed twice, when the
        // other rounds did not find what they missed.
        let last_resort = TrackerOptions {
            extended_finish: true,
            ..opts.tracker.cautious()
        };
        let ends = track_all(
            system,
            &[start, target],
            gamma,
            starts,
            &failed_twice,
            &last_resort,
            progress,
            effort,
        );
        effort.rounds += 1;
        ends.into_iter().flatten().for_each(|z| harvest.add(z));
        complete(harvest);
    }
}
