//! A scenario: what one run simulates. Plain serde data, read from TOML by the command line and
//! from dicts by Python; every section is optional and defaults to the paper's setup.
//!
//! Only the `[vehicle]` section exists so far (see [`crate::vehicle::VehicleParams`] for its keys).

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::model::Model;
use crate::vehicle::VehicleParams;

/// A scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: VehicleParams,
}

impl Scenario {
    /// The built-in default scenario: the paper's elastic-bladed quadrotor.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Validates the scenario and compiles its vehicle.
    pub fn model(&self) -> Result<Model> {
        self.vehicle.build()?.compile()
    }
}
