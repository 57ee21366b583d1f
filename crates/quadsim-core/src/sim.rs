//! Running the bare engine: no aerodynamics, no controller, constant joint torques and inputs.
//!
//! This is the entry point for comparisons with other engines (Pinocchio, MuJoCo, Drake): give
//! the same tree, initial state and torques to both and compare trajectories.

use nalgebra::DVector;

use crate::aero::{AeroOutput, Aerodynamics};
use crate::data::Data;
use crate::dynamics::{aba, forward_kinematics};
use crate::error::{Error, Result};
use crate::forces::apply_force_elements;
use crate::integrate::{Dynamics, IntegrationError, Integrator, IntegratorConfig};
use crate::model::{JointType, Model};

/// A vehicle's equations of motion for the integrators: the tree, its force elements and
/// springs, optionally the aerodynamics, under generalised forces `tau` and force-element
/// `inputs` that the caller holds (constant for a passive run; a controller's zero-order hold
/// otherwise).
pub struct System<'a> {
    model: &'a Model,
    aero: Option<&'a Aerodynamics>,
    /// Scratch, holding the kinematics and loads of the last evaluated stage.
    pub data: Data,
    /// Aerodynamic results of the last evaluated stage.
    pub aero_out: AeroOutput,
    /// Generalised forces (length nv).
    pub tau: DVector<f64>,
    /// Force-element inputs (length of [`Model::inputs`]).
    pub inputs: Vec<f64>,
}

impl<'a> System<'a> {
    /// The bare tree with joint torques `tau` (length nv) and inputs (length of
    /// [`Model::inputs`]); no aerodynamics.
    pub fn passive(model: &'a Model, tau: DVector<f64>, inputs: Vec<f64>) -> Result<Self> {
        Self::new(model, None, tau, inputs)
    }

    /// The tree with aerodynamic loads.
    pub fn with_aero(
        model: &'a Model,
        aero: &'a Aerodynamics,
        tau: DVector<f64>,
        inputs: Vec<f64>,
    ) -> Result<Self> {
        Self::new(model, Some(aero), tau, inputs)
    }

    fn new(
        model: &'a Model,
        aero: Option<&'a Aerodynamics>,
        tau: DVector<f64>,
        inputs: Vec<f64>,
    ) -> Result<Self> {
        check_len("tau", tau.len(), model.nv)?;
        check_len("inputs", inputs.len(), model.inputs.len())?;
        for (i, x) in tau.iter().chain(inputs.iter()).enumerate() {
            if !x.is_finite() {
                return Err(Error::OutOfRange {
                    key: format!("tau/inputs[{i}]"),
                    value: *x,
                    allowed: "joint torques and inputs must be finite".into(),
                });
            }
        }
        Ok(Self {
            model,
            aero,
            data: Data::new(model),
            aero_out: aero.map(|a| a.output()).unwrap_or_default(),
            tau,
            inputs,
        })
    }

    /// Evaluates the accelerations at `(q, v)` into [`Data::qdd`] (and every body's kinematics
    /// and loads into `data`, `aero_out`).
    pub fn evaluate(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        forward_kinematics(self.model, &mut self.data, q, v);
        apply_force_elements(self.model, &mut self.data, q, v, &self.tau, &self.inputs);
        if let Some(aero) = self.aero {
            aero.apply(&mut self.data, v, &mut self.aero_out);
        }
        aba(self.model, &mut self.data);
    }
}

impl Dynamics for System<'_> {
    fn acceleration(
        &mut self,
        _t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) {
        self.evaluate(q, v);
        qdd.copy_from(&self.data.qdd);
    }
}

/// A sampled trajectory.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Configurations.
    pub q: Vec<DVector<f64>>,
    /// Velocities.
    pub v: Vec<DVector<f64>>,
}

