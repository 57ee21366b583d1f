//! The Python module `quadsim._core`: a thin layer that converts arguments and delegates to
//! quadsim-core. No physics lives here.
//!
//! Every error variant maps to its own Python exception under `quadsim.QuadsimError` (a
//! `ValueError`): `ScenarioError` (malformed file or text) and its `InvalidValueError` (a value
//! out of range), `ModelError` (a bad body tree) and its `DimensionError`, `LogError`. OS
//! errors are `OSError`. Results cross as Python objects built directly, never as JSON text.

mod batch;
mod blade;
mod pva;
mod scenario;
mod simulate;

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::DVector;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use quadsim_core::multibody::dynamics::{crba, forward_dynamics, forward_kinematics};
use quadsim_core::multibody::model::JointType;
use quadsim_core::{Data, Model as CoreModel};
use quadsim_io::app::{self as app, operating_point, resolve_jobs, sweep_text_or_default};
use quadsim_io::{model_json, scenario_file, urdf, IoError};

create_exception!(
    _core,
    QuadsimError,
    PyValueError,
    "Base class of quadsim's errors about its inputs."
);
create_exception!(
    _core,
    ScenarioError,
    QuadsimError,
    "A scenario or sweep file or text is malformed: bad TOML, an unknown key, a wrong type."
);
create_exception!(
    _core,
    InvalidValueError,
    ScenarioError,
    "A value is out of its allowed range (the message names the key, the value and the range)."
);
create_exception!(
    _core,
    ModelError,
    QuadsimError,
    "A body tree is invalid, or a name looked up in it does not exist."
);
create_exception!(
    _core,
    DimensionError,
    ModelError,
    "A state or input vector has the wrong length for the model."
);
create_exception!(
    _core,
    LogError,
    QuadsimError,
    "A log (MCAP) could not be written, or a scenario could not be written as TOML."
);

/// The Python exception of an I/O-layer error: OS errors become `OSError` (with errno and file
/// name, so Python picks `FileNotFoundError` and the like); each other variant its own class.
fn io_err(e: IoError) -> PyErr {
    match e {
        IoError::File { path, error } => match error.raw_os_error() {
            Some(errno) => PyOSError::new_err((errno, error.to_string(), path)),
            None => PyOSError::new_err(format!("{path}: {error}")),
        },
        IoError::Parse { .. } => ScenarioError::new_err(e.to_string()),
        IoError::Invalid { .. } => InvalidValueError::new_err(e.to_string()),
        IoError::Log { .. } | IoError::Serialize { .. } => LogError::new_err(e.to_string()),
    }
}

/// The Python exception of a core error.
fn core_err(e: quadsim_core::Error) -> PyErr {
    use quadsim_core::Error as E;
    match e {
        E::OutOfRange { .. } | E::NotAllowed { .. } => InvalidValueError::new_err(e.to_string()),
        E::DimensionMismatch { .. } => DimensionError::new_err(e.to_string()),
        _ => ModelError::new_err(e.to_string()),
    }
}

