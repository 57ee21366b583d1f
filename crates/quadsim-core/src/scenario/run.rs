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

use nalgebra::{DVector, Vector3};

use crate::control::reference::RefSample;
use crate::control::{
    euler_derivatives, AccelerationFeedback, ControllerKind, CounterDrag, Measurement, Pva,
    TorqueBreakdown,
};
use crate::error::Result;
use crate::integrate::Integrator;
use crate::multibody::data::Data;
use crate::multibody::dynamics::frame_kinematics;
use crate::multibody::model::Model;
use crate::multibody::system::System;
use crate::rotorcraft::aero::{
    hover_drag_moment, hover_speed, AeroModelKind, AeroParams, Aerodynamics,
};
use crate::rotorcraft::layout::{RotorLayout, StructureLayout};
use crate::rotorcraft::trim::hover_trim;
use crate::rotorcraft::vehicle::{BladeStructure, VehicleParams};
use crate::rotorcraft::Vehicle;
use crate::scenario::initial::InitialState;
use crate::scenario::metrics::{rms_above, Accumulator, Metrics, Status};
use crate::scenario::recorder::{Recorder, Sample};
use crate::scenario::Scenario;

/// Everything a run needs, built once from a scenario and shareable between runs.
pub struct Prepared {
    /// The scenario.
    pub scenario: Scenario,
    /// The vehicle: its model and layout.
    pub vehicle: Vehicle,
    /// Its aerodynamics.
    pub aero: Aerodynamics,
    /// The rigid-simple vehicle for the adaptive correction.
    rigid: Option<(Vehicle, Aerodynamics)>,
    /// The starting state and torques.
    q0: DVector<f64>,
    v0: DVector<f64>,
    u0: Vec<f64>,
    /// The start time (s): 0, or `[initial] time`.
    t0: f64,
    hover_speed: f64,
    cdm0: f64,
}

impl Prepared {
    /// Validates the scenario, builds the models and trims the vehicle.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        scenario.validate()?;
        let vehicle = scenario.vehicle.build()?;
        let aero = Aerodynamics::new(&vehicle.layout, &scenario.vehicle, &scenario.aero)?;
        let model = &vehicle.model;
        let trimmed =
            scenario.aero.model != AeroModelKind::None && scenario.initial != InitialState::Rest;
        let (mut q0, mut v0, mut u0) = if trimmed {
            // Trimmed in still air: a horizontal wind has no hover with the structure level, so
            // the wind acts from t = 0 on a vehicle trimmed without it, like a gust front
            // arriving as the run starts (docs/physics.md §5).
            let still_air = AeroParams {
                wind: [0.0; 3],
                ..scenario.aero.clone()
            };
            let trim = hover_trim(&vehicle, &scenario.vehicle, &still_air)?;
            (trim.q, trim.v, trim.motor_torques)
        } else {
            (
                model.neutral_configuration(),
                DVector::zeros(model.nv),
                vec![0.0; model.inputs.len()],
            )
        };
        let p0 = scenario.reference.initial_position();
        let iq = vehicle.layout.structure.idx_q;
        for k in 0..3 {
            q0[iq + k] = p0[k];
        }
        let mut t0 = 0.0;
        if let InitialState::State(overrides) = &scenario.initial {
            overrides.apply(&vehicle.layout, &mut q0, &mut v0, &mut u0)?;
            if let Some(t) = overrides.time {
                let d = scenario.simulation.duration;
                if !(t.is_finite() && (0.0..d - 0.5 / scenario.controller.rate_hz).contains(&t)) {
                    return Err(crate::error::Error::OutOfRange {
                        key: "initial.time".into(),
                        value: t,
                        allowed: format!("it must lie in [0, simulation.duration = {d} s) with at least one control period left"),
                    });
                }
                t0 = t;
            }
        }
        let rigid = if matches!(
            scenario.controller.acceleration_feedback,
            AccelerationFeedback::Adaptive { .. }
        ) {
            let params = VehicleParams {
                blade_structure: BladeStructure::Rigid,
                ..scenario.vehicle.clone()
            };
            let aero_params = AeroParams {
                model: AeroModelKind::Simple,
                ..scenario.aero.clone()
            };
            let v = params.build()?;
            let a = Aerodynamics::new(&v.layout, &params, &aero_params)?;
            Some((v, a))
        } else {
            None
        };
        Ok(Self {
            hover_speed: hover_speed(&scenario.aero, &scenario.vehicle),
            cdm0: hover_drag_moment(&scenario.aero, &scenario.vehicle),
            scenario: scenario.clone(),
            vehicle,
            aero,
            rigid,
            q0,
            v0,
            u0,
            t0,
        })
    }

    /// The vehicle's body tree.
    pub fn model(&self) -> &Model {
        &self.vehicle.model
    }

    /// The hover speed Ω0 (rad/s).
    pub fn hover_speed(&self) -> f64 {
        self.hover_speed
    }

    /// Runs the scenario, sending samples to `recorder` at the log rate and calling
    /// `progress(t)` now and then.
    pub fn run(&self, recorder: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Metrics {
        Run::new(self).execute(recorder, progress)
    }

    /// A run to step by hand ([`Simulation::step`]).
    pub fn simulation(&self) -> Simulation<'_> {
        Simulation::new(self)
    }
}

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

    /// The torques the scenario's PVA controller sets at the current instant (one per rotor),
    /// for a caller's own controller to use or modify before [`Self::step`] with them. The
    /// controller's state advances as in a built-in step (its noise generator draws), so calling
    /// this once per instant and stepping with its torques is the built-in run exactly. `None`
    /// without a PVA controller.
    pub fn pva(&mut self) -> Option<&[f64]> {
        self.run.pva.as_ref()?;
        self.run.control();
        Some(&self.run.torques.total)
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

/// The adaptive correction's rigid-simple model, evaluated at the elastic vehicle's state.
struct RigidModel<'a> {
    vehicle: &'a Vehicle,
    system: System<'a, Aerodynamics>,
    state: RigidState,
    measurement: Measurement,
}

