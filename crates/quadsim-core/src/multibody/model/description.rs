//! A multibody system described as data: bodies, the joints that attach them to their parents,
//! and the force elements that act on them.
//!
//! This is quadsim's counterpart of VehicleSim's `add-body` / `add-line-force` / `add-moment`
//! macros (paper, Section II). A description is plain serde data, so it round-trips through JSON
//! and can be written by hand or by [`crate::rotorcraft::vehicle`]. [`ModelDescription::compile`] validates it
//! and turns it into the immutable [`crate::multibody::model::Model`] the algorithms run on.
//!
//! Units: SI throughout (m, kg, kg m², rad, N, N m). Vectors are `[x, y, z]`; a rotation is a
//! unit quaternion `[w, x, y, z]`; a 3×3 tensor is written as rows.

use serde::{Deserialize, Serialize};

/// Placement of a joint frame in its parent body's frame: `x_parent = R(quat) x_joint + xyz`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Origin of the joint frame in parent coordinates (m).
    pub xyz: [f64; 3],
    /// Orientation of the joint frame in parent axes, unit quaternion `[w, x, y, z]`.
    pub quat_wxyz: [f64; 4],
}

impl Placement {
    /// No offset, no rotation.
    pub const IDENTITY: Placement = Placement {
        xyz: [0.0; 3],
        quat_wxyz: [1.0, 0.0, 0.0, 0.0],
    };

    /// A pure translation.
    pub fn translation(xyz: [f64; 3]) -> Self {
        Self {
            xyz,
            quat_wxyz: [1.0, 0.0, 0.0, 0.0],
        }
    }

    /// A translation followed by a rotation of `angle` (rad) about parent axis z.
    pub fn translation_yaw(xyz: [f64; 3], angle: f64) -> Self {
        let (s, c) = (0.5 * angle).sin_cos();
        Self {
            xyz,
            quat_wxyz: [c, 0.0, 0.0, s],
        }
    }
}

/// Mass properties of one body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaDescription {
    /// Mass (kg); must be positive.
    pub mass: f64,
    /// Centre of mass in body coordinates (m).
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass in body axes, by rows (kg m²). Must be symmetric,
    /// positive definite and satisfy the triangle inequality of principal moments.
    pub inertia: [[f64; 3]; 3],
}

/// The joint that attaches a body to its parent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum JointKind {
    /// Six degrees of freedom. Configuration: position of the body origin in the joint frame and
    /// attitude as a unit quaternion; velocity: the body's spatial velocity in body axes.
    Free,
    /// One rotational degree of freedom about `axis`, given in the joint (= child body) frame.
    Revolute {
        /// Rotation axis; normalised on compilation; must not be zero.
        axis: [f64; 3],
        /// Optional rotational spring-damper acting across the joint.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        spring: Option<SpringDamper>,
    },
    /// No relative motion: the body is merged into its parent when the model is compiled, so it
    /// costs nothing in the dynamics but keeps its own frame for poses and force points.
    Fixed,
}

/// A linear rotational spring and viscous damper on a revolute joint:
/// `τ = −k (q − q_rest) − c q̇`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamper {
    /// Stiffness k (N m/rad), ≥ 0.
    pub stiffness: f64,
    /// Damping c (N m s/rad), ≥ 0.
    pub damping: f64,
    /// Rest angle q_rest (rad).
    pub rest_angle: f64,
}

/// One body and the joint to its parent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDescription {
    /// Unique name of the body.
    pub name: String,
    /// Name of the parent body; `None` attaches the body to the world frame.
    pub parent: Option<String>,
    /// Name of the joint (unique among joints).
    pub joint_name: String,
    /// Joint type.
    pub joint: JointKind,
    /// Placement of the joint frame in the parent's frame. At zero joint coordinates the body
    /// frame coincides with the joint frame.
    pub placement: Placement,
    /// Mass properties in the body frame.
    pub inertia: InertiaDescription,
    /// Optional shape used by viewers (URDF, Foxglove scene); it has no effect on dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Shape>,
}

/// A visual shape in its body's frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A box of the given full side lengths, centred at `center`.
    Box {
        /// Full side lengths along body x, y, z (m).
        size: [f64; 3],
        /// Centre in body coordinates (m).
        center: [f64; 3],
    },
    /// A cylinder along body z, centred at `center`.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
        /// Centre in body coordinates (m).
        center: [f64; 3],
    },
}

/// In which axes a force element's direction is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axes {
    /// The axes of the frame the element is attached to (it turns with the body).
    Body,
    /// World axes (fixed in space).
    World,
}

/// The scalar that multiplies a force element's direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Magnitude {
    /// A constant value.
    Constant(f64),
    /// The value of a named input, set by the caller at each evaluation (a controller output).
    Input(String),
}

/// A force element (VehicleSim's `add-line-force`, `add-moment`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceElementDescription {
    /// A force `magnitude · direction` applied at `point` of body `body`.
    PointForce {
        /// Element name.
        name: String,
        /// Body (or fixed frame) it acts on.
        body: String,
        /// Point of application, in that body's coordinates (m).
        point: [f64; 3],
        /// Direction (not necessarily unit; scaled by the magnitude).
        direction: [f64; 3],
        /// Axes of `direction`.
        axes: Axes,
        /// Scalar magnitude (N per unit of direction).
        magnitude: Magnitude,
    },
    /// A pure moment `magnitude · direction` on body `body`.
    Moment {
        /// Element name.
        name: String,
        /// Body it acts on.
        body: String,
        /// Direction (scaled by the magnitude).
        direction: [f64; 3],
        /// Axes of `direction`.
        axes: Axes,
        /// Scalar magnitude (N m per unit of direction).
        magnitude: Magnitude,
    },
    /// An action-reaction moment: `+magnitude · axis` on `body`, `−magnitude · axis` on
    /// `reaction_body`. The motor torque from a structure onto its rotor is one.
    MomentPair {
        /// Element name.
        name: String,
        /// Body receiving `+magnitude · axis`.
        body: String,
        /// Body receiving the reaction.
        reaction_body: String,
        /// Axis in `body`'s frame.
        axis: [f64; 3],
        /// Scalar magnitude (N m).
        magnitude: Magnitude,
    },
}

impl ForceElementDescription {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            Self::PointForce { name, .. }
            | Self::Moment { name, .. }
            | Self::MomentPair { name, .. } => name,
        }
    }
}

/// A whole multibody system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDescription {
    /// Name of the system.
    pub name: String,
    /// Gravitational acceleration in world axes (m/s²); docs/physics.md §1 uses (0, 0, −9.81).
    pub gravity: [f64; 3],
    /// Bodies, in any order; compilation sorts them parent-first.
    pub bodies: Vec<BodyDescription>,
    /// Force elements.
    #[serde(default)]
    pub forces: Vec<ForceElementDescription>,
}
