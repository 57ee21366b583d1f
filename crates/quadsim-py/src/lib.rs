//! The Python module `quadsim._core`: a thin layer that converts arguments and delegates to
//! quadsim-core. No physics lives here.
//!
//! Errors map to Python exceptions: `quadsim.ScenarioError` for bad scenario files or text,
//! `quadsim.ModelError` for values the core rejects (both subclass `quadsim.QuadsimError`, a
//! `ValueError`).

use nalgebra::DVector;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use quadsim_core::dynamics::{crba, forward_dynamics, forward_kinematics};
use quadsim_core::linearize::{linearize_scenario, OperatingPoint};
use quadsim_core::model::JointType;
use quadsim_core::{Data, Model as CoreModel};
use quadsim_io::linear_export::{linear_json, linear_mat};
use quadsim_io::{model_json, scenario_file, urdf, IoError};

create_exception!(
    _core,
    QuadsimError,
    PyValueError,
    "Base class of quadsim's errors."
);
create_exception!(
    _core,
    ScenarioError,
    QuadsimError,
    "A scenario file or text is malformed or out of range."
);
create_exception!(
    _core,
    ModelError,
    QuadsimError,
    "A model, state or input is invalid."
);

fn io_err(e: IoError) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

fn core_err(e: quadsim_core::Error) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// Two 1-D arrays returned together.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A compiled multibody model of a vehicle, built from a scenario.
#[pyclass(frozen, module = "quadsim._core")]
struct Model {
    model: CoreModel,
}

fn vector(
    name: &'static str,
    a: Option<PyReadonlyArray1<'_, f64>>,
    len: usize,
) -> PyResult<DVector<f64>> {
    match a {
        None => Ok(DVector::zeros(len)),
        Some(a) => {
            let s = a.as_slice()?;
            if s.len() != len {
                return Err(ModelError::new_err(format!(
                    "{name} has length {}; the model needs {len}",
                    s.len()
                )));
            }
            Ok(DVector::from_column_slice(s))
        }
    }
}

#[pymethods]
impl Model {
    /// The model of a scenario given as TOML text; the built-in paper scenario if `toml` is None.
    #[new]
    #[pyo3(signature = (toml=None))]
    fn new(toml: Option<&str>) -> PyResult<Self> {
        let scenario = match toml {
            Some(t) => scenario_file::parse(t, "<string>").map_err(io_err)?,
            None => quadsim_core::scenario::Scenario::paper(),
        };
        Ok(Self {
            model: scenario.model().map_err(core_err)?,
        })
    }

    /// The model of the scenario file at `path`.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let (scenario, _) = scenario_file::load(Some(&path)).map_err(io_err)?;
        Ok(Self {
            model: scenario.model().map_err(core_err)?,
        })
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
        q: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        tau: Option<PyReadonlyArray1<'py, f64>>,
        inputs: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<ArrayPair<'py>> {
        let m = &self.model;
        let (q, v) = (vector("q", Some(q), m.nq)?, vector("v", Some(v), m.nv)?);
        quadsim_core::sim::check_state(m, &q, &v).map_err(core_err)?;
        let tau = vector("tau", tau, m.nv)?;
        let inputs = vector("inputs", inputs, m.inputs.len())?;
        let mut data = Data::new(m);
        forward_dynamics(m, &mut data, &q, &v, &tau, inputs.as_slice());
        Ok((
            data.qdd.as_slice().to_vec().into_pyarray(py),
            data.tau.as_slice().to_vec().into_pyarray(py),
        ))
    }

    /// The joint-space mass matrix H(q).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let q = vector("q", Some(q), m.nq)?;
        let v = DVector::zeros(m.nv);
        quadsim_core::sim::check_state(m, &q, &v).map_err(core_err)?;
        let mut data = Data::new(m);
        forward_kinematics(m, &mut data, &q, &v);
        crba(m, &mut data);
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

