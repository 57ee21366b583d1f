//! One closed-loop run of a scenario: trim, control at a fixed rate with zero-order hold,
//! integration, logging through [`Recorder`]s, and the run's [`Metrics`].
//!
//! The vehicle starts trimmed in hover ([`crate::trim`]) at the reference's initial position
//! (at rest if the scenario has no aerodynamics). At each control instant the system is
//! evaluated at the current state with the torques held since the last instant; that gives the
//! measured accelerations; the controller then sets the torques for the next interval, and the
//! integrator advances to the next instant. A run that produces a non-finite state, a position
//! error beyond the divergence limit, or a tilt beyond 80° stops there and is reported as
//! diverged with its time and reason; everything up to that point is kept.

use nalgebra::{DVector, Vector3};
use rustfft::{num_complex::Complex, FftPlanner};
use serde::{Deserialize, Serialize};

use crate::aero::{
    hover_drag_moment, hover_speed, AeroModelKind, AeroOutput, AeroParams, Aerodynamics,
};
use crate::control::{euler_derivatives, ControllerKind, Measurement, Pva, TorqueBreakdown};
use crate::data::Data;
use crate::dynamics::frame_kinematics;
use crate::error::{check_min, Error, Result};
use crate::integrate::{Integrator, IntegratorConfig};
use crate::model::Model;
use crate::reference::RefSample;
use crate::scenario::Scenario;
use crate::sim::System;
use crate::vehicle::{BladeStructure, VehicleParams};

/// Integrator choice of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Fixed-step RK4 at `dt`.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with `rtol`, `atol`, at most `dt`.
    Dopri5,
}

/// The `[simulation]` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationParams {
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Step (RK4) or largest step (DOPRI5) (s).
    pub dt: f64,
    /// DOPRI5 relative tolerance.
    pub rtol: f64,
    /// DOPRI5 absolute tolerance.
    pub atol: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Logging rate (Hz).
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
            integrator: IntegratorKind::Rk4,
            dt: 1e-4,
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
        check_min(key("dt"), self.dt, 0.0, true)?;
        if self.dt > 1.0 / control_rate_hz + 1e-15 {
            return Err(Error::OutOfRange {
                key: key("dt"),
                value: self.dt,
                allowed: format!(
                    "it must not exceed the control period 1/controller.rate_hz = {} s",
                    1.0 / control_rate_hz
                ),
            });
        }
        check_min(key("rtol"), self.rtol, 0.0, true)?;
        check_min(key("atol"), self.atol, 0.0, true)?;
        check_min(key("duration"), self.duration, 0.0, true)?;
        check_min(key("log_rate_hz"), self.log_rate_hz, 0.0, true)?;
        check_min(key("divergence_limit"), self.divergence_limit, 0.0, true)?;
        check_min(key("settle_band"), self.settle_band, 0.0, true)?;
        if let Some(f) = self.oscillation_cutoff_hz {
            check_min(key("oscillation_cutoff_hz"), f, 0.0, true)?;
        }
        Ok(())
    }
}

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
    pub max_torque: [f64; 4],
    /// Time each rotor's torque spent at ±CM_max (s).
    pub saturation_time: [f64; 4],
    /// RMS of each CM_i above the oscillation cut-off (N m).
    pub torque_oscillation_rms: [f64; 4],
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
}

/// One logged instant, handed to every [`Recorder`].
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// The model.
    pub model: &'a Model,
    /// Configuration.
    pub q: &'a DVector<f64>,
    /// Velocity.
    pub v: &'a DVector<f64>,
    /// Kinematics and loads at (q, v) (poses, velocities, accelerations of every body).
    pub data: &'a Data,
    /// Aerodynamic loads.
    pub aero: &'a AeroOutput,
    /// The controller's torques.
    pub torques: &'a TorqueBreakdown,
    /// The reference.
    pub reference: &'a RefSample,
    /// What the controller measured.
    pub measurement: &'a Measurement,
}

/// A consumer of logged samples (MCAP and CSV writers, in-memory arrays).
pub trait Recorder {
    /// Called at the log rate.
    fn record(&mut self, sample: &Sample);
}

/// A recorder that keeps nothing (for unlogged runs and benchmarks).
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn record(&mut self, _: &Sample) {}
}

