//! The `[simulation]` section: integrator, step, duration, logging and the metrics' settings.

use serde::{Deserialize, Serialize};

use crate::error::{check_min, Error, Result};
use crate::integrate::IntegratorConfig;

/// The longest run, in control periods (`duration × controller.rate_hz`): 1e7 is 2.8 h of flight
/// at the default 1 kHz, and 320 MB of torque history for a quadrotor.
pub const MAX_CONTROL_PERIODS: f64 = 1e7;

/// Integrator choice of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Fixed-step RK4 at `dt`.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with `rtol`, `atol`, at most `dt`.
    Dopri5,
    /// Fixed-step ROS2 at `dt`, implicit in the flap hinges' springs and dampers: stable at
    /// steps where RK4 is not (see [`crate::integrate::rosenbrock`]).
    Ros2,
}

/// The `[simulation]` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationParams {
    /// Integrator. Default ROS2: the fastest that meets the accuracy bounds of
    /// `docs/performance.md` (position ≤ 1 mm, flap angle ≤ 1e-3 rad, torque-oscillation metric
    /// within 2 % of an RK4 dt = 1e-5 s reference) on the 1 m X and helix cases.
    pub integrator: IntegratorKind,
    /// Step (RK4, ROS2) or largest step (DOPRI5) (s), at most the control period (steps land on
    /// the control instants). Unset: chosen by [`super::step`] from the control period and the
    /// blades' flap dynamics, one control period wherever that is stable (the paper's vehicle
    /// with ROS2: 1e-3 s at 1 kHz, where the helix's oscillation metric is 0.8 % off and its
    /// position 7e-5 m, the 1 m X case's 0.9 % and 2e-5 m), and otherwise the largest whole
    /// fraction of it that is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// DOPRI5 relative tolerance.
    pub rtol: f64,
    /// DOPRI5 absolute tolerance.
    pub atol: f64,
    /// Simulated time (s), exactly: when it is not a whole number of control periods the last
    /// interval is shortened. At least one control period, at most [`MAX_CONTROL_PERIODS`].
    pub duration: f64,
    /// Logging rate (Hz), at most the control rate; samples are taken at every
    /// round(rate_hz / log_rate_hz)-th control instant.
    pub log_rate_hz: f64,
    /// A run whose position error exceeds this is declared diverged (m).
    pub divergence_limit: f64,
    /// Settling band on the position error (m).
    pub settle_band: f64,
    /// Control-torque oscillation is the RMS above this frequency (Hz); default (None): half the
    /// hover rotor frequency, Ω0 / (4π).
    pub oscillation_cutoff_hz: Option<f64>,
}

impl Default for SimulationParams {
    fn default() -> Self {
        Self {
            integrator: IntegratorKind::Ros2,
            dt: None,
            rtol: 1e-7,
            atol: 1e-9,
            duration: 8.0,
            log_rate_hz: 100.0,
            divergence_limit: 100.0,
            settle_band: 0.02,
            oscillation_cutoff_hz: None,
        }
    }
}

impl SimulationParams {
    /// Checks the values, naming keys under `prefix`.
    pub fn validate(&self, prefix: &str, control_rate_hz: f64) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        if let Some(dt) = self.dt {
            check_min(key("dt"), dt, 0.0, true)?;
            if dt > 1.0 / control_rate_hz + 1e-15 {
                return Err(Error::OutOfRange {
                    key: key("dt"),
                    value: dt,
                    allowed: format!(
                        "it must not exceed the control period 1/controller.rate_hz = {} s (leave it unset to take the control period, or a stable fraction of it)",
                        1.0 / control_rate_hz
                    ),
                });
            }
        }
        check_min(key("rtol"), self.rtol, 0.0, true)?;
        check_min(key("atol"), self.atol, 0.0, true)?;
        check_min(key("duration"), self.duration, 0.0, true)?;
        let periods = self.duration * control_rate_hz;
        if !(1.0 - 1e-9..=MAX_CONTROL_PERIODS).contains(&periods) {
            return Err(Error::OutOfRange {
                key: key("duration"),
                value: self.duration,
                allowed: format!(
                    "it must span from one control period 1/controller.rate_hz = {} s up to {MAX_CONTROL_PERIODS:e} periods ({} s at this rate): the torque-oscillation metric keeps the whole control-torque history in memory",
                    1.0 / control_rate_hz,
                    MAX_CONTROL_PERIODS / control_rate_hz
                ),
            });
        }
        check_min(key("log_rate_hz"), self.log_rate_hz, 0.0, true)?;
        if self.log_rate_hz > control_rate_hz {
            return Err(Error::OutOfRange {
                key: key("log_rate_hz"),
                value: self.log_rate_hz,
                allowed: format!(
                    "it must not exceed controller.rate_hz = {control_rate_hz} Hz: samples are logged at control instants"
                ),
            });
        }
        check_min(key("divergence_limit"), self.divergence_limit, 0.0, true)?;
        check_min(key("settle_band"), self.settle_band, 0.0, true)?;
        if let Some(f) = self.oscillation_cutoff_hz {
            check_min(key("oscillation_cutoff_hz"), f, 0.0, true)?;
        }
        Ok(())
    }
}

impl SimulationParams {
    /// The integrator these settings ask for, at the step `dt` (s): [`Self::dt`], or the one
    /// [`super::step`] chose when it is unset.
    pub fn integrator_config(&self, dt: f64) -> IntegratorConfig {
        match self.integrator {
            IntegratorKind::Rk4 => IntegratorConfig::Rk4 { dt },
            IntegratorKind::Ros2 => IntegratorConfig::Ros2 { dt },
            IntegratorKind::Dopri5 => IntegratorConfig::Dopri5 {
                rtol: self.rtol,
                atol: self.atol,
                dt_max: dt,
                dt_min: 1e-12,
            },
        }
    }
}
