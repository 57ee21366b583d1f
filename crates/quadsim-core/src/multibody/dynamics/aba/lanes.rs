//! ABA's passes over the lane groups ([`crate::multibody::model::lanes`]): the per-body steps of
//! the scalar path ([`super`]), taken with four bodies in the lanes of each value.
//!
//! Each function does for every group what the scalar pass of the same name does for one body,
//! with the same generic steps in the same order. A group's parent is an earlier group (lane by
//! lane) or one scalar body: that body's quantities enter every lane, and what the lanes hand
//! back to it is kept in the group's scratch for the scalar sweep, which adds it in body order.

use nalgebra::{DVector, Vector3};

use super::{
    bias_force, revolute_acceleration, revolute_force, revolute_pivot, revolute_velocity, Bias,
};
use crate::math::lanes::{lanes, F64x4, LANES};
use crate::math::spatial::{Force, Motion, Pose, RigidInertia};
use crate::multibody::data::{Data, LaneScratch};
use crate::multibody::model::lanes::{LaneGroup, LaneParent};
use crate::multibody::model::Model;

/// Value `x` of body `i`, for each of the group's bodies.
#[inline(always)]
fn each<'a, X>(g: &LaneGroup, x: &'a [X]) -> [&'a X; LANES] {
    g.bodies.map(|i| &x[i])
}

/// The group's scratch and, when its parent is a group, the parent's (an earlier group).
#[inline(always)]
fn with_parent(
    lanes: &mut [LaneScratch],
    k: usize,
    parent: LaneParent,
) -> (&mut LaneScratch, Option<&mut LaneScratch>) {
    let (before, from) = lanes.split_at_mut(k);
    let parent = match parent {
        LaneParent::Group(pg) => Some(&mut before[pg]),
        LaneParent::Body(_) => None,
    };
    (&mut from[0], parent)
}

/// Pass 1's placement of group `k`: its bodies' poses and joint axes in root axes, and their
/// rigid inertias there, which start their articulated inertias. They stay in the group's
/// scratch: nothing on the scalar path reads a laned body's (no scalar body hangs from a lane),
/// and [`super::super::body_acceleration`] takes its lane there. Written to the per-body fields
/// as well, an extraction and a store per entry, they were a tenth of the pass.
#[inline(always)]
fn place_group(model: &Model, data: &mut Data, k: usize) -> RigidInertia<F64x4> {
    let g = &model.lanes.groups[k];
    let (before, from) = data.lanes.split_at_mut(k);
    let scratch = &mut from[0];
    // Made in place: made apart and then stored, the pose was a call to `memcpy`.
    let pfb = &scratch.parent_from_body;
    scratch.root_from_body = match g.parent {
        // A root's child: its pose in its parent is its pose in root axes (as on the scalar path).
        LaneParent::Body(p) if model.bodies[p].parent.is_none() => *pfb,
        LaneParent::Body(p) => Pose::gather([&data.root_from_body[p]; LANES]).compose(pfb),
        LaneParent::Group(pg) => before[pg].root_from_body.compose(pfb),
    };
    let x = &scratch.root_from_body;
    scratch.s_root = g.along.in_parent(x);
    let inertia = g.inertia.transformed(x);
    scratch.ia = inertia.to_sym6();
    inertia
}

/// The placement alone, for a factorisation: every group in order.
pub(super) fn place(model: &Model, data: &mut Data) {
    for k in 0..model.lanes.groups.len() {
        place_group(model, data, k);
    }
}

/// The placement from the poses of `placed` (the same model's data after an evaluation at this
/// configuration): its poses and joint axes taken, the rigid inertias made from them.
pub(super) fn place_from(model: &Model, data: &mut Data, placed: &Data) {
    for (k, g) in model.lanes.groups.iter().enumerate() {
        let (from, scratch) = (&placed.lanes[k], &mut data.lanes[k]);
        scratch.root_from_body = from.root_from_body;
        scratch.s_root = from.s_root;
        scratch.ia = g.inertia.transformed(&from.root_from_body).to_sym6();
    }
}

/// Pass 1: placement, velocities, bias accelerations and velocity bias forces, every group in
/// order (parents first).
pub(super) fn place_and_move(model: &Model, data: &mut Data) {
    for (k, g) in model.lanes.groups.iter().enumerate() {
        let inertia = place_group(model, data, k);
        let v_parent = match g.parent {
            LaneParent::Body(p) => Motion::gather([&data.vel_root[p]; LANES]),
            LaneParent::Group(pg) => data.lanes[pg].vel_root,
        };
        let scratch = &mut data.lanes[k];
        let rate = scratch.rate;
        let (v, c, pv) = revolute_velocity(&v_parent, &scratch.s_root, rate, &inertia);
        scratch.vel_root = v;
        scratch.bias_root = c;
        scratch.pa_velocity = pv;
    }
}

