//! Blade materials and the flap hinge's spring (5) and damper (6).
//!
//! A material is Young's modulus E, density ρ and a damping ratio ξ. Together with the blade's
//! section they give the rotational spring and damper of every flap hinge of an elastic blade.
//!
//! **Spring, eq. (5).** `b_n = (3 E I / R) (½ + ½/n_t) n_f / n_t`, where R is the blade length
//! l_b (not the tip radius, docs/physics.md §2), n_t is the number of equal units the blade is divided
//! into and n_f the number of those units that are free to flap. The paper's layout is a fixed
//! root of 1/5 and two free segments of 2/5, so n_t = 5, n_f = 4. For a general layout quadsim
//! reads the root segment as one unit: n_t = 1 / (root fraction), n_f = n_t − 1.
//!
//! **Damper, eq. (6).** The paper asks that the discretised blade's tip decay match the continuous
//! blade's `A = A₀ exp(−2π ξ ω_n t)`. quadsim reads ω_n in that formula as the first natural
//! frequency in **hertz** (the 2π then turns it into rad/s), i.e. the standard light-damping
//! envelope `exp(−ξ ω₁ t)` with ω₁ in rad/s. Every hinge carries the same spring and damper, so
//! the damping matrix is `C = (c_n / b_n) K` (stiffness-proportional) and mode r decays at
//! `σ_r = (c_n / b_n) ω_r² / 2`. Setting σ₁ = ξ ω₁ with ω₁ the continuous cantilever's first
//! frequency gives `c_n = 2 ξ b_n / ω₁`.
//!
//! For ABS this gives c_n ≈ 5.7e-5 N m s/rad, about 16× less than the paper's printed
//! 0.0009 N m s/rad (which would need ξ ≈ 1.5 under this reading, or ξ ≈ 0.25 if ω_n were taken
//! in rad/s). The paper preset therefore keeps the printed value
//! (`vehicle.flap_damper_rule = "paper"`, the default); `"eq6"` uses (6) as above, which is what a
//! material sweep should use.

use serde::{Deserialize, Serialize};

use crate::error::{check_min, Result};

/// First root of the clamped-free beam's frequency equation, β₁L (Euler-Bernoulli).
pub const BETA1_L: f64 = 1.875_104_068_711_961;
/// Second root, β₂L.
pub const BETA2_L: f64 = 4.694_091_132_974_175;

/// A blade material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name, for logs and sweep tables.
    pub name: String,
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Damping ratio ξ of the material (dimensionless, ½ of the loss factor η).
    pub damping_ratio: f64,
}

impl Material {
    /// Checks the material's values, naming the key under `prefix` on error.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_min(
            format!("{prefix}.youngs_modulus"),
            self.youngs_modulus,
            0.0,
            true,
        )?;
        check_min(format!("{prefix}.density"), self.density, 0.0, true)?;
        check_min(
            format!("{prefix}.damping_ratio"),
            self.damping_ratio,
            0.0,
            false,
        )
    }

    /// A built-in material by name (case-insensitive): `abs`, `pla`, `nylon`, `cfrp`.
    pub fn builtin(name: &str) -> Option<Material> {
        BUILTIN
            .iter()
            .find(|m| m.0.eq_ignore_ascii_case(name))
            .map(|&(n, e, rho, xi)| Material {
                name: n.to_string(),
                youngs_modulus: e,
                density: rho,
                damping_ratio: xi,
            })
    }

    /// Names of the built-in materials.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|m| m.0).collect()
    }
}

/// Serde helpers: a material is written as its name when it is a built-in one, and read from
/// either a built-in name or a full table.
pub mod by_name_or_value {
    use super::Material;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Name(String),
        Value(Material),
    }

    /// Serialises a built-in material by name, any other in full.
    pub fn serialize<S: Serializer>(m: &Material, s: S) -> Result<S::Ok, S::Error> {
        match Material::builtin(&m.name) {
            Some(b) if &b == m => s.serialize_str(&m.name),
            _ => m.serialize(s),
        }
    }

    /// Reads a built-in name or a full table, with an error that lists the built-in names.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Material, D::Error> {
        match Repr::deserialize(d).map_err(|_| {
            serde::de::Error::custom(format!(
                "material must be one of {:?} or a table {{ name, youngs_modulus, density, damping_ratio }}",
                Material::builtin_names()
            ))
        })? {
            Repr::Value(m) => Ok(m),
            Repr::Name(n) => Material::builtin(&n).ok_or_else(|| {
                serde::de::Error::custom(format!(
                    "unknown material '{n}'; built-in materials are {:?}, or give a table {{ name, youngs_modulus, density, damping_ratio }}",
                    Material::builtin_names()
                ))
            }),
        }
    }
}

