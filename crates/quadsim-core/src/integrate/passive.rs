//! Running the bare engine: no external loads, no controller, constant joint torques and
//! inputs.
//!
//! This is the entry point for comparisons with other engines (Pinocchio, MuJoCo, Drake): give
//! the same tree, initial state and torques to both and compare trajectories.

use nalgebra::DVector;

use crate::error::Error;
use crate::integrate::{IntegrationError, Integrator, IntegratorConfig};
use crate::multibody::model::Model;
use crate::multibody::system::{check_state, System};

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
