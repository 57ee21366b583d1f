//! The motors between the controller's torque commands and the rotors (docs/physics.md §3).
//!
//! - **Ideal** (the default, the paper's): the commanded torque acts on the rotor.
//! - **DC motor with an ESC**: the command passes a first-order lag (the ESC and the current
//!   loop, time constant τ_esc), then the brushed-DC equations limit it. In the rotor's own spin
//!   sense, with ω the rotor speed:
//!
//!   ```text
//!   i = (τ + c_f) / K_t                      current for shaft torque τ (c_f: friction)
//!   V = i R + K_t ω                          winding voltage (K_e = K_t in SI units)
//!   i ∈ [max(−I_max, (−V_s − K_t ω)/R),  min(I_max, (V_s − K_t ω)/R)]
//!   τ_shaft = K_t i − c_f sgn ω
//!   ```
//!
//!   so at full voltage the torque falls along `τ = K_t (V_s − K_t ω) / R − c_f` as the speed
//!   rises, and never exceeds `K_t I_max − c_f`. The lag is applied at the control rate, exactly
//!   for a command held over the period: `τ_k = τ_{k−1} + (1 − e^{−Δt/τ_esc}) (τ_cmd − τ_{k−1})`,
//!   and the torque is held over the period like the command (the ESC updates at the control
//!   rate). The lag state is part of the run, not of the multibody state, so linear models see
//!   the torque input directly.

use serde::{Deserialize, Serialize};

use crate::error::{check_min, Result};

/// How the controller's torque command reaches the rotor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotorModel {
    /// The command is the torque (the paper's).
    #[default]
    Ideal,
    /// A brushed-DC motor behind an ESC with a first-order lag.
    Dc(DcMotor),
}

impl MotorModel {
    pub(crate) fn is_ideal(&self) -> bool {
        *self == MotorModel::Ideal
    }

    /// Checks the values, naming keys under `prefix` (e.g. `vehicle.motor`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let MotorModel::Dc(m) = self else {
            return Ok(());
        };
        let key = |k: &str| format!("{prefix}.{k}");
        check_min(key("torque_constant"), m.torque_constant, 0.0, true)?;
        check_min(key("resistance"), m.resistance, 0.0, true)?;
        check_min(key("supply_voltage"), m.supply_voltage, 0.0, true)?;
        check_min(key("current_limit"), m.current_limit, 0.0, true)?;
        check_min(key("friction"), m.friction, 0.0, false)?;
        check_min(key("esc_time_constant"), m.esc_time_constant, 0.0, false)
    }
}

/// A brushed-DC motor and its ESC, SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcMotor {
    /// Torque constant K_t (N m/A), equal to the back-EMF constant K_e (V s/rad); K_t = 60 /
    /// (2π K_v) for K_v in rpm/V.
    pub torque_constant: f64,
    /// Winding resistance R (Ω).
    pub resistance: f64,
    /// Supply voltage V_s (V).
    pub supply_voltage: f64,
    /// Current limit I_max (A).
    pub current_limit: f64,
    /// Coulomb friction torque c_f (N m), opposing the spin.
    #[serde(default)]
    pub friction: f64,
    /// ESC first-order time constant τ_esc (s); 0 for none.
    #[serde(default)]
    pub esc_time_constant: f64,
}

impl DcMotor {
    /// A motor for the paper's quadrotor (docs/physics.md §3): K_t = 0.02 N m/A (K_v ≈ 477
    /// rpm/V), R = 0.3 Ω, 3S supply 11.1 V, 10 A limit, 2 mN m friction, 20 ms ESC lag. At the
    /// hover (420 rad/s, 0.0561 N m) it draws 2.9 A at 9.3 V: 20 % voltage margin, and
    /// 0.178 N m available there, above CM_max = 0.11 N m.
    pub fn paper_example() -> Self {
        Self {
            torque_constant: 0.02,
            resistance: 0.3,
            supply_voltage: 11.1,
            current_limit: 10.0,
            friction: 0.002,
            esc_time_constant: 0.02,
        }
    }

