//! The handle through which Python watches and stops a running engine call
//! (continuation::progress::Progress): pass it as `progress=` to a solve, read `done` and
//! `total` from another thread while it runs, `cancel()` to make it return early.

use continuation::progress::Progress;
use pyo3::prelude::*;
use std::sync::Arc;

/// Paths done and planned by an engine call, and its cancel flag. A cancelled call returns
/// within about one path's time with what it found, reported cancelled and incomplete.
#[pyclass(name = "Progress", module = "dgpsolver._core", frozen)]
#[derive(Default)]
pub(crate) struct PyProgress(pub(crate) Arc<Progress>);

#[pymethods]
impl PyProgress {
    #[new]
    fn new() -> Self {
        Self::default()
    }

    /// Stop the call: the paths not started yet are skipped.
    fn cancel(&self) {
        self.0.cancel();
    }

    #[getter]
    fn cancelled(&self) -> bool {
        self.0.is_cancelled()
    }

    /// Paths tracked so far.
    #[getter]
    fn done(&self) -> usize {
        self.0.done()
    }

    /// Paths planned so far (it grows with re-tracking rounds and monodromy loops).
    #[getter]
    fn total(&self) -> usize {
        self.0.total()
    }

    fn __repr__(&self) -> String {
        format!(
            "Progress({}/{} paths{})",
            self.0.done(),
            self.0.total(),
            if self.0.is_cancelled() { ", cancelled" } else { "" }
        )
    }
}

/// The engine's handle of an optional Python one.
pub(crate) fn handle(progress: Option<&Bound<'_, PyProgress>>) -> Option<Arc<Progress>> {
    progress.map(|p| p.get().0.clone())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProgress>()
}
