//! Evaluation of the model's force elements and joint spring-dampers into [`Data::f_ext`] and
//! [`Data::tau`].

use nalgebra::DVector;

use crate::math::spatial::Force;
use crate::multibody::data::Data;
use crate::multibody::model::{Axes, ForceElement, Model};

/// Resets [`Data::f_ext`], then [`add_force_elements`].
pub fn apply_force_elements(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    inputs: &[f64],
) {
    Force::zero_all(&mut data.f_ext);
    add_force_elements(model, data, q, v, tau, inputs);
}

/// Sets [`Data::tau`] to `tau` plus the joint spring-damper torques `−k (q − q_rest) − c q̇`,
/// and adds every force element's wrench (magnitudes read from `inputs`, indexed as
/// [`Model::inputs`]) to [`Data::f_ext`], which keeps what it held: a
/// [`crate::multibody::system::System`] puts the state's external loads there first.
///
/// Requires [`crate::multibody::dynamics::forward_kinematics`] on the same state, for world-axes directions
/// and for moment pairs between bodies with different orientations.
pub fn add_force_elements(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    inputs: &[f64],
) {
    data.tau.copy_from(tau);
    let (joint_tau, q, v) = (data.tau.as_mut_slice(), q.as_slice(), v.as_slice());
    for j in &model.coordinates.springs {
        let s = &j.spring;
        joint_tau[j.idx_v] -= s.stiffness * (q[j.idx_q] - s.rest_angle) + s.damping * v[j.idx_v];
    }
    for (_, fe) in &model.forces {
        match fe {
            ForceElement::PointForce {
                body: Some(b),
                point,
                direction,
                axes,
                magnitude,
            } => {
                let d = body_axes(data, *b, direction, *axes);
                data.f_ext[*b] += Force::at_point(d * magnitude.value(inputs), point);
            }
            ForceElement::Moment {
                body: Some(b),
                direction,
                axes,
                magnitude,
            } => {
                let d = body_axes(data, *b, direction, *axes);
                data.f_ext[*b] += Force::new(d * magnitude.value(inputs), Default::default());
            }
            ForceElement::MomentPair {
                body,
                reaction_body,
                axis,
                magnitude,
            } => {
                let m = magnitude.value(inputs);
                // The axis is fixed in `body`; carry it to world axes, then into the reaction
                // body's axes. A body welded to the world takes (and transmits) nothing.
                let world_axis = match body {
                    Some(b) => data.world_from_body[*b].rot * axis,
                    None => *axis,
                };
                if let Some(b) = body {
                    data.f_ext[*b] += Force::new(axis * m, Default::default());
                }
                if let Some(r) = reaction_body {
                    let n = data.world_from_body[*r].rot.transpose() * world_axis;
                    data.f_ext[*r] += Force::new(-n * m, Default::default());
                }
            }
            // Elements on bodies welded to the world have no effect on the dynamics.
            ForceElement::PointForce { body: None, .. }
            | ForceElement::Moment { body: None, .. } => {}
        }
    }
}

#[inline]
fn body_axes(
    data: &Data,
    b: usize,
    d: &nalgebra::Vector3<f64>,
    axes: Axes,
) -> nalgebra::Vector3<f64> {
    match axes {
        Axes::Body => *d,
        Axes::World => data.world_from_body[b].rot.transpose() * d,
    }
}
