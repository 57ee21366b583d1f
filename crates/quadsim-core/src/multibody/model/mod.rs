//! The compiled, immutable multibody model (Pinocchio's `Model`): movable bodies in parent-first
//! order, their joints and state offsets, and resolved force elements.
//!
//! A [`Model`] is `Send + Sync` and shared by every run and thread; all per-run scratch lives in
//! [`crate::multibody::data::Data`].
//!
//! **Fixed joints are merged.** A body on a fixed joint adds its mass properties to its nearest
//! movable ancestor and disappears from the dynamics; it survives as a [`Frame`], so its pose can
//! still be reported and forces can still be applied at its points. The paper's rigid blades and
//! the fixed blade-root segments (Section IV) are such bodies, so the elastic quadrotor has 21
//! movable bodies and 26 degrees of freedom rather than 33 bodies.

mod compile;
pub mod description;
pub mod lanes;

use nalgebra::{Matrix6, Unit, Vector3};

pub use description::{
    Axes, BodyDescription, ForceElementDescription, InertiaDescription, JointKind, Magnitude,
    ModelDescription, Placement, Shape, SpringDamper,
};

use crate::error::{Error, Result};
use crate::math::axis::CoordinateAxis;
use crate::math::spatial::{Pose, RigidInertia};
pub use lanes::Lanes;

/// The motion allowed by a compiled joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointType {
    /// 6 DOF: `q = [x, y, z, qw, qx, qy, qz]` (position in the joint frame, attitude
    /// quaternion), `v = [ω; v]` in body axes (Featherstone ordering). Only between the world
    /// and a root body: a free joint transmits no force, so one under a parent body would be
    /// the same dynamics in less convenient coordinates.
    Free,
    /// 1 DOF about a unit axis in body (= joint) coordinates.
    Revolute {
        /// Unit rotation axis.
        axis: Unit<Vector3<f64>>,
        /// The coordinate axis it is, if it is one exactly (the kinematics and ABA then skip
        /// its zeros, [`crate::math::axis`]).
        along: Option<CoordinateAxis>,
    },
}

impl JointType {
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointType::Free => 7,
            JointType::Revolute { .. } => 1,
        }
    }

    /// Number of velocity coordinates (degrees of freedom).
    pub fn nv(&self) -> usize {
        match self {
            JointType::Free => 6,
            JointType::Revolute { .. } => 1,
        }
    }
}

/// One movable body of the compiled tree.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name (from the description).
    pub name: String,
    /// Index of the parent movable body; `None` for a child of the world.
    pub parent: Option<usize>,
    /// Index of the root of this body's subtree (the body attached to the world).
    pub root: usize,
    /// Name of the joint to the parent.
    pub joint_name: String,
    /// Joint type.
    pub joint: JointType,
    /// Joint frame in the parent movable body's frame (fixed bodies in between folded in).
    pub parent_from_joint: Pose,
    /// Offset of this joint's coordinates in `q`.
    pub idx_q: usize,
    /// Offset of this joint's coordinates in `v`.
    pub idx_v: usize,
    /// Spring-damper across the joint (revolute joints only).
    pub spring: Option<SpringDamper>,
    /// Mass properties including all merged fixed descendants.
    pub inertia: RigidInertia,
    /// The same as a 6×6 spatial inertia about the body origin, precomputed for ABA and CRBA.
    pub spatial_inertia: Matrix6<f64>,
}

/// A named frame: every described body, movable or merged.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Name of the described body.
    pub name: String,
    /// Movable body that carries it; `None` if it is welded to the world.
    pub body: Option<usize>,
    /// Its pose in that body's frame (or in the world frame if `body` is `None`).
    pub body_from_frame: Pose,
}

/// Where a compiled force element gets its scalar magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// A constant.
    Constant(f64),
    /// Index into the input vector.
    Input(usize),
}

impl Source {
    /// The value of this source for the given inputs.
    #[inline]
    pub fn value(&self, inputs: &[f64]) -> f64 {
        match *self {
            Source::Constant(c) => c,
            Source::Input(i) => inputs[i],
        }
    }
}

