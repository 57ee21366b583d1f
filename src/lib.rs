//! Helpers shared by quadsim's end-to-end tests, benchmarks and studies: reproducible random
//! states, small test trees, and the studies' series and differences ([`study`]).

pub mod study;

use nalgebra::{DVector, UnitQuaternion, Vector3};
use quadsim_core::multibody::model::{JointType, Model};

pub use quadsim_core::math::rng::SplitMix64;

/// A random state of `model`: angles in ±π, positions in ±1 m, unit quaternions, velocities in
/// ±`speed` (rotor spins in ±500 rad/s when `speed` ≥ 1), plus random joint torques and inputs.
pub fn random_state(
    model: &Model,
    seed: u64,
    speed: f64,
) -> (DVector<f64>, DVector<f64>, DVector<f64>, Vec<f64>) {
    let mut rng = SplitMix64::new(seed);
    let mut q = DVector::zeros(model.nq);
    for b in &model.bodies {
        match b.joint {
            JointType::Revolute { .. } => q[b.idx_q] = rng.uniform(-3.1, 3.1),
            JointType::Free => {
                for k in 0..3 {
                    q[b.idx_q + k] = rng.uniform(-1.0, 1.0);
                }
                let axis = Vector3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                );
                let quat = UnitQuaternion::from_scaled_axis(axis * 2.0);
                q[b.idx_q + 3] = quat.w;
                q[b.idx_q + 4] = quat.i;
                q[b.idx_q + 5] = quat.j;
                q[b.idx_q + 6] = quat.k;
            }
        }
    }
    let v = DVector::from_fn(model.nv, |_, _| rng.uniform(-speed, speed));
    let tau = DVector::from_fn(model.nv, |_, _| rng.uniform(-0.01, 0.01));
    let inputs = (0..model.inputs.len())
        .map(|_| rng.uniform(-0.1, 0.1))
        .collect();
    (q, v, tau, inputs)
}

use quadsim_core::multibody::model::{BodyDescription, InertiaDescription, JointKind, Placement};
use quadsim_core::rotorcraft::VehicleLayout;

/// A body description with diagonal inertia about its centre of mass, for small test trees.
pub fn body(
    name: &str,
    parent: Option<&str>,
    joint: JointKind,
    placement: Placement,
    mass: f64,
    com: [f64; 3],
    inertia_diag: [f64; 3],
) -> BodyDescription {
    let [a, b, c] = inertia_diag;
    BodyDescription {
        name: name.into(),
        parent: parent.map(str::to_string),
        joint_name: format!("{name}_joint"),
        joint,
        placement,
        inertia: InertiaDescription {
            mass,
            com,
            inertia: [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
        },
        shape: None,
    }
}

/// The revolute joint about `axis` with no spring.
pub fn revolute(axis: [f64; 3]) -> JointKind {
    JointKind::Revolute { axis, spring: None }
}

/// Sets every rotor spin of a vehicle to `omega` × the rotor's spin sign (rotor 1
/// counter-clockwise), i.e. the hover-like spin pattern of docs/physics.md §1.
pub fn spin_rotors(layout: &VehicleLayout, v: &mut DVector<f64>, omega: f64) {
    for r in &layout.rotors {
        v[r.idx_v] = r.spin_sign * omega;
    }
}

/// Sets every flap hinge angle of a vehicle to `angle` (rad).
pub fn deflect_flaps(layout: &VehicleLayout, q: &mut DVector<f64>, angle: f64) {
    for h in layout.hinges() {
        q[h.idx_q] = angle;
    }
}
