//! Validation of a [`ModelDescription`] and its compilation into a [`Model`]: topological sort,
//! merging of fixed joints, resolution of force elements and inputs.

use std::collections::HashMap;

use nalgebra::{Matrix3, Matrix6, Quaternion, Unit, UnitQuaternion, Vector3};

use super::description::*;
use super::{join_names, Body, Coordinates, ForceElement, Frame, JointType, Lanes, Model, Source};
use crate::error::{check_min, Error, Result};
use crate::math::axis::CoordinateAxis;
use crate::math::spatial::{Pose, RigidInertia};

/// Relative tolerance for the symmetry and triangle-inequality checks of inertia tensors.
/// A thin rod or plate sits exactly on the triangle inequality's edge, and the builder's
/// arithmetic rounds at ~1e-16; 1e-9 admits those and rejects any real violation.
const INERTIA_TOL: f64 = 1e-9;

pub(super) fn compile(desc: ModelDescription) -> Result<Model> {
    for (i, g) in desc.gravity.iter().enumerate() {
        if !g.is_finite() {
            return Err(Error::OutOfRange {
                key: format!("gravity[{i}]"),
                value: *g,
                allowed: "it must be finite".into(),
            });
        }
    }
    let index = unique_names(&desc)?;
    for b in &desc.bodies {
        validate_body(b)?;
    }
    let order = parent_first_order(&desc, &index)?;
    let (bodies, frames, nq, nv) = bodies_and_frames(&desc, &index, &order)?;
    let mut inputs: Vec<String> = Vec::new();
    let mut forces = Vec::with_capacity(desc.forces.len());
    for fe in &desc.forces {
        forces.push((
            fe.name().to_string(),
            compile_force(fe, &frames, &index, &mut inputs)?,
        ));
    }
    Ok(Model {
        lanes: Lanes::of(&bodies),
        stage_posed: stage_posed(&bodies, &forces),
        coordinates: Coordinates::of(&bodies),
        name: desc.name.clone(),
        gravity: Vector3::from(desc.gravity),
        bodies,
        frames,
        forces,
        inputs,
        nq,
        nv,
        description: desc,
    })
}

/// [`Model::stage_posed`]: the roots, the bodies whose world pose a force element reads, and
/// their ancestors.
fn stage_posed(bodies: &[Body], forces: &[(String, ForceElement)]) -> Vec<bool> {
    let mut posed: Vec<bool> = bodies.iter().map(|b| b.parent.is_none()).collect();
    for (_, fe) in forces {
        let read = match fe {
            ForceElement::PointForce {
                body,
                axes: Axes::World,
                ..
            }
            | ForceElement::Moment {
                body,
                axes: Axes::World,
                ..
            } => [*body, None],
            ForceElement::MomentPair {
                body,
                reaction_body,
                ..
            } => [*body, *reaction_body],
            ForceElement::PointForce { .. } | ForceElement::Moment { .. } => [None, None],
        };
        for start in read.into_iter().flatten() {
            let mut b = Some(start);
            while let Some(i) = b {
                posed[i] = true;
                b = bodies[i].parent;
            }
        }
    }
    posed
}

/// The compiled joint of a described body, or None for a fixed joint (merged into its parent).
fn movable_joint(b: &BodyDescription) -> Result<Option<(JointType, Option<SpringDamper>)>> {
    Ok(Some(match &b.joint {
        JointKind::Fixed => return Ok(None),
        JointKind::Free => {
            if b.parent.is_some() {
                return Err(Error::FreeJointUnderParent {
                    joint: b.joint_name.clone(),
                    body: b.name.clone(),
                });
            }
            (JointType::Free, None)
        }
        JointKind::Revolute { axis, spring } => {
            let axis = Unit::new_normalize(Vector3::from(*axis));
            if let Some(s) = spring {
                let key = |k: &str| format!("joint '{}'.spring.{k}", b.joint_name);
                check_min(key("stiffness"), s.stiffness, 0.0, false)?;
                check_min(key("damping"), s.damping, 0.0, false)?;
                check_min(key("rest_angle"), s.rest_angle, f64::NEG_INFINITY, false)?;
            }
            let along = CoordinateAxis::of(&axis);
            (JointType::Revolute { axis, along }, *spring)
        }
    }))
}