/// A compiled force element, resolved to movable bodies.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceElement {
    /// A force at a point.
    PointForce {
        /// Movable body index (`None`: welded to the world, no effect).
        body: Option<usize>,
        /// Point in body coordinates.
        point: Vector3<f64>,
        /// Direction in body axes or world axes.
        direction: Vector3<f64>,
        /// Axes of `direction`.
        axes: Axes,
        /// Magnitude.
        magnitude: Source,
    },
    /// A pure moment.
    Moment {
        /// Movable body index.
        body: Option<usize>,
        /// Direction in body axes or world axes.
        direction: Vector3<f64>,
        /// Axes of `direction`.
        axes: Axes,
        /// Magnitude.
        magnitude: Source,
    },
    /// Action-reaction moment between two bodies.
    MomentPair {
        /// Body receiving `+m · axis`.
        body: Option<usize>,
        /// Body receiving `−m · axis`.
        reaction_body: Option<usize>,
        /// Axis in `body`'s axes.
        axis: Vector3<f64>,
        /// Magnitude.
        magnitude: Source,
    },
}

/// The compiled multibody model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Name of the system.
    pub name: String,
    /// Gravity in world axes (m/s²).
    pub gravity: Vector3<f64>,
    /// Movable bodies, parents before children.
    pub bodies: Vec<Body>,
    /// Every described body as a frame, in description order.
    pub frames: Vec<Frame>,
    /// Force elements with their names.
    pub forces: Vec<(String, ForceElement)>,
    /// Names of the inputs the force elements read, in index order.
    pub inputs: Vec<String>,
    /// Number of configuration coordinates.
    pub nq: usize,
    /// Number of degrees of freedom.
    pub nv: usize,
    /// The description this model was compiled from (for export).
    pub description: ModelDescription,
    /// The bodies ABA takes four at a time ([`lanes`]): made on compile from `bodies`' topology
    /// and joint axes, with the laned bodies' joint frames and inertias, which must not change
    /// after it.
    pub lanes: Lanes,
    /// Whether each body's world pose is made at an integrator stage that needs only the
    /// dynamics (`dynamics::Extent::Stage`): the roots', those the force elements read (a
    /// world-axes direction's body, a moment pair's two bodies) and their ancestors'. Made from
    /// `bodies` and `forces` on compile, like `lanes`.
    pub stage_posed: Vec<bool>,
    /// The joints by kind, for the loops over coordinates. Made from `bodies` on compile,
    /// like `lanes`.
    pub coordinates: Coordinates,
}

/// A model's joints by kind: the revolute joints in runs whose bodies, `q` and `v` entries are
/// consecutive (one run, bodies 1 to 20, on the paper's vehicle), the free joints' bodies, and
/// the sprung joints.
///
/// Why: the integrators' configuration update and tangent rates, the kinematics' gathering of
/// the joint angles and the joint springs walked every body (656 bytes apart) to read its
/// joint type, indices and spring; over runs the revolute coordinates are slice operations.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinates {
    /// The revolute joints' runs, in body order.
    pub revolute: Vec<RevoluteRun>,
    /// The bodies with free joints, in body order.
    pub free: Vec<usize>,
    /// The revolute joints with a spring-damper, in body order.
    pub springs: Vec<JointSpring>,
}

/// A revolute joint's spring-damper with its coordinates' offsets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpring {
    /// The joint angle's offset in `q`.
    pub idx_q: usize,
    /// The joint rate's offset in `v`.
    pub idx_v: usize,
    /// The spring-damper.
    pub spring: SpringDamper,
}

impl Coordinates {
    /// The joints of `bodies` by kind.
    fn of(bodies: &[Body]) -> Coordinates {
        let mut revolute: Vec<RevoluteRun> = Vec::new();
        let mut free = Vec::new();
        let springs = bodies
            .iter()
            .filter_map(|b| {
                b.spring.map(|spring| JointSpring {
                    idx_q: b.idx_q,
                    idx_v: b.idx_v,
                    spring,
                })
            })
            .collect();
        for (i, b) in bodies.iter().enumerate() {
            if let JointType::Free = b.joint {
                free.push(i);
                continue;
            }
            match revolute.last_mut() {
                Some(r)
                    if r.body + r.len == i
                        && r.idx_q + r.len == b.idx_q
                        && r.idx_v + r.len == b.idx_v =>
                {
                    r.len += 1
                }
                _ => revolute.push(RevoluteRun {
                    body: i,
                    idx_q: b.idx_q,
                    idx_v: b.idx_v,
                    len: 1,
                }),
            }
        }
        Coordinates {
            revolute,
            free,
            springs,
        }
    }
}

