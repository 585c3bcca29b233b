//! Python binding of dgp-core: the module `dgpsolver._core`.
//!
//! The binding only converts: inputs are checked for shape here, everything else (geometry,
//! group, options) is checked by the engine, whose one-line messages become `ValueError`s.

// pyo3 0.22's #[pyfunction] expansion trips this lint on every PyResult return.
#![allow(clippy::useless_conversion)]

use continuation::tracker::TrackerOptions;
use dgp_core::equilibria::{self, group_name, solve_one_group, Equilibrium, GroupResult};
use dgp_core::igp::Geometry;
use dgp_core::taut::special::SolutionContinuum;
use dgp_core::taut::{solve_group, SolveOptions, TautReport, TautSolution};
use dgp_core::{DgpError, Robot};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};

// Each feature beyond the DGP keeps its bindings in a file of its own, registered below.
mod igp;
mod motion;
mod progress;
mod realsearch;
mod starts;

pub(crate) fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// An engine document as Python objects (dicts, lists, floats), for results whose shape is
/// a tree rather than columns. Through serde_json's value, so a non-finite number is None,
/// as in the JSON files the command writes: absent, not a number to compute with.
pub(crate) fn to_python<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let document = serde_json::to_value(value).map_err(|e| value_error(e.to_string()))?;
    pythonize::pythonize(py, &document).map_err(|e| value_error(e.to_string()))
}

/// A shape written the way numpy prints it: (3,), (2, 3).
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Any array-like as a float64 array: its shape and its entries in C order.
pub(crate) fn float_array(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let numpy = py.import_bound("numpy")?;
    let converted = numpy
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| value_error(format!("{name}: {}", e.value_bound(py))))?;
    let array = converted.downcast::<PyArrayDyn<f64>>()?.readonly();
    let view = array.as_array();
    Ok((view.shape().to_vec(), view.iter().copied().collect()))
}

/// Rows of an (n, 3) array. An empty input means no cables, which the engine reports.
pub(crate) fn points(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let (shape, data) = float_array(py, obj, name)?;
    if shape == [0] {
        return Ok(Vec::new());
    }
    if shape.len() != 2 || shape[1] != 3 {
        return Err(value_error(format!(
            "{name} must have shape (n, 3), got shape {}",
            shape_text(&shape)
        )));
    }
    Ok(data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

pub(crate) fn vector3(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let (shape, data) = float_array(py, obj, name)?;
    if shape != [3] {
        return Err(value_error(format!(
            "{name} must have shape (3,), got shape {}",
            shape_text(&shape)
        )));
    }
    Ok([data[0], data[1], data[2]])
}

pub(crate) fn vector(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (shape, data) = float_array(py, obj, name)?;
    if shape.len() != 1 {
        return Err(value_error(format!(
            "{name} must have shape (n,), got shape {}",
            shape_text(&shape)
        )));
    }
    Ok(data)
}

/// 0-based cable indices from any iterable of integers.
pub(crate) fn cable_group(obj: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    let not_indices = || value_error("group must be a sequence of integer cable indices (0-based)");
    let mut group = Vec::new();
    for item in obj.iter().map_err(|_| not_indices())? {
        let index: i64 = item?.extract().map_err(|_| not_indices())?;
        let index = usize::try_from(index)
            .map_err(|_| value_error(format!("invalid cable group: cable index {index} is negative")))?;
        group.push(index);
    }
    Ok(group)
}

/// Why a solve did not produce a report.
pub(crate) enum Failure {
    Engine(DgpError),
    Pool(String),
    Panic(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Engine(e) => value_error(e.to_string()),
            Failure::Pool(e) => PyRuntimeError::new_err(format!("cannot start the thread pool: {e}")),
            Failure::Panic(e) => PyRuntimeError::new_err(format!("internal error in dgp-core: {e}")),
        }
    }
}

pub(crate) fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Run an engine call on a dedicated pool of `threads` workers (default: the shared pool).
pub(crate) fn run_engine<T: Send>(
    threads: Option<usize>,
    solve: impl FnOnce() -> dgp_core::Result<T> + Send,
) -> Result<T, Failure> {
    let solve = || solve().map_err(Failure::Engine);
    // A panic must not unwind into the interpreter; it is reported as an internal error.
    catch_unwind(AssertUnwindSafe(|| match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Failure::Pool(e.to_string()))?
            .install(solve),
        None => solve(),
    }))
    .unwrap_or_else(|payload| Err(Failure::Panic(panic_message(payload))))
}

