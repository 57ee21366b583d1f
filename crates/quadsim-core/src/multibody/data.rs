//! Per-run scratch (Pinocchio's `Data`): everything the algorithms write, preallocated once from a
//! [`Model`] so that the step loop never touches the heap.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

use crate::math::cholesky6::Cholesky6;
use crate::math::lanes::{F64x4, Real, LANES};
use crate::math::spatial::{Force, Motion, Pose};
use crate::math::sym6::Sym6;
use crate::multibody::model::Model;

/// Scratch and results of the dynamics algorithms for one model.
///
/// Fields marked *result* are valid after the algorithm that fills them; the rest are internal.
#[derive(Clone, Debug)]
pub struct Data {
    /// *Result of kinematics*: each movable body's pose in its parent's frame.
    pub parent_from_body: Vec<Pose>,
    /// *Result of kinematics*: each movable body's pose in the world frame.
    pub world_from_body: Vec<Pose>,
    /// *Result of kinematics*: spatial velocity of each body, body axes.
    pub vel: Vec<Motion>,
    /// *Result of RNEA*: true spatial acceleration of each body (gravity not included), body
    /// axes. ABA leaves its own in root axes; [`crate::multibody::dynamics::body_acceleration`]
    /// gives any body's in these terms.
    pub acc: Vec<Motion>,
    /// External wrench on each body, body axes, about the body origin. Filled by
    /// [`crate::multibody::forces::apply_force_elements`]; other force models (aerodynamics) add to it.
    pub f_ext: Vec<Force>,
    /// Generalised forces used by ABA: the caller's joint torques plus joint springs/dampers.
    pub tau: DVector<f64>,
    /// *Result of ABA*: generalised accelerations.
    pub qdd: DVector<f64>,
    /// *Result of CRBA*: the joint-space mass matrix H(q) (upper and lower triangle).
    pub mass_matrix: DMatrix<f64>,
    /// *Result of RNEA*: generalised forces.
    pub rnea_tau: DVector<f64>,
    /// Each revolute joint's rate q̇ as the kinematics last saw it (0 for other joints); an
    /// integrator stage's kinematics leave a laned body's in its group's [`LaneScratch`] alone.
    pub(crate) joint_rate: Vec<f64>,
    /// Each revolute joint's angle, and its sine and cosine, as the kinematics last took them
    /// side by side (0, 0 and 1 for other joints).
    pub(crate) joint_angle: Vec<f64>,
    pub(crate) joint_sin: Vec<f64>,
    pub(crate) joint_cos: Vec<f64>,
    /// ABA's root-axes poses, velocities, bias and true accelerations and joint axes of the
    /// bodies on the scalar path; a laned body's are in its group's [`LaneScratch`] alone.
    pub(crate) root_from_body: Vec<Pose>,
    pub(crate) vel_root: Vec<Motion>,
    pub(crate) bias_root: Vec<Motion>,
    pub(crate) acc_root: Vec<Motion>,
    pub(crate) s_root: Vec<Motion>,
    /// ABA's articulated inertias (root axes).
    pub(crate) ia: Vec<Sym6>,
    /// CRBA's composite inertias (body axes).
    pub(crate) composite: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Force>,
    /// ABA's velocity part of the bias force, `v ×* I v` (root axes).
    pub(crate) pa_velocity: Vec<Force>,
    /// ABA's `Iᴬ c` and `Uᵀ c` of each revolute joint (c its bias acceleration).
    pub(crate) ia_bias: Vec<Vector6<f64>>,
    pub(crate) u_bias: Vec<f64>,
    /// ABA's Cholesky factor of a free joint's articulated inertia.
    pub(crate) free_factor: Vec<Option<Cholesky6>>,
    pub(crate) u_col: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_scalar: Vec<f64>,
    pub(crate) free_acc: Vec<Vector6<f64>>,
    pub(crate) f_body: Vec<Force>,
    /// ABA's scratch of each lane group ([`crate::multibody::model::lanes`]).
    pub(crate) lanes: Vec<LaneScratch>,
}

