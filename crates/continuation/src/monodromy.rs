//! Every solution at a random parameter point from a few of them, by monodromy: loops
//! base -> p1 -> p2 -> base through random complex points permute the solutions, and each
//! loop's end points that are new are added, until several loops in a row find nothing new
//! (no root count is needed).

use crate::endpoints::{SolutionSet, Symmetry};
use crate::parameter_homotopy::track_through;
use crate::progress::{track_each, Progress};
use crate::system::System;
use crate::tracker::TrackerOptions;
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct MonodromyOptions {
    /// Stop after this many consecutive loops that find no new solution.
    pub stall_loops: usize,
    pub max_loops: usize,
    /// Stop as soon as this many solutions are known (None: rely on the stall rule alone).
    pub target: Option<usize>,
    pub tracker: TrackerOptions,
    /// Path counts and cancel flag shared with a watching thread.
    pub progress: Option<Arc<Progress>>,
}

impl Default for MonodromyOptions {
    fn default() -> Self {
        MonodromyOptions {
            stall_loops: 5,
            max_loops: 200,
            target: None,
            tracker: TrackerOptions::default().cautious(),
            progress: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct MonodromyResult<const N: usize> {
    pub solutions: Vec<SVector<C, N>>,
    pub loops: usize,
    pub paths_tracked: usize,
    /// Stopped by a cancel (`Progress::cancel`): solutions may be missing.
    pub cancelled: bool,
}

/// Fill the solution set at `base` from the given solutions by monodromy loops; a cancel
/// through `opts.progress` ends the loop running then.
pub fn monodromy<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    base: &S::Params,
    seeds: Vec<SVector<C, N>>,
    rng: &mut ChaCha8Rng,
    opts: &MonodromyOptions,
) -> MonodromyResult<N> {
    let mut known = SolutionSet::<N, S::Symmetry>::default();
    known.extend(seeds.into_iter().map(|z| S::Symmetry::canonical(&z)));
    let (mut loops, mut stall, mut paths, mut cancelled) = (0usize, 0usize, 0usize, false);
    while loops < opts.max_loops && stall < opts.stall_loops && opts.target.is_none_or(|t| known.len() < t) {
        let p1 = system.random_point(rng);
        let p2 = system.random_point(rng);
        let chain = [base, &p1, &p2, base];
        let (ends, skipped) = track_each(opts.progress.as_deref(), known.points(), |z| {
            track_through(system, &chain, C::from(1.0), *z, &opts.tracker)
        });
        paths += known.len() - skipped;
        loops += 1;
        let added = known.extend(ends.into_iter().flatten());
        if skipped > 0 {
            cancelled = true;
            break;
        }
        stall = if added == 0 { stall + 1 } else { 0 };
    }
    MonodromyResult {
        solutions: known.into_points(),
        loops,
        paths_tracked: paths,
        cancelled,
    }
}