pub(crate) fn thread_count(threads: Option<i64>) -> PyResult<Option<usize>> {
    match threads {
        None => Ok(None),
        Some(n) if n >= 1 => Ok(Some(n as usize)),
        Some(n) => Err(value_error(format!(
            "invalid option: threads is {n}, it must be at least 1"
        ))),
    }
}

/// The keywords a pyfunction passes on to the engine's `SolveOptions`, checked in one place
/// (method, then threads, then tracker settings); what a function does not take keeps the
/// engine's default: `Settings::new(seed, threads).method(method).progress(progress).call()?`.
pub(crate) struct Settings<'a, 'py> {
    seed: u64,
    threads: Option<i64>,
    method: Option<&'a str>,
    starts: Option<&'a Bound<'py, starts::PyFamilyStarts>>,
    tracker: Option<&'a Bound<'py, PyDict>>,
    progress: Option<&'a Bound<'py, progress::PyProgress>>,
    certify: Option<bool>,
}

/// The options of one engine call and the pool it runs on.
pub(crate) struct EngineCall {
    opts: SolveOptions,
    threads: Option<usize>,
}

impl<'a, 'py> Settings<'a, 'py> {
    pub(crate) fn new(seed: u64, threads: Option<i64>) -> Self {
        Settings {
            seed,
            threads,
            method: None,
            starts: None,
            tracker: None,
            progress: None,
            certify: None,
        }
    }

    pub(crate) fn method(self, method: &'a str) -> Self {
        Settings {
            method: Some(method),
            ..self
        }
    }

    pub(crate) fn starts(self, starts: Option<&'a Bound<'py, starts::PyFamilyStarts>>) -> Self {
        Settings { starts, ..self }
    }

    pub(crate) fn tracker(self, tracker: Option<&'a Bound<'py, PyDict>>) -> Self {
        Settings { tracker, ..self }
    }

    pub(crate) fn progress(self, progress: Option<&'a Bound<'py, progress::PyProgress>>) -> Self {
        Settings { progress, ..self }
    }

    pub(crate) fn certify(self, certify: bool) -> Self {
        Settings {
            certify: Some(certify),
            ..self
        }
    }

    pub(crate) fn call(&self) -> PyResult<EngineCall> {
        let defaults = SolveOptions::default();
        let method = match self.method {
            Some(m) => m.parse().map_err(|e: DgpError| value_error(e.to_string()))?,
            None => defaults.method,
        };
        let threads = thread_count(self.threads)?;
        let opts = SolveOptions {
            method,
            seed: self.seed,
            starts: self.starts.map(|s| s.get().0.clone()),
            tracker: tracker_options(self.tracker)?,
            progress: progress::handle(self.progress),
            certify: self.certify.unwrap_or(defaults.certify),
            ..defaults
        };
        Ok(EngineCall { opts, threads })
    }
}

impl EngineCall {
    /// Run `solve` with these options, the interpreter released, on the call's pool.
    pub(crate) fn run<T: Send>(
        &self,
        py: Python<'_>,
        solve: impl FnOnce(&SolveOptions) -> dgp_core::Result<T> + Send,
    ) -> PyResult<T> {
        Ok(py.allow_threads(|| run_engine(self.threads, || solve(&self.opts)))?)
    }
}