/// Checks that `(q, v)` is a valid state of `model`: right lengths, finite, unit quaternions.
pub fn check_state(model: &Model, q: &DVector<f64>, v: &DVector<f64>) -> Result<()> {
    check_len("q", q.len(), model.nq)?;
    check_len("v", v.len(), model.nv)?;
    for (i, x) in q.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::OutOfRange {
                key: format!("q[{i}]"),
                value: *x,
                allowed: "it must be finite".into(),
            });
        }
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::OutOfRange {
                key: format!("v[{i}]"),
                value: *x,
                allowed: "it must be finite".into(),
            });
        }
    }
    for b in &model.bodies {
        if b.joint == JointType::Free {
            let n = q.rows(b.idx_q + 3, 4).norm();
            if (n - 1.0).abs() > 1e-6 {
                return Err(Error::OutOfRange {
                    key: format!(
                        "q[{}..{}] (quaternion of joint '{}')",
                        b.idx_q + 3,
                        b.idx_q + 7,
                        b.joint_name
                    ),
                    value: n,
                    allowed: "the attitude quaternion must have norm 1 (within 1e-6)".into(),
                });
            }
        }
    }
    Ok(())
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what,
            got,
            expected,
        })
    }
}

/// Why a passive run failed.
#[derive(Debug, thiserror::Error)]
pub enum PassiveRunError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] Error),
    /// The integration diverged; the trajectory up to the failure is kept.
    #[error("{error}")]
    Diverged {
        /// What went wrong.
        error: IntegrationError,
        /// Samples recorded before the failure.
        partial: Trajectory,
    },
}

/// A passive run: initial state, constant forcing, integrator and sampling.
#[derive(Clone, Debug)]
pub struct PassiveRun {
    /// Initial configuration (length nq).
    pub q0: DVector<f64>,
    /// Initial velocity (length nv).
    pub v0: DVector<f64>,
    /// Constant generalised forces (length nv).
    pub tau: DVector<f64>,
    /// Constant force-element inputs (length of [`Model::inputs`]).
    pub inputs: Vec<f64>,
    /// Integrator.
    pub integrator: IntegratorConfig,
    /// Simulated time (s).
    pub duration: f64,
    /// Sampling interval (s); the first sample is the initial state and the last is at
    /// `duration`.
    pub sample_dt: f64,
}

impl PassiveRun {
    /// The model at rest in its neutral configuration, unforced, with RK4 at `dt`.
    pub fn at_rest(model: &Model, dt: f64, duration: f64) -> Self {
        Self {
            q0: model.neutral_configuration(),
            v0: DVector::zeros(model.nv),
            tau: DVector::zeros(model.nv),
            inputs: vec![0.0; model.inputs.len()],
            integrator: IntegratorConfig::Rk4 { dt },
            duration,
            sample_dt: duration.max(dt),
        }
    }

    /// Integrates the run.
    pub fn simulate(self, model: &Model) -> std::result::Result<Trajectory, PassiveRunError> {
        check_state(model, &self.q0, &self.v0)?;
        crate::error::check_min("duration", self.duration, 0.0, false)?;
        crate::error::check_min("sample_dt", self.sample_dt, 0.0, true)?;
        let mut system = System::passive(model, self.tau, self.inputs)?;
        let mut stepper = Integrator::new(model, self.integrator);
        let (mut q, mut v) = (self.q0, self.v0);
        let mut out = Trajectory::default();
        let n = (self.duration / self.sample_dt - 1e-9).ceil().max(0.0) as usize;
        let mut t = 0.0;
        out.t.push(t);
        out.q.push(q.clone());
        out.v.push(v.clone());
        for k in 1..=n {
            let t_end = (k as f64 * self.sample_dt).min(self.duration);
            match stepper.advance_to(model, &mut system, t, &mut q, &mut v, t_end) {
                Ok(t1) => t = t1,
                Err(error) => {
                    return Err(PassiveRunError::Diverged {
                        error,
                        partial: out,
                    })
                }
            }
            out.t.push(t);
            out.q.push(q.clone());
            out.v.push(v.clone());
        }
        Ok(out)
    }
}