    /// The shaft torque (N m, in the rotor's own spin sense) it gives for the lagged command
    /// `torque` at rotor speed `omega` (rad/s, own sense), with the current and which limit
    /// holds.
    pub fn limit(&self, torque: f64, omega: f64) -> MotorSample {
        let (kt, r) = (self.torque_constant, self.resistance);
        let friction = self.friction * omega.signum();
        let wanted = (torque + friction) / kt;
        // The upper and lower current bounds, and whether the current limit (true) or the
        // supply voltage (false) sets each.
        let high_v = (self.supply_voltage - kt * omega) / r;
        let low_v = (-self.supply_voltage - kt * omega) / r;
        let high = if self.current_limit <= high_v {
            (self.current_limit, true)
        } else {
            (high_v, false)
        };
        let low = if -self.current_limit >= low_v {
            (-self.current_limit, true)
        } else {
            (low_v, false)
        };
        let (current, cut) = if wanted > high.0 {
            (high.0, Some(high.1))
        } else if wanted < low.0 {
            (low.0, Some(low.1))
        } else {
            (wanted, None)
        };
        MotorSample {
            torque: kt * current - friction,
            current,
            at_current_limit: cut == Some(true),
            at_voltage_limit: cut == Some(false),
        }
    }
}

/// One motor update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorSample {
    /// Shaft torque (N m, the rotor's own spin sense).
    pub torque: f64,
    /// Winding current (A).
    pub current: f64,
    /// Whether the current limit cut the command.
    pub at_current_limit: bool,
    /// Whether the supply voltage cut the command.
    pub at_voltage_limit: bool,
}

/// The motors of one run: each rotor's ESC state, and the running motor metrics.
#[derive(Clone, Debug)]
pub struct Motors {
    motor: DcMotor,
    /// The lag factor 1 − e^{−Δt/τ_esc} for the control period.
    lag: f64,
    /// Each rotor's lagged command (N m, signed about +Z).
    esc: Vec<f64>,
    /// Each motor's current over the last control period (A, signed as its torque).
    pub current: Vec<f64>,
    /// Largest |current| (A), and the time at the current and the voltage limit (s), per rotor.
    pub max_current: Vec<f64>,
    /// Time at the current limit (s), per rotor.
    pub current_limit_time: Vec<f64>,
    /// Time at the voltage limit (s), per rotor.
    pub voltage_limit_time: Vec<f64>,
}

impl Motors {
    /// The motors of a run at control period `dt` (s), their ESCs settled on `torques`.
    pub fn new(motor: DcMotor, dt: f64, torques: &[f64]) -> Self {
        let n = torques.len();
        let lag = if motor.esc_time_constant > 0.0 {
            1.0 - (-dt / motor.esc_time_constant).exp()
        } else {
            1.0
        };
        Self {
            motor,
            lag,
            esc: torques.to_vec(),
            current: vec![0.0; n],
            max_current: vec![0.0; n],
            current_limit_time: vec![0.0; n],
            voltage_limit_time: vec![0.0; n],
        }
    }

    /// One control period: the commands `torques` (signed about +Z) are replaced in place by the
    /// shaft torques the motors give at rotor speeds `omega` (signed about +Z) for spin senses
    /// `sigma`; `dt` (s) is counted towards the limit times.
    pub fn apply(&mut self, torques: &mut [f64], omega: &[f64], sigma: &[f64], dt: f64) {
        for i in 0..torques.len() {
            self.esc[i] += self.lag * (torques[i] - self.esc[i]);
            let s = self
                .motor
                .limit(sigma[i] * self.esc[i], sigma[i] * omega[i]);
            torques[i] = sigma[i] * s.torque;
            self.current[i] = s.current;
            self.max_current[i] = self.max_current[i].max(s.current.abs());
            if s.at_current_limit {
                self.current_limit_time[i] += dt;
            }
            if s.at_voltage_limit {
                self.voltage_limit_time[i] += dt;
            }
        }
    }
}