/// A JSON value as the Python object it describes (dict, list, float, ...), built directly.
fn to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<PyObject> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match n.as_i64() {
            Some(i) if !n.is_f64() => i.into_pyobject(py)?.into_any().unbind(),
            _ => n
                .as_f64()
                .unwrap_or(f64::NAN)
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// Two 1-D arrays returned together.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A compiled multibody model of a vehicle, built from a scenario.
#[pyclass(frozen, module = "quadsim._core")]
struct Model {
    model: CoreModel,
    /// The algorithms' scratch, kept between calls: allocating it (some twenty vectors and a
    /// mass matrix) cost about as much as the dynamics themselves at 26 DOF. A call holds the
    /// GIL, so the lock is never contended; it is there because the class is `frozen` (shared).
    scratch: std::sync::Mutex<Scratch>,
}

/// What a [`Model`] call writes: the algorithms' [`Data`] and its arguments' copies.
struct Scratch {
    data: Data,
    q: DVector<f64>,
    v: DVector<f64>,
    tau: DVector<f64>,
    inputs: DVector<f64>,
}

impl Model {
    fn of(model: CoreModel) -> Self {
        let scratch = std::sync::Mutex::new(Scratch {
            data: Data::new(&model),
            q: DVector::zeros(model.nq),
            v: DVector::zeros(model.nv),
            tau: DVector::zeros(model.nv),
            inputs: DVector::zeros(model.inputs.len()),
        });
        Self { model, scratch }
    }

    /// The scratch, whatever a panicking call left in it: every algorithm overwrites what it
    /// reads, and every argument is written before it is read.
    fn scratch(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A vector argument as float64: anything `numpy.asarray(x, dtype=float64)` accepts (lists,
/// float32 or int64 arrays, views) of length `len`, finite throughout; `None` gives zeros. The
/// errors name the argument, the expected shape and dtype, and a bad entry.
fn vector(name: &'static str, a: Option<&Bound<'_, PyAny>>, len: usize) -> PyResult<DVector<f64>> {
    let mut out = DVector::zeros(len);
    vector_into(name, a, &mut out)?;
    Ok(out)
}

/// [`vector`] written into `out`, whose length is the one wanted: a call that keeps its
/// argument vectors between calls allocates nothing.
fn vector_into(
    name: &'static str,
    a: Option<&Bound<'_, PyAny>>,
    out: &mut DVector<f64>,
) -> PyResult<()> {
    let len = out.len();
    let Some(a) = a.filter(|a| !a.is_none()) else {
        out.fill(0.0);
        return Ok(());
    };
    // Fast path: a contiguous float64 array of the right length needs no conversion. Copied
    // out at once (`to_vec`) rather than through a borrow (`readonly`), whose registration in
    // NumPy's borrow table and release cost more than the copy on a call of a few µs.
    if let Ok(arr) = a.downcast::<PyArray1<f64>>() {
        if let Ok(xs) = arr.to_vec() {
            if xs.len() == len && xs.iter().all(|x| x.is_finite()) {
                out.as_mut_slice().copy_from_slice(&xs);
                return Ok(());
            }
        }
    }
    let py = a.py();
    let wanted = format!("{name} must be a 1-D array of {len} float64 numbers (shape ({len},); a list, or any array NumPy converts to float64)");
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let converted = py
        .import("numpy")?
        .call_method("asarray", (a,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("{wanted}; it cannot be converted: {e}")))?;
    let array = converted
        .downcast::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(wanted.clone()))?
        .readonly();
    let view = array.as_array();
    if view.shape() != [len] {
        let dims: Vec<String> = view.shape().iter().map(|d| d.to_string()).collect();
        let shape = match dims.len() {
            1 => format!("({},)", dims[0]),
            _ => format!("({})", dims.join(", ")),
        };
        return Err(DimensionError::new_err(format!(
            "{wanted}; got shape {shape}"
        )));
    }
    if let Some((i, x)) = view.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(InvalidValueError::new_err(format!(
            "{name}[{i}] = {x} is not allowed; {name} must be finite"
        )));
    }
    for (o, x) in out.iter_mut().zip(view.iter()) {
        *o = *x;
    }
    Ok(())
}

/// Runs `f`, turning a panic (a quadsim bug) into a `QuadsimError` that `except Exception`
/// catches, instead of pyo3's `PanicException`, which derives from `BaseException`.
fn no_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        Err(QuadsimError::new_err(format!(
            "internal error (a quadsim bug; please report it with the scenario): {}",
            quadsim_io::sweep::panic_message(&*payload)
        )))
    })
}

#[pymethods]
impl Model {
    /// The model of a scenario (a `Scenario`, a path, TOML text); the built-in paper scenario
    /// if `toml` is None.
    #[new]
    #[pyo3(signature = (toml=None))]
    fn new(toml: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let scenario = scenario::scenario_arg(toml)?;
        Ok(Self::of(scenario.vehicle.build().map_err(core_err)?.model))
    }