/// Linearises the scenario given as TOML text (the built-in paper scenario if None) about
/// `at` ("hover" or "rest") and writes `path`.json and `path`.mat. Returns the two paths.
#[pyfunction]
#[pyo3(signature = (path, toml=None, at="hover"))]
fn write_linear_model(
    py: Python<'_>,
    path: std::path::PathBuf,
    toml: Option<&str>,
    at: &str,
) -> PyResult<(String, String)> {
    let scenario = match toml {
        Some(t) => scenario_file::parse(t, "<string>").map_err(io_err)?,
        None => quadsim_core::scenario::Scenario::paper(),
    };
    let (point, name) = match at {
        "hover" => (OperatingPoint::Hover, "hover trim"),
        "rest" => (
            OperatingPoint::Rest,
            "rest: not rotating, vacuum, no gravity",
        ),
        other => {
            return Err(ModelError::new_err(format!(
                "at = '{other}' is not allowed; use 'hover' or 'rest'"
            )))
        }
    };
    let lin = py
        .allow_threads(|| linearize_scenario(&scenario, point))
        .map_err(core_err)?;
    let base = path.with_extension("");
    let (json, mat) = (base.with_extension("json"), base.with_extension("mat"));
    let write = |p: &std::path::Path, bytes: &[u8]| {
        std::fs::write(p, bytes)
            .map_err(|e| ScenarioError::new_err(format!("{}: {e}", p.display())))
    };
    write(&json, linear_json(&lin, name).as_bytes())?;
    write(&mat, &linear_mat(&lin))?;
    Ok((json.display().to_string(), mat.display().to_string()))
}

/// Runs the scenario given as TOML text (the built-in default if None), writing NAME.mcap,
/// NAME.csv and NAME.metrics.json into `out`. Returns the metrics as a dict (the JSON of
/// quadsim's Metrics) with the files written.
#[pyfunction]
#[pyo3(signature = (out, toml=None))]
fn run(py: Python<'_>, out: std::path::PathBuf, toml: Option<&str>) -> PyResult<PyObject> {
    let scenario = match toml {
        Some(t) => scenario_file::parse(t, "<string>").map_err(io_err)?,
        None => quadsim_core::scenario::Scenario::paper(),
    };
    let prepared = quadsim_core::run::Prepared::new(&scenario).map_err(core_err)?;
    let written = py
        .allow_threads(|| {
            quadsim_io::run_files::run_to_dir(&prepared, "<python>", &out, &mut |_| {})
        })
        .map_err(io_err)?;
    let mut value =
        serde_json::to_value(&written.metrics).map_err(|e| ModelError::new_err(e.to_string()))?;
    value["files"] = serde_json::json!(written
        .files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>());
    value["wall_time_s"] = serde_json::json!(written.wall_time);
    let json = py.import("json")?;
    Ok(json.call_method1("loads", (value.to_string(),))?.unbind())
}

static SWEEP_STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Runs the sweep given as TOML text (the built-in default sweep if None) in parallel on `jobs`
/// threads (0: every core), into `out` (resumable, as `quadsim sweep`). Returns one dict per
/// run: id, status, reason, params (axis key -> value text) and metrics (column -> float).
#[pyfunction]
#[pyo3(signature = (out, toml=None, jobs=0))]
fn sweep(
    py: Python<'_>,
    out: std::path::PathBuf,
    toml: Option<&str>,
    jobs: usize,
) -> PyResult<PyObject> {
    use quadsim_io::sweep::{run_sweep, McapPolicy, Sweep, SweepOptions, METRIC_COLUMNS};
    let text = toml.unwrap_or(include_str!("../../../scenarios/sweeps/default.toml"));
    let sweep = Sweep::parse(text, "<string>", std::path::Path::new(".")).map_err(io_err)?;
    let jobs = if jobs == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        jobs
    };
    let opts = SweepOptions {
        out,
        jobs,
        mcap: McapPolicy::None,
        rank_by: "rms_norm_m".into(),
        stop: &SWEEP_STOP,
    };
    let report = py
        .allow_threads(|| run_sweep(&sweep, &opts, &|_| {}))
        .map_err(io_err)?;
    let rows: Vec<serde_json::Value> = report
        .rows
        .iter()
        .map(|r| {
            let params: serde_json::Map<String, serde_json::Value> = sweep.keys.iter().cloned().zip(r.values.iter().map(|v| serde_json::json!(v))).collect();
            let metrics: serde_json::Map<String, serde_json::Value> =
                METRIC_COLUMNS.iter().map(|c| (c.to_string(), serde_json::json!(r.metric(c).filter(|x| x.is_finite())))).collect();
            serde_json::json!({"id": r.id, "status": r.status, "reason": r.reason, "params": params, "metrics": metrics, "wall_time_s": r.wall_time})
        })
        .collect();
    let json = py.import("json")?;
    Ok(json
        .call_method1("loads", (serde_json::Value::Array(rows).to_string(),))?
        .unbind())
}

/// The compiled part of the `quadsim` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(write_linear_model, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add("QuadsimError", m.py().get_type::<QuadsimError>())?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