/// The movable bodies, the frames of every described body, nq and nv.
type Tree = (Vec<Body>, Vec<Frame>, usize, usize);

/// Walks the description parent-first (`order`): each described body becomes either a new
/// movable body or a frame merged into its nearest movable ancestor.
fn bodies_and_frames(
    desc: &ModelDescription,
    index: &HashMap<&str, usize>,
    order: &[usize],
) -> Result<Tree> {
    // Walk parent-first: each described body becomes either a new movable body or a frame merged
    // into its nearest movable ancestor.
    let mut bodies: Vec<Body> = Vec::new();
    let mut frames: Vec<Option<Frame>> = vec![None; desc.bodies.len()];
    let (mut nq, mut nv) = (0, 0);
    for &i in order {
        let b = &desc.bodies[i];
        // Frame of the parent: which movable body carries it, and where.
        let (carrier, carrier_from_parent) = match &b.parent {
            None => (None, Pose::IDENTITY),
            Some(p) => {
                let f = frames[index[p.as_str()]]
                    .as_ref()
                    .expect("parent-first order");
                (f.body, f.body_from_frame)
            }
        };
        let placement = carrier_from_parent.compose(&placement_pose(&b.placement));
        let inertia = rigid_inertia(&b.inertia);
        let Some(joint) = movable_joint(b)? else {
            if let Some(c) = carrier {
                let merged = bodies[c].inertia.combined(&inertia.transformed(&placement));
                bodies[c].inertia = merged;
            }
            frames[i] = Some(Frame {
                name: b.name.clone(),
                body: carrier,
                body_from_frame: placement,
            });
            continue;
        };
        let idx = bodies.len();
        bodies.push(Body {
            name: b.name.clone(),
            parent: carrier,
            root: carrier.map_or(idx, |c| bodies[c].root),
            joint_name: b.joint_name.clone(),
            joint: joint.0,
            parent_from_joint: placement,
            idx_q: nq,
            idx_v: nv,
            spring: joint.1,
            inertia,
            spatial_inertia: Matrix6::zeros(),
        });
        nq += joint.0.nq();
        nv += joint.0.nv();
        frames[i] = Some(Frame {
            name: b.name.clone(),
            body: Some(idx),
            body_from_frame: Pose::IDENTITY,
        });
    }
    for b in &mut bodies {
        b.spatial_inertia = b.inertia.to_matrix();
    }
    let frames: Vec<Frame> = frames
        .into_iter()
        .map(|f| f.expect("every body visited"))
        .collect();
    Ok((bodies, frames, nq, nv))
}

fn unique_names(desc: &ModelDescription) -> Result<HashMap<&str, usize>> {
    let mut index = HashMap::new();
    let mut joints = HashMap::new();
    for (i, b) in desc.bodies.iter().enumerate() {
        if index.insert(b.name.as_str(), i).is_some() {
            return Err(Error::DuplicateName {
                what: "body",
                name: b.name.clone(),
            });
        }
        if joints.insert(b.joint_name.as_str(), i).is_some() {
            return Err(Error::DuplicateName {
                what: "joint",
                name: b.joint_name.clone(),
            });
        }
    }
    let mut fnames = HashMap::new();
    for f in &desc.forces {
        if fnames.insert(f.name(), ()).is_some() {
            return Err(Error::DuplicateName {
                what: "force element",
                name: f.name().to_string(),
            });
        }
    }
    Ok(index)
}