/// The model-matched counter-drag (34)-(35): the scenario's aerodynamics evaluated with every
/// rotor at σΩ0.
struct CounterDragModel<'a> {
    system: System<'a, Aerodynamics>,
    /// The velocity with every rotor at σΩ0.
    v_hover: DVector<f64>,
    /// The moments, one per rotor (N m).
    moments: Vec<f64>,
}

/// Per-run mutable state; every buffer is sized here, so the control loop does not allocate.
struct Run<'a> {
    p: &'a Prepared,
    system: System<'a, Aerodynamics>,
    counter_drag: Option<CounterDragModel<'a>>,
    rigid: Option<RigidModel<'a>>,
    stepper: Integrator,
    pva: Option<Pva>,
    /// What the vehicle truly does, and what the controller measures.
    truth: Measurement,
    measured: Measurement,
    /// The torques of the last update, and those held over the control interval.
    torques: TorqueBreakdown,
    held: Vec<f64>,
    torque_history: Vec<Vec<f64>>,
    metrics: Accumulator,
    /// The state, the control instant k and its time, and the reference there.
    q: DVector<f64>,
    v: DVector<f64>,
    k: usize,
    t: f64,
    reference: RefSample,
    /// Control instants (the last index), period, and instants per logged sample.
    n_ctrl: usize,
    dt_c: f64,
    log_every: usize,
    /// How the run ended, once it has.
    status: Option<Status>,
}

impl<'a> Run<'a> {
    fn new(p: &'a Prepared) -> Self {
        let s = &p.scenario;
        let (model, layout) = (&p.vehicle.model, &p.vehicle.layout);
        let n_rotors = layout.rotors.len();
        let n_ctrl = control_instants(s, p.t0);
        let system = System::with_loads(model, &p.aero, DVector::zeros(model.nv), p.u0.clone())
            .expect("trim inputs fit the model");
        let rigid = p.rigid.as_ref().map(|(rv, ra)| RigidModel {
            vehicle: rv,
            system: System::with_loads(
                &rv.model,
                ra,
                DVector::zeros(rv.model.nv),
                vec![0.0; rv.model.inputs.len()],
            )
            .expect("rigid model has the same inputs"),
            state: RigidState::new(&p.vehicle, rv),
            measurement: Measurement::default(),
        });
        let spin: Vec<f64> = layout.rotors.iter().map(|r| r.spin_sign).collect();
        let is_pva = s.controller.kind == ControllerKind::Pva;
        let pva = is_pva.then(|| Pva::new(&s.controller, &spin, p.cdm0));
        let counter_drag =
            (is_pva && s.controller.counter_drag == CounterDrag::Model).then(|| CounterDragModel {
                system: System::with_loads(
                    model,
                    &p.aero,
                    DVector::zeros(model.nv),
                    vec![0.0; model.inputs.len()],
                )
                .expect("same model"),
                v_hover: DVector::zeros(model.nv),
                moments: vec![0.0; n_rotors],
            });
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
        Self {
            p,
            system,
            counter_drag,
            rigid,
            stepper: Integrator::new(model, s.simulation.integrator_config()),
            pva,
            truth: measurement.clone(),
            measured: measurement,
            torques,
            held,
            torque_history: vec![Vec::with_capacity(n_ctrl + 1); n_rotors],
            metrics: Accumulator::new(n_rotors, s.simulation.settle_band),
            q: p.q0.clone(),
            v: p.v0.clone(),
            k: 0,
            t: p.t0,
            reference: RefSample::default(),
            n_ctrl,
            dt_c: 1.0 / s.controller.rate_hz,
            log_every: ((s.controller.rate_hz / s.simulation.log_rate_hz).round() as usize).max(1),
            status: None,
        }
    }

