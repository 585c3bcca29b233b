//! Bindings of the start systems adapted to a family of robots (dgp_core::taut::family_starts).

use crate::progress::PyProgress;
use crate::{cable_group, value_error, PyRobot, Settings};
use dgp_core::taut::{family_starts, FamilyStarts};
use pyo3::prelude::*;
use std::sync::Arc;

/// Start systems adapted to a family of robots: pass to `solve_group_equilibria(starts=...)`.
/// Pickles as JSON, so it travels to worker processes.
#[pyclass(name = "FamilyStarts", module = "dgpsolver._core", frozen)]
pub(crate) struct PyFamilyStarts(pub(crate) Arc<FamilyStarts>);

#[pymethods]
impl PyFamilyStarts {
    /// The groups (0-based cables) that have an adapted start.
    #[getter]
    fn groups(&self) -> Vec<Vec<usize>> {
        self.0.groups.iter().map(|g| g.group.clone()).collect()
    }

    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&*self.0).map_err(|e| value_error(e.to_string()))
    }

    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let starts: FamilyStarts =
            serde_json::from_str(text).map_err(|e| value_error(format!("family starts: {e}")))?;
        Ok(PyFamilyStarts(Arc::new(starts)))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(PyObject, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?.unbind();
        Ok((from_json, (slf.get().to_json()?,)))
    }

    fn __repr__(&self) -> String {
        format!("FamilyStarts({} groups)", self.0.groups.len())
    }
}

/// Start systems for `groups` of the family of the robot.
#[pyfunction]
#[pyo3(signature = (robot, groups, threads=None, seed=1, progress=None))]
fn family_starts_for<'py>(
    py: Python<'py>,
    robot: PyRobot,
    groups: Vec<Bound<'py, PyAny>>,
    threads: Option<i64>,
    seed: u64,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<PyFamilyStarts> {
    let robot = robot.0;
    let groups: Vec<Vec<usize>> = groups.iter().map(cable_group).collect::<PyResult<_>>()?;
    let call = Settings::new(seed, threads).progress(progress).call()?;
    let starts = call.run(py, |opts| family_starts(&robot, &groups, opts))?;
    Ok(PyFamilyStarts(Arc::new(starts)))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFamilyStarts>()?;
    m.add_function(wrap_pyfunction!(family_starts_for, m)?)?;
    Ok(())
}
