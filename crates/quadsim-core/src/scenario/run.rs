//! One closed-loop run of a scenario: trim, control at a fixed rate with zero-order hold,
//! integration, logging through [`Recorder`]s, and the run's [`Metrics`].
//!
//! The vehicle starts trimmed in hover ([`crate::rotorcraft::trim`]) in still air at the
//! reference's initial position (at rest if the scenario has no aerodynamics); a scenario's wind
//! acts from t = 0. At each control instant the system is
//! evaluated at the current state with the torques held since the last instant; that gives the
//! measured accelerations; the controller then sets the torques for the next interval, and the
//! integrator advances to the next instant. A run that produces a non-finite state, a position
//! error beyond the divergence limit, or a tilt beyond 80° stops there and is reported as
//! diverged with its time and reason; everything up to that point is kept.

use nalgebra::DVector;

use crate::control::reference::RefSample;
use crate::control::{ControllerKind, Measurement, TorqueBreakdown};
use crate::error::Result;
use crate::integrate::Integrator;
use crate::multibody::system::System;
use crate::rotorcraft::aero::Aerodynamics;
use crate::rotorcraft::motor::{MotorModel, Motors};
use crate::scenario::controller::{measure, PvaLoop};
use crate::scenario::metrics::{rms_above, Accumulator, Metrics, MotorMetrics, Status};
use crate::scenario::prepared::Prepared;
use crate::scenario::recorder::{Recorder, Sample};
use crate::scenario::Scenario;

/// A run advanced one control period at a time: by its own controller, or by torques the caller
/// gives (zero-order hold over the period). [`Prepared::run`] is this stepped to the end with
/// the built-in controller, so both give the same numbers.
pub struct Simulation<'a> {
    run: Run<'a>,
}

impl<'a> Simulation<'a> {
    /// A run at its first control instant, observed (measurement and reference at t = 0).
    pub fn new(prepared: &'a Prepared) -> Self {
        let mut run = Run::new(prepared);
        run.observe();
        Self { run }
    }

    /// One control period: `torques` (one per rotor, N m signed about +Z) held over it, or the
    /// scenario's controller's when `None`; the current instant is recorded first. Returns
    /// whether the run goes on (false once it has reached its duration or diverged).
    pub fn step(&mut self, torques: Option<&[f64]>, recorder: &mut dyn Recorder) -> Result<bool> {
        if let Some(t) = torques {
            let n = self.run.held.len();
            if t.len() != n {
                return Err(crate::error::Error::DimensionMismatch {
                    what: "torques",
                    got: t.len(),
                    expected: n,
                });
            }
            if let Some((i, x)) = t.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(crate::error::Error::OutOfRange {
                    key: format!("torques[{i}]"),
                    value: *x,
                    allowed: "torques must be finite".into(),
                });
            }
        }
        Ok(self.run.advance(torques, recorder))
    }

    /// Time of the current control instant (s).
    pub fn time(&self) -> f64 {
        self.run.t
    }

    /// Index of the current control instant.
    pub fn instant(&self) -> usize {
        self.run.k
    }

    /// The state (q, v) at the current instant.
    pub fn state(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.run.q, &self.run.v)
    }

    /// The aerodynamics' own states at the current instant: the Pitt-Peters inflow
    /// (ν₀, ν_x, ν_y) of each rotor, m/s ([`crate::rotorcraft::aero::PittPeters`]); empty
    /// for the other inflow models.
    pub fn aux_state(&self) -> &DVector<f64> {
        &self.run.z
    }

    /// What the vehicle truly does at the current instant (before sensor noise).
    pub fn measurement(&self) -> &Measurement {
        &self.run.truth
    }

    /// The reference at the current instant.
    pub fn reference(&self) -> &RefSample {
        &self.run.reference
    }

    /// The torques of the last step (the controller's breakdown, or the given torques as total).
    pub fn torques(&self) -> &TorqueBreakdown {
        &self.run.torques
    }

    /// How the run ended, once it has.
    pub fn status(&self) -> Option<&Status> {
        self.run.status.as_ref()
    }

    /// The run's metrics up to the current instant (a run stopped before its end counts as
    /// completed so far).
    pub fn metrics(&self) -> Metrics {
        self.run.finish()
    }
}

