//! `quadsim.BatchSimulator`: n vehicles stepped together, one rayon task per vehicle with the
//! GIL released, each with its own scenario drawn from per-key distributions (domain
//! randomisation), reset one by one.

use std::sync::Arc;

use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadsim_core::math::rng::SplitMix64;
use quadsim_core::scenario::{NoRecorder, Prepared, Scenario as CoreScenario, Simulation};
use rayon::prelude::*;

use crate::scenario::{scenario_arg, to_toml};
use crate::simulate::Cell;
use crate::{core_err, io_err, DimensionError, InvalidValueError};

/// A distribution of one scenario key.
#[derive(Clone, Debug)]
enum Draw {
    Uniform(f64, f64),
    Normal(f64, f64),
    Choice(Vec<toml::Value>),
}

impl Draw {
    fn parse(key: &str, spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        let bad = || {
            InvalidValueError::new_err(format!(
                "randomize[{key:?}] must be (\"uniform\", lo, hi), (\"normal\", mean, std) or (\"choice\", [values...])"
            ))
        };
        let kind: String = spec
            .get_item(0)
            .and_then(|k| k.extract())
            .map_err(|_| bad())?;
        match kind.as_str() {
            "uniform" | "normal" => {
                let (_, a, b): (String, f64, f64) = spec.extract().map_err(|_| bad())?;
                if !(a.is_finite() && b.is_finite())
                    || (kind == "uniform" && b < a)
                    || (kind == "normal" && b < 0.0)
                {
                    return Err(bad());
                }
                Ok(if kind == "uniform" {
                    Draw::Uniform(a, b)
                } else {
                    Draw::Normal(a, b)
                })
            }
            "choice" => {
                let values = spec.get_item(1).map_err(|_| bad())?;
                let items: Vec<toml::Value> = values
                    .try_iter()
                    .map_err(|_| bad())?
                    .map(|x| to_toml(&x?, key))
                    .collect::<PyResult<_>>()?;
                if items.is_empty() {
                    return Err(bad());
                }
                Ok(Draw::Choice(items))
            }
            _ => Err(bad()),
        }
    }

    fn sample(&self, rng: &mut SplitMix64) -> toml::Value {
        match self {
            Draw::Uniform(lo, hi) => toml::Value::Float(rng.uniform(*lo, *hi)),
            Draw::Normal(m, s) => {
                // Box-Muller: two uniforms, one deviate (reproducible per draw).
                let (u1, u2) = (1.0 - rng.next_f64(), rng.next_f64());
                toml::Value::Float(
                    m + s * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos(),
                )
            }
            Draw::Choice(v) => {
                v[((rng.next_f64() * v.len() as f64) as usize).min(v.len() - 1)].clone()
            }
        }
    }
}

/// The scenario of vehicle `i` in episode `episode`: the base with every randomised key drawn
/// from a generator seeded by (seed, i, episode) alone, so a vehicle's draws do not depend on
/// the batch size, the thread count or the other vehicles' resets.
fn vehicle_scenario(
    base: &CoreScenario,
    draws: &[(String, Draw)],
    seed: u64,
    i: usize,
    episode: u64,
) -> PyResult<CoreScenario> {
    if draws.is_empty() {
        return Ok(base.clone());
    }
    let mut rng = SplitMix64::new(
        seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ episode.wrapping_mul(0xD1B5_4A32_D192_ED03),
    );
    let mut v = toml::Value::try_from(base).expect("a scenario serialises");
    for (key, d) in draws {
        quadsim_io::scenario_file::set_key(&mut v, key, d.sample(&mut rng));
    }
    quadsim_io::scenario_file::from_value(v, &format!("<vehicle {i}>"), &|_| None).map_err(io_err)
}

/// The flat observation of one vehicle, in [`OBSERVATION`] order.
pub fn observe_into(sim: &Simulation<'_>, out: &mut [f64]) {
    let m = sim.measurement();
    let r = sim.reference();
    let mut k = 0;
    let mut put = |xs: &[f64]| {
        out[k..k + xs.len()].copy_from_slice(xs);
        k += xs.len();
    };
    put(&[sim.time()]);
    put(m.pos.as_slice());
    put(m.vel.as_slice());
    put(m.euler[0].as_slice());
    put(m.euler[1].as_slice());
    put(r.pos[0].as_slice());
    put(r.pos[1].as_slice());
    put(&[r.yaw[0]]);
    put(&m.rotor_speed);
}