/// ABA's quantities for the four bodies of one lane group, as the per-body fields of [`Data`]
/// hold them for the others (root axes).
#[derive(Clone, Debug)]
pub(crate) struct LaneScratch {
    /// The lanes' kinematics as [`crate::multibody::dynamics::forward_kinematics`] makes them
    /// (also in the per-body fields): poses in their parents; poses in the world, which an
    /// integrator stage of loads that read no non-root kinematics makes only for the groups
    /// with a body in [`crate::multibody::model::Model::stage_posed`]; and velocities (body
    /// axes), which only a full evaluation makes.
    pub(crate) parent_from_body: Pose<F64x4>,
    pub(crate) world_from_body: Pose<F64x4>,
    pub(crate) vel: Motion<F64x4>,
    /// The lanes' joint rates, which ABA reads here (a stage's kinematics write them nowhere
    /// else).
    pub(crate) rate: F64x4,
    pub(crate) root_from_body: Pose<F64x4>,
    pub(crate) s_root: Motion<F64x4>,
    pub(crate) vel_root: Motion<F64x4>,
    pub(crate) bias_root: Motion<F64x4>,
    pub(crate) acc_root: Motion<F64x4>,
    pub(crate) ia: Sym6<F64x4>,
    pub(crate) pa: Force<F64x4>,
    pub(crate) pa_velocity: Force<F64x4>,
    /// What each lane hands a scalar parent, which takes them in body order: its articulated
    /// bias force, and its articulated inertia less `U Uᵀ/D`.
    pub(crate) pa_parent: [Vector6<f64>; LANES],
    pub(crate) ia_parent: [Sym6; LANES],
    pub(crate) ia_bias: Vector6<F64x4>,
    pub(crate) u_bias: F64x4,
    pub(crate) u_col: Vector6<F64x4>,
    pub(crate) d_inv: F64x4,
    pub(crate) u_scalar: F64x4,
}

impl LaneScratch {
    fn new() -> Self {
        let z = F64x4::splat(0.0);
        let motion = Motion::new(Vector3::repeat(z), Vector3::repeat(z));
        let force = Force::new(Vector3::repeat(z), Vector3::repeat(z));
        let pose = Pose {
            rot: Matrix3::repeat(z),
            pos: Vector3::repeat(z),
        };
        LaneScratch {
            parent_from_body: pose,
            world_from_body: pose,
            vel: motion,
            rate: z,
            root_from_body: pose,
            s_root: motion,
            vel_root: motion,
            bias_root: motion,
            acc_root: motion,
            ia: Sym6::from_upper([z; 21]),
            pa: force,
            pa_velocity: force,
            pa_parent: [Vector6::zeros(); LANES],
            ia_parent: [Sym6::ZERO; LANES],
            ia_bias: Vector6::repeat(z),
            u_bias: z,
            u_col: Vector6::repeat(z),
            d_inv: z,
            u_scalar: z,
        }
    }
}

impl Data {
    /// Allocates scratch for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.bodies.len();
        Self {
            parent_from_body: vec![Pose::IDENTITY; n],
            world_from_body: vec![Pose::IDENTITY; n],
            vel: vec![Motion::ZERO; n],
            acc: vec![Motion::ZERO; n],
            f_ext: vec![Force::ZERO; n],
            tau: DVector::zeros(model.nv),
            qdd: DVector::zeros(model.nv),
            mass_matrix: DMatrix::zeros(model.nv, model.nv),
            rnea_tau: DVector::zeros(model.nv),
            joint_rate: vec![0.0; n],
            joint_angle: vec![0.0; n],
            joint_sin: vec![0.0; n],
            joint_cos: vec![1.0; n],
            root_from_body: vec![Pose::IDENTITY; n],
            vel_root: vec![Motion::ZERO; n],
            bias_root: vec![Motion::ZERO; n],
            acc_root: vec![Motion::ZERO; n],
            s_root: vec![Motion::ZERO; n],
            ia: vec![Sym6::ZERO; n],
            composite: vec![Matrix6::zeros(); n],
            pa: vec![Force::ZERO; n],
            pa_velocity: vec![Force::ZERO; n],
            ia_bias: vec![Vector6::zeros(); n],
            u_bias: vec![0.0; n],
            free_factor: vec![None; n],
            u_col: vec![Vector6::zeros(); n],
            d_inv: vec![0.0; n],
            u_scalar: vec![0.0; n],
            free_acc: vec![Vector6::zeros(); n],
            f_body: vec![Force::ZERO; n],
            lanes: vec![LaneScratch::new(); model.lanes.groups.len()],
        }
    }
}
