//! `quadsim.Pva`: the scenario's PVA controller as an object of its own, to call from a Python
//! control loop around `quadsim.Simulator`.
//!
//! It owns the same [`PvaLoop`] a built-in run owns (filters, noise generator, acceleration
//! history, the rigid-simple twin of the adaptive rule and the counter-drag model), built from
//! its own scenario, so `sim.step(pva(sim))` once per period is the built-in run exactly, and
//! a controller of the paper's design can fly a different vehicle state of the same layout.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadsim_core::control::TorqueBreakdown;
use quadsim_core::multibody::system::Loads;
use quadsim_core::scenario::{Prepared, PvaLoop};

use crate::scenario::scenario_arg;
use crate::simulate::Simulator;
use crate::{core_err, DimensionError, InvalidValueError};

self_cell::self_cell!(
    /// A prepared scenario and the PVA loop that borrows it, owned together.
    struct LoopCell {
        owner: Arc<Prepared>,
        #[covariant]
        dependent: PvaLoop,
    }
);

fn new_loop(p: Arc<Prepared>) -> PyResult<LoopCell> {
    LoopCell::try_new(p, |p| {
        PvaLoop::new(p).ok_or_else(|| {
            InvalidValueError::new_err(
                "controller.kind = \"none\": this scenario has no PVA controller; quadsim.Pva needs controller.kind = \"pva\"",
            )
        })
    })
}

/// The PVA controller of `scenario` (a `Scenario`, a path, TOML text or None): `pva(sim)` gives
/// the torques (R,) it sets at `sim`'s current instant and advances its own state (noise,
/// filters, the adaptive rule). `breakdown` holds the last update by loop.
#[pyclass(module = "quadsim._core", name = "Pva", unsendable)]
pub struct Pva {
    cell: LoopCell,
    torques: TorqueBreakdown,
}

#[pymethods]
impl Pva {
    #[new]
    #[pyo3(signature = (scenario=None))]
    fn new(scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let p = Arc::new(Prepared::new(&s).map_err(core_err)?);
        let rotors = p.vehicle.layout.rotors.len();
        Ok(Self {
            cell: new_loop(p)?,
            torques: TorqueBreakdown::zeros(rotors),
        })
    }

    /// The torques (R,) for the instant `simulator` is at: from its true state, measurement
    /// and reference and the torques it held over the last period. The simulator must have the
    /// same coordinates and rotors as this controller's scenario.
    fn __call__<'py>(
        &mut self,
        py: Python<'py>,
        simulator: PyRef<'_, Simulator>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let sim = simulator.cell.borrow_dependent();
        let (q, v) = sim.state();
        let own = self.cell.borrow_owner();
        let (model, rotors) = (&own.vehicle.model, own.vehicle.layout.rotors.len());
        let theirs = simulator.cell.borrow_owner();
        if (q.len(), v.len(), theirs.vehicle.layout.rotors.len()) != (model.nq, model.nv, rotors) {
            return Err(DimensionError::new_err(format!(
                "simulator has nq = {}, nv = {} and {} rotors; this Pva's scenario has nq = {}, nv = {} and {rotors} rotors (build both from scenarios with the same vehicle layout)",
                q.len(),
                v.len(),
                theirs.vehicle.layout.rotors.len(),
                model.nq,
                model.nv
            )));
        }
        let z = sim.aux_state();
        let own = self.cell.borrow_owner().aero.aux_len();
        if z.len() != own {
            return Err(DimensionError::new_err(format!(
                "simulator has {} inflow states and this Pva's scenario {own} (aero.inflow = \"pitt_peters\" carries three per rotor; build both with the same aero.inflow)",
                z.len()
            )));
        }
        let out = &mut self.torques;
        self.cell.with_dependent_mut(|_, c| {
            c.update(
                sim.time(),
                q,
                v,
                z,
                sim.measurement(),
                sim.reference(),
                &sim.torques().total,
                None,
                out,
            )
        });
        Ok(self.torques.total.clone().into_pyarray(py))
    }

    /// Back to the controller's first update (its noise generator restarts from the seed).
    fn reset(&mut self) -> PyResult<()> {
        let p = self.cell.borrow_owner().clone();
        self.cell = new_loop(p)?;
        Ok(())
    }

    /// The last update by loop: height, roll, pitch, yaw, counter_drag and total (R,) (N m,
    /// before saturation except total), attitude_ref (roll, pitch) (rad),
    /// feedback_acceleration (3,) (rad/s², after filtering or correction) and adaptive_weight.
    #[getter]
    fn breakdown<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.torques;
        let d = PyDict::new(py);
        for (name, x) in [
            ("height", &t.height),
            ("roll", &t.roll),
            ("pitch", &t.pitch),
            ("yaw", &t.yaw),
            ("counter_drag", &t.counter_drag),
            ("total", &t.total),
        ] {
            d.set_item(name, x.clone().into_pyarray(py))?;
        }
        d.set_item("attitude_ref", t.attitude_ref.to_vec().into_pyarray(py))?;
        d.set_item(
            "feedback_acceleration",
            t.feedback_acceleration.to_vec().into_pyarray(py),
        )?;
        d.set_item("adaptive_weight", t.adaptive_weight)?;
        Ok(d)
    }
}
