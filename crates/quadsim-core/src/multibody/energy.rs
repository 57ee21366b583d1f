//! Conserved quantities of the tree: mechanical energy and spatial momentum. They are the
//! yardsticks of the conservation tests, and of any user who wants to check an integrator.

use nalgebra::DVector;

use crate::math::spatial::Force;
use crate::multibody::data::Data;
use crate::multibody::model::Model;

/// Mechanical energy split into its parts (J).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// Σ ½ vᵢᵀ Iᵢ vᵢ.
    pub kinetic: f64,
    /// −Σ mᵢ g · cᵢ (zero at the world origin).
    pub gravity: f64,
    /// Σ ½ k (q − q_rest)² over joint springs.
    pub spring: f64,
}

impl Energy {
    /// Kinetic plus potential energy.
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.spring
    }
}

/// Mechanical energy at the state last passed to [`crate::multibody::dynamics::forward_kinematics`]
/// (`q` supplies the spring deflections).
pub fn energy(model: &Model, data: &Data, q: &DVector<f64>) -> Energy {
    let mut e = Energy {
        kinetic: 0.0,
        gravity: 0.0,
        spring: 0.0,
    };
    for (i, b) in model.bodies.iter().enumerate() {
        e.kinetic += b.inertia.kinetic_energy(&data.vel[i]);
        let com = data.world_from_body[i].transform_point(&b.inertia.com);
        e.gravity -= b.inertia.mass * model.gravity.dot(&com);
        if let Some(s) = &b.spring {
            let dq = q[b.idx_q] - s.rest_angle;
            e.spring += 0.5 * s.stiffness * dq * dq;
        }
    }
    e
}

/// Total spatial momentum in world axes about the world origin: `[angular; linear]`
/// (kg m²/s, kg m/s).
pub fn momentum(model: &Model, data: &Data) -> Force {
    let mut h = Force::ZERO;
    for (i, b) in model.bodies.iter().enumerate() {
        h += data.world_from_body[i].act_force(&b.inertia.mul_motion(&data.vel[i]));
    }
    h
}