    fn execute(mut self, recorder: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Metrics {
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
            None if self.pva.is_some() => self.control(),
            None => {}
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
        if let Err(e) = self.stepper.advance_to(
            &p.vehicle.model,
            &mut self.system,
            t,
            &mut self.q,
            &mut self.v,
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
        self.metrics
            .clone()
            .finish(status, self.t, osc, cutoff, self.stepper.stats)
    }

    /// One PVA update at the current state: noise, the adaptive rule's rigid-model acceleration,
    /// the counter-drag, then the torques to hold.
    fn control(&mut self) {
        let p = self.p;
        let (q, v, reference) = (&self.q, &self.v, &self.reference);
        let Some(pva) = self.pva.as_mut() else {
            return;
        };
        pva.corrupt(&self.truth, &mut self.measured);
        let model_acc = match self.rigid.as_mut() {
            Some(rigid) if pva.needs_model_acceleration() => {
                rigid.state.update(q, v);
                rigid.system.inputs.copy_from_slice(&self.held);
                rigid.system.evaluate(&rigid.state.q, &rigid.state.v);
                // Only the Euler accelerations are used; the rigid model's rotors are not read.
                measure(
                    &rigid.vehicle.model,
                    &rigid.vehicle.layout.structure,
                    &[],
                    &rigid.system.data,
                    &rigid.state.v,
                    &mut rigid.measurement,
                );
                Some(rigid.measurement.euler[2])
            }
            _ => None,
        };
        let cdm = self.counter_drag.as_mut().map(|cd| {
            cd.v_hover.copy_from(v);
            for r in &p.vehicle.layout.rotors {
                cd.v_hover[r.idx_v] = r.spin_sign * p.hover_speed;
            }
            // Only the drag moments are read: no accelerations needed.
            cd.system.evaluate_loads(q, &cd.v_hover);
            for (m, d) in cd
                .moments
                .iter_mut()
                .zip(&cd.system.loads_out.rotor_drag_moment)
            {
                *m = -d;
            }
            cd.moments.as_slice()
        });
        pva.update(&self.measured, reference, model_acc, cdm, &mut self.torques);
        self.held.copy_from_slice(&self.torques.total);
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

/// Writes the structure's measurement from the last evaluation into `out`: position, velocity
/// and acceleration (world), Z-Y-X Euler angles with their rates and accelerations, and the
/// speeds of `rotors` (into `out.rotor_speed`, of the same length).
fn measure(
    model: &Model,
    structure: &StructureLayout,
    rotors: &[RotorLayout],
    data: &Data,
    v: &DVector<f64>,
    out: &mut Measurement,
) {
    let b = structure.body;
    let k = frame_kinematics(model, data, structure.frame);
    let rot = nalgebra::Rotation3::from_matrix_unchecked(k.world_from_frame.rot);
    let (roll, pitch, yaw) = rot.euler_angles();
    let euler = Vector3::new(roll, pitch, yaw);
    let (rates, accs) = euler_derivatives(&euler, &data.vel[b].ang, &data.acc[b].ang);
    out.pos = k.world_from_frame.pos;
    out.vel = k.linear_velocity;
    out.acc = k.linear_acceleration;
    out.euler = [euler, rates, accs];
    for (w, r) in out.rotor_speed.iter_mut().zip(rotors) {
        *w = v[r.idx_v];
    }
}

/// Copies the elastic vehicle's structure and rotor coordinates into the rigid vehicle's state
/// (the blades are dropped): index ranges resolved once from the two layouts, buffers reused,
/// so the control loop does not allocate.
struct RigidState {
    /// (source offset, destination offset, length) in q, then in v.
    q_map: Vec<(usize, usize, usize)>,
    v_map: Vec<(usize, usize, usize)>,
    q: DVector<f64>,
    v: DVector<f64>,
}

impl RigidState {
    fn new(elastic: &Vehicle, rigid: &Vehicle) -> Self {
        let (from, to) = (&elastic.layout, &rigid.layout);
        let mut q_map = vec![(from.structure.idx_q, to.structure.idx_q, 7)];
        let mut v_map = vec![(from.structure.idx_v, to.structure.idx_v, 6)];
        for (a, b) in from.rotors.iter().zip(&to.rotors) {
            q_map.push((a.idx_q, b.idx_q, 1));
            v_map.push((a.idx_v, b.idx_v, 1));
        }
        Self {
            q_map,
            v_map,
            q: rigid.model.neutral_configuration(),
            v: DVector::zeros(rigid.model.nv),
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
