//! Binding of the motion tracker (`dgp_core::motion`). The trajectory crosses as two
//! arrays, the start as a Python object of the engine's `Start`; the timeline comes back
//! as columns (numpy arrays, one entry per row: a million rows cost a few arrays, not a
//! million dicts) beside its events, as dicts.

use crate::{float_array, shape_text, to_python, value_error, vector, PyRobot, Settings};
use dgp_core::motion::{track as track_motion, Row, Start, TrackOptions, Trajectory};
use numpy::ndarray::{Array1, Array2};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::depythonize;

/// Follow the robot's equilibrium along a trajectory: `t` (K,) and `lengths` (K, n), the
/// cable lengths at the sample times; `start` "LowestEnergy", {"Index": i} or {"Pose":
/// {...}}. Returns a dict: the rows' columns t, positions, quaternions, tensions, taut,
/// margin, other_stable, sample, event (-1 where a row has none), and events,
/// stable_at_start, complete.
#[pyfunction]
#[pyo3(signature = (robot, t, lengths, start=None, stride=0, seed=1, threads=None))]
#[allow(clippy::too_many_arguments)]
fn track<'py>(
    py: Python<'py>,
    robot: PyRobot,
    t: &Bound<'py, PyAny>,
    lengths: &Bound<'py, PyAny>,
    start: Option<&Bound<'py, PyAny>>,
    stride: usize,
    seed: u64,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let robot = robot.0;
    let trajectory = trajectory(py, t, lengths)?;
    let start: Start = match start {
        None => Start::LowestEnergy,
        Some(s) => depythonize(s).map_err(|e| value_error(format!("start: {e}")))?,
    };
    let call = Settings::new(seed, threads).certify(false).call()?;
    let result = call.run(py, |solve| {
        let opts = TrackOptions {
            start,
            stride,
            solve: solve.clone(),
            ..TrackOptions::default()
        };
        track_motion(&robot, &trajectory, &opts)
    })?;
    let d = timeline(py, &result.rows, robot.cables())?;
    d.set_item("events", to_python(py, &result.events)?)?;
    d.set_item("stable_at_start", result.stable_at_start)?;
    d.set_item("complete", result.complete)?;
    Ok(d)
}

fn trajectory(py: Python<'_>, t: &Bound<'_, PyAny>, lengths: &Bound<'_, PyAny>) -> PyResult<Trajectory> {
    let t = vector(py, t, "trajectory t")?;
    let (shape, data) = float_array(py, lengths, "trajectory lengths")?;
    if shape.len() != 2 || shape[1] == 0 {
        return Err(value_error(format!(
            "trajectory lengths must have shape (K, n), got shape {}",
            shape_text(&shape)
        )));
    }
    let lengths = data.chunks_exact(shape[1]).map(<[f64]>::to_vec).collect();
    Ok(Trajectory { t, lengths })
}

/// The rows as columns: each field of `Row` one array.
fn timeline<'py>(py: Python<'py>, rows: &[Row], cables: usize) -> PyResult<Bound<'py, PyDict>> {
    let k = rows.len();
    let shape = |e: numpy::ndarray::ShapeError| value_error(e.to_string());
    let floats = |width: usize, field: &dyn Fn(&Row) -> &[f64]| {
        Array2::from_shape_vec((k, width), rows.iter().flat_map(|r| field(r).to_vec()).collect()).map_err(shape)
    };
    let index = |field: &dyn Fn(&Row) -> Option<usize>| {
        Array1::from_iter(rows.iter().map(|r| field(r).map_or(-1, |i| i as i64)))
    };
    let mut taut = Array2::from_elem((k, cables), false);
    for (row, r) in rows.iter().enumerate() {
        for &i in &r.taut {
            taut[(row, i)] = true;
        }
    }
    let d = PyDict::new_bound(py);
    d.set_item("t", Array1::from_iter(rows.iter().map(|r| r.t)).into_pyarray_bound(py))?;
    d.set_item("positions", floats(3, &|r| &r.position)?.into_pyarray_bound(py))?;
    d.set_item("quaternions", floats(4, &|r| &r.quaternion)?.into_pyarray_bound(py))?;
    d.set_item("tensions", floats(cables, &|r| &r.tensions)?.into_pyarray_bound(py))?;
    d.set_item("taut", taut.into_pyarray_bound(py))?;
    d.set_item(
        "margin",
        Array1::from_iter(rows.iter().map(|r| r.margin)).into_pyarray_bound(py),
    )?;
    d.set_item("other_stable", index(&|r| r.other_stable).into_pyarray_bound(py))?;
    d.set_item("sample", index(&|r| r.sample).into_pyarray_bound(py))?;
    d.set_item("event", index(&|r| r.event).into_pyarray_bound(py))?;
    Ok(d)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(track, m)?)?;
    Ok(())
}
