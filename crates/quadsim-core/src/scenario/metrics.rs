//! The metrics of one run, accumulated as it goes: tracking, torques per rotor, saturation,
//! torque oscillation above a frequency, blade deflection, stall.

use nalgebra::DVector;
use rustfft::{num_complex::Complex, FftPlanner};
use serde::{Deserialize, Serialize};

use crate::control::reference::RefSample;
use crate::control::{Measurement, TorqueBreakdown};
use crate::integrate::IntegratorStats;
use crate::multibody::data::Data;
use crate::rotorcraft::aero::AeroOutput;
use crate::rotorcraft::layout::VehicleLayout;

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Status {
    /// Ran to the end.
    Completed,
    /// Stopped early.
    Diverged {
        /// When (s).
        time: f64,
        /// Why.
        reason: String,
    },
}

/// Metrics of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// How the run ended.
    pub status: Status,
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// RMS tracking error per axis x, y, z (m).
    pub rms_error: [f64; 3],
    /// Largest |error| per axis (m).
    pub max_error: [f64; 3],
    /// Error at the end per axis (m).
    pub final_error: [f64; 3],
    /// RMS yaw error (rad).
    pub rms_yaw_error: f64,
    /// Time after which the position error norm stays within the settling band (s), if it does.
    pub settling_time: Option<f64>,
    /// Largest |CM_i| per rotor (N m).
    pub max_torque: Vec<f64>,
    /// Time each rotor's torque spent at ±CM_max (s).
    pub saturation_time: Vec<f64>,
    /// RMS of each CM_i above the oscillation cut-off (N m).
    pub torque_oscillation_rms: Vec<f64>,
    /// The cut-off used (Hz).
    pub oscillation_cutoff_hz: f64,
    /// Largest blade tip deflection from the rotor plane, over blades and time (m).
    pub max_tip_deflection: f64,
    /// Largest |flap angle| (rad).
    pub max_flap_angle: f64,
    /// Fraction of blade section evaluations beyond stall.
    pub stall_fraction: f64,
    /// Largest |θ̈| of the structure, measured (rad/s²).
    pub max_pitch_acceleration: f64,
    /// Integrator steps and dynamics evaluations.
    pub steps: u64,
    /// Dynamics evaluations.
    pub evaluations: u64,
    /// The DC motors' current and limits (absent with ideal motors).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorMetrics>,
}

/// What the DC motors did over a run, per rotor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorMetrics {
    /// Largest |winding current| (A).
    pub max_current: Vec<f64>,
    /// Time the current limit cut the command (s).
    pub current_limit_time: Vec<f64>,
    /// Time the supply voltage cut the command (s).
    pub voltage_limit_time: Vec<f64>,
}

/// RMS of the part of `x` (sampled at `rate` Hz) above `cutoff` Hz, by Parseval on its FFT.
pub(crate) fn rms_above(x: &[f64], rate: f64, cutoff: f64) -> f64 {
    let n = x.len();
    if n < 4 {
        return 0.0;
    }
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let mut power = 0.0;
    for (k, c) in buf.iter().enumerate() {
        let f = (k.min(n - k)) as f64 * rate / n as f64;
        if f > cutoff {
            power += c.norm_sqr();
        }
    }
    (power / (n as f64 * n as f64)).sqrt()
}

/// Running sums for the metrics, sized for the vehicle at the start so that adding a sample
/// does not allocate.
#[derive(Clone, Default)]
pub(crate) struct Accumulator {
    n: usize,
    sq: [f64; 3],
    max: [f64; 3],
    last: [f64; 3],
    yaw_sq: f64,
    band: f64,
    /// Time of the last sample whose error norm was outside the band.
    last_outside: Option<f64>,
    inside_now: bool,
    max_torque: Vec<f64>,
    saturation: Vec<f64>,
    max_tip: f64,
    max_flap: f64,
    stalled: usize,
    points: usize,
    max_pitch_acc: f64,
}

impl Accumulator {
    /// Empty sums for `rotors` rotors, with settling band `band` (m).
    pub(crate) fn new(rotors: usize, band: f64) -> Self {
        Self {
            band,
            max_torque: vec![0.0; rotors],
            saturation: vec![0.0; rotors],
            ..Default::default()
        }
    }

    /// Adds the tracking and torques of one control instant.
    pub(crate) fn add(
        &mut self,
        t: f64,
        m: &Measurement,
        r: &RefSample,
        tq: &TorqueBreakdown,
        cm_max: f64,
        dt: f64,
    ) {
        let e = r.pos[0] - m.pos;
        self.n += 1;
        for k in 0..3 {
            self.sq[k] += e[k] * e[k];
            self.max[k] = self.max[k].max(e[k].abs());
            self.last[k] = e[k];
        }
        let ey = (r.yaw[0] - m.euler[0].z + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        self.yaw_sq += ey * ey;
        self.inside_now = e.norm() <= self.band;
        if !self.inside_now {
            self.last_outside = Some(t);
        }
        for i in 0..self.max_torque.len() {
            self.max_torque[i] = self.max_torque[i].max(tq.total[i].abs());
            if tq.total[i].abs() >= cm_max * (1.0 - 1e-12) {
                self.saturation[i] += dt;
            }
        }
        self.max_pitch_acc = self.max_pitch_acc.max(m.euler[2].y.abs());
    }

    /// Adds the blade deflections and stall counts of one control instant.
    pub(crate) fn add_blades(
        &mut self,
        q: &DVector<f64>,
        layout: &VehicleLayout,
        data: &Data,
        aero: &AeroOutput,
    ) {
        for h in layout.hinges() {
            self.max_flap = self.max_flap.max(q[h.idx_q].abs());
        }
        for blade in &layout.blades {
            let w = data.world_from_body[blade.tip_body].transform_point(&blade.tip_point);
            let r = &data.world_from_body[layout.rotors[blade.rotor].body];
            let local = r.rot.transpose() * (w - r.pos);
            self.max_tip = self.max_tip.max(local.z.abs());
        }
        self.stalled += aero.stalled_points;
        self.points += aero.total_points;
    }

    /// The metrics, with the run's end `status` at time `t`, the torque oscillation `osc` above
    /// `cutoff` (Hz) and the integrator's `stats`.
    pub(crate) fn finish(
        self,
        status: Status,
        t: f64,
        osc: Vec<f64>,
        cutoff: f64,
        stats: IntegratorStats,
    ) -> Metrics {
        let n = self.n.max(1) as f64;
        Metrics {
            status,
            simulated_time: t,
            rms_error: self.sq.map(|s| (s / n).sqrt()),
            max_error: self.max,
            final_error: self.last,
            rms_yaw_error: (self.yaw_sq / n).sqrt(),
            // Settled if the error ends inside the band: at the last instant it was outside.
            settling_time: self.inside_now.then(|| self.last_outside.unwrap_or(0.0)),
            max_torque: self.max_torque,
            saturation_time: self.saturation,
            torque_oscillation_rms: osc,
            oscillation_cutoff_hz: cutoff,
            max_tip_deflection: self.max_tip,
            max_flap_angle: self.max_flap,
            stall_fraction: if self.points > 0 {
                self.stalled as f64 / self.points as f64
            } else {
                0.0
            },
            max_pitch_acceleration: self.max_pitch_acc,
            steps: stats.steps,
            evaluations: stats.evaluations,
            motor: None,
        }
    }
}
