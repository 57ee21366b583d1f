//! The vehicle builder: turns rotorcraft parameters into a [`ModelDescription`].
//!
//! The tree follows the paper's Fig. 5 (Section IV):
//!
//! ```text
//! world ─free─ str ─┬─ revolute z ─ rotor1 ─┬─ fixed ─ blade11_seg1 ─ flap y ─ blade11_seg2 ─ flap y ─ blade11_seg3
//!                   │                       └─ fixed ─ blade12_seg1 ─ ...
//!                   ├─ rotor2 ...
//! ```
//!
//! Frames (PHYSICS.md §1): `str` has X toward rotor 1, Y toward rotor 2, Z up; rotor i sits at
//! distance d on the arm at azimuth (i−1)·360°/N. Every spin joint turns about the structure's +Z,
//! so Ω is signed about +Z: rotor 1 (and every odd rotor) spins counter-clockwise seen from above
//! (Ω > 0), even rotors clockwise (Ω < 0). Blade j of a rotor lies along the rotor frame's
//! azimuth (j−1)·360°/B; each blade body's x axis runs outward along the span from the root at
//! radius e, y lies in the rotor plane, z along the rotor axis.
//!
//! Each flap hinge turns about its segment's y axis, in the rotor plane and perpendicular to the
//! span (the classical flap hinge), not about the chord line pitched by α_s: the difference in the
//! hinge moment arm is cos α_s = 0.986 at the paper's 9.5°, and an in-plane hinge keeps the flap
//! angle meaning what rotorcraft texts (Johnson, *Helicopter Theory*, ch. 5) mean by it. The joint
//! axis is −y, so a positive flap angle β lifts the tip (β > 0 up, Johnson's sign).
//!
//! Mass properties (PHYSICS.md §2): a blade segment is a uniform box of its length × chord ×
//! thickness, pitched by α_s about the span (nose up for the rotor's spin sense), of the
//! material's density. The hub takes what remains of the rotor mass M_S and spin inertia J_r after
//! the blades; its transverse inertia is that of a thin disc, J_hub / 2, since the paper gives
//! none.

use serde::{Deserialize, Serialize};

use crate::error::{check_min, Error, Result};
use crate::materials::{
    cantilever_frequency, flap_damper, flap_spring, section_second_moment, Material, BETA1_L,
};
use crate::model::{
    BodyDescription, ForceElementDescription, InertiaDescription, JointKind, Magnitude,
    ModelDescription, Placement, Shape, SpringDamper,
};

/// Whether the blades bend.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum BladeStructure {
    /// One rigid body welded to the rotor (the paper's rigid model).
    Rigid,
    /// A fixed root segment followed by flap-hinged segments (the paper's elastic model).
    Elastic {
        /// Segment lengths as fractions of the blade length, root first; they must sum to 1.
        /// The first is the fixed root. Paper: `[0.2, 0.4, 0.4]`.
        segments: Vec<f64>,
    },
}

/// How the flap hinge spring is chosen when no explicit `hinge_stiffness` is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlapSpringRule {
    /// The paper's eq. (5).
    #[default]
    Eq5,
    /// Match the continuous cantilever's static tip deflection under a tip load:
    /// `k = 3EI Σ_k (L − x_k)² / L³` over the hinge positions x_k (closed form).
    TipDeflection,
    /// Match the continuous cantilever's first natural frequency (non-rotating): eq. (5) scaled
    /// by (ω₁,continuous / ω₁,discrete)², computed on the blade's own multibody model. With the
    /// eq. (6) damper this also makes the first mode's damping ratio equal the material's ξ.
    FirstFrequency,
}

/// How the flap hinge damper is chosen when no explicit `hinge_damping` is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlapDamperRule {
    /// The paper's printed c_n = 0.0009 N m s/rad, whatever the material (Section IV).
    #[default]
    Paper,
    /// Eq. (6) from the material's damping ratio (see [`crate::materials`]): what a material
    /// sweep should use.
    Eq6,
}

/// Rotor sense of rotation of rotor 1, seen from above; the others alternate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpinSense {
    /// Counter-clockwise seen from +Z (Ω > 0 about +Z).
    Ccw,
    /// Clockwise seen from +Z (Ω < 0 about +Z).
    Cw,
}

