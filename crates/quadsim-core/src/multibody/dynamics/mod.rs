//! Rigid-body tree algorithms on a [`Model`] with scratch in [`Data`] (Featherstone 2008):
//!
//! - [`forward_kinematics`]: poses and velocities of every body (pass 1 of ABA and RNEA), and
//!   [`forward_velocities`], the velocities alone at poses already made;
//! - [`aba`]: forward dynamics in O(n), the articulated-body algorithm (Featherstone Table 7.1),
//!   and [`aba_at_same_state`], its force sweeps alone for new forces at the same state;
//! - [`factor_articulated`] (or [`factor_articulated_placed`], from an evaluation's poses) and
//!   [`solve_articulated`]: `(H(q) + A) x = b` in O(n) by ABA's factors, A a diagonal
//!   joint-space armature (the stiff integrator's linear solves);
//! - [`rnea`]: inverse dynamics, the recursive Newton-Euler algorithm (Table 5.1);
//! - [`crba`]: the joint-space mass matrix, the composite-rigid-body algorithm (Table 6.2).
//!
//! ABA is what the simulator integrates; CRBA + RNEA solve the same equations
//! `H(q) q̈ + C(q, q̇) = τ + J(q)ᵀ f_ext` a second, independent way, and the test suite holds the
//! two to agree to 1e-10.
//!
//! Gravity enters as a fictitious upward acceleration of the world, `a₀ = −g` (Featherstone
//! §5.3), which is exact and costs nothing per body; the body accelerations stored in
//! [`Data::acc`] have it removed again, so they are the true accelerations an accelerometer-free
//! observer would see (what the PVA controller feeds back).

mod aba;
mod crba;
mod rnea;

pub use aba::{
    aba, aba_at_same_state, factor_articulated, factor_articulated_placed, solve_articulated,
};
pub use crba::crba;
pub use rnea::rnea;

use nalgebra::{DVector, Quaternion, Unit, UnitQuaternion, Vector3, Vector6};

use crate::math::axis::{then_revolute, CoordinateAxis};
use crate::math::lanes::{F64x4, LANES};
use crate::math::spatial::{rotation_about, Force, Motion, Pose};
use crate::math::trig::sin_cos_each;
use crate::multibody::data::Data;
use crate::multibody::model::lanes::LaneParent;
use crate::multibody::model::{JointType, Model};

/// The joint transform `joint_from_body` for the coordinates `q` of one joint.
#[inline]
pub(crate) fn joint_pose(joint: &JointType, q: &[f64]) -> Pose {
    match joint {
        JointType::Revolute { axis, .. } => Pose::new(rotation_about(axis, q[0]), Vector3::zeros()),
        JointType::Free => {
            let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]));
            Pose::new(
                quat.to_rotation_matrix().into_inner(),
                Vector3::new(q[0], q[1], q[2]),
            )
        }
    }
}

/// The joint's spatial velocity `S q̇` in body axes.
///
/// Always inlined: returned from a call, the motion was written to the stack piecewise and read
/// back whole, a store-forwarding stall on every body's velocity (a fifth of its time).
#[inline(always)]
pub(crate) fn joint_motion(joint: &JointType, v: &[f64]) -> Motion {
    match joint {
        JointType::Revolute { axis, along } => {
            Motion::new(revolute_rate(axis, along, v[0]), Vector3::zeros())
        }
        JointType::Free => Motion::new(
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        ),
    }
}

/// Body `i`'s joint's spatial velocity `S q̇` in body axes, from what [`forward_kinematics`]
/// kept: a revolute joint's rate, or a free joint's body velocity (a free joint is a root,
/// checked on compile, so its body's velocity is its joint's). The same bits as
/// [`joint_motion`] of the state's `q̇`.
#[inline]
pub(crate) fn kept_joint_motion(model: &Model, data: &Data, i: usize) -> Motion {
    match model.bodies[i].joint {
        JointType::Revolute { axis, along } => Motion::new(
            revolute_rate(&axis, &along, data.joint_rate[i]),
            Vector3::zeros(),
        ),
        JointType::Free => data.vel[i],
    }
}

/// A revolute joint's angular velocity `a q̇` in its own axes, by the coordinate axis where the
/// axis is one (the same numbers).
#[inline]
fn revolute_rate(
    axis: &Unit<Vector3<f64>>,
    along: &Option<CoordinateAxis>,
    rate: f64,
) -> Vector3<f64> {
    match along {
        Some(k) => k.times(rate),
        None => axis.into_inner() * rate,
    }
}