/// Pass 2's articulated inertias, every group leaves to root: with `with_bias`, each joint's
/// `Iᴬ c` and `Uᵀ c` too; `armature` as in the scalar pass. A parent group takes its children's
/// `Iᴬ − U Uᵀ/D` here; a scalar parent by [`hand_inertia`]. Returns whether every pivot is
/// positive.
pub(super) fn articulate(
    model: &Model,
    data: &mut Data,
    armature: Option<&DVector<f64>>,
    with_bias: bool,
) -> bool {
    let mut positive = true;
    for (k, g) in model.lanes.groups.iter().enumerate().rev() {
        let (scratch, parent) = with_parent(&mut data.lanes, k, g.parent);
        let bias = scratch.bias_root.to_vector();
        if with_bias {
            scratch.ia_bias = scratch.ia.mul_vec(&bias);
        }
        let joint_armature = armature.map(|a| F64x4::from_fn(|l| a[g.idx_v[l]]));
        let (u, d, d_inv) = revolute_pivot(&scratch.ia, &scratch.s_root, joint_armature);
        scratch.u_col = u;
        scratch.d_inv = d_inv;
        match parent {
            Some(parent) => parent.ia.add_rank1_downdate(&scratch.ia, d_inv, &u),
            // Each lane's term, for the scalar sweep to add in body order.
            None => scratch.ia_parent = scratch.ia.rank1_downdated(d_inv, &u).lanes(),
        }
        if with_bias {
            scratch.u_bias = u.dot(&bias);
        }
        positive &= d.all_positive();
    }
    positive
}

/// Lane `l` of group `k` hands its `Iᴬ − U Uᵀ/D` to its parent, the scalar body `p`: the scalar
/// sweep calls this at the lane's body, in reverse body order
/// ([`crate::multibody::model::lanes::Backward::Hand`]).
#[inline(always)]
pub(super) fn hand_inertia(data: &mut Data, k: usize, l: usize, p: usize) {
    data.ia[p].add(&data.lanes[k].ia_parent[l]);
}

/// Every group's bias force before the sweeps (see [`super::bias_force`]).
pub(super) fn bias_forces(model: &Model, data: &mut Data) {
    for (g, scratch) in model.lanes.groups.iter().zip(data.lanes.iter_mut()) {
        let f = Force::gather(each(g, &data.f_ext));
        scratch.pa = bias_force(&scratch.pa_velocity, &scratch.root_from_body, &f);
    }
}

/// Zero bias forces (a linear solve's start).
pub(super) fn clear_forces(data: &mut Data) {
    let z = Vector3::<F64x4>::zeros();
    for scratch in &mut data.lanes {
        scratch.pa = Force::new(z, z);
    }
}

/// Pass 2's force sweep, every group leaves to root: each joint's `u` and the articulated bias
/// force it hands its parent, added to a parent group's here and kept for a scalar parent.
pub(super) fn sweep_forces(model: &Model, data: &mut Data, tau: &[f64], bias: Bias) {
    for (k, g) in model.lanes.groups.iter().enumerate().rev() {
        let (scratch, parent) = with_parent(&mut data.lanes, k, g.parent);
        let joint_tau = F64x4::from_fn(|l| tau[g.idx_v[l]]);
        let joint_bias = match bias {
            Bias::Included => Some((&scratch.ia_bias, scratch.u_bias)),
            Bias::None => None,
        };
        let (u_scalar, pa_a) = revolute_force(
            joint_tau,
            &scratch.s_root,
            &scratch.pa,
            (&scratch.u_col, scratch.d_inv),
            joint_bias,
        );
        scratch.u_scalar = u_scalar;
        match parent {
            Some(parent) => parent.pa += Force::from_vector(&pa_a),
            None => scratch.pa_parent = lanes(&pa_a),
        }
    }
}

/// Pass 3, every group root to leaves: the joint accelerations into `qdd`, and the bodies'
/// accelerations (root axes) into their scratch.
pub(super) fn sweep_accelerations(model: &Model, data: &mut Data, qdd: &mut [f64], bias: Bias) {
    for (k, g) in model.lanes.groups.iter().enumerate() {
        let a_parent = match g.parent {
            LaneParent::Body(p) => Motion::gather([&data.acc_root[p]; LANES]),
            LaneParent::Group(pg) => data.lanes[pg].acc_root,
        };
        let scratch = &mut data.lanes[k];
        let a_prime = match bias {
            Bias::Included => a_parent + scratch.bias_root,
            Bias::None => a_parent,
        };
        let (a, acc) = revolute_acceleration(
            &a_prime,
            scratch.u_scalar,
            (&scratch.u_col, scratch.d_inv),
            &scratch.s_root,
        );
        scratch.acc_root = acc;
        for (&iv, a) in g.idx_v.iter().zip(a.to_array()) {
            qdd[iv] = a;
        }
    }
}