/// Per-run mutable state; every buffer is sized here, so the control loop does not allocate.
pub(super) struct Run<'a> {
    p: &'a Prepared,
    system: System<'a, Aerodynamics>,
    stepper: Integrator,
    /// The PVA controller, when the scenario has one.
    control: Option<PvaLoop<'a>>,
    /// What the vehicle truly does.
    truth: Measurement,
    /// The torques of the last update, and those held over the control interval.
    torques: TorqueBreakdown,
    held: Vec<f64>,
    torque_history: Vec<Vec<f64>>,
    metrics: Accumulator,
    /// The state, the control instant k and its time, and the reference there.
    q: DVector<f64>,
    v: DVector<f64>,
    /// The aerodynamics' own states (Pitt-Peters inflow; empty otherwise).
    z: DVector<f64>,
    k: usize,
    t: f64,
    reference: RefSample,
    /// Control instants (the last index), period, and instants per logged sample.
    n_ctrl: usize,
    dt_c: f64,
    log_every: usize,
    /// How the run ended, once it has.
    status: Option<Status>,
    /// The DC motors between the commands and the rotors, and each rotor's spin sense.
    motors: Option<Motors>,
    spin: Vec<f64>,
}

impl<'a> Run<'a> {
    pub(super) fn new(p: &'a Prepared) -> Self {
        let s = &p.scenario;
        let (model, layout) = (&p.vehicle.model, &p.vehicle.layout);
        let n_rotors = layout.rotors.len();
        let n_ctrl = control_instants(s, p.t0);
        let system = System::with_loads(model, &p.aero, DVector::zeros(model.nv), p.u0.clone())
            .expect("trim inputs fit the model");
        // The torques held over each control interval, one per rotor.
        let held: Vec<f64> = match (s.controller.kind, &s.controller.constant_torques) {
            (ControllerKind::Pva, _) => p.u0.clone(),
            (ControllerKind::None, Some(c)) => c.clone(),
            (ControllerKind::None, None) => vec![0.0; model.inputs.len()],
        };
        let mut torques = TorqueBreakdown::zeros(n_rotors);
        for (t, h) in torques.total.iter_mut().zip(&held) {
            *t = *h;
        }
        let measurement = Measurement {
            rotor_speed: vec![0.0; n_rotors],
            ..Default::default()
        };
        let dt_c = 1.0 / s.controller.rate_hz;
        let motors = match s.vehicle.motor {
            MotorModel::Ideal => None,
            MotorModel::Dc(m) => Some(Motors::new(m, dt_c, &held)),
        };
        Self {
            p,
            system,
            stepper: Integrator::with_aux(
                model,
                s.simulation.integrator_config(p.step.dt),
                p.z0.len(),
            ),
            control: PvaLoop::new(p),
            truth: measurement,
            torques,
            held,
            torque_history: vec![Vec::with_capacity(n_ctrl + 1); n_rotors],
            metrics: Accumulator::new(n_rotors, s.simulation.settle_band),
            q: p.q0.clone(),
            v: p.v0.clone(),
            z: p.z0.clone(),
            k: 0,
            t: p.t0,
            reference: RefSample::default(),
            n_ctrl,
            dt_c,
            log_every: ((s.controller.rate_hz / s.simulation.log_rate_hz).round() as usize).max(1),
            status: None,
            motors,
            spin: layout.rotors.iter().map(|r| r.spin_sign).collect(),
        }
    }

    pub(super) fn execute(
        mut self,
        recorder: &mut dyn Recorder,
        progress: &mut dyn FnMut(f64),
    ) -> Metrics {
        self.observe();
        loop {
            let k = self.k;
            let more = self.advance(None, recorder);
            if k.is_multiple_of(200) || !more {
                progress(self.t);
            }
            if !more {
                break;
            }
        }
        self.finish()
    }

    /// Evaluates the system at the current state with the torques held so far: the true
    /// measurement and the reference at the current instant.
    fn observe(&mut self) {
        let p = self.p;
        self.system.aux.copy_from(&self.z);
        self.system.evaluate(&self.q, &self.v);
        let layout = &p.vehicle.layout;
        measure(
            &p.vehicle.model,
            &layout.structure,
            &layout.rotors,
            &self.system.data,
            &self.v,
            &mut self.truth,
        );
        self.reference = p.scenario.reference.sample(self.t);
    }

