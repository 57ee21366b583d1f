//! URDF export of a model description.
//!
//! Every described body is a `<link>` (fixed bodies too, with `fixed` joints, so viewers show
//! every blade segment), with its inertial, and its shape as visual and collision geometry.
//! A body on a free joint to the world is the URDF root (URDF has no joint for a floating base:
//! ROS, Pinocchio's `buildModel(..., JointModelFreeFlyer())` and MuJoCo's `<freejoint>` add it).
//! If there are several roots, or a root is not free, a `world` link is added and the roots hang
//! from it by `floating` or their own joints.
//!
//! URDF has no joint springs. The damper goes in `<dynamics damping>`, which ROS, Pinocchio and
//! MuJoCo read; the spring goes in a Gazebo extension (`<gazebo reference="joint">` with
//! `<springStiffness>` and `<springReference>`, read by sdformat's URDF parser) and is complete
//! in the JSON export.

use std::fmt::Write;

use nalgebra::{Quaternion, Rotation3, UnitQuaternion};
use quadsim_core::multibody::model::{BodyDescription, JointKind, Model, Placement, Shape};

/// The model's description as a URDF document.
pub fn to_urdf(model: &Model) -> String {
    let d = &model.description;
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(s, "<!-- Written by quadsim {}. SI units. Joint springs: see the <gazebo> elements, or `quadsim model export --format json`. -->", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, "<robot name=\"{}\">", xml_escape(&d.name));
    let roots: Vec<&BodyDescription> = d.bodies.iter().filter(|b| b.parent.is_none()).collect();
    let single_free_root = roots.len() == 1 && roots[0].joint == JointKind::Free;
    if !single_free_root {
        let _ = writeln!(s, "  <link name=\"world\"/>");
    }
    let mut springs = String::new();
    for b in &d.bodies {
        write_link(&mut s, b);
        let parent = match &b.parent {
            Some(p) => p.as_str(),
            None if single_free_root => continue,
            None => "world",
        };
        let (kind, axis) = match &b.joint {
            JointKind::Free => ("floating", None),
            JointKind::Fixed => ("fixed", None),
            JointKind::Revolute { axis, .. } => (
                if parent == "world" || b.joint_name.ends_with("_spin") {
                    "continuous"
                } else {
                    "revolute"
                },
                Some(axis),
            ),
        };
        let _ = writeln!(
            s,
            "  <joint name=\"{}\" type=\"{kind}\">",
            xml_escape(&b.joint_name)
        );
        let _ = writeln!(
            s,
            "    <parent link=\"{}\"/>\n    <child link=\"{}\"/>",
            xml_escape(parent),
            xml_escape(&b.name)
        );
        let _ = writeln!(s, "    {}", origin(&b.placement));
        if let Some(a) = axis {
            let _ = writeln!(s, "    <axis xyz=\"{} {} {}\"/>", a[0], a[1], a[2]);
        }
        if let JointKind::Revolute { spring, .. } = &b.joint {
            if kind == "revolute" {
                let _ = writeln!(s, "    <limit lower=\"-1.5708\" upper=\"1.5708\" effort=\"1000\" velocity=\"10000\"/>");
            }
            if let Some(sp) = spring {
                let _ = writeln!(
                    s,
                    "    <dynamics damping=\"{}\" friction=\"0\"/>",
                    sp.damping
                );
                let _ = writeln!(
                    springs,
                    "  <gazebo reference=\"{}\">\n    <springStiffness>{}</springStiffness>\n    <springReference>{}</springReference>\n  </gazebo>",
                    xml_escape(&b.joint_name),
                    sp.stiffness,
                    sp.rest_angle
                );
            }
        }
        let _ = writeln!(s, "  </joint>");
    }
    s.push_str(&springs);
    let _ = writeln!(s, "</robot>");
    s
}

fn write_link(s: &mut String, b: &BodyDescription) {
    let i = &b.inertia;
    let t = &i.inertia;
    let _ = writeln!(s, "  <link name=\"{}\">", xml_escape(&b.name));
    let _ = writeln!(
        s,
        "    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>",
        i.com[0], i.com[1], i.com[2], i.mass, t[0][0], t[0][1], t[0][2], t[1][1], t[1][2], t[2][2]
    );
    if let Some(shape) = &b.shape {
        let (geometry, center) = match shape {
            Shape::Box { size, center } => (
                format!("<box size=\"{} {} {}\"/>", size[0], size[1], size[2]),
                center,
            ),
            Shape::Cylinder {
                radius,
                length,
                center,
            } => (
                format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>"),
                center,
            ),
        };
        for tag in ["visual", "collision"] {
            let _ = writeln!(
                s,
                "    <{tag}>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <geometry>{geometry}</geometry>\n    </{tag}>",
                center[0], center[1], center[2]
            );
        }
    }
    let _ = writeln!(s, "  </link>");
}

/// `<origin>` of a placement, with URDF's fixed-axis roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)).
fn origin(p: &Placement) -> String {
    let [w, x, y, z] = p.quat_wxyz;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
    let (r, pi, ya) = Rotation3::from(q).euler_angles();
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{r} {pi} {ya}\"/>",
        p.xyz[0], p.xyz[1], p.xyz[2]
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
