//! The vehicle's structure as data: which body is the structure, which joints are the rotors and
//! the flap hinges, and where their coordinates sit in `q` and `v`.
//!
//! The builder ([`crate::rotorcraft::vehicle::VehicleParams::build`]) returns a layout with every
//! model it makes. Aerodynamics, trim, the run loop, the recorders and the analyses index it, so
//! no code outside the builder and the exporters reads structure out of a body name, and every
//! per-rotor quantity is sized by [`VehicleLayout::rotors`], for any number of rotors and blades.

use crate::analysis::linearize::CoordinateLabels;
use crate::math::spatial::Pose;
use nalgebra::Vector3;

/// The vehicle's structure (the paper's STR), the root of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct StructureLayout {
    /// Movable body index.
    pub body: usize,
    /// Frame index (the same body, as a named frame).
    pub frame: usize,
    /// Offset of its free joint's 7 configuration coordinates in `q`.
    pub idx_q: usize,
    /// Offset of its 6 velocity coordinates in `v` (ω then v, body axes).
    pub idx_v: usize,
}

/// One rotor: its hub body, spin joint, sense and place on the structure.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorLayout {
    /// Movable body index of the hub.
    pub body: usize,
    /// Offset of the spin angle in `q`.
    pub idx_q: usize,
    /// Offset of the spin rate Ω (signed about the structure's +Z) in `v`.
    pub idx_v: usize,
    /// +1 counter-clockwise seen from above, −1 clockwise.
    pub spin_sign: f64,
    /// Azimuth of the arm, (i−1)·2π/N from the structure's +X (rad).
    pub azimuth: f64,
    /// Hub centre in the structure's frame (m).
    pub position: Vector3<f64>,
    /// Index of its motor torque in the model's inputs.
    pub motor_input: usize,
}

/// One aerodynamic element: a rigid piece of blade (a whole rigid blade, or one segment).
#[derive(Clone, Debug, PartialEq)]
pub struct BladeElement {
    /// Movable body carrying the element (a flap segment, or the hub for welded parts).
    pub body: usize,
    /// Element frame in the carrier body's frame: x along the span from the element's root,
    /// y in the rotor plane, z along the rotor axis when undeflected.
    pub body_from_element: Pose,
    /// Radius of the element's root along the undeflected blade (m).
    pub r_root: f64,
    /// Span of the element (m).
    pub length: f64,
}

/// One flap hinge: a revolute joint with the blade's spring and damper.
#[derive(Clone, Debug, PartialEq)]
pub struct FlapHinge {
    /// Movable body outboard of the hinge.
    pub body: usize,
    /// Offset of the flap angle β in `q` (β > 0 lifts the tip).
    pub idx_q: usize,
    /// Offset of the flap rate in `v`.
    pub idx_v: usize,
    /// 1-based position along the blade, counted with the fixed root as 1 (the first hinge is 2).
    pub number: usize,
}

/// One blade: its elements root to tip, its hinges root to tip, and its tip.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeLayout {
    /// Index of its rotor in [`VehicleLayout::rotors`].
    pub rotor: usize,
    /// Index of the blade on its rotor, 0-based.
    pub index: usize,
    /// Aerodynamic elements, root first.
    pub elements: Vec<BladeElement>,
    /// Flap hinges, root first (none for a rigid blade).
    pub hinges: Vec<FlapHinge>,
    /// Body carrying the tip.
    pub tip_body: usize,
    /// The tip (the outboard end of the span axis) in that body's frame (m).
    pub tip_point: Vector3<f64>,
}

/// The whole vehicle's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleLayout {
    /// The structure.
    pub structure: StructureLayout,
    /// The rotors, in the builder's order (rotor 1 on the structure's +X).
    pub rotors: Vec<RotorLayout>,
    /// The blades, rotor-major: blade j of rotor i is `i * blades_per_rotor + j`.
    pub blades: Vec<BladeLayout>,
    /// Blades on each rotor.
    pub blades_per_rotor: usize,
}

impl VehicleLayout {
    /// Every flap hinge, blade by blade, root to tip (the order of the model's bodies).
    pub fn hinges(&self) -> impl Iterator<Item = &FlapHinge> {
        self.blades.iter().flat_map(|b| b.hinges.iter())
    }

    /// Number of flap hinges on the vehicle.
    pub fn hinge_count(&self) -> usize {
        self.blades.iter().map(|b| b.hinges.len()).sum()
    }
}

/// Mode labels from the layout: the structure's rigid-body motions, rotor spins (cyclic) and
/// flap hinges.
impl CoordinateLabels for VehicleLayout {
    /// "rigid-body roll", "rotor 2 spin", "flap blade 1.2 hinge 3".
    fn label(&self, i: usize) -> String {
        let s = &self.structure;
        if (s.idx_v..s.idx_v + 6).contains(&i) {
            const WHAT: [&str; 6] = [
                "roll",
                "pitch",
                "yaw",
                "x translation",
                "y translation",
                "z translation (heave)",
            ];
            return format!("rigid-body {}", WHAT[i - s.idx_v]);
        }
        if let Some(r) = self.rotors.iter().position(|r| r.idx_v == i) {
            return format!("rotor {} spin", r + 1);
        }
        for b in &self.blades {
            if let Some(h) = b.hinges.iter().find(|h| h.idx_v == i) {
                return format!(
                    "flap blade {}.{} hinge {}",
                    b.rotor + 1,
                    b.index + 1,
                    h.number
                );
            }
        }
        format!("coordinate {i}")
    }

    fn is_cyclic(&self, i: usize) -> bool {
        self.rotors.iter().any(|r| r.idx_v == i)
    }
}
