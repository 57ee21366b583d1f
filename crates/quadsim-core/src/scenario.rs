//! A scenario: what one run simulates. Plain serde data, read from TOML by the command line and
//! from dicts by Python; every section is optional and defaults to the paper's setup.
//!
//! Sections so far: `[vehicle]` ([`crate::vehicle::VehicleParams`]) and `[aero]`
//! ([`crate::aero::AeroParams`]).

use serde::{Deserialize, Serialize};

use crate::aero::{AeroParams, Aerodynamics};
use crate::error::Result;
use crate::model::Model;
use crate::vehicle::VehicleParams;

/// A scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: VehicleParams,
    /// The aerodynamics.
    pub aero: AeroParams,
}

impl Scenario {
    /// The built-in default scenario: the paper's elastic-bladed quadrotor.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Checks every section, naming keys as `section.key`.
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate("vehicle")?;
        self.aero.validate("aero", &self.vehicle)
    }

    /// Validates the scenario and compiles its vehicle.
    pub fn model(&self) -> Result<Model> {
        self.vehicle.build()?.compile()
    }

    /// The compiled aerodynamics of the scenario's vehicle `model`.
    pub fn aerodynamics(&self, model: &Model) -> Result<Aerodynamics> {
        Aerodynamics::new(model, &self.vehicle, &self.aero)
    }
}