/// Writes `Sᵀ f` (the joint-space projection of a body-axes wrench) into `out`.
#[inline]
pub(crate) fn project_force(joint: &JointType, f: &Force, out: &mut [f64]) {
    match joint {
        JointType::Revolute { axis, .. } => out[0] = axis.dot(&f.ang),
        JointType::Free => {
            out[..3].copy_from_slice(f.ang.as_slice());
            out[3..6].copy_from_slice(f.lin.as_slice());
        }
    }
}

/// The fictitious world acceleration `a₀ = [0; −g]` that stands in for gravity.
#[inline]
pub(crate) fn world_acceleration(model: &Model) -> Motion {
    Motion::new(Vector3::zeros(), -model.gravity)
}

/// Removes the fictitious gravity acceleration from each body's acceleration (RNEA's).
#[inline]
pub(crate) fn remove_gravity(model: &Model, data: &mut Data) {
    for (acc, pose) in data.acc.iter_mut().zip(&data.world_from_body) {
        acc.lin += pose.rot.transpose() * model.gravity;
    }
}

/// Body `i`'s true spatial acceleration (gravity not included), body axes, from the last
/// [`aba`] on `data` (or [`forward_dynamics`]): its root-axes acceleration turned to the body's
/// axes, with the fictitious gravity removed as [`rnea`] removes it from [`Data::acc`].
#[inline]
pub fn body_acceleration(model: &Model, data: &Data, i: usize) -> Motion {
    // A laned body's root-axes pose and acceleration are in its lane group's scratch alone.
    let (x, a) = match model.lanes.lane_of[i] {
        Some((g, l)) => {
            let lanes = &data.lanes[g];
            (lanes.root_from_body.lanes()[l], lanes.acc_root.lanes()[l])
        }
        None => (data.root_from_body[i], data.acc_root[i]),
    };
    let mut acc = x.inv_act_motion(&a);
    acc.lin += data.world_from_body[i].rot.transpose() * model.gravity;
    acc
}

/// Pass 1: computes every body's pose ([`Data::parent_from_body`], [`Data::world_from_body`])
/// and spatial velocity ([`Data::vel`]), and keeps each revolute joint's rate for ABA and RNEA
/// (which form their velocity-product accelerations `cᵢ = vᵢ × S q̇ᵢ` from it, each in its own
/// axes: ABA in root axes, RNEA in body axes).
///
/// `q` and `v` must have the model's `nq` and `nv` entries (checked by the callers that take user
/// input, with [`crate::multibody::system::check_state`]).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &DVector<f64>, v: &DVector<f64>) {
    make_kinematics(model, data, q, v, Extent::Full);
}

/// How much of the kinematics [`make_kinematics`] makes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Extent {
    /// All of [`forward_kinematics`].
    Full,
    /// What ABA and the force elements read, for an integrator stage of a tree whose loads
    /// read only the roots' kinematics
    /// ([`crate::multibody::system::Loads::reads_non_root_kinematics`]): every
    /// body's pose in its parent (a laned body's in its group's scratch alone: written per
    /// body, the four lanes' extraction and stores were 2 % of a bare tree's RK4 step) and joint
    /// rate, the roots' velocities, and the world poses of the bodies in
    /// [`Model::stage_posed`]. ABA makes its own poses and velocities, in root
    /// axes; the other bodies' world poses and body-axes velocities are for the loads and the
    /// logs (a fifth of a bare tree's evaluation: docs/performance.md, "Stop 29"), and
    /// [`complete_kinematics`] makes them.
    Stage,
}

/// [`forward_kinematics`], or with [`Extent::Stage`] only its part that a bare tree's dynamics
/// read; that part is the same bits either way.
pub(crate) fn make_kinematics(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    extent: Extent,
) {
    let (q, v) = (q.as_slice(), v.as_slice());
    // The revolute joints' sines and cosines first, side by side in vector lanes (a loop of
    // their own, as the aerodynamics' arctangents): the same bits as one call per joint.
    for r in &model.coordinates.revolute {
        data.joint_angle[r.body..][..r.len].copy_from_slice(&q[r.idx_q..][..r.len]);
    }
    sin_cos_each(&data.joint_angle, &mut data.joint_sin, &mut data.joint_cos);
    let full = extent == Extent::Full;
    // The scalar bodies first: none hangs from a lane group, which holds whole subtrees.
    for &i in &model.lanes.scalar {
        let b = &model.bodies[i];
        let pfb = match b.joint {
            JointType::Revolute { axis, along } => then_revolute(
                &b.parent_from_joint,
                &axis,
                along,
                data.joint_sin[i],
                data.joint_cos[i],
            ),
            JointType::Free => {
                let joint = joint_pose(&b.joint, &q[b.idx_q..]);
                // A free joint at the world's origin (a vehicle's root): composing with the
                // identity would give the same numbers, but for the sign of an exact zero.
                if b.parent_from_joint == Pose::IDENTITY {
                    joint
                } else {
                    b.parent_from_joint.compose(&joint)
                }
            }
        };
        // The world pose from the pose in registers: read back from where it was just
        // stored, it stalled store forwarding.
        if full || model.stage_posed[i] {
            data.world_from_body[i] = in_world(model, data, i, &pfb);
        }
        data.parent_from_body[i] = pfb;
        if full || b.parent.is_none() {
            place_velocity(model, data, i, v);
        } else {
            data.joint_rate[i] = v[b.idx_v];
        }
    }
    lane_kinematics(model, data, v, full);
}

