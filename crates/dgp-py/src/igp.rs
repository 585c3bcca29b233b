//! Bindings of the inverse problems. The assignment and the results cross as JSON documents
//! (the engine's serde types), so the Python layer builds and reads plain dictionaries.

use crate::progress::PyProgress;
use crate::{value_error, PyGeometry, Settings};
use dgp_core::igp::{check_feasibility, solve_igp, Assignment, IgpSolution};
use pyo3::prelude::*;

/// Every solution of an inverse problem; `assignment` is the JSON of the engine's
/// `Assignment`. Returns the JSON of the report. progress: a `Progress` handle.
#[pyfunction]
#[pyo3(signature = (problem, assignment, seed=1, threads=None, progress=None))]
fn solve_igp_json<'py>(
    py: Python<'py>,
    problem: PyGeometry,
    assignment: &str,
    seed: u64,
    threads: Option<i64>,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<String> {
    let geometry = problem.0;
    let assignment: Assignment =
        serde_json::from_str(assignment).map_err(|e| value_error(format!("assignment: {e}")))?;
    let call = Settings::new(seed, threads).progress(progress).call()?;
    let report = call.run(py, |opts| solve_igp(&geometry, &assignment, opts))?;
    serde_json::to_string(&report).map_err(|e| value_error(e.to_string()))
}

/// The DGP at the lengths of one IGP solution (JSON of `IgpSolution`): JSON of the check.
#[pyfunction]
#[pyo3(signature = (problem, solution, seed=1, threads=None, progress=None))]
fn check_igp_json<'py>(
    py: Python<'py>,
    problem: PyGeometry,
    solution: &str,
    seed: u64,
    threads: Option<i64>,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<String> {
    let geometry = problem.0;
    let solution: IgpSolution = serde_json::from_str(solution).map_err(|e| value_error(format!("solution: {e}")))?;
    let call = Settings::new(seed, threads).progress(progress).call()?;
    let check = call.run(py, |opts| check_feasibility(&geometry, &solution, opts))?;
    serde_json::to_string(&check).map_err(|e| value_error(e.to_string()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_igp_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_igp_json, m)?)?;
    Ok(())
}
