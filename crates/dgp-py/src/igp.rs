//! Bindings of the inverse problems. The assignment and the results cross as Python objects
//! of the engine's serde types (pythonize: dicts, lists, floats), so the Python layer reads
//! plain dictionaries, as it reads the other results.

use crate::progress::PyProgress;
use crate::{to_python, value_error, PyGeometry, Settings};
use dgp_core::igp::{check_feasibility, solve_igp as solve, Assignment, IgpSolution};
use pyo3::prelude::*;
use pythonize::depythonize;

/// Every solution of an inverse problem; `assignment` is the engine's `Assignment` as a
/// dict. Returns the report as a dict. progress: a `Progress` handle.
#[pyfunction]
#[pyo3(signature = (problem, assignment, seed=1, threads=None, progress=None))]
fn solve_igp<'py>(
    py: Python<'py>,
    problem: PyGeometry,
    assignment: &Bound<'py, PyAny>,
    seed: u64,
    threads: Option<i64>,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<Bound<'py, PyAny>> {
    let geometry = problem.0;
    let assignment: Assignment = depythonize(assignment).map_err(|e| value_error(format!("assignment: {e}")))?;
    let call = Settings::new(seed, threads).progress(progress).call()?;
    let report = call.run(py, |opts| solve(&geometry, &assignment, opts))?;
    to_python(py, &report)
}

/// The DGP at the lengths of one IGP solution (the engine's `IgpSolution` as a dict, as
/// solve_igp returned it): the check as a dict.
#[pyfunction]
#[pyo3(signature = (problem, solution, seed=1, threads=None, progress=None))]
fn check_igp<'py>(
    py: Python<'py>,
    problem: PyGeometry,
    solution: &Bound<'py, PyAny>,
    seed: u64,
    threads: Option<i64>,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<Bound<'py, PyAny>> {
    let geometry = problem.0;
    let solution: IgpSolution = depythonize(solution).map_err(|e| value_error(format!("solution: {e}")))?;
    let call = Settings::new(seed, threads).progress(progress).call()?;
    let check = call.run(py, |opts| check_feasibility(&geometry, &solution, opts))?;
    to_python(py, &check)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_igp, m)?)?;
    m.add_function(wrap_pyfunction!(check_igp, m)?)?;
    Ok(())
}