/// The solutions as a dict of numpy arrays, one row per solution.
fn solution_set<'py>(py: Python<'py>, solutions: &[TautSolution], cables: usize) -> PyResult<Bound<'py, PyDict>> {
    let k = solutions.len();
    let shape_err = |e: numpy::ndarray::ShapeError| PyRuntimeError::new_err(e.to_string());
    let mut tensions = Vec::with_capacity(k * cables);
    for s in solutions {
        if s.tensions.len() != cables {
            return Err(PyRuntimeError::new_err(format!(
                "internal error in dgp-core: a solution has {} tensions for {cables} taut cables",
                s.tensions.len()
            )));
        }
        tensions.extend_from_slice(&s.tensions);
    }
    let position: Vec<Complex64> = solutions.iter().flat_map(|s| s.position).collect();
    let quaternion: Vec<Complex64> = solutions.iter().flat_map(|s| s.quaternion).collect();
    let rotation: Vec<Complex64> = solutions
        .iter()
        .flat_map(|s| s.rotation.into_iter().flatten())
        .collect();
    let zero_cable = |s: &TautSolution| s.zero_tension_cable.map_or(-1, |c| c as i64);

    let d = PyDict::new_bound(py);
    d.set_item(
        "position",
        Array2::from_shape_vec((k, 3), position)
            .map_err(shape_err)?
            .into_pyarray_bound(py),
    )?;
    d.set_item(
        "quaternion",
        Array2::from_shape_vec((k, 4), quaternion)
            .map_err(shape_err)?
            .into_pyarray_bound(py),
    )?;
    d.set_item(
        "rotation",
        Array3::from_shape_vec((k, 3, 3), rotation)
            .map_err(shape_err)?
            .into_pyarray_bound(py),
    )?;
    d.set_item(
        "tensions",
        Array2::from_shape_vec((k, cables), tensions)
            .map_err(shape_err)?
            .into_pyarray_bound(py),
    )?;
    d.set_item(
        "is_real",
        Array1::from_iter(solutions.iter().map(|s| s.is_real)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "residual",
        Array1::from_iter(solutions.iter().map(|s| s.residual)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "condition",
        Array1::from_iter(solutions.iter().map(|s| s.condition)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "zero_tension_cable",
        Array1::from_iter(solutions.iter().map(zero_cable)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "certified",
        Array1::from_iter(solutions.iter().map(|s| s.certified)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "real_certified",
        Array1::from_iter(solutions.iter().map(|s| s.real_certified)).into_pyarray_bound(py),
    )?;
    d.set_item(
        "box_radius",
        Array1::from_iter(solutions.iter().map(|s| s.box_radius.unwrap_or(f64::NAN))).into_pyarray_bound(py),
    )?;
    d.set_item(
        "position_radius",
        Array1::from_iter(solutions.iter().map(|s| s.position_radius.unwrap_or(f64::NAN))).into_pyarray_bound(py),
    )?;
    d.set_item(
        "orientation_radius",
        Array1::from_iter(solutions.iter().map(|s| s.orientation_radius.unwrap_or(f64::NAN))).into_pyarray_bound(py),
    )?;
    d.set_item(
        "tension_radius",
        Array1::from_iter(solutions.iter().map(|s| s.tension_radius.unwrap_or(f64::NAN))).into_pyarray_bound(py),
    )?;
    d.set_item(
        "not_certified",
        solutions.iter().map(|s| s.not_certified.clone()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "multiplicity",
        Array1::from_iter(solutions.iter().map(|s| s.multiplicity as i64)).into_pyarray_bound(py),
    )?;
    Ok(d)
}

/// What a robot and an inverse problem's geometry are read from, for the message of a
/// missing field.
const ROBOT_FIELDS: &str = "robot: expected a, b, g, load and lengths";
const GEOMETRY_FIELDS: &str = "geometry: expected a, b, g and load";

/// One field of a robot or of a problem as it crosses from Python: the attribute `name` of
/// the object (a `dgpsolver.Robot`, an `IgpProblem`), or its entry in a mapping.
pub(crate) fn field<'py>(obj: &Bound<'py, PyAny>, name: &str, expected: &str) -> PyResult<Bound<'py, PyAny>> {
    let missing = || value_error(format!("{expected}, got no {name}"));
    match obj.downcast::<PyDict>() {
        Ok(map) => map.get_item(name)?.ok_or_else(missing),
        Err(_) => obj.getattr(name).map_err(|_| missing()),
    }
}

/// The geometry of a robot or of an inverse problem as it crosses from Python: an
/// `IgpProblem`, or any object or mapping with a, b, g and load, each read as the engine's
/// checks read arrays (the messages name the field, its shape or entry).
pub(crate) struct PyGeometry(pub Geometry);

impl PyGeometry {
    fn read(obj: &Bound<'_, PyAny>, expected: &str) -> PyResult<Self> {
        let py = obj.py();
        let field = |name| field(obj, name, expected);
        Ok(PyGeometry(Geometry {
            a: points(py, &field("a")?, "a")?,
            b: points(py, &field("b")?, "b")?,
            g: vector3(py, &field("g")?, "g")?,
            load: vector3(py, &field("load")?, "load")?,
        }))
    }
}

impl<'py> FromPyObject<'py> for PyGeometry {
    fn extract_bound(obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        PyGeometry::read(obj, GEOMETRY_FIELDS)
    }
}

/// A robot as it crosses from Python, converted once for every function of the module: a
/// `dgpsolver.Robot`, or any object or mapping with a geometry (`PyGeometry`) and lengths.
pub(crate) struct PyRobot(pub Robot);

impl<'py> FromPyObject<'py> for PyRobot {
    fn extract_bound(obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        let Geometry { a, b, g, load } = PyGeometry::read(obj, ROBOT_FIELDS)?.0;
        let lengths = vector(obj.py(), &field(obj, "lengths", ROBOT_FIELDS)?, "lengths")?;
        Ok(PyRobot(Robot { a, b, g, load, lengths }))
    }
}

/// Check a robot as the engine would before solving; raises ValueError naming the problem.
/// With `distinct_anchors`, as the inverse problem does: no two anchors of the base, nor of
/// the platform, at one point.
#[pyfunction]
#[pyo3(signature = (robot, distinct_anchors = false))]
fn validate_robot(robot: PyRobot, distinct_anchors: bool) -> PyResult<()> {
    let checked = if distinct_anchors {
        robot.0.validate_distinct_anchors()
    } else {
        robot.0.validate()
    };
    checked.map_err(|e| value_error(e.to_string()))
}

/// Every equilibrium of the robot with exactly the cables of `group` (0-based) taut.
///
/// robot: a `dgpsolver.Robot` or a mapping with a, b: (n, 3) base and platform anchors (b in
/// the platform frame); g: load point in the platform frame; load: (3,) load vector;
/// lengths: (n,) cable lengths. Returns a dict of the report's counts and, under "solutions"
/// and "zero_tension", dicts of numpy arrays. progress: a `Progress` handle to watch or
/// cancel the call from another thread.
#[pyfunction]
#[pyo3(signature = (robot, group=None, method="parameter-then-general", threads=None, seed=1, starts=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn solve_taut<'py>(
    py: Python<'py>,
    robot: PyRobot,
    group: Option<&Bound<'py, PyAny>>,
    method: &str,
    threads: Option<i64>,
    seed: u64,
    starts: Option<&Bound<'py, starts::PyFamilyStarts>>,
    progress: Option<&Bound<'py, progress::PyProgress>>,
) -> PyResult<Bound<'py, PyDict>> {
    let robot = robot.0;
    let group = match group {
        Some(obj) => cable_group(obj)?,
        None => (0..robot.a.len()).collect(),
    };
    let call = Settings::new(seed, threads)
        .method(method)
        .starts(starts)
        .progress(progress)
        .call()?;
    let report = call.run(py, |opts| solve_group(&robot, &group, opts))?;

    let d = report_counts(py, &report)?;
    d.set_item("group", report.group.clone())?;
    d.set_item("solutions", solution_set(py, &report.solutions, report.group.len())?)?;
    d.set_item(
        "zero_tension",
        solution_set(py, &report.zero_tension, report.group.len())?,
    )?;
    Ok(d)
}

/// The counts of a taut-cable report (everything but the solutions).
fn report_counts<'py>(py: Python<'py>, report: &TautReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new_bound(py);
    d.set_item("expected", report.expected)?;
    d.set_item("found", report.found)?;
    d.set_item("expected_zero_tension", report.expected_zero_tension)?;
    d.set_item("found_zero_tension", report.found_zero_tension)?;
    d.set_item("paths_tracked", report.paths_tracked)?;
    d.set_item("rounds", report.rounds)?;
    d.set_item("used_general", report.used_general)?;
    d.set_item("complete", report.complete)?;
    d.set_item("cancelled", report.cancelled)?;
    d.set_item("certified", report.certified)?;
    d.set_item("proven_complete", report.proven_complete)?;
    d.set_item("verdict", report.verdict.clone())?;
    d.set_item("paths", report.paths)?;
    d.set_item("finite", report.finite)?;
    d.set_item("isolated", report.isolated)?;
    d.set_item("singular", report.singular)?;
    d.set_item("at_infinity", report.at_infinity)?;
    d.set_item("at_infinity_confirmed", report.at_infinity_confirmed)?;
    d.set_item("failed", report.failed)?;
    d.set_item("special", report.special)?;
    d.set_item("unreachable", report.unreachable.clone())?;
    let continua = report
        .positive_dimensional
        .iter()
        .map(|c| continuum_dict(py, c))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("positive_dimensional", continua)?;
    Ok(d)
}