    /// The model of the scenario file at `path`.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let (scenario, _) = scenario_file::load(Some(&path)).map_err(io_err)?;
        Ok(Self::of(scenario.vehicle.build().map_err(core_err)?.model))
    }

    /// Number of configuration coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq
    }

    /// Number of degrees of freedom.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv
    }

    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Names of the force-element inputs (the motor torques), in order.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.model.inputs.clone()
    }

    /// The joints as (name, type, idx_q, idx_v), in tree order. Types: "free" (q: x y z qw qx
    /// qy qz; v: wx wy wz vx vy vz in body axes) or "revolute".
    fn joints(&self) -> Vec<(String, &'static str, usize, usize)> {
        self.model
            .bodies
            .iter()
            .map(|b| {
                let kind = match b.joint {
                    JointType::Free => "free",
                    JointType::Revolute { .. } => "revolute",
                };
                (b.joint_name.clone(), kind, b.idx_q, b.idx_v)
            })
            .collect()
    }

    /// The neutral configuration (identity attitude, zero angles).
    fn neutral_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.model
            .neutral_configuration()
            .as_slice()
            .to_vec()
            .into_pyarray(py)
    }

    /// Forward dynamics. Returns (qdd, tau_total), where tau_total is `tau` plus the joint
    /// springs and dampers. `tau` and `inputs` default to zero.
    #[pyo3(signature = (q, v, tau=None, inputs=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: Option<&Bound<'py, PyAny>>,
        inputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<ArrayPair<'py>> {
        let m = &self.model;
        let mut guard = self.scratch();
        let s = &mut *guard;
        vector_into("q", Some(q), &mut s.q)?;
        vector_into("v", Some(v), &mut s.v)?;
        quadsim_core::multibody::system::check_state(m, &s.q, &s.v).map_err(core_err)?;
        vector_into("tau", tau, &mut s.tau)?;
        vector_into("inputs", inputs, &mut s.inputs)?;
        forward_dynamics(m, &mut s.data, &s.q, &s.v, &s.tau, s.inputs.as_slice());
        Ok((
            PyArray1::from_slice(py, s.data.qdd.as_slice()),
            PyArray1::from_slice(py, s.data.tau.as_slice()),
        ))
    }

    /// The joint-space mass matrix H(q).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let q = vector("q", Some(q), m.nq)?;
        let v = DVector::zeros(m.nv);
        quadsim_core::multibody::system::check_state(m, &q, &v).map_err(core_err)?;
        let data = &mut self.scratch().data;
        forward_kinematics(m, data, &q, &v);
        crba(m, data);
        let h = &data.mass_matrix;
        let rows: Vec<Vec<f64>> = (0..m.nv)
            .map(|r| (0..m.nv).map(|c| h[(r, c)]).collect())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| ModelError::new_err(e.to_string()))
    }

    /// The body tree as URDF text.
    fn urdf(&self) -> String {
        urdf::to_urdf(&self.model)
    }

    /// The body tree as quadsim JSON text.
    fn json(&self) -> String {
        model_json(&self.model)
    }

    fn __repr__(&self) -> String {
        format!(
            "<quadsim.Model '{}': nq={}, nv={}, {} bodies>",
            self.model.name,
            self.model.nq,
            self.model.nv,
            self.model.bodies.len()
        )
    }
}

/// Linearises the scenario (a `Scenario`, a path, TOML text; the built-in paper scenario if None) about
/// `at` ("hover" or "rest") and writes `path`.json and `path`.mat. Returns the two paths.
#[pyfunction]
#[pyo3(signature = (path, toml=None, at="hover"))]
fn write_linear_model(
    py: Python<'_>,
    path: std::path::PathBuf,
    toml: Option<&Bound<'_, PyAny>>,
    at: &str,
) -> PyResult<(String, String)> {
    let scenario = scenario::scenario_arg(toml)?;
    let point = operating_point(at).map_err(io_err)?;
    let files = py
        .allow_threads(|| app::write_linear_model(&scenario, point, &path))
        .map_err(io_err)?;
    Ok((
        files.json.display().to_string(),
        files.mat.display().to_string(),
    ))
}