/// Everything a run needs, built once from a scenario and shareable between runs.
pub struct Prepared {
    /// The scenario.
    pub scenario: Scenario,
    /// The vehicle's model.
    pub model: Model,
    /// Its aerodynamics.
    pub aero: Aerodynamics,
    /// The rigid-simple model for the adaptive correction.
    rigid: Option<(Model, Aerodynamics)>,
    /// The starting state and torques.
    q0: DVector<f64>,
    v0: DVector<f64>,
    u0: Vec<f64>,
    hover_speed: f64,
    cdm0: f64,
}

impl Prepared {
    /// Validates the scenario, builds the models and trims the vehicle.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        scenario.validate()?;
        let model = scenario.model()?;
        let aero = scenario.aerodynamics(&model)?;
        let has_aero = scenario.aero.model != AeroModelKind::None;
        let (mut q0, v0, u0) = if has_aero {
            let trim = crate::trim::hover_trim(&model, &scenario.vehicle, &scenario.aero)?;
            (trim.q, trim.v, trim.motor_torques)
        } else {
            (
                model.neutral_configuration(),
                DVector::zeros(model.nv),
                vec![0.0; model.inputs.len()],
            )
        };
        let p0 = scenario.reference.initial_position();
        for k in 0..3 {
            q0[k] = p0[k];
        }
        let rigid = if matches!(
            scenario.controller.acceleration_feedback,
            crate::control::AccelerationFeedback::Adaptive { .. }
        ) {
            let vehicle = VehicleParams {
                blade_structure: BladeStructure::Rigid,
                ..scenario.vehicle.clone()
            };
            let params = AeroParams {
                model: AeroModelKind::Simple,
                ..scenario.aero.clone()
            };
            let m = vehicle.build()?.compile()?;
            let a = Aerodynamics::new(&m, &vehicle, &params)?;
            Some((m, a))
        } else {
            None
        };
        Ok(Self {
            hover_speed: hover_speed(&scenario.aero, &scenario.vehicle),
            cdm0: hover_drag_moment(&scenario.aero, &scenario.vehicle),
            scenario: scenario.clone(),
            model,
            aero,
            rigid,
            q0,
            v0,
            u0,
        })
    }

    /// The hover speed Ω0 (rad/s).
    pub fn hover_speed(&self) -> f64 {
        self.hover_speed
    }

    /// Runs the scenario, sending samples to `recorder` at the log rate and calling
    /// `progress(t)` now and then.
    pub fn run(&self, recorder: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Metrics {
        Run::new(self).execute(self, recorder, progress)
    }
}

/// Per-run mutable state.
struct Run<'a> {
    system: System<'a>,
    /// Evaluates the counter-drag moments (34)-(35) at Ω0.
    counter_drag: Option<System<'a>>,
    /// The velocity with every rotor at σΩ0, for the counter-drag.
    v_hover: DVector<f64>,
    /// The rigid model's state, for the adaptive correction.
    rigid_state: Option<RigidState>,
    rigid: Option<System<'a>>,
    stepper: Integrator,
    pva: Option<Pva>,
    torque_history: [Vec<f64>; 4],
}

fn integrator_config(sim: &SimulationParams) -> IntegratorConfig {
    match sim.integrator {
        IntegratorKind::Rk4 => IntegratorConfig::Rk4 { dt: sim.dt },
        IntegratorKind::Dopri5 => IntegratorConfig::Dopri5 {
            rtol: sim.rtol,
            atol: sim.atol,
            dt_max: sim.dt,
            dt_min: 1e-12,
        },
    }
}

