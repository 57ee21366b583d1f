//! The recorder trait: where a run's samples go at the log rate (MCAP and CSV writers in
//! quadsim-io, in-memory arrays), and the sample they get.

use nalgebra::DVector;

use crate::control::reference::RefSample;
use crate::control::{Measurement, TorqueBreakdown};
use crate::multibody::data::Data;
use crate::multibody::model::Model;
use crate::rotorcraft::aero::AeroOutput;
use crate::rotorcraft::layout::VehicleLayout;

/// One logged instant, handed to every [`Recorder`].
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// The model.
    pub model: &'a Model,
    /// Its layout.
    pub layout: &'a VehicleLayout,
    /// Configuration.
    pub q: &'a DVector<f64>,
    /// Velocity.
    pub v: &'a DVector<f64>,
    /// Kinematics and loads at (q, v) (poses, velocities, accelerations of every body).
    pub data: &'a Data,
    /// Aerodynamic loads.
    pub aero: &'a AeroOutput,
    /// The aerodynamics' own states: the Pitt-Peters inflow (ν₀, ν_x, ν_y) of each rotor (m/s),
    /// empty for the other inflow models.
    pub inflow_state: &'a [f64],
    /// The DC motors' currents over the coming control period (A), empty with ideal motors.
    pub motor_current: &'a [f64],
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
