//! Ground effect: a ground plane and Cheeseman & Bennett's thrust factor (docs/physics.md §3).

use serde::{Deserialize, Serialize};

/// A ground plane under the vehicle, for ground effect.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundPlane {
    /// Height of the ground plane in world Z (m).
    pub height: f64,
}

/// Cheeseman & Bennett's ground-effect thrust factor, `T/T∞ = 1 / (1 − (R / 4z)²)`, for a
/// rotor of radius `radius` with its hub `z` above the ground (ARC R&M 3021, 1955: the image
/// method with uniform inflow, at constant power). Below z/R = 0.5, where the image model has no
/// meaning, it is held at its value there, 4/3.
pub fn ground_effect_factor(z: f64, radius: f64) -> f64 {
    let x = (z / radius).max(0.5);
    1.0 / (1.0 - 1.0 / (16.0 * x * x))
}