impl<'a> Run<'a> {
    fn new(p: &'a Prepared) -> Self {
        let s = &p.scenario;
        let n_ctrl = (s.simulation.duration * s.controller.rate_hz).round() as usize;
        let system = System::with_aero(&p.model, &p.aero, DVector::zeros(p.model.nv), p.u0.clone())
            .expect("trim inputs fit the model");
        let rigid = p.rigid.as_ref().map(|(m, a)| {
            System::with_aero(m, a, DVector::zeros(m.nv), vec![0.0; m.inputs.len()])
                .expect("rigid model has the same inputs")
        });
        let spin = [0, 1, 2, 3].map(|i| s.vehicle.spin_sign(i));
        let pva = (s.controller.kind == ControllerKind::Pva)
            .then(|| Pva::new(&s.controller, spin, p.cdm0));
        let counter_drag = (s.controller.kind == ControllerKind::Pva
            && s.controller.counter_drag == crate::control::CounterDrag::Model)
            .then(|| {
                System::with_aero(
                    &p.model,
                    &p.aero,
                    DVector::zeros(p.model.nv),
                    vec![0.0; p.model.inputs.len()],
                )
                .expect("same model")
            });
        Self {
            system,
            counter_drag,
            v_hover: DVector::zeros(p.model.nv),
            rigid_state: p
                .rigid
                .as_ref()
                .map(|(rm, _)| RigidState::new(&p.model, rm)),
            rigid,
            stepper: Integrator::new(&p.model, integrator_config(&s.simulation)),
            pva,
            torque_history: std::array::from_fn(|_| Vec::with_capacity(n_ctrl + 1)),
        }
    }

    /// Measurement of the structure from the last evaluation.
    /// `structure` is the structure's (frame, body) index pair, looked up once per run.
    fn measure(
        model: &Model,
        structure: (usize, usize),
        data: &Data,
        v: &DVector<f64>,
        rotor_v: &[usize; 4],
    ) -> Measurement {
        let (s, b) = structure;
        let k = frame_kinematics(model, data, s);
        let rot = nalgebra::Rotation3::from_matrix_unchecked(k.world_from_frame.rot);
        let (roll, pitch, yaw) = rot.euler_angles();
        let euler = Vector3::new(roll, pitch, yaw);
        let (rates, accs) = euler_derivatives(&euler, &data.vel[b].ang, &data.acc[b].ang);
        Measurement {
            pos: k.world_from_frame.pos,
            vel: k.linear_velocity,
            acc: k.linear_acceleration,
            euler: [euler, rates, accs],
            rotor_speed: rotor_v.map(|i| v[i]),
        }
    }