/// Consecutive revolute joints: bodies `body..body + len`, with coordinates
/// `idx_q..idx_q + len` in `q` and `idx_v..idx_v + len` in `v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RevoluteRun {
    /// The first body.
    pub body: usize,
    /// Its coordinate's offset in `q`.
    pub idx_q: usize,
    /// Its coordinate's offset in `v`.
    pub idx_v: usize,
    /// The number of joints.
    pub len: usize,
}

impl Model {
    /// Compiles and validates a description. Equivalent to [`ModelDescription::compile`].
    pub fn new(description: ModelDescription) -> Result<Self> {
        compile::compile(description)
    }

    /// Index of the movable body called `name`.
    pub fn body_index(&self, name: &str) -> Result<usize> {
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| Error::UnknownName {
                what: "movable body",
                name: name.to_string(),
                known: join_names(self.bodies.iter().map(|b| b.name.as_str())),
            })
    }

    /// Index of the frame called `name`.
    pub fn frame_index(&self, name: &str) -> Result<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| Error::UnknownName {
                what: "frame",
                name: name.to_string(),
                known: join_names(self.frames.iter().map(|f| f.name.as_str())),
            })
    }

    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Result<usize> {
        self.inputs
            .iter()
            .position(|f| f == name)
            .ok_or_else(|| Error::UnknownName {
                what: "input",
                name: name.to_string(),
                known: join_names(self.inputs.iter().map(|s| s.as_str())),
            })
    }

    /// The movable body whose joint is called `name`.
    pub fn joint_body(&self, name: &str) -> Result<usize> {
        self.bodies
            .iter()
            .position(|b| b.joint_name == name)
            .ok_or_else(|| Error::UnknownName {
                what: "joint",
                name: name.to_string(),
                known: join_names(self.bodies.iter().map(|b| b.joint_name.as_str())),
            })
    }

    /// Total mass of all movable bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Names of the coordinates of q and of v, in order: a free joint's `BODY.x`, `.y`, `.z`,
    /// `.qw`, `.qx`, `.qy`, `.qz` and `BODY.wx` … `.vz` (body axes), a revolute joint's
    /// `JOINT.angle` and `JOINT.rate`.
    pub fn coordinate_names(&self) -> (Vec<String>, Vec<String>) {
        let (mut q, mut v) = (Vec::new(), Vec::new());
        for b in &self.bodies {
            match b.joint {
                JointType::Free => {
                    for c in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
                        q.push(format!("{}.{c}", b.name));
                    }
                    for c in ["wx", "wy", "wz", "vx", "vy", "vz"] {
                        v.push(format!("{}.{c}", b.name));
                    }
                }
                JointType::Revolute { .. } => {
                    q.push(format!("{}.angle", b.joint_name));
                    v.push(format!("{}.rate", b.joint_name));
                }
            }
        }
        (q, v)
    }

    /// The neutral configuration: zero joint angles, identity attitudes, zero positions.
    pub fn neutral_configuration(&self) -> nalgebra::DVector<f64> {
        let mut q = nalgebra::DVector::zeros(self.nq);
        for b in &self.bodies {
            if b.joint == JointType::Free {
                q[b.idx_q + 3] = 1.0;
            }
        }
        q
    }
}

impl ModelDescription {
    /// Validates the description and compiles it into a [`Model`].
    pub fn compile(self) -> Result<Model> {
        compile::compile(self)
    }
}

/// Joins names for error messages, eliding long lists.
pub(crate) fn join_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let all: Vec<&str> = names.collect();
    if all.is_empty() {
        return "(none)".to_string();
    }
    const SHOW: usize = 12;
    let mut s = all
        .iter()
        .take(SHOW)
        .copied()
        .collect::<Vec<_>>()
        .join(", ");
    if all.len() > SHOW {
        s.push_str(&format!(", ... ({} more)", all.len() - SHOW));
    }
    s
}
