//! What a run needs, built once from a scenario and shared by its runs: the validated scenario,
//! the vehicle and its aerodynamics, the rigid-simple twin of the adaptive correction, and the
//! trimmed starting state.
//!
//! The vehicle starts trimmed in hover ([`crate::rotorcraft::trim`]) in still air at the
//! reference's initial position (at rest if the scenario has no aerodynamics, or with
//! `[initial] type = "rest"`); an `[initial]` state overrides parts of it.

use nalgebra::DVector;

use nalgebra::Vector3;

use crate::control::{AccelerationFeedback, AdaptiveSource, Noise};
use crate::error::Result;
use crate::multibody::model::Model;
use crate::multibody::system::Loads;
use crate::rotorcraft::aero::{
    hover_drag_moment, hover_speed, AeroModelKind, AeroParams, Aerodynamics, Calibration,
    InducedDrag, InflowModel,
};
use crate::rotorcraft::motor::MotorModel;
use crate::rotorcraft::trim::{hover_trim_at, pitch_for_hover_speed};
use crate::rotorcraft::vehicle::{BladeStructure, BladeTwist, VehicleParams};
use crate::rotorcraft::Vehicle;
use crate::scenario::initial::InitialState;
use crate::scenario::metrics::Metrics;
use crate::scenario::recorder::Recorder;
use crate::scenario::run::{Run, Simulation};
use crate::scenario::Scenario;
use crate::scenario::Step;

/// Everything a run needs, built once from a scenario and shareable between runs.
pub struct Prepared {
    /// The scenario.
    pub scenario: Scenario,
    /// The vehicle: its model and layout.
    pub vehicle: Vehicle,
    /// Its aerodynamics.
    pub aero: Aerodynamics,
    /// The rigid-simple vehicle for the adaptive correction.
    pub(super) rigid: Option<(Vehicle, Aerodynamics)>,
    /// The rigid-simple run's Euler accelerations, for the adaptive rule's recorded reading.
    pub(super) recorded: Option<RecordedAcceleration>,
    /// The starting state and torques.
    pub(super) q0: DVector<f64>,
    pub(super) v0: DVector<f64>,
    /// The aerodynamics' own states at the start (the Pitt-Peters inflow; empty otherwise).
    pub(super) z0: DVector<f64>,
    pub(super) u0: Vec<f64>,
    /// The start time (s): 0, or `[initial] time`.
    pub(super) t0: f64,
    pub(super) hover_speed: f64,
    pub(super) cdm0: f64,
    /// The integrator's step.
    pub(super) step: Step,
    /// The hover speed, or a start state's faster rotors (rad/s): what the step is chosen for.
    pub(super) fastest_rotor_speed: f64,
}