    /// One control instant after [`Self::observe`]: the torques (the PVA controller's, or
    /// `torques` given by the caller), the record, the divergence check, then the integration
    /// to the next instant under those torques and its observation. Returns whether the run
    /// goes on (false once it has ended, by reaching its duration or diverging).
    fn advance(&mut self, torques: Option<&[f64]>, recorder: &mut dyn Recorder) -> bool {
        if self.status.is_some() {
            return false;
        }
        let p = self.p;
        let s = &p.scenario;
        let k = self.k;
        match torques {
            Some(t) => {
                // The caller's torques have no loop breakdown: its parts read zero, so a log
                // never shows a stale controller breakdown beside them.
                self.held.copy_from_slice(t);
                self.torques.total.copy_from_slice(t);
                let b = &mut self.torques;
                for part in [
                    &mut b.height,
                    &mut b.roll,
                    &mut b.pitch,
                    &mut b.yaw,
                    &mut b.counter_drag,
                ] {
                    part.fill(0.0);
                }
            }
            None => self.control(),
        }
        // The command (the controller's, or the caller's) through the motors.
        if let Some(m) = self.motors.as_mut() {
            self.held.copy_from_slice(&self.torques.total);
            m.apply(
                &mut self.held,
                &self.truth.rotor_speed,
                &self.spin,
                self.dt_c,
            );
        }
        let reference = self.reference;
        self.record(
            k.is_multiple_of(self.log_every),
            self.t,
            &reference,
            recorder,
        );
        if let Some(reason) = divergence(&self.truth, &reference, s.simulation.divergence_limit) {
            self.status = Some(Status::Diverged {
                time: self.t,
                reason,
            });
            return false;
        }
        if k == self.n_ctrl {
            self.status = Some(Status::Completed);
            return false;
        }
        // Integrate to the next control instant under the held torques.
        self.system.inputs.copy_from_slice(&self.held);
        let t = self.t;
        let t_next = (t + self.dt_c).min(s.simulation.duration);
        if let Err(e) = self.stepper.advance_with_aux(
            &p.vehicle.model,
            &mut self.system,
            t,
            &mut self.q,
            &mut self.v,
            &mut self.z,
            t_next,
        ) {
            self.status = Some(Status::Diverged {
                time: t,
                reason: e.to_string(),
            });
            return false;
        }
        self.k += 1;
        self.t = (p.t0 + self.k as f64 * self.dt_c).min(s.simulation.duration);
        self.observe();
        true
    }

    /// The run's metrics, up to where it is.
    fn finish(&self) -> Metrics {
        let p = self.p;
        let s = &p.scenario;
        let rate = s.controller.rate_hz;
        let cutoff = s
            .simulation
            .oscillation_cutoff_hz
            .unwrap_or(p.hover_speed / (4.0 * std::f64::consts::PI));
        let osc = self
            .torque_history
            .iter()
            .map(|h| rms_above(h, rate, cutoff))
            .collect();
        let status = self.status.clone().unwrap_or(Status::Completed);
        let mut m = self
            .metrics
            .clone()
            .finish(status, self.t, osc, cutoff, self.stepper.stats);
        m.motor = self.motors.as_ref().map(|motors| MotorMetrics {
            max_current: motors.max_current.clone(),
            current_limit_time: motors.current_limit_time.clone(),
            voltage_limit_time: motors.voltage_limit_time.clone(),
        });
        m
    }

    /// One PVA update at the current state, its torques held over the next interval; nothing
    /// without a PVA controller.
    fn control(&mut self) {
        if let Some(c) = self.control.as_mut() {
            c.update(
                self.t,
                &self.q,
                &self.v,
                &self.z,
                &self.truth,
                &self.reference,
                &self.held,
                // The measurement's evaluation at this q (`observe`).
                Some(&self.system.data),
                &mut self.torques,
            );
            self.held.copy_from_slice(&self.torques.total);
        }
    }

    /// Adds the instant to the torque history and the metrics, and sends it to the recorder
    /// when `log` is set.
    fn record(&mut self, log: bool, t: f64, reference: &RefSample, recorder: &mut dyn Recorder) {
        let p = self.p;
        let (q, v) = (&self.q, &self.v);
        let dt_c = 1.0 / p.scenario.controller.rate_hz;
        for (h, x) in self.torque_history.iter_mut().zip(&self.torques.total) {
            h.push(*x);
        }
        self.metrics.add(
            t,
            &self.truth,
            reference,
            &self.torques,
            p.scenario.controller.max_torque,
            dt_c,
        );
        self.metrics.add_blades(
            q,
            &p.vehicle.layout,
            &self.system.data,
            &self.system.loads_out,
        );
        if log {
            recorder.record(&Sample {
                t,
                model: &p.vehicle.model,
                layout: &p.vehicle.layout,
                q,
                v,
                data: &self.system.data,
                aero: &self.system.loads_out,
                inflow_state: self.z.as_slice(),
                motor_current: self.motors.as_ref().map_or(&[], |m| m.current.as_slice()),
                torques: &self.torques,
                reference,
                measurement: &self.truth,
            });
        }
    }
}

/// The index of the last control instant: instants are at t0 + k / rate_hz, and the last at exactly
/// `duration` (a shortened last interval when the duration is not a whole number of periods;
/// the 1e-9 absorbs the rounding of durations that are).
fn control_instants(s: &Scenario, t0: f64) -> usize {
    ((s.simulation.duration - t0) * s.controller.rate_hz - 1e-9).ceil() as usize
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
