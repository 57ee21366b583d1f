//! The articulated-body algorithm (Featherstone 2008, Table 7.1), O(n) forward dynamics.

use nalgebra::{Matrix6, Vector6};

use super::{remove_gravity, world_acceleration, write6};
use crate::data::Data;
use crate::model::{JointType, Model};
use crate::spatial::{mat_mul_motion, transform_inertia_to_parent, Force, Motion};

/// Forward dynamics: fills [`Data::qdd`] and [`Data::acc`] from the state set by
/// [`super::forward_kinematics`], the generalised forces [`Data::tau`] and the external wrenches
/// [`Data::f_ext`].
///
/// Solves `H(q) q̈ = τ + Jᵀ f_ext − C(q, q̇)` without forming H. Free joints take the 6×6
/// articulated inertia's Cholesky factorisation (it is always positive definite for positive
/// masses); revolute joints take the scalar `D = sᵀ Iᴬ s`. The function performs no heap
/// allocation.
pub fn aba(model: &Model, data: &mut Data) {
    // Pass 1b: rigid-body inertias and bias forces pᵢ = vᵢ ×* Iᵢvᵢ − f_extᵢ.
    for (i, b) in model.bodies.iter().enumerate() {
        let v = data.vel[i];
        data.ia[i] = b.spatial_inertia;
        data.pa[i] = v.cross_force(&b.inertia.mul_motion(&v)) - data.f_ext[i];
    }
    // Pass 2: articulated inertias, leaves to root.
    for (i, b) in model.bodies.iter().enumerate().rev() {
        let ia = data.ia[i];
        let pa = data.pa[i];
        let (ia_child, pa_child) = match b.joint {
            JointType::Revolute { axis } => {
                let s = axis.into_inner();
                let u = ia.fixed_view::<6, 3>(0, 0) * s;
                let d_inv = 1.0 / s.dot(&u.fixed_rows::<3>(0));
                let u_scalar = data.tau[b.idx_v] - s.dot(&pa.ang);
                data.u_col[i] = u;
                data.d_inv[i] = d_inv;
                data.u_scalar[i] = u_scalar;
                if b.parent.is_none() {
                    continue;
                }
                let ia_a = ia - u * u.transpose() * d_inv;
                let pa_a = pa
                    + mat_mul_motion(&ia_a, &data.bias[i])
                    + Force::from_vector(&(u * (u_scalar * d_inv)));
                (ia_a, pa_a)
            }
            JointType::Free => {
                let tau6 = Vector6::from_column_slice(&data.tau.as_slice()[b.idx_v..b.idx_v + 6]);
                let rhs = tau6 - pa.to_vector();
                let chol = ia.cholesky().expect(
                    "articulated inertia of a body with positive mass is positive definite",
                );
                data.free_acc[i] = chol.solve(&rhs);
                if b.parent.is_none() {
                    continue;
                }
                (Matrix6::zeros(), Force::from_vector(&tau6))
            }
        };
        let p = b.parent.expect("handled above");
        let x = &data.parent_from_body[i];
        data.ia[p] += transform_inertia_to_parent(x, &ia_child);
        data.pa[p] += x.act_force(&pa_child);
    }
    // Pass 3: accelerations, root to leaves.
    let a0 = world_acceleration(model);
    for (i, b) in model.bodies.iter().enumerate() {
        let x = &data.parent_from_body[i];
        let a_parent = match b.parent {
            Some(p) => data.acc[p],
            None => a0,
        };
        let a_prime: Motion = x.inv_act_motion(&a_parent) + data.bias[i];
        match b.joint {
            JointType::Revolute { axis } => {
                let u = &data.u_col[i];
                let qdd = (data.u_scalar[i] - u.dot(&a_prime.to_vector())) * data.d_inv[i];
                data.qdd[b.idx_v] = qdd;
                data.acc[i] =
                    a_prime + Motion::new(axis.into_inner() * qdd, nalgebra::Vector3::zeros());
            }
            JointType::Free => {
                let a = data.free_acc[i];
                write6(
                    &mut data.qdd.as_mut_slice()[b.idx_v..],
                    &(a - a_prime.to_vector()),
                );
                data.acc[i] = Motion::from_vector(&a);
            }
        }
    }
    remove_gravity(model, data);
}