/// Parameters of the vehicle. Every field is optional in a scenario file; missing ones take the
/// paper's values ([`VehicleParams::paper`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleParams {
    /// Structure (STR) mass M_STR (kg).
    pub structure_mass: f64,
    /// Structure principal inertias I_xx, I_yy, I_zz (kg m²).
    pub structure_inertia: [f64; 3],
    /// Number of rotors N, evenly spaced in azimuth.
    pub rotor_count: usize,
    /// Arm length d: centre to rotor axis (m).
    pub arm_length: f64,
    /// Spin sense of rotor 1; rotors alternate.
    pub first_rotor_spin: SpinSense,
    /// Rotor mass M_S including its blades (kg).
    pub rotor_mass: f64,
    /// Rotor spin inertia J_r including its blades (kg m²).
    pub rotor_spin_inertia: f64,
    /// Blades per rotor B.
    pub blade_count: usize,
    /// Blade root radius e (m).
    pub blade_root_radius: f64,
    /// Blade length l_b (m).
    pub blade_length: f64,
    /// Blade chord c (m), uniform.
    pub blade_chord: f64,
    /// Blade thickness h (m), uniform; sets the section's second moment c h³ / 12.
    pub blade_thickness: f64,
    /// Structural angle of attack α_s (rad): the blade pitch, nose up.
    pub blade_pitch: f64,
    /// Rigid or elastic blades.
    pub blade_structure: BladeStructure,
    /// Blade material: a built-in name (`"abs"`, `"pla"`, `"nylon"`, `"cfrp"`) or a table with
    /// `name`, `youngs_modulus`, `density`, `damping_ratio`.
    #[serde(with = "crate::materials::by_name_or_value")]
    pub material: Material,
    /// Rule for the hinge spring (default: eq. (5)).
    pub flap_spring_rule: FlapSpringRule,
    /// Overrides the rule's hinge spring (N m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_stiffness: Option<f64>,
    /// Rule for the hinge damper (default: the paper's printed value).
    pub flap_damper_rule: FlapDamperRule,
    /// Overrides the rule's hinge damper (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_damping: Option<f64>,
    /// Gravitational acceleration g (m/s²), acting along −Z.
    pub gravity: f64,
}

/// The paper's flap spring b_n (N m/rad), Section IV.
pub const PAPER_FLAP_SPRING: f64 = 0.0865;
/// The paper's flap damper c_n (N m s/rad), Section IV.
pub const PAPER_FLAP_DAMPER: f64 = 0.0009;

impl Default for VehicleParams {
    fn default() -> Self {
        Self::paper()
    }
}

impl VehicleParams {
    /// The paper's quadrotor (Table 2 and PHYSICS.md §2) with elastic blades of 1/5 + 2/5 + 2/5.
    ///
    /// The blade thickness is the one that makes eq. (5) give the paper's b_n with ABS
    /// (h ≈ 1.19 mm, PHYSICS.md §2); the hinge damper is the paper's printed c_n
    /// ([`FlapDamperRule::Paper`]; see [`crate::materials`] for why eq. (6) does not give it).
    pub fn paper() -> Self {
        let abs = Material::builtin("abs").expect("abs is built in");
        let (length, chord, root) = (0.07, 0.020, 0.2);
        let i_section = PAPER_FLAP_SPRING / flap_spring(abs.youngs_modulus, 1.0, length, root);
        let thickness = (12.0 * i_section / chord).cbrt();
        Self {
            structure_mass: 0.750,
            structure_inertia: [0.0081, 0.0081, 0.0016],
            rotor_count: 4,
            arm_length: 0.3,
            first_rotor_spin: SpinSense::Ccw,
            rotor_mass: 0.035,
            rotor_spin_inertia: 6e-5,
            blade_count: 2,
            blade_root_radius: 0.05,
            blade_length: length,
            blade_chord: chord,
            blade_thickness: thickness,
            blade_pitch: 9.5f64.to_radians(),
            blade_structure: BladeStructure::Elastic {
                segments: vec![0.2, 0.4, 0.4],
            },
            material: abs,
            flap_spring_rule: FlapSpringRule::Eq5,
            hinge_stiffness: None,
            flap_damper_rule: FlapDamperRule::Paper,
            hinge_damping: None,
            gravity: 9.81,
        }
    }

    /// The paper's quadrotor with rigid blades.
    pub fn paper_rigid() -> Self {
        Self {
            blade_structure: BladeStructure::Rigid,
            ..Self::paper()
        }
    }

