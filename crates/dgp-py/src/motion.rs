//! Binding of the motion tracker (`dgp_core::motion`). The trajectory, the start and the
//! result cross as JSON documents of the engine's serde types.

use crate::{value_error, PyRobot, Settings};
use dgp_core::motion::{track, Start, TrackOptions, Trajectory};
use pyo3::prelude::*;

/// Follow the robot's equilibrium along a trajectory: `trajectory` is the JSON of
/// `Trajectory` ({"t": [...], "lengths": [[...], ...]}), `start` that of `Start`
/// ("LowestEnergy", {"Index": i}, {"Pose": {...}}). Returns the JSON of `TrackResult`.
#[pyfunction]
#[pyo3(signature = (robot, trajectory, start="\"LowestEnergy\"", stride=0, seed=1, threads=None))]
fn track_json(
    py: Python<'_>,
    robot: PyRobot,
    trajectory: &str,
    start: &str,
    stride: usize,
    seed: u64,
    threads: Option<i64>,
) -> PyResult<String> {
    let robot = robot.0;
    let trajectory: Trajectory =
        serde_json::from_str(trajectory).map_err(|e| value_error(format!("trajectory: {e}")))?;
    let start: Start = serde_json::from_str(start).map_err(|e| value_error(format!("start: {e}")))?;
    let call = Settings::new(seed, threads).certify(false).call()?;
    let result = call.run(py, |solve| {
        let opts = TrackOptions {
            start,
            stride,
            solve: solve.clone(),
            ..TrackOptions::default()
        };
        track(&robot, &trajectory, &opts)
    })?;
    serde_json::to_string(&result).map_err(|e| value_error(e.to_string()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(track_json, m)?)?;
    Ok(())
}