/// Runs the scenario (a `Scenario`, a path, TOML text; the built-in default if None), writing NAME.mcap,
/// NAME.csv and NAME.metrics.json into `out`. Returns the metrics as a dict (the JSON of
/// quadsim's Metrics) with the files written.
#[pyfunction]
#[pyo3(signature = (out, toml=None))]
fn run(
    py: Python<'_>,
    out: std::path::PathBuf,
    toml: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyObject> {
    let scenario = scenario::scenario_arg(toml)?;
    let prepared = quadsim_core::scenario::Prepared::new(&scenario).map_err(core_err)?;
    let written = py.allow_threads(|| {
        no_panic(|| {
            quadsim_io::run_files::run_to_dir(
                &prepared,
                "<python>",
                &out,
                &mut |_| {},
                &mut quadsim_core::scenario::NoRecorder,
            )
            .map_err(io_err)
        })
    })?;
    let mut value =
        serde_json::to_value(&written.metrics).map_err(|e| ModelError::new_err(e.to_string()))?;
    value["files"] = serde_json::json!(written
        .files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>());
    value["wall_time_s"] = serde_json::json!(written.wall_time);
    to_py(py, &value)
}

static SWEEP_STOP: AtomicBool = AtomicBool::new(false);

/// Runs the sweep given as TOML text (the built-in default sweep if None) in parallel on `jobs`
/// threads (0: every core), into `out` (resumable, as `quadsim sweep`). Returns one dict per
/// run of this sweep (rows of other sweeps in the same summary are not returned): id, status,
/// reason, params (axis key -> value text) and metrics (column -> float). Ctrl-C stops it
/// after the runs in flight, which are recorded, and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (out, toml=None, jobs=0))]
fn sweep_file(
    py: Python<'_>,
    out: std::path::PathBuf,
    toml: Option<&str>,
    jobs: usize,
) -> PyResult<PyObject> {
    use quadsim_io::sweep::{run_sweep, McapPolicy, SweepOptions};
    let sweep = sweep_text_or_default(toml, "<string>").map_err(io_err)?;
    let opts = SweepOptions {
        out,
        jobs: resolve_jobs(jobs),
        mcap: McapPolicy::None,
        rank_by: "rms_norm_m".into(),
        keep_best: 0,
        stop: &SWEEP_STOP,
    };
    // The sweep runs on a worker thread while this one checks for Ctrl-C every 50 ms: on
    // KeyboardInterrupt the runs in flight finish and are recorded (the sweep resumes), then
    // the interrupt is raised.
    SWEEP_STOP.store(false, Ordering::SeqCst);
    let mut interrupt = None;
    let report = py.allow_threads(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| run_sweep(&sweep, &opts, &|_| {}));
            while !worker.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if interrupt.is_none() {
                    if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                        SWEEP_STOP.store(true, Ordering::SeqCst);
                        interrupt = Some(e);
                    }
                }
            }
            worker.join()
        })
    });
    let report = match report {
        Ok(r) => r.map_err(io_err)?,
        Err(_) => {
            return Err(QuadsimError::new_err(
                "internal error: the sweep thread panicked",
            ))
        }
    };
    if let Some(e) = interrupt {
        return Err(e);
    }
    if !report.warnings.is_empty() {
        let warnings = py.import("warnings")?;
        for w in &report.warnings {
            warnings.call_method1("warn", (w.as_str(),))?;
        }
    }
    // Every row, read back from the summary: the report keeps only counts and the best rows.
    let rows = quadsim_io::sweep::summary_rows(&opts.out, &sweep).map_err(io_err)?;
    rows_list(py, &sweep, &rows)
}

/// Rows as the Python dicts `sweep_file` returns (with `line`, the summary line).
fn rows_list(
    py: Python<'_>,
    sweep: &quadsim_io::sweep::Sweep,
    rows_in: &[quadsim_io::sweep::Row],
) -> PyResult<PyObject> {
    let rows = PyList::empty(py);
    for r in rows_in {
        let params = PyDict::new(py);
        for (k, v) in sweep.keys.iter().zip(&r.values) {
            params.set_item(k, v)?;
        }
        let metrics = PyDict::new(py);
        for c in sweep.metrics.iter() {
            metrics.set_item(c, r.metric(c).filter(|x| x.is_finite()))?;
        }
        let row = PyDict::new(py);
        row.set_item("id", &r.id)?;
        row.set_item("status", r.status.as_str())?;
        row.set_item("reason", &r.reason)?;
        row.set_item("params", params)?;
        row.set_item("metrics", metrics)?;
        row.set_item("wall_time_s", r.wall_time)?;
        row.set_item("line", r.csv())?;
        rows.append(row)?;
    }
    Ok(rows.into_any().unbind())
}

/// The run ids of the sweep in TOML `text`, in run order.
#[pyfunction]
fn sweep_ids(text: &str) -> PyResult<Vec<String>> {
    let sweep = sweep_text_or_default(Some(text), "<sweep>").map_err(io_err)?;
    Ok(sweep.runs().map(|r| r.id).collect())
}