/// A set of solutions of positive dimension: its dimension, paths, what moves, and a real
/// point of it (position, quaternion, tensions in the user's units) where one was found.
fn continuum_dict<'py>(py: Python<'py>, c: &SolutionContinuum) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new_bound(py);
    d.set_item("dimension", c.dimension)?;
    d.set_item("paths", c.paths)?;
    d.set_item("moves", c.moves.clone())?;
    let real = c.real_point.as_ref().map(|s| {
        let re = |v: &[Complex64]| v.iter().map(|x| x.re).collect::<Vec<f64>>();
        (re(&s.position), re(&s.quaternion), re(&s.tensions))
    });
    match real {
        Some((position, quaternion, tensions)) => {
            let point = PyDict::new_bound(py);
            point.set_item("position", position)?;
            point.set_item("quaternion", quaternion)?;
            point.set_item("tensions", tensions)?;
            d.set_item("real_point", point)?;
        }
        None => d.set_item("real_point", py.None())?,
    }
    Ok(d)
}

pub(crate) fn equilibrium_dict<'py>(py: Python<'py>, e: &Equilibrium) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new_bound(py);
    d.set_item("flag", e.flag as i32)?;
    d.set_item("position", e.position.to_vec())?;
    d.set_item(
        "rotation",
        e.rotation.map(|r| r.iter().map(|row| row.to_vec()).collect::<Vec<_>>()),
    )?;
    d.set_item("quaternion", e.quaternion.map(|q| q.to_vec()))?;
    d.set_item("tensions", e.tensions.clone())?;
    d.set_item("hessian_eigenvalues", e.hessian_eigenvalues.clone())?;
    d.set_item("stable", e.stable)?;
    d.set_item("residual", e.residual)?;
    d.set_item("admissible_fraction", e.admissible_fraction)?;
    d.set_item("multiplicity", e.multiplicity)?;
    d.set_item("certified", e.certified)?;
    d.set_item("real_certified", e.real_certified)?;
    d.set_item("box_radius", e.box_radius)?;
    d.set_item("position_radius", e.position_radius)?;
    d.set_item("orientation_radius", e.orientation_radius)?;
    d.set_item("tension_radius", e.tension_radius)?;
    Ok(d)
}

