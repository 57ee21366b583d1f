//! Linear models of a scenario's vehicle, at hover or at rest, labelled by its layout.

use nalgebra::DVector;

use crate::analysis::linearize::{linearize, modes, LinearModel, Mode};
use crate::error::Result;
use crate::multibody::system::System;
use crate::rotorcraft::aero::{AeroModelKind, AeroParams, Aerodynamics};
use crate::rotorcraft::observation::VehicleObservation;
use crate::rotorcraft::trim::hover_trim_at;
use crate::rotorcraft::vehicle::VehicleParams;
use crate::rotorcraft::Vehicle;
use crate::scenario::Scenario;

/// Where to linearise a scenario's vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OperatingPoint {
    /// Hover trim ([`crate::rotorcraft::trim::hover_trim`]) with the scenario's aerodynamics and
    /// gravity, in still air.
    Hover,
    /// At rest and not rotating, in vacuum and without gravity: the structural modes.
    Rest,
}

/// A scenario's vehicle linearised, with the vehicle it was made from (for its labels).
#[derive(Clone, Debug)]
pub struct LinearizedVehicle {
    /// The linear model.
    pub linear: LinearModel,
    /// The vehicle at its operating point (gravity removed at rest).
    pub vehicle: Vehicle,
}

impl LinearizedVehicle {
    /// The modes of the linear model, labelled by the vehicle's layout.
    pub fn modes(&self) -> Result<Vec<Mode>> {
        modes(&self.linear, &self.vehicle.layout)
    }
}

/// Linearises a scenario's vehicle about `point`.
pub fn linearize_scenario(scenario: &Scenario, point: OperatingPoint) -> Result<LinearizedVehicle> {
    scenario.validate()?;
    let calibrated = crate::scenario::prepared::calibrate(scenario)?;
    let scenario = calibrated.as_ref().unwrap_or(scenario);
    let (vehicle, aero_params) = match point {
        // In still air, as a run starts (docs/physics.md §3): a horizontal wind has no level
        // hover to linearise about.
        OperatingPoint::Hover => (
            scenario.vehicle.clone(),
            AeroParams {
                wind: [0.0; 3],
                ..scenario.aero.clone()
            },
        ),
        OperatingPoint::Rest => (
            VehicleParams {
                gravity: 0.0,
                ..scenario.vehicle.clone()
            },
            AeroParams {
                model: AeroModelKind::None,
                structure_drag: 0.0,
                ..scenario.aero.clone()
            },
        ),
    };
    let built = vehicle.build()?;
    let model = &built.model;
    let aero = Aerodynamics::new(&built.layout, &vehicle, &aero_params)?;
    let (q0, v0, z0, u0) = match point {
        OperatingPoint::Hover => {
            let trim = hover_trim_at(&built, &vehicle, &aero_params, scenario.trim_position())?;
            let z0 = aero.hover_states(&trim.rotor_inflow);
            (trim.q, trim.v, z0, trim.motor_torques)
        }
        OperatingPoint::Rest => (
            model.neutral_configuration(),
            DVector::zeros(model.nv),
            // Without aerodynamic loads there are no inflow states.
            aero.hover_states(&[]),
            vec![0.0; model.inputs.len()],
        ),
    };
    let mut system = System::with_loads(model, &aero, DVector::zeros(model.nv), u0.clone())?;
    let observation = VehicleObservation {
        model,
        layout: &built.layout,
    };
    let linear = linearize(&mut system, &observation, &q0, &v0, &z0, &u0);
    Ok(LinearizedVehicle {
        linear,
        vehicle: built,
    })
}
