//! The composite-rigid-body algorithm (Featherstone 2008, Table 6.2): the joint-space mass matrix.

use nalgebra::Vector3;

use super::project_force;
use crate::math::spatial::{mat_mul_motion, transform_inertia_to_parent, Force, Motion};
use crate::multibody::data::Data;
use crate::multibody::model::{JointType, Model};

/// Fills [`Data::mass_matrix`] with `H(q)` for the poses set by [`super::forward_kinematics`].
///
/// Composite inertias accumulate leaves-to-root; each joint's columns of H are then its
/// composite-inertia wrenches `Iᶜ S` carried up the tree and projected on each ancestor's motion
/// subspace. Entries between joints on different branches are structurally zero; [`Data::new`]
/// zeroes them and this function never writes them.
pub fn crba(model: &Model, data: &mut Data) {
    for (i, b) in model.bodies.iter().enumerate() {
        data.composite[i] = b.spatial_inertia;
    }
    let mut col = [0.0; 6];
    for (i, b) in model.bodies.iter().enumerate().rev() {
        let ic = data.composite[i];
        for k in 0..b.joint.nv() {
            let s = match b.joint {
                JointType::Revolute { axis, .. } => {
                    Motion::new(axis.into_inner(), Vector3::zeros())
                }
                JointType::Free => {
                    let mut e = [0.0; 6];
                    e[k] = 1.0;
                    Motion::from_vector(&nalgebra::Vector6::from(e))
                }
            };
            let mut f: Force = mat_mul_motion(&ic, &s);
            let column = b.idx_v + k;
            let mut j = i;
            loop {
                let bj = &model.bodies[j];
                project_force(&bj.joint, &f, &mut col);
                for (r, &h) in col.iter().enumerate().take(bj.joint.nv()) {
                    data.mass_matrix[(bj.idx_v + r, column)] = h;
                    data.mass_matrix[(column, bj.idx_v + r)] = h;
                }
                match bj.parent {
                    Some(p) => {
                        f = data.parent_from_body[j].act_force(&f);
                        j = p;
                    }
                    None => break,
                }
            }
        }
        if let Some(p) = b.parent {
            data.composite[p] += transform_inertia_to_parent(&data.parent_from_body[i], &ic);
        }
    }
}
