//! The bodies of one blade: a fixed root segment and flap-hinged segments (or one rigid body),
//! and their names. The vehicle builder puts them on every rotor; [`blade_chain`] puts one on a
//! lone hub for the blade analyses.
//!
//! Names are the builder's business: they label bodies in exports and logs, and the builder
//! looks them up once to fill the [`crate::rotorcraft::layout::VehicleLayout`]; nothing else
//! reads them.

use crate::error::Result;
use crate::multibody::model::{
    BodyDescription, InertiaDescription, JointKind, ModelDescription, Placement, SpringDamper,
};
use crate::rotorcraft::vehicle::{diag, VehicleParams};

/// Name of rotor `i`'s hub body (0-based `i`).
pub(crate) fn rotor_name(i: usize) -> String {
    format!("rotor{}", i + 1)
}

/// Name of the body of segment `k` of blade `j` on rotor `i` (0-based), in a blade of
/// `segments` segments.
pub(crate) fn segment_name(i: usize, j: usize, k: usize, segments: usize) -> String {
    if segments == 1 {
        format!("blade{}{}", i + 1, j + 1)
    } else {
        format!("blade{}{}_seg{}", i + 1, j + 1, k + 1)
    }
}

/// Name of the flap hinge inboard of segment `k` (k ≥ 1) of blade `j` on rotor `i`.
fn hinge_name(i: usize, j: usize, k: usize) -> String {
    format!("blade{}{}_flap{}", i + 1, j + 1, k + 1)
}

/// Appends blade `j` of rotor `i` (0-based), on the hub body `rotor`, with every hinge carrying
/// `hinge`.
pub(crate) fn push_blade(
    params: &VehicleParams,
    bodies: &mut Vec<BodyDescription>,
    rotor: &str,
    i: usize,
    j: usize,
    hinge: SpringDamper,
) {
    let azimuth = std::f64::consts::TAU * j as f64 / params.blade_count as f64;
    let (s, c) = azimuth.sin_cos();
    let e = params.blade_root_radius;
    let root = Placement::translation_yaw([e * c, e * s, 0.0], azimuth);
    let pitch = params.spin_sign(i) * params.blade_pitch;
    let fractions = params.segment_fractions();
    let mut parent = rotor.to_string();
    let mut prev_len = 0.0;
    for (k, f) in fractions.iter().enumerate() {
        let len = f * params.blade_length;
        let body = segment_name(i, j, k, fractions.len());
        let (joint_name, joint, placement) = if k == 0 {
            (format!("{body}_fixed"), JointKind::Fixed, root)
        } else {
            (
                hinge_name(i, j, k),
                JointKind::Revolute {
                    axis: [0.0, -1.0, 0.0],
                    spring: Some(hinge),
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
            inertia: params.segment_inertia(len, pitch),
            shape: Some(crate::multibody::model::Shape::Box {
                size: [len, params.blade_chord, params.blade_thickness],
                center: [0.5 * len, 0.0, 0.0],
            }),
        });
        parent = body;
        prev_len = len;
    }
}

/// The hub's mass properties as a body: a thin disc of the hub's spin inertia.
pub(crate) fn hub_inertia(params: &VehicleParams) -> InertiaDescription {
    let (hub_mass, hub_spin) = params.hub_mass_properties();
    InertiaDescription {
        mass: hub_mass,
        com: [0.0; 3],
        inertia: diag([0.5 * hub_spin, 0.5 * hub_spin, hub_spin]),
    }
}

/// One blade on a hub that spins about world z, alone, in vacuum and without gravity, with
/// hinges of spring-damper `hinge`: the model [`crate::rotorcraft::blade`] analyses with the
/// hub's motion prescribed. The hub's spin is coordinate 0; the hinges follow, root to tip.
pub fn blade_chain(params: &VehicleParams, hinge: SpringDamper) -> Result<ModelDescription> {
    params.validate("vehicle")?;
    let rotor = rotor_name(0);
    let mut bodies = vec![BodyDescription {
        name: rotor.clone(),
        parent: None,
        joint_name: format!("{rotor}_spin"),
        joint: JointKind::Revolute {
            axis: [0.0, 0.0, 1.0],
            spring: None,
        },
        placement: Placement::IDENTITY,
        inertia: hub_inertia(params),
        shape: None,
    }];
    push_blade(params, &mut bodies, &rotor, 0, 0, hinge);
    Ok(ModelDescription {
        name: "blade on a spinning hub".into(),
        gravity: [0.0; 3],
        bodies,
        forces: vec![],
    })
}
