//! The vehicle builder: [`VehicleParams`] → a body tree ([`ModelDescription`]) and, once compiled,
//! a [`Vehicle`]: the [`Model`] with its [`VehicleLayout`].
//!
//! The tree follows the paper's Fig. 5 (Section IV):
//!
//! ```text
//! world ─free─ str ─┬─ revolute z ─ rotor1 ─┬─ fixed ─ blade11_seg1 ─ flap y ─ blade11_seg2 ─ flap y ─ blade11_seg3
//!                   │                       └─ fixed ─ blade12_seg1 ─ ...
//!                   ├─ rotor2 ...
//! ```
//!
//! Frames (docs/physics.md §1): `str` has X toward rotor 1, Y toward rotor 2, Z up; rotor i sits
//! at distance d on the arm at azimuth (i−1)·360°/N. Every spin joint turns about the
//! structure's +Z, so Ω is signed about +Z: rotor 1 (and every odd rotor) spins
//! counter-clockwise seen from above (Ω > 0), even rotors clockwise (Ω < 0). Blade j of a rotor
//! lies along the rotor frame's azimuth (j−1)·360°/B; each blade body's x axis runs outward along
//! the span from the root at radius e, y lies in the rotor plane, z along the rotor axis.
//!
//! Each flap hinge turns about its segment's y axis, in the rotor plane and perpendicular to the
//! span (the classical flap hinge), not about the chord line pitched by α_s: the difference in the
//! hinge moment arm is cos α_s = 0.986 at the paper's 9.5°, and an in-plane hinge keeps the flap
//! angle meaning what rotorcraft texts (Johnson, *Helicopter Theory*, ch. 5) mean by it. The joint
//! axis is −y, so a positive flap angle β lifts the tip (β > 0 up, Johnson's sign).
//!
//! The builder is the one place that names bodies and reads the names back: after compiling it
//! resolves each name it made once, into the layout's indices.

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::multibody::model::{
    BodyDescription, ForceElementDescription, InertiaDescription, JointKind, Magnitude, Model,
    ModelDescription, Placement, Shape,
};
use crate::rotorcraft::blade::bodies::{hub_inertia, push_blade, rotor_name, segment_name};
use crate::rotorcraft::layout::{
    BladeElement, BladeLayout, FlapHinge, RotorLayout, StructureLayout, VehicleLayout,
};
use crate::rotorcraft::vehicle::{diag, BladeStructure, VehicleParams};

/// The structure body's name.
const STRUCTURE: &str = "str";

/// Name of rotor `i`'s motor input (0-based `i`).
fn motor_name(i: usize) -> String {
    format!("motor{}", i + 1)
}

/// A built vehicle: its compiled body tree and where its parts sit in it. Immutable and shared
/// by every run and thread.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The body tree.
    pub model: Model,
    /// The structure, rotors, blades and hinges, as indices into `model`.
    pub layout: VehicleLayout,
}

impl VehicleParams {
    /// Validates the parameters and describes the body tree (for exporters; runs use
    /// [`Self::build`]).
    pub fn describe(&self) -> Result<ModelDescription> {
        self.validate("vehicle")?;
        let mut bodies = vec![BodyDescription {
            name: STRUCTURE.into(),
            parent: None,
            joint_name: format!("{STRUCTURE}_free"),
            joint: JointKind::Free,
            placement: Placement::IDENTITY,
            inertia: InertiaDescription {
                mass: self.structure_mass,
                com: [0.0; 3],
                inertia: diag(self.structure_inertia),
            },
            shape: Some(Shape::Box {
                size: [2.0 * self.arm_length, 0.03, 0.02],
                center: [0.0; 3],
            }),
        }];
        let mut forces = Vec::new();
        let hinge = self.hinge_spring_damper();
        let n = self.rotor_count;
        for i in 0..n {
            let azimuth = self.rotor_azimuth(i);
            let rotor = rotor_name(i);
            let (s, c) = azimuth.sin_cos();
            bodies.push(BodyDescription {
                name: rotor.clone(),
                parent: Some(STRUCTURE.into()),
                joint_name: format!("{rotor}_spin"),
                joint: JointKind::Revolute {
                    axis: [0.0, 0.0, 1.0],
                    spring: None,
                },
                placement: Placement::translation_yaw(
                    [self.arm_length * c, self.arm_length * s, 0.0],
                    azimuth,
                ),
                inertia: hub_inertia(self),
                shape: Some(Shape::Cylinder {
                    radius: self.blade_root_radius,
                    length: 0.01,
                    center: [0.0; 3],
                }),
            });
            forces.push(ForceElementDescription::MomentPair {
                name: motor_name(i),
                body: rotor.clone(),
                reaction_body: STRUCTURE.into(),
                axis: [0.0, 0.0, 1.0],
                magnitude: Magnitude::Input(motor_name(i)),
            });
            for j in 0..self.blade_count {
                push_blade(self, &mut bodies, &rotor, i, j, hinge);
            }
        }
        Ok(ModelDescription {
            name: format!(
                "{}-rotor vehicle, {} blades per rotor, {} blades",
                n,
                self.blade_count,
                match self.blade_structure {
                    BladeStructure::Rigid => "rigid",
                    BladeStructure::Elastic { .. } => "elastic",
                }
            ),
            gravity: [0.0, 0.0, -self.gravity],
            bodies,
            forces,
        })
    }

