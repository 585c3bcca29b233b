//! Bindings of the search for robots with many real solutions (dgp_core::realsearch).
//!
//! Solutions are passed as complex arrays of shape (k, 7 + m), in the reduced frame of the
//! reduced parameter vector p (see dgp_core::realsearch).

use crate::{run_engine, shape_text, value_error, vector};
use dgp_core::realsearch;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Rows of a complex (k, n) array.
fn complex_rows(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<Vec<Complex64>>> {
    let numpy = py.import_bound("numpy")?;
    let converted = numpy
        .call_method1("asarray", (obj, "complex128"))
        .map_err(|e| value_error(format!("{name}: {}", e.value_bound(py))))?;
    let array = converted.downcast::<PyArrayDyn<Complex64>>()?.readonly();
    let view = array.as_array();
    let shape = view.shape().to_vec();
    if shape.len() != 2 || shape[1] != n {
        return Err(value_error(format!(
            "{name} must have shape (k, {n}), got shape {}",
            shape_text(&shape)
        )));
    }
    let flat: Vec<Complex64> = view.iter().copied().collect();
    Ok(flat.chunks_exact(n).map(|c| c.to_vec()).collect())
}

fn check_cables(m: usize) -> PyResult<()> {
    if (2..=6).contains(&m) {
        Ok(())
    } else {
        Err(value_error(format!("{m} cables: the search handles 2 to 6")))
    }
}

/// Length of the reduced parameter vector (thesis (4.54)) of an m-cable robot.
#[pyfunction]
fn realsearch_parameter_count(m: usize) -> PyResult<usize> {
    check_cables(m)?;
    Ok(realsearch::parameter_count(m))
}

/// The robot of reduced parameters p as a dict a, b, g, load, lengths (reduced frame).
#[pyfunction]
fn realsearch_robot<'py>(py: Python<'py>, m: usize, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let p = vector(py, p, "p")?;
    let r = realsearch::robot(m, &p).map_err(|e| value_error(e.to_string()))?;
    let d = PyDict::new_bound(py);
    d.set_item("a", r.a.iter().map(|v| v.to_vec()).collect::<Vec<_>>())?;
    d.set_item("b", r.b.iter().map(|v| v.to_vec()).collect::<Vec<_>>())?;
    d.set_item("g", r.g.to_vec())?;
    d.set_item("load", r.load.to_vec())?;
    d.set_item("lengths", r.lengths)?;
    Ok(d)
}

/// dz/dP at every solution: complex array (k, 7 + m, len(p)).
#[pyfunction]
fn realsearch_sensitivities<'py>(
    py: Python<'py>,
    m: usize,
    p: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<Complex64>>> {
    check_cables(m)?;
    let p = vector(py, p, "p")?;
    let zs = complex_rows(py, z, "z", 7 + m)?;
    let mats = py.allow_threads(|| run_engine(None, || realsearch::sensitivities(m, &p, &zs)))?;
    let (n, np) = (7 + m, p.len());
    let flat: Vec<Complex64> = mats
        .iter()
        .flat_map(|j| (0..n).flat_map(move |r| (0..np).map(move |c| j[(r, c)])))
        .collect();
    let array = Array3::from_shape_vec((zs.len(), n, np), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(array.into_dyn().into_pyarray_bound(py))
}

/// Newton's method from every row of z at the parameters p: dict z (k, 7 + m), converged,
/// is_real, residual (k,).
#[pyfunction]
fn realsearch_newton<'py>(
    py: Python<'py>,
    m: usize,
    p: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    check_cables(m)?;
    let p = vector(py, p, "p")?;
    let zs = complex_rows(py, z, "z", 7 + m)?;
    let points = py.allow_threads(|| run_engine(None, || realsearch::newton(m, &p, &zs)))?;
    let k = points.len();
    let flat: Vec<Complex64> = points.iter().flat_map(|q| q.z.iter().copied()).collect();
    let d = PyDict::new_bound(py);
    let z = Array2::from_shape_vec((k, 7 + m), flat).map_err(|e| value_error(e.to_string()))?;
    d.set_item("z", z.into_pyarray_bound(py))?;
    d.set_item(
        "converged",
        Array1::from_iter(points.iter().map(|q| q.converged)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "is_real",
        Array1::from_iter(points.iter().map(|q| q.is_real)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "residual",
        Array1::from_iter(points.iter().map(|q| q.residual)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "update",
        Array1::from_iter(points.iter().map(|q| q.update)).into_pyarray_bound(py),
    )?;
    Ok(d)
}

/// Up to two distinct real solutions near the (almost merged) complex solution z (7 + m,):
/// a real array (j, 7 + m), j <= 2.
#[pyfunction]
fn realsearch_split<'py>(
    py: Python<'py>,
    m: usize,
    p: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    check_cables(m)?;
    let p = vector(py, p, "p")?;
    let numpy = py.import_bound("numpy")?;
    let row = numpy.call_method1("atleast_2d", (z,))?;
    let zs = complex_rows(py, &row, "z", 7 + m)?;
    if zs.len() != 1 {
        return Err(value_error("z must be one solution vector"));
    }
    let found = py.allow_threads(|| run_engine(None, || realsearch::split_pair(m, &p, &zs[0])))?;
    let flat: Vec<f64> = found.iter().flat_map(|w| w.iter().map(|c| c.re)).collect();
    let array = Array2::from_shape_vec((found.len(), 7 + m), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(array.into_dyn().into_pyarray_bound(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(realsearch_parameter_count, m)?)?;
    m.add_function(wrap_pyfunction!(realsearch_robot, m)?)?;
    m.add_function(wrap_pyfunction!(realsearch_sensitivities, m)?)?;
    m.add_function(wrap_pyfunction!(realsearch_newton, m)?)?;
    m.add_function(wrap_pyfunction!(realsearch_split, m)?)?;
    Ok(())
}
