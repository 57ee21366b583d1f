//! `quadsim.simulate` (a whole run, as NumPy arrays) and `quadsim.Simulator` (a run stepped
//! from Python, by its own controller or by the caller's torques).

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadsim_core::scenario::{NoRecorder, Prepared, Simulation};
use quadsim_io::arrays::ArrayRecorder;

use crate::scenario::scenario_arg;
use crate::{core_err, io_err, no_panic, to_py, vector};

fn prepare(scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Prepared> {
    let s = scenario_arg(scenario)?;
    Prepared::new(&s).map_err(core_err)
}

fn metrics_dict(py: Python<'_>, m: &quadsim_core::scenario::Metrics) -> PyResult<PyObject> {
    to_py(py, &serde_json::to_value(m).expect("metrics serialise"))
}

/// The arrays of `rec` as a dict of NumPy arrays: (N,) or (N, width).
fn arrays(py: Python<'_>, rec: ArrayRecorder) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let n = rec.len();
    for (name, s) in rec.series {
        let a = s.values.into_pyarray(py);
        let a = match s.width {
            None => a.into_any(),
            Some(w) => a.reshape([n, w])?.into_any(),
        };
        d.set_item(name, a)?;
    }
    Ok(d)
}

/// Runs a scenario (a `Scenario`, a path, TOML text, or None for the default) and returns a dict:
/// `arrays` (NumPy arrays at the log rate, see the docs for names, shapes and units),
/// `metrics` (dict), `wall_time_s`, `dt_s` and `step` (the integrator's step and how it was
/// chosen: `simulation.dt`, or the stable one taken when that is unset), and `files` when `out` is given (then NAME.mcap, NAME.csv and
/// NAME.metrics.json are written there, the same files as `quadsim run`). The GIL is released
/// while it runs.
#[pyfunction]
#[pyo3(signature = (scenario=None, out=None))]
pub fn simulate(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    out: Option<std::path::PathBuf>,
) -> PyResult<PyObject> {
    let prepared = prepare(scenario)?;
    let mut rec = ArrayRecorder::default();
    let (metrics, wall, files) = py.allow_threads(|| {
        no_panic(|| match &out {
            Some(dir) => {
                let w = quadsim_io::run_files::run_to_dir(
                    &prepared,
                    "<python>",
                    dir,
                    &mut |_| {},
                    &mut rec,
                )
                .map_err(io_err)?;
                Ok((w.metrics, w.wall_time, w.files))
            }
            None => {
                let started = std::time::Instant::now();
                let m = prepared.run(&mut rec, &mut |_| {});
                Ok((m, started.elapsed().as_secs_f64(), Vec::new()))
            }
        })
    })?;
    let result = PyDict::new(py);
    result.set_item("arrays", arrays(py, rec)?)?;
    result.set_item("metrics", metrics_dict(py, &metrics)?)?;
    result.set_item("wall_time_s", wall)?;
    let step = prepared.step();
    result.set_item("dt_s", step.dt)?;
    result.set_item(
        "step",
        step.describe(prepared.scenario.simulation.integrator),
    )?;
    result.set_item(
        "files",
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>(),
    )?;
    Ok(result.into_any().unbind())
}

self_cell::self_cell!(
    /// A prepared scenario and the run that borrows it, owned together.
    pub struct Cell {
        owner: Arc<Prepared>,
        #[covariant]
        dependent: Simulation,
    }
);

/// A run stepped from Python, one control period per `step`: with `torques` (one per rotor,
/// N m signed about +Z, held over the period) for your own controller, or without for the
/// scenario's own (the PVA controller). `observation()` gives what the vehicle does now.
#[pyclass(module = "quadsim._core", name = "Simulator", unsendable)]
pub struct Simulator {
    pub(crate) cell: Cell,
    recorder: Option<ArrayRecorder>,
}

#[pymethods]
impl Simulator {
    /// A simulator of `scenario` (a `Scenario`, a path, TOML text, or None), at t = 0. With
    /// `record=True` it keeps the arrays of `simulate` (read them with `arrays()`).
    #[new]
    #[pyo3(signature = (scenario=None, record=false))]
    fn new(scenario: Option<&Bound<'_, PyAny>>, record: bool) -> PyResult<Self> {
        let prepared = Arc::new(prepare(scenario)?);
        Ok(Self {
            cell: Cell::new(prepared, |p| Simulation::new(p)),
            recorder: record.then(ArrayRecorder::default),
        })
    }

    /// Back to the start. `seed` sets the sensor-noise seed (`controller.noise.seed`); `state`
    /// a start state, as a dict of `[initial]`'s `state` fields (`{"position": [...], "q": [...],
    /// "time": 2.0, ...}`). Without either the run restarts exactly as before (it is
    /// deterministic).
    #[pyo3(signature = (seed=None, state=None))]
    fn reset(&mut self, seed: Option<u64>, state: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let mut prepared = self.cell.borrow_owner().clone();
        if seed.is_some() || state.is_some() {
            let mut s = prepared.scenario.clone();
            if let Some(seed) = seed {
                s.controller.noise.seed = seed;
            }
            if let Some(d) = state {
                let mut v = crate::scenario::to_toml(d.as_any(), "state")?;
                if let toml::Value::Table(t) = &mut v {
                    t.insert("type".into(), toml::Value::String("state".into()));
                }
                s.initial = v.try_into().map_err(|e: toml::de::Error| {
                    crate::ScenarioError::new_err(format!("state: {}", e.message()))
                })?;
            }
            prepared = Arc::new(Prepared::new(&s).map_err(core_err)?);
        }
        self.cell = Cell::new(prepared, |p| Simulation::new(p));
        if self.recorder.is_some() {
            self.recorder = Some(ArrayRecorder::default());
        }
        Ok(())
    }

    /// One control period. Returns whether the run goes on (False once it reached its duration
    /// or diverged; see `status`).
    #[pyo3(signature = (torques=None))]
    fn step(&mut self, torques: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
        let n = self.cell.borrow_owner().vehicle.layout.rotors.len();
        let t = match torques.filter(|t| !t.is_none()) {
            Some(t) => Some(vector("torques", Some(t), n)?),
            None => None,
        };
        let rec = &mut self.recorder;
        self.cell.with_dependent_mut(|_, sim| {
            let mut none = NoRecorder;
            let r: &mut dyn quadsim_core::scenario::Recorder = match rec {
                Some(r) => r,
                None => &mut none,
            };
            sim.step(t.as_ref().map(|t| t.as_slice()), r)
                .map_err(core_err)
        })
    }

    /// Time of the current control instant (s).
    #[getter]
    fn time(&self) -> f64 {
        self.cell.borrow_dependent().time()
    }

    /// The full state (q, v) now, as NumPy arrays (copies).
    #[getter]
    fn state<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (q, v) = self.cell.borrow_dependent().state();
        (
            q.as_slice().to_vec().into_pyarray(py),
            v.as_slice().to_vec().into_pyarray(py),
        )
    }

    /// The Pitt-Peters inflow now (a copy), one row per rotor: the mean induced velocity ν₀ and
    /// its gradients ν_x, ν_y across the disc (m/s; structure axes, v_i = ν₀ + ν_x x/R +
    /// ν_y y/R). Shape (rotors, 3); (0, 3) for the other inflow models, which have no states.
    #[getter]
    fn inflow_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let z = self.cell.borrow_dependent().aux_state();
        let rows = z.len() / 3;
        z.as_slice().to_vec().into_pyarray(py).reshape([rows, 3])
    }

    /// None while running; then "completed" or "diverged at t = ... s: reason".
    #[getter]
    fn status(&self) -> Option<String> {
        self.cell.borrow_dependent().status().map(|s| match s {
            quadsim_core::scenario::Status::Completed => "completed".to_string(),
            quadsim_core::scenario::Status::Diverged { time, reason } => {
                format!("diverged at t = {time} s: {reason}")
            }
        })
    }

    /// What the vehicle does now (before sensor noise), and the reference: position, velocity,
    /// acceleration (world, (3,)), euler, euler_rates, euler_accelerations (Z-Y-X, (3,)),
    /// rotor_speed ((R,), signed about +Z), reference_position (5, 3) (position and its first four
    /// derivatives), reference_yaw (5,), and the last step's torque (R,).
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.cell.borrow_dependent();
        let m = sim.measurement();
        let r = sim.reference();
        let d = PyDict::new(py);
        let v3 = |v: &nalgebra::Vector3<f64>| vec![v.x, v.y, v.z].into_pyarray(py);
        d.set_item("time", sim.time())?;
        d.set_item("position", v3(&m.pos))?;
        d.set_item("velocity", v3(&m.vel))?;
        d.set_item("acceleration", v3(&m.acc))?;
        d.set_item("euler", v3(&m.euler[0]))?;
        d.set_item("euler_rates", v3(&m.euler[1]))?;
        d.set_item("euler_accelerations", v3(&m.euler[2]))?;
        d.set_item("rotor_speed", m.rotor_speed.clone().into_pyarray(py))?;
        let rp: Vec<f64> = r.pos.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        d.set_item("reference_position", rp.into_pyarray(py).reshape([5, 3])?)?;
        d.set_item("reference_yaw", r.yaw.to_vec().into_pyarray(py))?;
        d.set_item("torque", sim.torques().total.clone().into_pyarray(py))?;
        Ok(d)
    }

    /// The metrics so far, as `simulate` gives them.
    fn metrics(&self, py: Python<'_>) -> PyResult<PyObject> {
        metrics_dict(py, &self.cell.borrow_dependent().metrics())
    }

    /// The recorded arrays (with `record=True`), as `simulate`'s `arrays`.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.recorder {
            Some(r) => arrays(
                py,
                ArrayRecorder {
                    series: r.series.clone(),
                },
            ),
            None => Err(crate::QuadsimError::new_err(
                "this Simulator records nothing; create it with record=True",
            )),
        }
    }

    /// Number of rotors (the length of `torques`).
    #[getter]
    fn n_rotors(&self) -> usize {
        self.cell.borrow_owner().vehicle.layout.rotors.len()
    }
}
