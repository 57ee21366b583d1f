//! A scenario: what one run simulates. Plain serde data, read from TOML by the command line and
//! from dicts by Python; every section is optional and defaults to the paper's setup.
//!
//! Sections: `[vehicle]` ([`crate::rotorcraft::vehicle::VehicleParams`]), `[aero]`
//! ([`crate::rotorcraft::aero::AeroParams`]), `[controller]` ([`crate::control::ControllerParams`]),
//! `[reference]` ([`crate::control::reference::ReferenceSpec`]), `[simulation]`
//! ([`simulation::SimulationParams`]), `[output]` ([`OutputParams`]) and `[initial]`
//! ([`initial::InitialState`]).

pub mod controller;
pub mod initial;
pub mod linear;
pub mod metrics;
pub mod prepared;
pub mod recorder;
pub mod run;
pub mod simulation;
pub mod step;

pub use controller::PvaLoop;
pub use initial::{InitialState, StateOverrides};
pub use metrics::{Metrics, Status};
pub use prepared::Prepared;
pub use recorder::{NoRecorder, Recorder, Sample};
pub use run::Simulation;
pub use simulation::{IntegratorKind, SimulationParams};
pub use step::{Step, StepRule};

use serde::{Deserialize, Serialize};

use crate::control::reference::ReferenceSpec;
use crate::control::ControllerParams;
use crate::error::Result;
use crate::rotorcraft::aero::AeroParams;
use crate::rotorcraft::vehicle::VehicleParams;

/// A scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: VehicleParams,
    /// The aerodynamics.
    pub aero: AeroParams,
    /// The controller.
    pub controller: ControllerParams,
    /// The reference trajectory.
    pub reference: ReferenceSpec,
    /// Integration, duration, logging, metrics.
    pub simulation: SimulationParams,
    /// What `quadsim run` writes.
    pub output: OutputParams,
    /// Where the run starts (default: trimmed hover).
    #[serde(skip_serializing_if = "InitialState::is_default")]
    pub initial: InitialState,
}

/// The `[output]` section: which files `quadsim run` writes (the directory is a command-line
/// option).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputParams {
    /// Write the MCAP log.
    pub mcap: bool,
    /// Write the CSV time series.
    pub csv: bool,
    /// Name of the run's files (without extension).
    pub name: String,
}

impl Default for OutputParams {
    fn default() -> Self {
        Self {
            mcap: true,
            csv: true,
            name: "run".into(),
        }
    }
}

impl Scenario {
    /// The built-in default scenario: the paper's elastic-bladed quadrotor.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Where the structure sits for its hover trim: at the reference's start when a ground
    /// plane makes the height matter, else at the origin (the dynamics do not depend on the
    /// position there, and trimming at the origin keeps the arithmetic of every earlier run).
    pub fn trim_position(&self) -> [f64; 3] {
        match self.aero.ground {
            Some(_) => self.reference.initial_position().into(),
            None => [0.0; 3],
        }
    }

    /// Checks every section, naming keys as `section.key`.
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate("vehicle")?;
        self.aero.validate("aero", &self.vehicle)?;
        self.controller
            .validate("controller", self.vehicle.rotor_count)?;
        self.reference.validate("reference")?;
        self.simulation
            .validate("simulation", self.controller.rate_hz)?;
        self.check_hover_exists()?;
        if self.output.name.is_empty() || self.output.name.contains(['/', '\\']) {
            return Err(crate::error::Error::NotAllowed {
                key: "output.name".into(),
                value: format!("\"{}\"", self.output.name),
                allowed: "it must be a non-empty file name without directory separators".into(),
            });
        }
        Ok(())
    }

    /// A run with aerodynamics starts trimmed in hover, and the PVA controller's counter-drag
    /// (33) needs the hover speed Ω0 and drag moment CDM_0: both need weight, air and a positive
    /// hover lift coefficient C_L(α_s). Without them Ω0 is 0, infinite or NaN, and the first
    /// evaluation would see a non-finite state; so these are refused here, naming the key.
    fn check_hover_exists(&self) -> Result<()> {
        use crate::control::ControllerKind;
        use crate::error::Error;
        use crate::rotorcraft::aero::AeroModelKind;
        let with_aero = self.aero.model != AeroModelKind::None;
        let why = if with_aero {
            "with aerodynamics (aero.model other than \"none\") the run starts trimmed in hover"
        } else if self.controller.kind == ControllerKind::Pva {
            "the PVA controller's counter-drag (33) needs the hover speed and drag moment"
        } else {
            return Ok(());
        };
        let positive = |key: &str, value: f64, what: &str| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(Error::OutOfRange {
                    key: key.into(),
                    value,
                    allowed: format!(
                        "it must be > 0: {why}, and {what}; for a run without weight or air use aero.model = \"none\" and controller.kind = \"none\""
                    ),
                })
            }
        };
        positive(
            "vehicle.gravity",
            self.vehicle.gravity,
            "without weight the hover speed is 0",
        )?;
        positive(
            "aero.air_density",
            self.aero.air_density,
            "without air no rotor speed gives lift",
        )?;
        let cl = self.aero.hover_lift_coefficient(&self.vehicle);
        if !(cl.is_finite() && cl > 0.0) {
            return Err(Error::OutOfRange {
                key: "vehicle.blade_pitch".into(),
                value: self.vehicle.blade_pitch,
                allowed: format!(
                    "it must give a positive hover lift coefficient C_L(α_s) = aero.lift_coefficient_zero + aero.lift_slope · blade_pitch (here {cl:.4}): {why}, and the blades give no lift at this pitch"
                ),
            });
        }
        Ok(())
    }
}
