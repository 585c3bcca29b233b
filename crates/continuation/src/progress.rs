//! Watching and stopping a long solve from another thread: a shared handle with a cancel
//! flag and counts of paths, checked by the path loops between paths (one relaxed atomic
//! load per path, negligible next to tracking one) and by the trackers' step loops inside a
//! path (`interrupted`), so that a cancel also stops a long path (an end game, a stretch in
//! double-double arithmetic) within a step instead of at its end.
//!
//! A cancelled loop tracks no further path: the paths it skips count as failed, the solve
//! returns what it found so far and says it was cancelled (`Effort::cancelled`,
//! `MonodromyResult::cancelled`), so that its caller never takes a partial set for a
//! complete one. Without a cancel the results are those of a solve without a handle.

use rayon::prelude::*;
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Cancel flag and path counts of a solve, shared (in an `Arc`) with the thread that watches it.
#[derive(Debug, Default)]
pub struct Progress {
    cancel: AtomicBool,
    done: AtomicUsize,
    total: AtomicUsize,
}

impl Progress {
    pub fn new() -> Self {
        Self::default()
    }

    /// Ask the solve to stop: the paths not started yet are skipped.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Paths tracked (or skipped after a cancel) so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Paths planned so far: it grows as re-tracking rounds and monodromy loops are decided.
    pub fn total(&self) -> usize {
        self.total.load(Ordering::Relaxed)
    }

    fn plan(&self, paths: usize) {
        self.total.fetch_add(paths, Ordering::Relaxed);
    }

    fn finish(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}

/// Whether an optional handle asks to stop.
pub fn cancelled(progress: Option<&Progress>) -> bool {
    progress.is_some_and(Progress::is_cancelled)
}

thread_local! {
    /// The handle of the solve whose path this thread is tracking (set by `track_each` for
    /// the duration of one path).
    static WATCHED: Cell<Option<*const Progress>> = const { Cell::new(None) };
    /// Whether `interrupted` answered yes during the path being tracked.
    static INTERRUPTED: Cell<bool> = const { Cell::new(false) };
}

/// Whether the path this thread is tracking must stop because its solve was cancelled: the
/// step loops of the trackers ask it at every step (a thread-local read and a relaxed load).
/// Outside `track_each` (no handle) it is always false.
pub fn interrupted() -> bool {
    let hit = WATCHED.with(|watched| match watched.get() {
        // SAFETY: `watching` sets the pointer from a reference that outlives the call it
        // wraps, and restores the previous value when that call returns or unwinds.
        Some(progress) => unsafe { (*progress).is_cancelled() },
        None => false,
    });
    if hit {
        INTERRUPTED.with(|i| i.set(true));
    }
    hit
}

/// Run `f` with `progress` as this thread's watched handle; returns f's result and whether a
/// step loop inside it was interrupted. Nested calls restore the outer handle, and an
/// interruption inside also marks the outer call.
fn watching<R>(progress: &Progress, f: impl FnOnce() -> R) -> (R, bool) {
    struct Restore(Option<*const Progress>, bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            WATCHED.with(|w| w.set(self.0));
            let inner = INTERRUPTED.with(|i| i.get());
            INTERRUPTED.with(|i| i.set(self.1 || inner));
        }
    }
    let _restore = Restore(
        WATCHED.with(|w| w.replace(Some(progress as *const Progress))),
        INTERRUPTED.with(|i| i.replace(false)),
    );
    let result = f();
    (result, INTERRUPTED.with(|i| i.get()))
}