    /// Validates the parameters, builds and compiles the body tree, and lays it out.
    pub fn build(&self) -> Result<Vehicle> {
        let model = self.describe()?.compile()?;
        let layout = self.lay_out(&model)?;
        Ok(Vehicle { model, layout })
    }

    /// Azimuth of rotor `i`'s arm from the structure's +X (rad).
    pub fn rotor_azimuth(&self, i: usize) -> f64 {
        std::f64::consts::TAU * i as f64 / self.rotor_count as f64
    }

    /// Resolves the names [`Self::describe`] gave into indices of the compiled `model`.
    fn lay_out(&self, model: &Model) -> Result<VehicleLayout> {
        let s = model.body_index(STRUCTURE)?;
        let structure = StructureLayout {
            body: s,
            frame: model.frame_index(STRUCTURE)?,
            idx_q: model.bodies[s].idx_q,
            idx_v: model.bodies[s].idx_v,
        };
        let fractions = self.segment_fractions();
        let mut rotors = Vec::with_capacity(self.rotor_count);
        let mut blades = Vec::with_capacity(self.rotor_count * self.blade_count);
        for i in 0..self.rotor_count {
            let b = model.body_index(&rotor_name(i))?;
            let body = &model.bodies[b];
            rotors.push(RotorLayout {
                body: b,
                idx_q: body.idx_q,
                idx_v: body.idx_v,
                spin_sign: self.spin_sign(i),
                azimuth: self.rotor_azimuth(i),
                position: body.parent_from_joint.pos,
                motor_input: model.input_index(&motor_name(i))?,
            });
            for j in 0..self.blade_count {
                let mut elements = Vec::with_capacity(fractions.len());
                let mut hinges = Vec::new();
                let mut r_root = self.blade_root_radius;
                for (k, f) in fractions.iter().enumerate() {
                    let name = segment_name(i, j, k, fractions.len());
                    let frame = &model.frames[model.frame_index(&name)?];
                    let carrier = frame.body.ok_or_else(|| Error::UnknownName {
                        what: "movable blade body",
                        name: name.clone(),
                        known: "blades welded to the world carry no aerodynamics".into(),
                    })?;
                    if k > 0 {
                        let hb = &model.bodies[carrier];
                        hinges.push(FlapHinge {
                            body: carrier,
                            idx_q: hb.idx_q,
                            idx_v: hb.idx_v,
                            number: k + 1,
                        });
                    }
                    let length = f * self.blade_length;
                    elements.push(BladeElement {
                        body: carrier,
                        body_from_element: frame.body_from_frame,
                        r_root,
                        length,
                    });
                    r_root += length;
                }
                let tip = elements.last().expect("a blade has at least one segment");
                blades.push(BladeLayout {
                    rotor: i,
                    index: j,
                    tip_body: tip.body,
                    tip_point: tip
                        .body_from_element
                        .transform_point(&Vector3::new(tip.length, 0.0, 0.0)),
                    elements,
                    hinges,
                });
            }
        }
        Ok(VehicleLayout {
            structure,
            rotors,
            blades,
            blades_per_rotor: self.blade_count,
        })
    }
}