/// The Gymnasium tasks' features of one vehicle (12 + R): position error to the reference (m,
/// world), velocity error (m/s), Z-Y-X Euler angles (rad), their rates (rad/s), and the rotor
/// speeds / 1000 (signed, rad/s / 1000).
fn task_features(sim: &Simulation<'_>, out: &mut [f64]) {
    let m = sim.measurement();
    let r = sim.reference();
    let (e_p, e_v) = (m.pos - r.pos[0], m.vel - r.pos[1]);
    out[0..3].copy_from_slice(e_p.as_slice());
    out[3..6].copy_from_slice(e_v.as_slice());
    out[6..9].copy_from_slice(m.euler[0].as_slice());
    out[9..12].copy_from_slice(m.euler[1].as_slice());
    for (o, w) in out[12..].iter_mut().zip(&m.rotor_speed) {
        *o = w / 1000.0;
    }
}

/// `name`, an array-like of shape (n, r), as a float64 array: a float64 array is borrowed as
/// it is (no copy), anything else converted once; a wrong shape is named.
fn matrix_arg<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    name: &str,
    n: usize,
    r: usize,
) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let wrong = |got: String| {
        DimensionError::new_err(format!(
            "{name} must be a 2-D array of shape ({n}, {r}), float64; got {got}"
        ))
    };
    let a = match x.downcast::<numpy::PyArray2<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let kwargs = PyDict::new(py);
            kwargs.set_item("dtype", "float64")?;
            py.import("numpy")?
                .call_method("ascontiguousarray", (x,), Some(&kwargs))
                .map_err(|_| wrong("something that is not numeric".into()))?
                .downcast_into::<numpy::PyArray2<f64>>()
                .map_err(|_| wrong("an array that is not 2-D".into()))?
        }
    };
    let a = a.readonly();
    if a.shape() != [n, r] {
        return Err(wrong(format!(
            "shape ({})",
            a.shape()
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(a)
}

/// The elements of `a` in row-major order: borrowed when contiguous.
fn row_major<'a>(a: &'a PyReadonlyArray2<'_, f64>) -> std::borrow::Cow<'a, [f64]> {
    match a.as_slice() {
        Ok(s) => std::borrow::Cow::Borrowed(s),
        Err(_) => std::borrow::Cow::Owned(a.as_array().iter().copied().collect()),
    }
}

/// What `task_step` returns: features, rewards, terminated, truncated.
type TaskStep<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

/// A batch's (q, v), one row per vehicle.
type StatePair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// Names of the flat observation's entries before the rotor speeds.
pub const OBSERVATION: [&str; 20] = [
    "time",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "roll",
    "pitch",
    "yaw",
    "roll_rate",
    "pitch_rate",
    "yaw_rate",
    "ref_x",
    "ref_y",
    "ref_z",
    "ref_vx",
    "ref_vy",
    "ref_vz",
    "ref_yaw",
];

/// n vehicles stepped together: `step(torques)` with torques (n, R) (N m, signed about +Z) or
/// None for each scenario's own controller; one rayon task per vehicle, the GIL released.
/// `randomize={"vehicle.structure_mass": ("uniform", 0.6, 0.9), ...}` draws every listed key
/// per vehicle and per reset from a generator seeded by (seed, vehicle, episode).
#[pyclass(module = "quadsim._core", name = "BatchSimulator")]
pub struct BatchSimulator {
    base: CoreScenario,
    draws: Vec<(String, Draw)>,
    seed: u64,
    cells: Vec<Cell>,
    episodes: Vec<u64>,
    running: Vec<bool>,
    /// The Gymnasium tasks' autoreset flags: the vehicles whose episode ended at the last
    /// `task_step` and are reset at the next.
    autoreset: Vec<bool>,
    rotors: usize,
    pool: rayon::ThreadPool,
}

fn build(s: &CoreScenario) -> PyResult<Cell> {
    let p = Arc::new(Prepared::new(s).map_err(core_err)?);
    Ok(Cell::new(p, |p| Simulation::new(p)))
}

impl BatchSimulator {
    /// One control period for every running vehicle where `mask` is set, with `torques`
    /// (n × R, row-major) or each scenario's own controller; the GIL released, one rayon task
    /// per vehicle.
    fn advance(&mut self, py: Python<'_>, torques: Option<&[f64]>, mask: &[bool]) -> PyResult<()> {
        let r = self.rotors;
        let (cells, running, pool) = (&mut self.cells, &mut self.running, &self.pool);
        let result: Result<(), String> = py.allow_threads(|| {
            pool.install(|| {
                cells
                    .par_iter_mut()
                    .zip(running.par_iter_mut())
                    .enumerate()
                    .try_for_each(|(i, (c, go))| {
                        if !*go || !mask[i] {
                            return Ok(());
                        }
                        let t = torques.map(|s| &s[i * r..(i + 1) * r]);
                        c.with_dependent_mut(|_, sim| sim.step(t, &mut NoRecorder))
                            .map(|more| *go = more)
                            .map_err(|e| e.to_string())
                    })
            })
        });
        result.map_err(InvalidValueError::new_err)
    }

    /// Restarts the vehicles `which` (valid indices) at t = 0 with their next episode's draws.
    fn reset_vehicles(&mut self, which: &[usize]) -> PyResult<()> {
        for &i in which {
            self.episodes[i] += 1;
            let s = vehicle_scenario(&self.base, &self.draws, self.seed, i, self.episodes[i])?;
            self.cells[i] = build(&s)?;
            self.running[i] = true;
            self.autoreset[i] = false;
        }
        Ok(())
    }

    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let width = OBSERVATION.len() + self.rotors;
        let mut out = vec![0.0; self.cells.len() * width];
        for (c, row) in self.cells.iter().zip(out.chunks_mut(width)) {
            observe_into(c.borrow_dependent(), row);
        }
        out.into_pyarray(py).reshape([self.cells.len(), width])
    }
}

#[pymethods]
impl BatchSimulator {
    /// `n` vehicles of `scenario` (a `Scenario`, a path, TOML text or None), each with its own
    /// draws of the `randomize` keys; `threads` (None: every core) rayon workers.
    #[new]
    #[pyo3(signature = (scenario=None, n=1, *, randomize=None, seed=0, threads=None))]
    fn new(
        scenario: Option<&Bound<'_, PyAny>>,
        n: usize,
        randomize: Option<&Bound<'_, PyDict>>,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(InvalidValueError::new_err(
                "n = 0 is not allowed; a batch needs at least one vehicle",
            ));
        }
        let base = scenario_arg(scenario)?;
        let mut draws = Vec::new();
        if let Some(r) = randomize {
            for (k, spec) in r.iter() {
                let key: String = k.extract()?;
                draws.push((key.clone(), Draw::parse(&key, &spec)?));
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0).min(n))
            .build()
            .map_err(|e| InvalidValueError::new_err(e.to_string()))?;
        let scenarios: Vec<CoreScenario> = (0..n)
            .map(|i| vehicle_scenario(&base, &draws, seed, i, 0))
            .collect::<PyResult<_>>()?;
        let cells = scenarios.iter().map(build).collect::<PyResult<Vec<_>>>()?;
        let rotors = cells[0].borrow_owner().vehicle.layout.rotors.len();
        if cells
            .iter()
            .any(|c| c.borrow_owner().vehicle.layout.rotors.len() != rotors)
        {
            return Err(InvalidValueError::new_err("every vehicle of a batch must have the same rotor count (do not randomise vehicle.rotor_count)"));
        }
        Ok(Self {
            base,
            draws,
            seed,
            episodes: vec![0; n],
            running: vec![true; n],
            autoreset: vec![false; n],
            cells,
            rotors,
            pool,
        })
    }

    /// Number of vehicles.
    fn __len__(&self) -> usize {
        self.cells.len()
    }

    /// Rotors per vehicle (the second dimension of `torques`).
    #[getter]
    fn n_rotors(&self) -> usize {
        self.rotors
    }

    /// Each rotor's spin sense (+1 counter-clockwise seen from above, -1 clockwise): the sign a
    /// torque needs to drive it forward.
    #[getter]
    fn spin_signs(&self) -> Vec<f64> {
        self.cells[0]
            .borrow_owner()
            .vehicle
            .layout
            .rotors
            .iter()
            .map(|r| r.spin_sign)
            .collect()
    }

    /// Each rotor's saturation CM_max (N m): `controller.max_torque` of vehicle 0.
    #[getter]
    fn max_torque(&self) -> f64 {
        self.cells[0].borrow_owner().scenario.controller.max_torque
    }

    /// Names of the observation columns: time, position, velocity, Euler angles and rates, the
    /// reference position, velocity and yaw, then omega1..omegaR.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        OBSERVATION
            .iter()
            .map(|s| s.to_string())
            .chain((1..=self.rotors).map(|i| format!("omega{i}")))
            .collect()
    }

    /// The observations now, (n, 20 + R).
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.observations(py)
    }

    /// Whether each vehicle's run diverged (its status; False while running or completed).
    #[getter]
    fn diverged<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.cells
            .iter()
            .map(|c| {
                matches!(
                    c.borrow_dependent().status(),
                    Some(quadsim_core::scenario::Status::Diverged { .. })
                )
            })
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Whether each vehicle is still running (False once it reached its duration or diverged).
    #[getter]
    fn running<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.running.clone().into_pyarray(py)
    }

    /// One control period for every running vehicle (only those where `mask` is True, if
    /// given); `torques` (n, R) float64, or None for each scenario's own controller. Returns the
    /// observations (n, 20 + R); `running` says which vehicles go on. The GIL is released while
    /// the vehicles step.
    #[pyo3(signature = (torques=None, mask=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        torques: Option<&Bound<'py, PyAny>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.cells.len();
        let mask = mask.unwrap_or_else(|| vec![true; n]);
        if mask.len() != n {
            return Err(DimensionError::new_err(format!(
                "mask has length {}; the batch has {n} vehicles",
                mask.len()
            )));
        }
        let r = self.rotors;
        let given = match torques.filter(|t| !t.is_none()) {
            None => None,
            Some(t) => Some(matrix_arg(py, t, "torques", n, r)?),
        };
        let flat = given.as_ref().map(row_major);
        let slice = flat.as_deref();
        if let Some((i, x)) = slice.and_then(|s| s.iter().enumerate().find(|(_, x)| !x.is_finite()))
        {
            return Err(InvalidValueError::new_err(format!(
                "torques[{}, {}] = {x} is not allowed; torques must be finite",
                i / r,
                i % r
            )));
        }
        self.advance(py, slice, &mask)?;
        self.observations(py)
    }

    /// One step of the Gymnasium tasks (`quadsim.gym`), all in Rust: `actions` (n, R) in
    /// [-1, 1] (clipped) become torques σ (a + 1) / 2 · CM_max; a vehicle whose episode ended at
    /// the last step is reset instead of stepped (autoreset NEXT_STEP: reward 0, not
    /// terminated or truncated). Returns the task features (n, 12 + R), rewards (n,),
    /// terminated (n,) (diverged, or the position error beyond `escape` m) and truncated (n,)
    /// (the duration reached). See `quadsim.gym` for the definitions.
    fn task_step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        escape: f64,
    ) -> PyResult<TaskStep<'py>> {
        let (n, r) = (self.cells.len(), self.rotors);
        let given = matrix_arg(py, actions, "actions", n, r)?;
        let a = row_major(&given);
        if let Some((i, x)) = a.iter().enumerate().find(|(_, x)| x.is_nan()) {
            return Err(InvalidValueError::new_err(format!(
                "actions[{}, {}] = {x} is not allowed; actions must be numbers in [-1, 1]",
                i / r,
                i % r
            )));
        }
        // The vehicles whose episode ended last step start a new one and are not stepped.
        let mask: Vec<bool> = self.autoreset.iter().map(|x| !x).collect();
        let again: Vec<usize> = (0..n).filter(|&i| !mask[i]).collect();
        self.reset_vehicles(&again)?;
        let mut torques = vec![0.0; n * r];
        for (i, c) in self.cells.iter().enumerate() {
            let p = c.borrow_owner();
            let half = 0.5 * p.scenario.controller.max_torque;
            for (k, rotor) in p.vehicle.layout.rotors.iter().enumerate() {
                let x = a[i * r + k].clamp(-1.0, 1.0);
                torques[i * r + k] = rotor.spin_sign * (x + 1.0) * half;
            }
        }
        self.advance(py, Some(&torques), &mask)?;
        let width = 12 + r;
        let mut features = vec![0.0; n * width];
        let mut reward = vec![0.0; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        for i in 0..n {
            let f = &mut features[i * width..(i + 1) * width];
            let sim = self.cells[i].borrow_dependent();
            task_features(sim, f);
            if !mask[i] {
                // The autoreset step: a fresh episode's first observation, nothing else.
                continue;
            }
            let sq = |xs: &[f64]| xs.iter().map(|x| x * x).sum::<f64>();
            reward[i] = -(sq(&f[0..3]) + 0.1 * sq(&f[3..6]) + 0.01 * sq(&f[9..12]));
            let diverged = matches!(
                sim.status(),
                Some(quadsim_core::scenario::Status::Diverged { .. })
            );
            terminated[i] = diverged || sq(&f[0..3]).sqrt() > escape;
            truncated[i] = !self.running[i] && !terminated[i];
            self.autoreset[i] = terminated[i] || truncated[i];
        }
        Ok((
            features.into_pyarray(py).reshape([n, width])?,
            reward.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
        ))
    }

    /// The task features (n, 12 + R) now (see `task_step`).
    fn task_observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, width) = (self.cells.len(), 12 + self.rotors);
        let mut out = vec![0.0; n * width];
        for (c, row) in self.cells.iter().zip(out.chunks_mut(width)) {
            task_features(c.borrow_dependent(), row);
        }
        out.into_pyarray(py).reshape([n, width])
    }

    /// Restarts the vehicles `indices` (all if None) at t = 0, each with new draws of the
    /// randomised keys (its next episode). Returns the observations.
    #[pyo3(signature = (indices=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Option<Vec<usize>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.cells.len();
        let which = indices.unwrap_or_else(|| (0..n).collect());
        if let Some(&i) = which.iter().find(|&&i| i >= n) {
            return Err(InvalidValueError::new_err(format!(
                "reset index {i} is not allowed; the batch has {n} vehicles"
            )));
        }
        self.reset_vehicles(&which)?;
        self.observations(py)
    }

    /// The scenario vehicle `i` runs now (with its draws).
    fn scenario(&self, i: usize) -> PyResult<crate::scenario::Scenario> {
        let c = self.cells.get(i).ok_or_else(|| {
            InvalidValueError::new_err(format!(
                "vehicle {i} is not allowed; the batch has {} vehicles",
                self.cells.len()
            ))
        })?;
        Ok(crate::scenario::Scenario {
            inner: c.borrow_owner().scenario.clone(),
        })
    }

    /// The metrics of vehicle `i` so far.
    fn metrics(&self, py: Python<'_>, i: usize) -> PyResult<PyObject> {
        let c = self.cells.get(i).ok_or_else(|| {
            InvalidValueError::new_err(format!(
                "vehicle {i} is not allowed; the batch has {} vehicles",
                self.cells.len()
            ))
        })?;
        crate::to_py(
            py,
            &serde_json::to_value(c.borrow_dependent().metrics()).expect("metrics serialise"),
        )
    }

    /// The full states (q (n, nq), v (n, nv)), when every vehicle has the same coordinates.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<StatePair<'py>> {
        let (q0, v0) = self.cells[0].borrow_dependent().state();
        let (nq, nv) = (q0.len(), v0.len());
        let mut q = Vec::with_capacity(self.cells.len() * nq);
        let mut v = Vec::with_capacity(self.cells.len() * nv);
        for c in &self.cells {
            let (a, b) = c.borrow_dependent().state();
            if a.len() != nq || b.len() != nv {
                return Err(DimensionError::new_err(
                    "the vehicles have different state sizes",
                ));
            }
            q.extend_from_slice(a.as_slice());
            v.extend_from_slice(b.as_slice());
        }
        let n = self.cells.len();
        Ok((
            q.into_pyarray(py).reshape([n, nq])?,
            v.into_pyarray(py).reshape([n, nv])?,
        ))
    }
}