fn group_result_dict<'py>(py: Python<'py>, r: &GroupResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new_bound(py);
    d.set_item("group", r.group.clone())?;
    d.set_item("name", group_name(&r.group))?;
    d.set_item("complete", r.complete())?;
    d.set_item("proven_complete", r.proven_complete())?;
    d.set_item("verdict", r.verdict())?;
    d.set_item("complex", r.complex)?;
    match &r.taut {
        Some(report) => d.set_item("taut", report_counts(py, report)?)?,
        None => d.set_item("taut", py.None())?,
    }
    let real = r
        .real
        .iter()
        .map(|e| equilibrium_dict(py, e))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("real", real)?;
    Ok(d)
}

/// A path-tracking setting a user may change: its name, whether it is a whole count, and
/// how it is read from and written to the engine's options.
struct TrackerSetting {
    name: &'static str,
    whole: bool,
    get: fn(&TrackerOptions) -> f64,
    set: fn(&mut TrackerOptions, f64),
}

/// The settings a user may change, in the order the messages list them. The Python package
/// reads its defaults from here (`tracker_defaults`), and `tracker_options` writes through it.
const TRACKER_SETTINGS: [TrackerSetting; 5] = [
    TrackerSetting {
        name: "max_steps",
        whole: true,
        get: |t| t.max_steps as f64,
        set: |t, v| t.max_steps = v as usize,
    },
    TrackerSetting {
        name: "max_corrector_iterations",
        whole: true,
        get: |t| t.max_corrector_iterations as f64,
        set: |t, v| t.max_corrector_iterations = v as usize,
    },
    TrackerSetting {
        name: "corrector_tolerance",
        whole: false,
        get: |t| t.corrector_tolerance,
        set: |t, v| t.corrector_tolerance = v,
    },
    TrackerSetting {
        name: "min_step",
        whole: false,
        get: |t| t.min_step,
        set: |t, v| t.min_step = v,
    },
    TrackerSetting {
        name: "max_step",
        whole: false,
        get: |t| t.max_step,
        set: |t, v| t.max_step = v,
    },
];