fn validate_body(b: &BodyDescription) -> Result<()> {
    let m = b.inertia.mass;
    if !(m.is_finite() && m > 0.0) {
        return Err(Error::NonPositiveMass {
            body: b.name.clone(),
            mass: m,
        });
    }
    for (k, c) in b.inertia.com.iter().enumerate() {
        check_min(
            format!("body '{}'.com[{k}]", b.name),
            *c,
            f64::NEG_INFINITY,
            false,
        )?;
    }
    validate_inertia(&b.name, &b.inertia.inertia)?;
    for (k, x) in b.placement.xyz.iter().enumerate() {
        check_min(
            format!("joint '{}'.placement.xyz[{k}]", b.joint_name),
            *x,
            f64::NEG_INFINITY,
            false,
        )?;
    }
    let qn: f64 = b
        .placement
        .quat_wxyz
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt();
    if !(qn.is_finite() && (qn - 1.0).abs() < 1e-6) {
        return Err(Error::OutOfRange {
            key: format!("joint '{}'.placement.quat_wxyz", b.joint_name),
            value: qn,
            allowed: "the quaternion's norm must be 1 (within 1e-6)".into(),
        });
    }
    if let JointKind::Revolute { axis, .. } = &b.joint {
        let n = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(n.is_finite() && n > 1e-12) {
            return Err(Error::ZeroAxis {
                joint: b.joint_name.clone(),
                axis: *axis,
            });
        }
    }
    Ok(())
}

/// A rigid body's inertia about its centre of mass must be symmetric, positive definite, and its
/// principal moments must satisfy I₁ + I₂ ≥ I₃ for every ordering (a mass distribution can't
/// give anything else: I₁ + I₂ − I₃ = 2∫z² dm ≥ 0).
fn validate_inertia(body: &str, rows: &[[f64; 3]; 3]) -> Result<()> {
    let bad = |reason: String| Error::BadInertia {
        body: body.to_string(),
        inertia: *rows,
        reason,
    };
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(bad("entries must be finite".into()));
    }
    let m = Matrix3::from_fn(|r, c| rows[r][c]);
    let scale = m.abs().max().max(f64::MIN_POSITIVE);
    if (m - m.transpose()).abs().max() > INERTIA_TOL * scale {
        return Err(bad("it must be symmetric".into()));
    }
    let eig = m.symmetric_eigen().eigenvalues;
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a.min(b).min(c) <= 0.0 {
        return Err(bad(format!(
            "it must be positive definite, but its principal moments are {a:.6e}, {b:.6e}, {c:.6e}"
        )));
    }
    let tol = INERTIA_TOL * (a + b + c);
    for (x, y, z) in [(a, b, c), (b, c, a), (c, a, b)] {
        if x + y < z - tol {
            return Err(bad(format!(
                "its principal moments {x:.6e} + {y:.6e} < {z:.6e} break the triangle inequality"
            )));
        }
    }
    Ok(())
}

/// Orders the bodies so that every parent precedes its children, rejecting unknown parents and
/// cycles.
fn parent_first_order(desc: &ModelDescription, index: &HashMap<&str, usize>) -> Result<Vec<usize>> {
    let n = desc.bodies.len();
    let mut parent = vec![None; n];
    for (i, b) in desc.bodies.iter().enumerate() {
        if let Some(p) = &b.parent {
            let Some(&pi) = index.get(p.as_str()) else {
                return Err(Error::UnknownParent {
                    joint: b.joint_name.clone(),
                    body: b.name.clone(),
                    parent: p.clone(),
                    known: join_names(desc.bodies.iter().map(|b| b.name.as_str())),
                });
            };
            parent[i] = Some(pi);
        }
    }
    // 0 = unvisited, 1 = on the current path, 2 = placed.
    let mut state = vec![0u8; n];
    let mut order = Vec::with_capacity(n);
    for start in 0..n {
        let mut path: Vec<usize> = Vec::new();
        let mut cur = Some(start);
        while let Some(i) = cur {
            match state[i] {
                2 => break,
                1 => {
                    let pos = path.iter().position(|&p| p == i).unwrap_or(0);
                    let mut names: Vec<&str> = path[pos..]
                        .iter()
                        .map(|&p| desc.bodies[p].name.as_str())
                        .collect();
                    names.push(&desc.bodies[i].name);
                    return Err(Error::Cycle {
                        cycle: names.join(" -> "),
                    });
                }
                _ => {
                    state[i] = 1;
                    path.push(i);
                    cur = parent[i];
                }
            }
        }
        for &i in path.iter().rev() {
            state[i] = 2;
            order.push(i);
        }
    }
    Ok(order)
}