    /// Checks every parameter, naming the key under `prefix` (e.g. `vehicle`) on error.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        check_min(key("structure_mass"), self.structure_mass, 0.0, true)?;
        for (i, x) in self.structure_inertia.iter().enumerate() {
            check_min(key(&format!("structure_inertia[{i}]")), *x, 0.0, true)?;
        }
        count_at_least(key("rotor_count"), self.rotor_count, 1)?;
        count_at_least(key("blade_count"), self.blade_count, 1)?;
        check_min(key("arm_length"), self.arm_length, 0.0, false)?;
        check_min(key("rotor_mass"), self.rotor_mass, 0.0, true)?;
        check_min(
            key("rotor_spin_inertia"),
            self.rotor_spin_inertia,
            0.0,
            true,
        )?;
        check_min(key("blade_root_radius"), self.blade_root_radius, 0.0, false)?;
        check_min(key("blade_length"), self.blade_length, 0.0, true)?;
        check_min(key("blade_chord"), self.blade_chord, 0.0, true)?;
        check_min(key("blade_thickness"), self.blade_thickness, 0.0, true)?;
        check_min(key("blade_pitch"), self.blade_pitch.abs(), 0.0, false)?;
        if self.blade_pitch.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::OutOfRange {
                key: key("blade_pitch"),
                value: self.blade_pitch,
                allowed: "it must lie strictly between -pi/2 and pi/2 rad".into(),
            });
        }
        check_min(key("gravity"), self.gravity, 0.0, false)?;
        self.material.validate(&key("material"))?;
        if let Some(k) = self.hinge_stiffness {
            check_min(key("hinge_stiffness"), k, 0.0, true)?;
        }
        if let Some(c) = self.hinge_damping {
            check_min(key("hinge_damping"), c, 0.0, false)?;
        }
        if let BladeStructure::Elastic { segments } = &self.blade_structure {
            if segments.len() < 2 {
                return Err(Error::OutOfRange {
                    key: key("blade_structure.segments"),
                    value: segments.len() as f64,
                    allowed: "an elastic blade needs a fixed root and at least one hinged segment (2 or more fractions)".into(),
                });
            }
            for (i, f) in segments.iter().enumerate() {
                check_min(
                    key(&format!("blade_structure.segments[{i}]")),
                    *f,
                    0.0,
                    true,
                )?;
            }
            let sum: f64 = segments.iter().sum();
            if (sum - 1.0).abs() > 1e-9 {
                return Err(Error::OutOfRange {
                    key: key("blade_structure.segments"),
                    value: sum,
                    allowed: "the segment fractions must sum to 1".into(),
                });
            }
        }
        let (hub_mass, hub_inertia) = self.hub_mass_properties();
        if hub_mass <= 0.0 {
            return Err(Error::OutOfRange {
                key: key("rotor_mass"),
                value: self.rotor_mass,
                allowed: format!(
                    "it must exceed the mass of its {} blades, {:.6e} kg",
                    self.blade_count,
                    self.blade_count as f64 * self.blade_mass()
                ),
            });
        }
        if hub_inertia <= 0.0 {
            return Err(Error::OutOfRange {
                key: key("rotor_spin_inertia"),
                value: self.rotor_spin_inertia,
                allowed: format!(
                    "it must exceed the spin inertia of its blades, {:.6e} kg m²",
                    self.rotor_spin_inertia - hub_inertia
                ),
            });
        }
        Ok(())
    }

    /// Mass per unit span m' = ρ c h (kg/m).
    pub fn blade_mass_per_length(&self) -> f64 {
        self.material.density * self.blade_chord * self.blade_thickness
    }

    /// Mass of one blade (kg).
    pub fn blade_mass(&self) -> f64 {
        self.blade_mass_per_length() * self.blade_length
    }

    /// Second moment of area of the blade section (m⁴).
    pub fn section_second_moment(&self) -> f64 {
        section_second_moment(self.blade_chord, self.blade_thickness)
    }

    /// Root fraction of an elastic blade (the whole blade if rigid).
    fn root_fraction(&self) -> f64 {
        match &self.blade_structure {
            BladeStructure::Rigid => 1.0,
            BladeStructure::Elastic { segments } => segments[0],
        }
    }

    /// Eq. (5)'s hinge spring for this blade (N m/rad).
    pub fn eq5_spring(&self) -> f64 {
        flap_spring(
            self.material.youngs_modulus,
            self.section_second_moment(),
            self.blade_length,
            self.root_fraction(),
        )
    }

    /// The flap hinge spring b_n (N m/rad): the override, or the rule.
    pub fn hinge_spring(&self) -> f64 {
        if let Some(k) = self.hinge_stiffness {
            return k;
        }
        let ei = self.material.youngs_modulus * self.section_second_moment();
        match self.flap_spring_rule {
            FlapSpringRule::Eq5 => self.eq5_spring(),
            FlapSpringRule::TipDeflection => {
                let l = self.blade_length;
                let mut x = 0.0;
                let mut sum = 0.0;
                for (k, f) in self.segment_fractions().iter().enumerate() {
                    if k > 0 {
                        sum += (l - x) * (l - x);
                    }
                    x += f * l;
                }
                3.0 * ei * sum / l.powi(3)
            }
            FlapSpringRule::FirstFrequency => {
                let eq5 = Self {
                    flap_spring_rule: FlapSpringRule::Eq5,
                    ..self.clone()
                };
                let discrete = crate::blade::flap_modes(&eq5, 0.0)
                    .expect("a validated blade has a flap model")
                    .first()
                    .map(|m| m.frequency)
                    .unwrap_or(f64::NAN);
                self.eq5_spring() * (self.continuous_flap_frequency() / discrete).powi(2)
            }
        }
    }

    /// First flap frequency of the continuous (Euler-Bernoulli) blade, ω₁ (rad/s).
    pub fn continuous_flap_frequency(&self) -> f64 {
        cantilever_frequency(
            BETA1_L,
            self.material.youngs_modulus * self.section_second_moment(),
            self.blade_mass_per_length(),
            self.blade_length,
        )
    }

    /// The flap hinge damper c_n (N m s/rad): the override, or the rule.
    pub fn hinge_damper(&self) -> f64 {
        self.hinge_damping
            .unwrap_or_else(|| match self.flap_damper_rule {
                FlapDamperRule::Paper => PAPER_FLAP_DAMPER,
                FlapDamperRule::Eq6 => flap_damper(
                    self.material.damping_ratio,
                    self.hinge_spring(),
                    self.continuous_flap_frequency(),
                ),
            })
    }

    /// Spin sign of rotor `i` (0-based): +1 counter-clockwise from above, −1 clockwise.
    pub fn spin_sign(&self, i: usize) -> f64 {
        let first = match self.first_rotor_spin {
            SpinSense::Ccw => 1.0,
            SpinSense::Cw => -1.0,
        };
        if i.is_multiple_of(2) {
            first
        } else {
            -first
        }
    }

    /// Total vehicle mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.structure_mass + self.rotor_count as f64 * self.rotor_mass
    }

    /// Hub mass (kg) and hub spin inertia (kg m²) after the blades are taken out. The blades'
    /// share is summed from the very segment bodies [`Self::build`] creates, so the rotor's total
    /// spin inertia is J_r exactly.
    pub fn hub_mass_properties(&self) -> (f64, f64) {
        let b = self.blade_count as f64;
        let mut blade_spin = 0.0;
        let mut r0 = self.blade_root_radius;
        for f in self.segment_fractions() {
            let len = f * self.blade_length;
            let seg = self.segment_inertia(len, self.blade_pitch);
            let r = r0 + seg.com[0];
            blade_spin += seg.inertia[2][2] + seg.mass * r * r;
            r0 += len;
        }
        (
            self.rotor_mass - b * self.blade_mass(),
            self.rotor_spin_inertia - b * blade_spin,
        )
    }

    /// Segment lengths as fractions of the blade, root first (`[1.0]` for a rigid blade).
    fn segment_fractions(&self) -> Vec<f64> {
        match &self.blade_structure {
            BladeStructure::Rigid => vec![1.0],
            BladeStructure::Elastic { segments } => segments.clone(),
        }
    }

    /// Validates the parameters and builds the body tree.
    pub fn build(&self) -> Result<ModelDescription> {
        self.validate("vehicle")?;
        let mut bodies = vec![BodyDescription {
            name: "str".into(),
            parent: None,
            joint_name: "str_free".into(),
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
        let (hub_mass, hub_spin) = self.hub_mass_properties();
        let n = self.rotor_count;
        for i in 0..n {
            let azimuth = std::f64::consts::TAU * i as f64 / n as f64;
            let rotor = format!("rotor{}", i + 1);
            let (s, c) = azimuth.sin_cos();
            bodies.push(BodyDescription {
                name: rotor.clone(),
                parent: Some("str".into()),
                joint_name: format!("{rotor}_spin"),
                joint: JointKind::Revolute {
                    axis: [0.0, 0.0, 1.0],
                    spring: None,
                },
                placement: Placement::translation_yaw(
                    [self.arm_length * c, self.arm_length * s, 0.0],
                    azimuth,
                ),
                inertia: InertiaDescription {
                    mass: hub_mass,
                    com: [0.0; 3],
                    inertia: diag([0.5 * hub_spin, 0.5 * hub_spin, hub_spin]),
                },
                shape: Some(Shape::Cylinder {
                    radius: self.blade_root_radius,
                    length: 0.01,
                    center: [0.0; 3],
                }),
            });
            forces.push(ForceElementDescription::MomentPair {
                name: format!("motor{}", i + 1),
                body: rotor.clone(),
                reaction_body: "str".into(),
                axis: [0.0, 0.0, 1.0],
                magnitude: Magnitude::Input(format!("motor{}", i + 1)),
            });
            for j in 0..self.blade_count {
                self.push_blade(&mut bodies, &rotor, i, j);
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

    /// One blade on a hub that spins about world z, alone, in vacuum and without gravity: the
    /// model [`crate::blade`] analyses with the hub's motion prescribed.
    pub fn blade_chain(&self) -> Result<ModelDescription> {
        self.validate("vehicle")?;
        let (hub_mass, hub_spin) = self.hub_mass_properties();
        let mut bodies = vec![BodyDescription {
            name: "rotor1".into(),
            parent: None,
            joint_name: "rotor1_spin".into(),
            joint: JointKind::Revolute {
                axis: [0.0, 0.0, 1.0],
                spring: None,
            },
            placement: Placement::IDENTITY,
            inertia: InertiaDescription {
                mass: hub_mass,
                com: [0.0; 3],
                inertia: diag([0.5 * hub_spin, 0.5 * hub_spin, hub_spin]),
            },
            shape: None,
        }];
        self.push_blade(&mut bodies, "rotor1", 0, 0);
        Ok(ModelDescription {
            name: "blade on a spinning hub".into(),
            gravity: [0.0; 3],
            bodies,
            forces: vec![],
        })
    }

    fn push_blade(&self, bodies: &mut Vec<BodyDescription>, rotor: &str, i: usize, j: usize) {
        let azimuth = std::f64::consts::TAU * j as f64 / self.blade_count as f64;
        let (s, c) = azimuth.sin_cos();
        let e = self.blade_root_radius;
        let root = Placement::translation_yaw([e * c, e * s, 0.0], azimuth);
        let name = format!("blade{}{}", i + 1, j + 1);
        let pitch = self.spin_sign(i) * self.blade_pitch;
        let fractions = self.segment_fractions();
        let spring = SpringDamper {
            stiffness: self.hinge_spring(),
            damping: self.hinge_damper(),
            rest_angle: 0.0,
        };
        let mut parent = rotor.to_string();
        let mut prev_len = 0.0;
        for (k, f) in fractions.iter().enumerate() {
            let len = f * self.blade_length;
            let body = if fractions.len() == 1 {
                name.clone()
            } else {
                format!("{name}_seg{}", k + 1)
            };
            let (joint_name, joint, placement) = if k == 0 {
                (format!("{body}_fixed"), JointKind::Fixed, root)
            } else {
                (
                    format!("{name}_flap{}", k + 1),
                    JointKind::Revolute {
                        axis: [0.0, -1.0, 0.0],
                        spring: Some(spring),
                    },
                    Placement::translation([prev_len, 0.0, 0.0]),
                )
            };
            bodies.push(BodyDescription {
                name: body.clone(),
                parent: Some(parent),
                joint_name,
                joint,
                placement,
                inertia: self.segment_inertia(len, pitch),
                shape: Some(Shape::Box {
                    size: [len, self.blade_chord, self.blade_thickness],
                    center: [0.5 * len, 0.0, 0.0],
                }),
            });
            parent = body;
            prev_len = len;
        }
    }

    /// A uniform box segment of span `len`, pitched by `pitch` about its span axis.
    fn segment_inertia(&self, len: f64, pitch: f64) -> InertiaDescription {
        let m = self.blade_mass_per_length() * len;
        let (c, h) = (self.blade_chord, self.blade_thickness);
        let (ixx, iyy, izz) = (
            m * (c * c + h * h) / 12.0,
            m * (len * len + h * h) / 12.0,
            m * (len * len + c * c) / 12.0,
        );
        // Rotate the section's (y, z) principal axes by the pitch angle about x.
        let (s, co) = pitch.sin_cos();
        let yy = iyy * co * co + izz * s * s;
        let zz = iyy * s * s + izz * co * co;
        let yz = (iyy - izz) * s * co;
        InertiaDescription {
            mass: m,
            com: [0.5 * len, 0.0, 0.0],
            inertia: [[ixx, 0.0, 0.0], [0.0, yy, yz], [0.0, yz, zz]],
        }
    }
}

fn diag(d: [f64; 3]) -> [[f64; 3]; 3] {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}

fn count_at_least(key: String, n: usize, min: usize) -> Result<()> {
    if n >= min {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            key,
            value: n as f64,
            allowed: format!("it must be an integer >= {min}"),
        })
    }
}