/// The defaults of the path-tracking settings a user may change: (counts, numbers), two
/// dicts of name -> default, in the order the messages list them.
#[pyfunction]
fn tracker_defaults(py: Python<'_>) -> PyResult<(Bound<'_, PyDict>, Bound<'_, PyDict>)> {
    let (counts, numbers) = (PyDict::new_bound(py), PyDict::new_bound(py));
    let defaults = TrackerOptions::default();
    for setting in &TRACKER_SETTINGS {
        let default = (setting.get)(&defaults);
        if setting.whole {
            counts.set_item(setting.name, default as u64)?;
        } else {
            numbers.set_item(setting.name, default)?;
        }
    }
    Ok((counts, numbers))
}

/// Path-tracking settings over the defaults; unknown keys and non-positive values are refused.
pub(crate) fn tracker_options(settings: Option<&Bound<'_, PyDict>>) -> PyResult<TrackerOptions> {
    let mut t = TrackerOptions::default();
    let Some(settings) = settings else { return Ok(t) };
    for (key, value) in settings.iter() {
        let key: String = key.extract()?;
        let Some(setting) = TRACKER_SETTINGS.iter().find(|s| s.name == key) else {
            let known: Vec<&str> = TRACKER_SETTINGS.iter().map(|s| s.name).collect();
            return Err(value_error(format!(
                "invalid option: unknown tracker setting {key} (use {})",
                known.join(", ")
            )));
        };
        let bad = || {
            value_error(format!(
                "invalid option: tracker setting {key} must be a positive number, got {value}"
            ))
        };
        let number: f64 = value.extract().map_err(|_| bad())?;
        if !(number.is_finite() && number > 0.0) || (setting.whole && number.fract() != 0.0) {
            return Err(bad());
        }
        (setting.set)(&mut t, number);
    }
    if t.min_step > t.max_step {
        return Err(value_error(format!(
            "invalid option: tracker min_step {} is larger than max_step {}",
            t.min_step, t.max_step
        )));
    }
    t.initial_step = t.initial_step.min(t.max_step).max(t.min_step);
    Ok(t)
}

/// Every real equilibrium of the robot with exactly the cables of `group` (0-based) taut,
/// classified by the flag S of thesis section 5.1.1.2 (-2 not admissible, -1 admissible,
/// 0 nonnegative tensions, 1 feasible). Returns a dict: group, name (e.g. "3-245"),
/// complete, complex (count of complex solutions), taut (the all-taut report's counts, None
/// for one cable) and real (a list of dicts, one per real equilibrium). `tracker` overrides
/// path-tracking settings: max_steps, max_corrector_iterations, corrector_tolerance,
/// min_step, max_step. progress: a `Progress` handle to watch or cancel the call.
/// certify: prove each solution (Krawczyk's test); without it no group is proven complete.
#[pyfunction]
#[pyo3(signature = (robot, group, method="parameter-then-general", threads=None, seed=1, tracker=None, starts=None, progress=None, certify=true))]
#[allow(clippy::too_many_arguments)]
fn solve_group_equilibria<'py>(
    py: Python<'py>,
    robot: PyRobot,
    group: &Bound<'py, PyAny>,
    method: &str,
    threads: Option<i64>,
    seed: u64,
    tracker: Option<&Bound<'py, PyDict>>,
    starts: Option<&Bound<'py, starts::PyFamilyStarts>>,
    progress: Option<&Bound<'py, progress::PyProgress>>,
    certify: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let robot = robot.0;
    let group = cable_group(group)?;
    let call = Settings::new(seed, threads)
        .method(method)
        .starts(starts)
        .tracker(tracker)
        .progress(progress)
        .certify(certify)
        .call()?;
    let result = call.run(py, |opts| solve_one_group(&robot, &group, opts))?;
    group_result_dict(py, &result)
}

/// Every group of taut cables of an n-cable robot (0-based), by size then lexicographically;
/// `sizes` restricts the group sizes (default all).
#[pyfunction]
#[pyo3(signature = (n, sizes=None))]
fn cable_groups(n: usize, sizes: Option<Vec<usize>>) -> PyResult<Vec<Vec<usize>>> {
    equilibria::groups(n, sizes.as_deref()).map_err(|e| value_error(e.to_string()))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(solve_taut, m)?)?;
    m.add_function(wrap_pyfunction!(validate_robot, m)?)?;
    m.add_function(wrap_pyfunction!(solve_group_equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(cable_groups, m)?)?;
    m.add_function(wrap_pyfunction!(tracker_defaults, m)?)?;
    igp::register(m)?;
    motion::register(m)?;
    starts::register(m)?;
    realsearch::register(m)?;
    progress::register(m)?;
    Ok(())
}
