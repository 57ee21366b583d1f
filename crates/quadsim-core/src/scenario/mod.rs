//! A scenario: what one run simulates. Plain serde data, read from TOML by the command line and
//! from dicts by Python; every section is optional and defaults to the paper's setup.
//!
//! Sections: `[vehicle]` ([`crate::rotorcraft::vehicle::VehicleParams`]), `[aero]`
//! ([`crate::rotorcraft::aero::AeroParams`]), `[controller]` ([`crate::control::ControllerParams`]),
//! `[reference]` ([`crate::control::reference::ReferenceSpec`]), `[simulation]`
//! ([`simulation::SimulationParams`]) and `[output]` ([`OutputParams`]).

pub mod linear;
pub mod metrics;
pub mod recorder;
pub mod run;
pub mod simulation;

pub use metrics::{Metrics, Status};
pub use recorder::{NoRecorder, Recorder, Sample};
pub use run::Prepared;
pub use simulation::{IntegratorKind, SimulationParams};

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

    /// Checks every section, naming keys as `section.key`.
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate("vehicle")?;
        self.aero.validate("aero", &self.vehicle)?;
        self.controller
            .validate("controller", self.vehicle.rotor_count)?;
        self.reference.validate("reference")?;
        self.simulation
            .validate("simulation", self.controller.rate_hz)?;
        if self.output.name.is_empty() || self.output.name.contains(['/', '\\']) {
            return Err(crate::error::Error::NotAllowed {
                key: "output.name".into(),
                value: format!("\"{}\"", self.output.name),
                allowed: "it must be a non-empty file name without directory separators".into(),
            });
        }
        Ok(())
    }
}