/// [`make_kinematics`] of the lane groups, parents first, four bodies at a time by the scalar
/// path's operations (the same bits): each body's pose in its parent, its world pose where
/// `full` or [`Model::stage_posed`] asks for it, and with `full` its velocity. Kept in the
/// groups' scratch, where ABA and a child group read them, and written per body.
///
/// Why: one body at a time, a laned body's products left three quarters of the vector width
/// idle, and the kinematics were a sixth of a bare tree's integrator stage.
fn lane_kinematics(model: &Model, data: &mut Data, v: &[f64], full: bool) {
    for (k, g) in model.lanes.groups.iter().enumerate() {
        let (before, from) = data.lanes.split_at_mut(k);
        let scratch = &mut from[0];
        let (s, c) = (
            F64x4::from_fn(|l| data.joint_sin[g.bodies[l]]),
            F64x4::from_fn(|l| data.joint_cos[g.bodies[l]]),
        );
        let pfb = g.along.then_rotation(&g.parent_from_joint, s, c);
        scratch.parent_from_body = pfb;
        let posed = g.bodies.map(|i| full || model.stage_posed[i]);
        if posed.contains(&true) {
            let world = match g.parent {
                LaneParent::Body(p) => Pose::gather([&data.world_from_body[p]; LANES]),
                LaneParent::Group(pg) => before[pg].world_from_body,
            }
            .compose(&pfb);
            scratch.world_from_body = world;
            for ((&i, x), posed) in g.bodies.iter().zip(world.lanes()).zip(posed) {
                if posed {
                    data.world_from_body[i] = x;
                }
            }
        }
        let rate = F64x4::from_fn(|l| v[g.idx_v[l]]);
        scratch.rate = rate;
        if full {
            let v_parent = match g.parent {
                LaneParent::Body(p) => Motion::gather([&data.vel[p]; LANES]),
                LaneParent::Group(pg) => before[pg].vel,
            };
            let o = Vector3::zeros();
            let vel = pfb.inv_act_motion(&v_parent) + Motion::new(g.along.times(rate), o);
            scratch.vel = vel;
            for (&i, x) in g.bodies.iter().zip(vel.lanes()) {
                data.vel[i] = x;
            }
        }
        if full {
            for (&i, r) in g.bodies.iter().zip(rate.to_array()) {
                data.joint_rate[i] = r;
            }
            scatter_poses(g.bodies, &pfb, &mut data.parent_from_body);
        }
    }
}

/// Each lane of `x` into `to` at its body `bodies[l]`.
#[inline(always)]
fn scatter_poses(bodies: [usize; LANES], x: &Pose<F64x4>, to: &mut [Pose]) {
    for (&i, x) in bodies.iter().zip(x.lanes()) {
        to[i] = x;
    }
}

/// Completes kinematics made with [`Extent::Stage`] at velocity `v` into those of
/// [`forward_kinematics`]: the world poses and body velocities it left out, by the same
/// operations (the same bits).
pub(crate) fn complete_kinematics(model: &Model, data: &mut Data, v: &DVector<f64>) {
    let v = v.as_slice();
    for (g, scratch) in model.lanes.groups.iter().zip(&data.lanes) {
        scatter_poses(
            g.bodies,
            &scratch.parent_from_body,
            &mut data.parent_from_body,
        );
    }
    for (i, b) in model.bodies.iter().enumerate() {
        if !model.stage_posed[i] {
            let pfb = data.parent_from_body[i];
            data.world_from_body[i] = in_world(model, data, i, &pfb);
        }
        if b.parent.is_some() {
            place_velocity(model, data, i, v);
        }
    }
}