pub(crate) fn placement_pose(p: &Placement) -> Pose {
    let [w, x, y, z] = p.quat_wxyz;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
    Pose::new(q.to_rotation_matrix().into_inner(), Vector3::from(p.xyz))
}

fn rigid_inertia(d: &InertiaDescription) -> RigidInertia {
    let i = Matrix3::from_fn(|r, c| d.inertia[r][c]);
    RigidInertia {
        mass: d.mass,
        com: Vector3::from(d.com),
        // Symmetrise away the rounding that validation tolerated.
        inertia_com: 0.5 * (i + i.transpose()),
    }
}

fn compile_force(
    fe: &ForceElementDescription,
    frames: &[Frame],
    index: &HashMap<&str, usize>,
    inputs: &mut Vec<String>,
) -> Result<ForceElement> {
    let resolve = |body: &str| -> Result<&Frame> {
        index
            .get(body)
            .map(|&i| &frames[i])
            .ok_or_else(|| Error::UnknownBody {
                element: fe.name().to_string(),
                body: body.to_string(),
                known: join_names(frames.iter().map(|f| f.name.as_str())),
            })
    };
    let mut source = |m: &Magnitude| -> Result<Source> {
        Ok(match m {
            Magnitude::Constant(c) => {
                check_min(
                    format!("force element '{}'.magnitude", fe.name()),
                    *c,
                    f64::NEG_INFINITY,
                    false,
                )?;
                Source::Constant(*c)
            }
            Magnitude::Input(name) => {
                let i = inputs.iter().position(|n| n == name).unwrap_or_else(|| {
                    inputs.push(name.clone());
                    inputs.len() - 1
                });
                Source::Input(i)
            }
        })
    };
    let finite = |key: &str, v: &[f64; 3]| -> Result<Vector3<f64>> {
        for (k, x) in v.iter().enumerate() {
            check_min(
                format!("force element '{}'.{key}[{k}]", fe.name()),
                *x,
                f64::NEG_INFINITY,
                false,
            )?;
        }
        Ok(Vector3::from(*v))
    };
    Ok(match fe {
        ForceElementDescription::PointForce {
            body,
            point,
            direction,
            axes,
            magnitude,
            ..
        } => {
            let f = resolve(body)?;
            let d = finite("direction", direction)?;
            ForceElement::PointForce {
                body: f.body,
                point: f.body_from_frame.transform_point(&finite("point", point)?),
                direction: match axes {
                    Axes::Body => f.body_from_frame.rot * d,
                    Axes::World => d,
                },
                axes: *axes,
                magnitude: source(magnitude)?,
            }
        }
        ForceElementDescription::Moment {
            body,
            direction,
            axes,
            magnitude,
            ..
        } => {
            let f = resolve(body)?;
            let d = finite("direction", direction)?;
            ForceElement::Moment {
                body: f.body,
                direction: match axes {
                    Axes::Body => f.body_from_frame.rot * d,
                    Axes::World => d,
                },
                axes: *axes,
                magnitude: source(magnitude)?,
            }
        }
        ForceElementDescription::MomentPair {
            body,
            reaction_body,
            axis,
            magnitude,
            ..
        } => {
            let f = resolve(body)?;
            let r = resolve(reaction_body)?;
            ForceElement::MomentPair {
                body: f.body,
                reaction_body: r.body,
                axis: f.body_from_frame.rot * finite("axis", axis)?,
                magnitude: source(magnitude)?,
            }
        }
    })
}