    fn execute(
        mut self,
        p: &Prepared,
        recorder: &mut dyn Recorder,
        progress: &mut dyn FnMut(f64),
    ) -> Metrics {
        let s = &p.scenario;
        let model = &p.model;
        let rotor_v: [usize; 4] = std::array::from_fn(|i| {
            model
                .body_index(&format!("rotor{}", i + 1))
                .map(|b| model.bodies[b].idx_v)
                .unwrap_or(0)
        });
        let structure_of = |m: &Model| {
            (
                m.frame_index("str").expect("vehicle has a structure"),
                m.body_index("str").expect("vehicle has a structure"),
            )
        };
        let structure = structure_of(model);
        let rigid_structure = p
            .rigid
            .as_ref()
            .map_or(structure, |(rm, _)| structure_of(rm));
        let flap_bodies: Vec<usize> = model
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.joint_name.contains("_flap"))
            .map(|(i, _)| i)
            .collect();
        let tips = tip_frames(model, &s.vehicle);
        let (mut q, mut v) = (p.q0.clone(), p.v0.clone());
        let rate = s.controller.rate_hz;
        let dt_c = 1.0 / rate;
        let n_ctrl = (s.simulation.duration * rate).round() as usize;
        let log_every = ((rate / s.simulation.log_rate_hz).round() as usize).max(1);
        let mut acc = Accumulator {
            band: s.simulation.settle_band,
            ..Default::default()
        };
        let mut status = Status::Completed;
        // The torques held over each control interval, one per rotor.
        let mut held: Vec<f64> = match (s.controller.kind, &s.controller.constant_torques) {
            (ControllerKind::Pva, _) => p.u0.clone(),
            (ControllerKind::None, Some(c)) => c.clone(),
            (ControllerKind::None, None) => vec![0.0; model.inputs.len()],
        };
        let mut torques = TorqueBreakdown {
            total: std::array::from_fn(|i| held.get(i).copied().unwrap_or(0.0)),
            ..Default::default()
        };
        let mut t = 0.0;
        for k in 0..=n_ctrl {
            t = k as f64 * dt_c;
            self.system.evaluate(&q, &v);
            let truth = Self::measure(model, structure, &self.system.data, &v, &rotor_v);
            let reference = s.reference.sample(t);
            let measured = match &mut self.pva {
                Some(pva) => pva.corrupt(&truth),
                None => truth,
            };
            if let Some(pva) = &mut self.pva {
                let model_acc = match (&mut self.rigid, p.rigid.as_ref()) {
                    (Some(rs), Some((rm, _))) if pva.needs_model_acceleration() => {
                        let map = self
                            .rigid_state
                            .as_mut()
                            .expect("built with the rigid model");
                        map.update(&q, &v);
                        rs.inputs.copy_from_slice(&held);
                        rs.evaluate(&map.q, &map.v);
                        // Only the Euler accelerations are used; the rotor-speed slots are unused.
                        Some(Self::measure(rm, rigid_structure, &rs.data, &map.v, &[0; 4]).euler[2])
                    }
                    _ => None,
                };
                let v0 = &mut self.v_hover;
                let cdm = self.counter_drag.as_mut().map(|cs| {
                    v0.copy_from(&v);
                    for (i, &iv) in rotor_v.iter().enumerate() {
                        v0[iv] = s.vehicle.spin_sign(i) * p.hover_speed;
                    }
                    cs.evaluate(&q, v0);
                    std::array::from_fn(|i| -cs.aero_out.rotor_drag_moment[i])
                });
                torques = pva.update(&measured, &reference, model_acc, cdm);
                held.copy_from_slice(&torques.total);
            }
            for (i, x) in torques.total.iter().enumerate() {
                self.torque_history[i].push(*x);
            }
            acc.add(
                t,
                &truth,
                &reference,
                &torques,
                s.controller.max_torque,
                dt_c,
            );
            acc.add_blades(
                &q,
                model,
                &flap_bodies,
                &self.system.data,
                &tips,
                &self.system.aero_out,
            );
            if k % log_every == 0 {
                recorder.record(&Sample {
                    t,
                    model,
                    q: &q,
                    v: &v,
                    data: &self.system.data,
                    aero: &self.system.aero_out,
                    torques: &torques,
                    reference: &reference,
                    measurement: &truth,
                });
            }
            if let Some(reason) = divergence(&truth, &reference, s.simulation.divergence_limit) {
                status = Status::Diverged { time: t, reason };
                break;
            }
            if k % 200 == 0 {
                progress(t);
            }
            if k == n_ctrl {
                break;
            }
            self.system.inputs.copy_from_slice(&held);
            if let Err(e) =
                self.stepper
                    .advance_to(model, &mut self.system, t, &mut q, &mut v, t + dt_c)
            {
                status = Status::Diverged {
                    time: t,
                    reason: e.to_string(),
                };
                break;
            }
        }
        progress(t);
        let cutoff = s
            .simulation
            .oscillation_cutoff_hz
            .unwrap_or(p.hover_speed / (4.0 * std::f64::consts::PI));
        let osc = std::array::from_fn(|i| rms_above(&self.torque_history[i], rate, cutoff));
        acc.finish(status, t, osc, cutoff, self.stepper.stats)
    }
}

/// Copies the elastic model's structure and rotor coordinates into the rigid model's state
/// (the blades are dropped): index ranges resolved once, buffers reused, so the control loop
/// does not allocate.
struct RigidState {
    /// (source offset, destination offset, length) in q, then in v.
    q_map: Vec<(usize, usize, usize)>,
    v_map: Vec<(usize, usize, usize)>,
    q: DVector<f64>,
    v: DVector<f64>,
}

impl RigidState {
    fn new(model: &Model, rigid: &Model) -> Self {
        let mut q_map = Vec::new();
        let mut v_map = Vec::new();
        for b in &rigid.bodies {
            let src = &model.bodies[model
                .body_index(&b.name)
                .expect("rigid bodies exist in the elastic model")];
            q_map.push((src.idx_q, b.idx_q, b.joint.nq()));
            v_map.push((src.idx_v, b.idx_v, b.joint.nv()));
        }
        Self {
            q_map,
            v_map,
            q: rigid.neutral_configuration(),
            v: DVector::zeros(rigid.nv),
        }
    }

    fn update(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        for &(src, dst, n) in &self.q_map {
            self.q.rows_mut(dst, n).copy_from(&q.rows(src, n));
        }
        for &(src, dst, n) in &self.v_map {
            self.v.rows_mut(dst, n).copy_from(&v.rows(src, n));
        }
    }
}