impl Prepared {
    /// Validates the scenario, builds the models and trims the vehicle.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        scenario.validate()?;
        let calibrated = calibrate(scenario)?;
        let scenario = calibrated.as_ref().unwrap_or(scenario);
        let vehicle = scenario.vehicle.build()?;
        let aero = Aerodynamics::new(&vehicle.layout, &scenario.vehicle, &scenario.aero)?;
        let model = &vehicle.model;
        let trimmed =
            scenario.aero.model != AeroModelKind::None && scenario.initial != InitialState::Rest;
        // With induced inflow or twisted blades the hover speed and the hover drag moment are
        // the trim's, not the paper model's closed forms.
        let mut hover = (
            hover_speed(&scenario.aero, &scenario.vehicle),
            hover_drag_moment(&scenario.aero, &scenario.vehicle),
        );
        let mut z0 = DVector::zeros(aero.aux_len());
        let (mut q0, mut v0, mut u0) = if trimmed {
            // Trimmed in still air: a horizontal wind has no hover with the structure level, so
            // the wind acts from t = 0 on a vehicle trimmed without it, like a gust front
            // arriving as the run starts (docs/physics.md §5).
            let still_air = AeroParams {
                wind: [0.0; 3],
                ..scenario.aero.clone()
            };
            let trim = hover_trim_at(
                &vehicle,
                &scenario.vehicle,
                &still_air,
                scenario.trim_position(),
            )?;
            z0 = aero.hover_states(&trim.rotor_inflow);
            if scenario.aero.inflow != InflowModel::None
                || scenario.vehicle.blade_twist != BladeTwist::None
            {
                let n = trim.motor_torques.len() as f64;
                hover = (
                    trim.rotor_speed,
                    trim.motor_torques.iter().map(|t| t.abs()).sum::<f64>() / n,
                );
            }
            (trim.q, trim.v, trim.motor_torques)
        } else {
            (
                model.neutral_configuration(),
                DVector::zeros(model.nv),
                vec![0.0; model.inputs.len()],
            )
        };
        if let (MotorModel::Dc(m), true) = (scenario.vehicle.motor, trimmed) {
            // The motors must hold the hover the run starts from.
            for (i, r) in vehicle.layout.rotors.iter().enumerate() {
                let (tau, omega) = (r.spin_sign * u0[i], r.spin_sign * v0[r.idx_v]);
                let s = m.limit(tau, omega);
                if s.at_current_limit || s.at_voltage_limit {
                    return Err(crate::error::Error::NotAllowed {
                        key: "vehicle.motor".into(),
                        value: format!(
                            "{{ type = \"dc\", torque_constant = {}, resistance = {}, supply_voltage = {}, current_limit = {}, friction = {}, esc_time_constant = {} }}",
                            m.torque_constant, m.resistance, m.supply_voltage, m.current_limit, m.friction, m.esc_time_constant
                        ),
                        allowed: format!(
                            "rotor {} must hold {tau:.4} N m at {omega:.1} rad/s to hover, and this motor gives at most {:.4} N m there ({} limit, {:.2} A); raise supply_voltage, current_limit or torque_constant",
                            i + 1,
                            s.torque,
                            if s.at_current_limit { "current" } else { "voltage" },
                            s.current
                        ),
                    });
                }
            }
        }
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
        let source = match scenario.controller.acceleration_feedback {
            AccelerationFeedback::Adaptive { source, .. } => Some(source),
            _ => None,
        };
        let recorded = match source {
            Some(AdaptiveSource::Recorded) => Some(RecordedAcceleration::fly(scenario)?),
            _ => None,
        };
        let rigid = if source == Some(AdaptiveSource::Online) {
            let params = VehicleParams {
                blade_structure: BladeStructure::Rigid,
                ..scenario.vehicle.clone()
            };
            let aero_params = AeroParams {
                model: AeroModelKind::Simple,
                inflow: scenario.aero.inflow.quasi_steady(),
                ..scenario.aero.clone()
            };
            let v = params.build()?;
            let a = Aerodynamics::new(&v.layout, &params, &aero_params)?;
            Some((v, a))
        } else {
            None
        };
        // The step must hold at the fastest the rotors are expected to spin: the hover speed,
        // or a start state's faster rotors.
        let fastest = vehicle
            .layout
            .rotors
            .iter()
            .map(|r| v0[r.idx_v].abs())
            .fold(hover.0.abs(), f64::max);
        let step = super::step::choose(scenario, fastest)?;
        Ok(Self {
            z0,
            step,
            fastest_rotor_speed: fastest,
            hover_speed: hover.0,
            cdm0: hover.1,
            scenario: scenario.clone(),
            vehicle,
            aero,
            rigid,
            recorded,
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

    /// The integrator's step: `simulation.dt`, or the one chosen when it is unset.
    pub fn step(&self) -> &Step {
        &self.step
    }

    /// The rotor speed a chosen step is judged at, before the manoeuvre margin (rad/s): the
    /// hover speed, or a start state's faster rotors.
    pub fn fastest_rotor_speed(&self) -> f64 {
        self.fastest_rotor_speed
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

/// The Euler accelerations (φ̈, θ̈, ψ̈) of the rigid-simple model flying the scenario's reference
/// with its own PVA controller, at every control instant: the adaptive rule's `"recorded"`
/// reading of (36).
pub(super) struct RecordedAcceleration {
    t0: f64,
    dt: f64,
    values: Vec<Vector3<f64>>,
}

impl RecordedAcceleration {
    /// Flies the rigid-simple twin of `scenario`: rigid blades, simple aerodynamics, measured
    /// acceleration feedback, no sensor noise, the same reference, start and control rate.
    fn fly(scenario: &Scenario) -> Result<Self> {
        let mut twin = scenario.clone();
        twin.vehicle.blade_structure = BladeStructure::Rigid;
        twin.aero.model = AeroModelKind::Simple;
        twin.controller.acceleration_feedback = AccelerationFeedback::Measured;
        twin.controller.noise = Noise::default();
        let failed = |reason: String| crate::error::Error::Numerical {
            what: "the rigid-simple run of controller.acceleration_feedback.source = \"recorded\""
                .into(),
            reason,
        };
        let p = Prepared::new(&twin).map_err(|e| failed(e.to_string()))?;
        let mut sim = p.simulation();
        let mut values = vec![sim.measurement().euler[2]];
        let mut none = crate::scenario::NoRecorder;
        while sim.step(None, &mut none)? {
            values.push(sim.measurement().euler[2]);
        }
        if let Some(crate::scenario::Status::Diverged { time, reason }) = sim.status() {
            return Err(failed(format!("it diverged at t = {time} s: {reason}")));
        }
        Ok(Self {
            t0: p.t0,
            dt: 1.0 / scenario.controller.rate_hz,
            values,
        })
    }

    /// The recorded accelerations at time `t`, linear between control instants and held beyond
    /// the last.
    pub(super) fn at(&self, t: f64) -> Vector3<f64> {
        let x = ((t - self.t0) / self.dt).max(0.0);
        let k = x.floor() as usize;
        let last = self.values.len() - 1;
        if k >= last {
            return self.values[last];
        }
        let f = x - k as f64;
        self.values[k] * (1.0 - f) + self.values[k + 1] * f
    }
}

/// `scenario` with its blade pitch calibrated when `aero.calibrate = "pitch_for_omega0"` (None
/// when there is nothing to calibrate): α_s solved so that the hover trim in still air is at
/// the paper model's Ω0, with k of (4) held at its value for the given pitch (the airfoil's
/// polar stays the paper's). Runs and linear models both start from it.
pub fn calibrate(scenario: &Scenario) -> Result<Option<Scenario>> {
    if scenario.aero.calibrate != Calibration::PitchForOmega0
        || scenario.aero.model == AeroModelKind::None
    {
        return Ok(None);
    }
    let mut s = scenario.clone();
    s.aero.induced_drag = InducedDrag::Factor(s.aero.induced_drag_factor(&s.vehicle));
    // In still air and out of ground effect.
    let still_air = AeroParams {
        wind: [0.0; 3],
        ground: None,
        ..s.aero.clone()
    };
    let target = hover_speed(&s.aero, &s.vehicle);
    s.vehicle.blade_pitch = pitch_for_hover_speed(&s.vehicle, &still_air, target)?;
    Ok(Some(s))
}
