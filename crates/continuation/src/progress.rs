//! Watching and stopping a long solve from another thread: a shared handle with a cancel
//! flag and counts of paths, checked by the path loops between paths (one relaxed atomic
//! load per path, negligible next to tracking one).
//!
//! A cancelled loop tracks no further path: the paths it skips count as failed, the solve
//! returns what it found so far and says it was cancelled (`Effort::cancelled`,
//! `MonodromyResult::cancelled`), so that its caller never takes a partial set for a
//! complete one. Without a cancel the results are those of a solve without a handle.

use rayon::prelude::*;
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

/// `track` on every item in parallel (results in the items' order), counted on the handle;
/// once the handle is cancelled the items not started yet give None without being tracked.
/// Returns the results and how many items were skipped.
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
                Ok(track(item))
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
}
