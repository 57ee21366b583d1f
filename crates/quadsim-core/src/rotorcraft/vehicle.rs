//! The vehicle's parameters: what a scenario's `[vehicle]` section sets, with the paper's values
//! as defaults, their validation and the mass properties that follow from them. The body tree
//! is made from them by [`crate::rotorcraft::builder`].
//!
//! Mass properties (docs/physics.md §2): a blade segment is a uniform box of its length × chord ×
//! thickness, pitched by α_s about the span (nose up for the rotor's spin sense), of the
//! material's density. The hub takes what remains of the rotor mass M_S and spin inertia J_r after
//! the blades; its transverse inertia is that of a thin disc, J_hub / 2, since the paper gives
//! none.

use serde::{Deserialize, Serialize};

use crate::error::{check_min, Error, Result};
use crate::multibody::model::InertiaDescription;
use crate::rotorcraft::materials::{
    cantilever_frequency, flap_spring, section_second_moment, Material, BETA1_L,
};
use crate::rotorcraft::motor::MotorModel;

/// The blades' geometric twist (beyond the paper, whose blades are flat at α_s): the pitch
/// θ(r) the aerodynamics see along the radius r. With twist, α_s (`vehicle.blade_pitch`) is
/// the pitch at three-quarter radius, r₇₅ = 0.75 R, the rotorcraft convention for collective.
/// The twist is aerodynamic geometry only: the blade's mass properties keep the section pitched
/// at α_s (a twist of a few degrees moves the section's flap inertia by less than its square).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum BladeTwist {
    /// Flat blades, θ(r) = α_s: the paper's.
    #[default]
    None,
    /// θ(r) = α_s + θ_tw (r − r₇₅) / (R − e): a linear twist of `tip_minus_root` (rad) from the
    /// root e to the tip R (negative washes the tip out, as on most propellers).
    Linear {
        /// Tip pitch minus root pitch θ_tw (rad).
        tip_minus_root: f64,
    },
    /// θ(r) = α_s r₇₅ / r: the hyperbolic twist that makes the small-angle blade-element
    /// inflow uniform in hover (Leishman, *Principles of Helicopter Aerodynamics*, §3.3.4),
    /// the ideal rotor of momentum theory.
    Ideal,
}

impl BladeTwist {
    pub(crate) fn is_none(&self) -> bool {
        *self == BladeTwist::None
    }

    /// The pitch at radius `r` of blades with pitch `alpha_s` at 0.75 R, root `e`, tip `tip`.
    #[inline]
    pub fn pitch_at(&self, alpha_s: f64, r: f64, e: f64, tip: f64) -> f64 {
        match *self {
            BladeTwist::None => alpha_s,
            BladeTwist::Linear { tip_minus_root } => {
                alpha_s + tip_minus_root * (r - 0.75 * tip) / (tip - e)
            }
            BladeTwist::Ideal => alpha_s * 0.75 * tip / r,
        }
    }
}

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
    /// Eq. (6) from the material's damping ratio (see [`crate::rotorcraft::materials`]): what a material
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
    /// Geometric twist (none by default, then left out of a serialised scenario).
    #[serde(skip_serializing_if = "BladeTwist::is_none")]
    pub blade_twist: BladeTwist,
    /// Rigid or elastic blades.
    pub blade_structure: BladeStructure,
    /// Blade material: a built-in name (`"abs"`, `"pla"`, `"nylon"`, `"cfrp"`) or a table with
    /// `name`, `youngs_modulus`, `density`, `damping_ratio`.
    #[serde(with = "crate::rotorcraft::materials::by_name_or_value")]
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
    /// The motors (ideal by default, then left out of a serialised scenario).
    #[serde(skip_serializing_if = "MotorModel::is_ideal")]
    pub motor: MotorModel,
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
    /// The paper's quadrotor (Table 2 and docs/physics.md §2) with elastic blades of 1/5 + 2/5 + 2/5.
    ///
    /// The blade thickness is the one that makes eq. (5) give the paper's b_n with ABS
    /// (h ≈ 1.19 mm, docs/physics.md §2); the hinge damper is the paper's printed c_n
    /// ([`FlapDamperRule::Paper`]; see [`crate::rotorcraft::materials`] for why eq. (6) does not give it).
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
            blade_twist: BladeTwist::None,
            blade_structure: BladeStructure::Elastic {
                segments: vec![0.2, 0.4, 0.4],
            },
            material: abs,
            flap_spring_rule: FlapSpringRule::Eq5,
            hinge_stiffness: None,
            flap_damper_rule: FlapDamperRule::Paper,
            hinge_damping: None,
            gravity: 9.81,
            motor: MotorModel::Ideal,
        }
    }

    /// The paper's quadrotor with rigid blades.
    pub fn paper_rigid() -> Self {
        Self {
            blade_structure: BladeStructure::Rigid,
            ..Self::paper()
        }
    }

    /// The twisted pitch must stay within ±π/2 over the whole span (checked at the root and the
    /// tip, where a linear or hyperbolic θ(r) is extreme).
    fn validate_twist(&self, key: &str) -> Result<()> {
        let (e, tip) = (
            self.blade_root_radius,
            self.blade_root_radius + self.blade_length,
        );
        if let BladeTwist::Linear { tip_minus_root } = self.blade_twist {
            check_min(
                format!("{key}.tip_minus_root"),
                tip_minus_root,
                f64::NEG_INFINITY,
                false,
            )?;
        }
        if self.blade_twist == BladeTwist::Ideal && e <= 0.0 {
            return Err(Error::NotAllowed {
                key: format!("{key}.type"),
                value: "\"ideal\"".into(),
                allowed: format!("the hyperbolic twist α_s·0.75R/r is infinite at r = 0; it needs vehicle.blade_root_radius > 0 (here {e} m)"),
            });
        }
        for (where_, r) in [("root", e), ("tip", tip)] {
            let theta = self.blade_twist.pitch_at(self.blade_pitch, r, e, tip);
            if theta.is_nan() || theta.abs() >= std::f64::consts::FRAC_PI_2 {
                return Err(Error::OutOfRange {
                    key: key.into(),
                    value: theta,
                    allowed: format!(
                        "the twisted pitch at the {where_} (r = {r} m, shown as the value, rad) must lie strictly between -pi/2 and pi/2 rad"
                    ),
                });
            }
        }
        Ok(())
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
        self.validate_twist(&key("blade_twist"))?;
        check_min(key("gravity"), self.gravity, 0.0, false)?;
        self.motor.validate(&key("motor"))?;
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
        self.segment_fractions()[0]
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

    /// First flap frequency of the continuous (Euler-Bernoulli) blade, ω₁ (rad/s).
    pub fn continuous_flap_frequency(&self) -> f64 {
        cantilever_frequency(
            BETA1_L,
            self.material.youngs_modulus * self.section_second_moment(),
            self.blade_mass_per_length(),
            self.blade_length,
        )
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

    /// Segment lengths as fractions of the blade, root first (`[1.0]` for a rigid blade). The
    /// one place that reads [`BladeStructure`] for its segments.
    pub fn segment_fractions(&self) -> &[f64] {
        match &self.blade_structure {
            BladeStructure::Rigid => &[1.0],
            BladeStructure::Elastic { segments } => segments,
        }
    }

    /// A uniform box segment of span `len`, pitched by `pitch` about its span axis.
    pub(crate) fn segment_inertia(&self, len: f64, pitch: f64) -> InertiaDescription {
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

pub(crate) fn diag(d: [f64; 3]) -> [[f64; 3]; 3] {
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