/// Body `i`'s pose in the world, from its pose in its parent `pfb` and its parent's in the
/// world.
#[inline(always)]
fn in_world(model: &Model, data: &Data, i: usize, pfb: &Pose) -> Pose {
    match model.bodies[i].parent {
        Some(p) => data.world_from_body[p].compose(pfb),
        None => *pfb,
    }
}

/// [`forward_kinematics`] at velocity `v` with the poses of `posed`, which must hold the
/// kinematics of the same q: its poses are copied, and only the velocities are made, by the
/// same operations (the same bits as [`forward_kinematics`] at (q, v)).
///
/// Why: the model-matched counter-drag evaluates the drag at the control instant's
/// configuration with the rotors at σΩ0; the poses are the measurement's, and making them again
/// (a sine and cosine per joint, a composition per body) was half of that kinematics.
pub fn forward_velocities(model: &Model, data: &mut Data, posed: &Data, v: &DVector<f64>) {
    data.parent_from_body
        .copy_from_slice(&posed.parent_from_body);
    for (scratch, from) in data.lanes.iter_mut().zip(&posed.lanes) {
        scratch.parent_from_body = from.parent_from_body;
    }
    data.world_from_body.copy_from_slice(&posed.world_from_body);
    let v = v.as_slice();
    for i in 0..model.bodies.len() {
        place_velocity(model, data, i, v);
    }
    for (g, scratch) in model.lanes.groups.iter().zip(data.lanes.iter_mut()) {
        scratch.rate = F64x4::from_fn(|l| v[g.idx_v[l]]);
    }
}

/// Body `i`'s velocity in its own axes, `vᵢ = ᵢX_p v_p + sᵢ q̇ᵢ` (its parent's done and its pose
/// placed), and its joint rate.
#[inline]
fn place_velocity(model: &Model, data: &mut Data, i: usize, v: &[f64]) {
    let b = &model.bodies[i];
    let vj = joint_motion(&b.joint, &v[b.idx_v..]);
    data.vel[i] = match b.parent {
        Some(p) => data.parent_from_body[i].inv_act_motion(&data.vel[p]) + vj,
        None => vj,
    };
    if let JointType::Revolute { .. } = b.joint {
        data.joint_rate[i] = v[b.idx_v];
    }
}

/// World-frame kinematics of one point-frame, for logs and controllers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameKinematics {
    /// Pose of the frame in the world.
    pub world_from_frame: Pose,
    /// Velocity of the frame origin, world axes (m/s).
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity, world axes (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// Classical acceleration of the frame origin, world axes (m/s²), gravity not included.
    pub linear_acceleration: Vector3<f64>,
    /// Angular acceleration, world axes (rad/s²).
    pub angular_acceleration: Vector3<f64>,
}

/// Pose, velocity and acceleration of frame `frame` (an index into [`Model::frames`]).
///
/// Requires [`forward_kinematics`] and then [`aba`] on the same state (the accelerations are
/// ABA's, as [`body_acceleration`] gives them).
pub fn frame_kinematics(model: &Model, data: &Data, frame: usize) -> FrameKinematics {
    let f = &model.frames[frame];
    let Some(b) = f.body else {
        return FrameKinematics {
            world_from_frame: f.body_from_frame,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        };
    };
    let wb = &data.world_from_body[b];
    let r = f.body_from_frame.pos;
    let v = &data.vel[b];
    let a = &body_acceleration(model, data, b);
    // Shift the spatial vectors to the frame origin, then form the classical acceleration
    // a_P = a_spatial(P) + ω × v(P).
    let v_p = v.lin + v.ang.cross(&r);
    let a_p = a.lin + a.ang.cross(&r) + v.ang.cross(&v_p);
    FrameKinematics {
        world_from_frame: wb.compose(&f.body_from_frame),
        linear_velocity: wb.rot * v_p,
        angular_velocity: wb.rot * v.ang,
        linear_acceleration: wb.rot * a_p,
        angular_acceleration: wb.rot * a.ang,
    }
}

/// Writes the 6-vector `v` into `out` (a free joint's slice of `q̈` or `τ`).
#[inline]
pub(crate) fn write6(out: &mut [f64], v: &Vector6<f64>) {
    out[..6].copy_from_slice(v.as_slice());
}

/// One full forward-dynamics evaluation: kinematics, force elements and springs, then ABA.
/// Leaves q̈ in [`Data::qdd`]. This is what the integrators call at every stage.
pub fn forward_dynamics(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    inputs: &[f64],
) {
    forward_kinematics(model, data, q, v);
    crate::multibody::forces::apply_force_elements(model, data, q, v, tau, inputs);
    aba(model, data);
}