/// Runs the runs `ids` of the sweep in TOML `text` on `jobs` threads (0: every core), writing
/// nothing, and returns their rows (dicts with `line`): a distributed sweep's worker task. The
/// GIL is released.
#[pyfunction]
#[pyo3(signature = (text, ids, jobs=0))]
fn sweep_run_ids(py: Python<'_>, text: &str, ids: Vec<String>, jobs: usize) -> PyResult<PyObject> {
    let sweep = sweep_text_or_default(Some(text), "<sweep>").map_err(io_err)?;
    let rows = py
        .allow_threads(|| quadsim_io::sweep::run_selected(&sweep, &ids, resolve_jobs(jobs)))
        .map_err(io_err)?;
    rows_list(py, &sweep, &rows)
}

/// A sweep's output folder held by a driver whose runs go elsewhere (a Dask cluster): locked
/// while open, resumed from its `summary.csv`, appended (and synced) as rows come back.
#[pyclass(module = "quadsim._core", unsendable)]
struct SweepOutput {
    sweep: quadsim_io::sweep::Sweep,
    out: Option<quadsim_io::sweep::SweepOutput>,
}

impl SweepOutput {
    /// The sweep and its open output (borrowed apart, so the plan is never copied).
    fn open_output(
        &mut self,
    ) -> PyResult<(
        &quadsim_io::sweep::Sweep,
        &mut quadsim_io::sweep::SweepOutput,
    )> {
        match self.out.as_mut() {
            Some(out) => Ok((&self.sweep, out)),
            None => Err(QuadsimError::new_err("this SweepOutput is closed")),
        }
    }
}

#[pymethods]
impl SweepOutput {
    /// Locks `out` for the sweep in TOML `text` and reads what it already holds.
    #[new]
    fn new(py: Python<'_>, out: std::path::PathBuf, text: &str) -> PyResult<Self> {
        let sweep = sweep_text_or_default(Some(text), "<sweep>").map_err(io_err)?;
        let o = quadsim_io::sweep::SweepOutput::open(&sweep, &out).map_err(io_err)?;
        if !o.warnings.is_empty() {
            let warnings = py.import("warnings")?;
            for w in &o.warnings {
                warnings.call_method1("warn", (w.as_str(),))?;
            }
        }
        Ok(Self {
            sweep,
            out: Some(o),
        })
    }

    /// The ids not yet in the summary, in run order.
    fn todo(&mut self) -> PyResult<Vec<String>> {
        let (sweep, out) = self.open_output()?;
        Ok(out.todo(sweep))
    }

    /// Records rows (their `line`s), skipping ids already recorded.
    fn append(&mut self, lines: Vec<String>) -> PyResult<()> {
        let rows: Vec<quadsim_io::sweep::Row> = lines
            .iter()
            .map(|l| {
                quadsim_io::sweep::Row::from_line(l, &self.sweep).ok_or_else(|| {
                    LogError::new_err(format!("not a summary row of this sweep: {l:?}"))
                })
            })
            .collect::<PyResult<_>>()?;
        let (sweep, out) = self.open_output()?;
        out.append(sweep, &rows).map_err(io_err)
    }

    /// This sweep's rows in the summary, as `sweep_file` returns them.
    fn rows(&mut self, py: Python<'_>) -> PyResult<PyObject> {
        let (sweep, out) = self.open_output()?;
        let rows = out.rows(sweep).map_err(io_err)?;
        rows_list(py, sweep, &rows)
    }

    /// Releases the folder's lock.
    fn close(&mut self) {
        self.out = None;
    }
}

/// The compiled part of the `quadsim` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulate::Simulator>()?;
    m.add_class::<pva::Pva>()?;
    m.add_class::<batch::BatchSimulator>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(blade::blade_analysis, m)?)?;
    m.add_function(wrap_pyfunction!(write_linear_model, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_file, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_ids, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run_ids, m)?)?;
    m.add_class::<SweepOutput>()?;
    m.add_function(wrap_pyfunction!(scenario::sweep_text, m)?)?;
    m.add("QuadsimError", m.py().get_type::<QuadsimError>())?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("InvalidValueError", m.py().get_type::<InvalidValueError>())?;
    m.add("DimensionError", m.py().get_type::<DimensionError>())?;
    m.add("LogError", m.py().get_type::<LogError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The numerics' version that sweep ids hash and run files record.
    m.add("NUMERICS_VERSION", quadsim_core::NUMERICS_VERSION)?;
    Ok(())
}