/// (name, E [Pa], ρ [kg/m³], ξ). Damping ratios are half the loss coefficient η, valid for light
/// damping near resonance.
const BUILTIN: [(&str, f64, f64, f64); 4] = [
    // ABS: E = 1.5 GPa and ξ = 0.0975 are the paper's (Section IV, citing Ashby 2005 for E and
    // Dundar 2012 for ξ). ρ = 1040 kg/m³ is docs/physics.md §2's assumption, the common datasheet
    // value for general-purpose ABS (Ashby, Materials Selection in Mechanical Design, 4th ed.,
    // 2011, Table A: ABS 1010-1210 kg/m³).
    ("abs", 1.5e9, 1040.0, 0.0975),
    // PLA (injection-grade, e.g. NatureWorks Ingeo 4043D datasheet: tensile modulus 3.6 GPa,
    // specific gravity 1.24). ξ = 0.015 from a loss coefficient η ≈ 0.03 at room temperature,
    // inside Ashby (2011)'s loss-coefficient band for glassy thermoplastics (η ≈ 0.01-0.05).
    ("pla", 3.5e9, 1240.0, 0.015),
    // Nylon PA66, dry as moulded: E ≈ 2.8 GPa, ρ = 1140 kg/m³ (Ashby 2011, Table A: polyamides
    // 2.6-3.2 GPa, 1120-1140 kg/m³). ξ = 0.02 from η ≈ 0.04 (same Ashby chart; nylon is among the
    // lossier engineering thermoplastics).
    ("nylon", 2.8e9, 1140.0, 0.02),
    // CFRP, quasi-isotropic woven laminate: E ≈ 70 GPa, ρ = 1600 kg/m³ (Ashby 2011, Table A:
    // CFRP quasi-isotropic 69-150 GPa, 1500-1600 kg/m³). ξ = 0.005 from η ≈ 0.01 (Ashby's band
    // for composites, 1e-3 to 2e-2).
    ("cfrp", 70e9, 1600.0, 0.005),
];

/// Second moment of area of a solid rectangular section about its chordwise axis, `c h³ / 12`
/// (m⁴), for flap (out-of-plane) bending.
pub fn section_second_moment(chord: f64, thickness: f64) -> f64 {
    chord * thickness.powi(3) / 12.0
}

/// Eq. (5): the flap spring of every hinge (N m/rad), for a blade of `length` (= R in (5)),
/// section second moment `i_section`, and a fixed root of `root_fraction` of the length.
pub fn flap_spring(e: f64, i_section: f64, length: f64, root_fraction: f64) -> f64 {
    let n_t = 1.0 / root_fraction;
    let n_f = n_t - 1.0;
    3.0 * e * i_section / length * (0.5 + 0.5 / n_t) * n_f / n_t
}

/// First natural frequency ω₁ (rad/s) of a uniform Euler-Bernoulli cantilever:
/// `(β₁L)² √(EI / (m' L⁴))`.
pub fn cantilever_frequency(beta_l: f64, ei: f64, mass_per_length: f64, length: f64) -> f64 {
    beta_l * beta_l * (ei / (mass_per_length * length.powi(4))).sqrt()
}

/// Eq. (6) read as described in the module docs: the hinge damper (N m s/rad) that makes the
/// first flap mode decay as `exp(−ξ ω₁ t)`, `c_n = 2 ξ b_n / ω₁`.
pub fn flap_damper(damping_ratio: f64, spring: f64, omega1: f64) -> f64 {
    2.0 * damping_ratio * spring / omega1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_material_is_valid_and_found_by_name() {
        for name in Material::builtin_names() {
            let m = Material::builtin(&name.to_uppercase()).expect("builtin");
            m.validate("material").unwrap();
        }
        assert!(Material::builtin("balsa").is_none());
    }

    #[test]
    fn eq5_reduces_to_the_papers_factor_for_the_papers_layout() {
        // n_t = 5, n_f = 4: (1/2 + 1/10) 4/5 = 0.48.
        let k = flap_spring(1.0, 1.0, 1.0, 0.2);
        assert!((k - 3.0 * 0.48).abs() < 1e-12);
    }
}