/// For each blade, (tip body, tip point in that body, rotor body).
fn tip_frames(model: &Model, vehicle: &VehicleParams) -> Vec<(usize, Vector3<f64>, usize)> {
    let mut out = Vec::new();
    let fractions = match &vehicle.blade_structure {
        BladeStructure::Rigid => vec![1.0],
        BladeStructure::Elastic { segments } => segments.clone(),
    };
    for i in 0..vehicle.rotor_count {
        let Ok(rotor) = model.body_index(&format!("rotor{}", i + 1)) else {
            continue;
        };
        for j in 0..vehicle.blade_count {
            let name = if fractions.len() == 1 {
                format!("blade{}{}", i + 1, j + 1)
            } else {
                format!("blade{}{}_seg{}", i + 1, j + 1, fractions.len())
            };
            if let Ok(f) = model.frame_index(&name) {
                let frame = &model.frames[f];
                if let Some(b) = frame.body {
                    let len = fractions.last().copied().unwrap_or(1.0) * vehicle.blade_length;
                    out.push((
                        b,
                        frame
                            .body_from_frame
                            .transform_point(&Vector3::new(len, 0.0, 0.0)),
                        rotor,
                    ));
                }
            }
        }
    }
    out
}

fn divergence(m: &Measurement, r: &RefSample, limit: f64) -> Option<String> {
    let finite = m
        .pos
        .iter()
        .chain(m.vel.iter())
        .chain(m.euler[0].iter())
        .all(|x| x.is_finite());
    if !finite {
        return Some("non-finite state".into());
    }
    let e = (r.pos[0] - m.pos).norm();
    if e > limit {
        return Some(format!(
            "position error {e:.3} m exceeds the divergence limit {limit} m"
        ));
    }
    let tilt = m.euler[0].x.cos() * m.euler[0].y.cos();
    if tilt < 80f64.to_radians().cos() {
        return Some(format!(
            "tilt beyond 80 deg (roll {:.1} deg, pitch {:.1} deg)",
            m.euler[0].x.to_degrees(),
            m.euler[0].y.to_degrees()
        ));
    }
    None
}

/// RMS of the part of `x` (sampled at `rate` Hz) above `cutoff` Hz, by Parseval on its FFT.
fn rms_above(x: &[f64], rate: f64, cutoff: f64) -> f64 {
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

/// Running sums for the metrics.
#[derive(Default)]
struct Accumulator {
    n: usize,
    sq: [f64; 3],
    max: [f64; 3],
    last: [f64; 3],
    yaw_sq: f64,
    band: f64,
    /// Time of the last sample whose error norm was outside the band.
    last_outside: Option<f64>,
    inside_now: bool,
    max_torque: [f64; 4],
    saturation: [f64; 4],
    max_tip: f64,
    max_flap: f64,
    stalled: usize,
    points: usize,
    max_pitch_acc: f64,
}

impl Accumulator {
    fn add(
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
        for i in 0..4 {
            self.max_torque[i] = self.max_torque[i].max(tq.total[i].abs());
            if tq.total[i].abs() >= cm_max * (1.0 - 1e-12) {
                self.saturation[i] += dt;
            }
        }
        self.max_pitch_acc = self.max_pitch_acc.max(m.euler[2].y.abs());
    }

    fn add_blades(
        &mut self,
        q: &DVector<f64>,
        model: &Model,
        flaps: &[usize],
        data: &Data,
        tips: &[(usize, Vector3<f64>, usize)],
        aero: &AeroOutput,
    ) {
        for &b in flaps {
            self.max_flap = self.max_flap.max(q[model.bodies[b].idx_q].abs());
        }
        for (b, p, rotor) in tips {
            let w = data.world_from_body[*b].transform_point(p);
            let r = &data.world_from_body[*rotor];
            let local = r.rot.transpose() * (w - r.pos);
            self.max_tip = self.max_tip.max(local.z.abs());
        }
        self.stalled += aero.stalled_points;
        self.points += aero.total_points;
    }

    fn finish(
        self,
        status: Status,
        t: f64,
        osc: [f64; 4],
        cutoff: f64,
        stats: crate::integrate::IntegratorStats,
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
        }
    }
}