/// `track` on every item in parallel (results in the items' order), counted on the handle;
/// once the handle is cancelled the items not started yet give None without being tracked,
/// and a path running then stops at its next step (`interrupted`) and gives None too.
/// Returns the results and how many items were skipped or interrupted.
pub fn track_each<T: Sync, R: Send>(
    progress: Option<&Progress>,
    items: &[T],
    track: impl Fn(&T) -> Option<R> + Sync,
) -> (Vec<Option<R>>, usize) {
    let Some(progress) = progress else {
        return (items.par_iter().map(&track).collect(), 0);
    };
    progress.plan(items.len());
    let ends: Vec<Result<Option<R>, ()>> = items
        .par_iter()
        .map(|item| {
            let end = if progress.is_cancelled() {
                Err(())
            } else {
                match watching(progress, || track(item)) {
                    (_, true) => Err(()),
                    (result, false) => Ok(result),
                }
            };
            progress.finish();
            end
        })
        .collect();
    let skipped = ends.iter().filter(|e| e.is_err()).count();
    (ends.into_iter().map(|e| e.ok().flatten()).collect(), skipped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracker::{track, Homotopy, PathStatus, TrackerOptions};
    use nalgebra::{SMatrix, SVector};
    use num_complex::Complex64 as C;

    #[test]
    fn a_cancel_skips_the_paths_not_started() {
        let progress = Progress::new();
        let items: Vec<usize> = (0..100).collect();
        let (ends, skipped) = track_each(Some(&progress), &items, |&i| Some(i * 2));
        assert!(skipped == 0 && ends == items.iter().map(|i| Some(i * 2)).collect::<Vec<_>>());
        assert_eq!((progress.done(), progress.total()), (100, 100));
        // the first path tracked cancels the call: every later one is skipped
        let tracked = AtomicUsize::new(0);
        let progress = Progress::new();
        let (ends, skipped) = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| {
                track_each(Some(&progress), &items, |&i| {
                    tracked.fetch_add(1, Ordering::Relaxed);
                    progress.cancel();
                    Some(i)
                })
            });
        assert!(skipped == 99 && progress.is_cancelled());
        assert_eq!(tracked.load(Ordering::Relaxed), 1);
        assert_eq!(ends.iter().flatten().count(), 1);
        assert_eq!((progress.done(), progress.total()), (100, 100));
    }

    #[test]
    fn without_a_handle_every_path_is_tracked() {
        let items = [1, 2, 3];
        assert_eq!(
            track_each(None, &items, |&i| Some(i)),
            (vec![Some(1), Some(2), Some(3)], 0)
        );
        assert!(!cancelled(None));
    }

    /// z = 1 + t, tracked in steps of at most 1e-6 (a million steps: a long path); the
    /// homotopy cancels its solve's handle at its `cancel_at`-th evaluation.
    struct LongPath<'a> {
        progress: &'a Progress,
        cancel_at: usize,
        evaluations: AtomicUsize,
    }

    impl Homotopy<1> for LongPath<'_> {
        fn residual_and_jacobian(&self, z: &SVector<C, 1>, t: f64) -> (SVector<C, 1>, SMatrix<C, 1, 1>) {
            if self.evaluations.fetch_add(1, Ordering::Relaxed) + 1 == self.cancel_at {
                self.progress.cancel();
            }
            (SVector::from([z[0] - 1.0 - t]), SMatrix::from([[C::new(1.0, 0.0)]]))
        }
        fn t_derivative(&self, _z: &SVector<C, 1>, _t: f64) -> SVector<C, 1> {
            SVector::from([C::new(-1.0, 0.0)])
        }
    }

    fn long_path_options() -> TrackerOptions {
        TrackerOptions {
            initial_step: 1e-6,
            max_step: 1e-6,
            max_steps: 2_000_000,
            ..TrackerOptions::default()
        }
    }

    #[test]
    fn a_cancel_stops_the_path_running_at_its_next_step() {
        let progress = Progress::new();
        let path = LongPath {
            progress: &progress,
            cancel_at: 1000,
            evaluations: AtomicUsize::new(0),
        };
        let start = [SVector::from([C::new(1.0, 0.0)])];
        let (ends, skipped) = track_each(Some(&progress), &start, |z| {
            Some(track(&path, *z, &long_path_options()))
        });
        // the path stops within a step of the cancel (a step costs a few evaluations), is
        // counted as skipped, and gives no end point
        let evaluations = path.evaluations.load(Ordering::Relaxed);
        assert!((1000..1010).contains(&evaluations), "{evaluations} evaluations");
        assert!(skipped == 1 && ends[0].is_none());
        // the same path tracked directly (no handle watched) is not stopped by the cancel
        let direct = track(&path, start[0], &long_path_options());
        assert!(direct.status == PathStatus::Success && (direct.z[0] - 2.0).norm() < 1e-9);
        assert!(!interrupted());
    }

    #[test]
    fn an_interruption_inside_a_nested_call_marks_the_outer_path() {
        let (outer, inner) = (Progress::new(), Progress::new());
        let (ends, skipped) = track_each(Some(&outer), &[0], |_| {
            let (_, inner_skipped) = track_each(Some(&inner), &[0], |_| {
                inner.cancel();
                Some(interrupted())
            });
            // back in the outer path: its own handle is watched again, and it is not cancelled
            Some((inner_skipped, interrupted()))
        });
        assert_eq!(ends, vec![None]);
        assert_eq!(skipped, 1);
        assert!(!outer.is_cancelled());
    }
}
