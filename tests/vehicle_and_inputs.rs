//! The paper's vehicle as built, eq. (5), and the rejection of bad model input.

use nalgebra::{DVector, Vector3};
use quadsim_core::multibody::dynamics::{crba, forward_kinematics};
use quadsim_core::multibody::model::{JointKind, ModelDescription, Placement};
use quadsim_core::rotorcraft::materials::{flap_spring, section_second_moment, Material};
use quadsim_core::rotorcraft::vehicle::{BladeStructure, VehicleParams};
use quadsim_core::{Data, Error};
use quadsim_suite::{body, revolute};

#[test]
fn eq5_gives_the_papers_abs_flap_spring() {
    // docs/physics.md §2: a 20 mm chord and 1.19 mm thickness, ABS E = 1.5 GPa, l_b = 70 mm, root 1/5.
    let abs = Material::builtin("abs").unwrap();
    let b_n = flap_spring(
        abs.youngs_modulus,
        section_second_moment(0.020, 1.19e-3),
        0.07,
        0.2,
    );
    assert!((b_n - 0.0865).abs() < 0.01 * 0.0865, "b_n = {b_n}");
    // The preset's section is the one that gives it exactly.
    assert!((VehicleParams::paper().hinge_spring() - 0.0865).abs() < 1e-12);
}

#[test]
fn paper_vehicle_has_the_papers_structure_and_mass_properties() {
    for (params, nv, bodies) in [
        (VehicleParams::paper_rigid(), 10, 5),
        (VehicleParams::paper(), 26, 21),
    ] {
        let built = params.build().unwrap();
        let model = &built.model;
        assert_eq!(model.nv, nv);
        assert_eq!(model.bodies.len(), bodies);
        // Every described body keeps a frame: STR, 4 hubs, 8 blades or 8 × 3 segments.
        assert_eq!(model.frames.len(), if nv == 10 { 13 } else { 29 });
        assert!(
            (model.total_mass() - 0.89).abs() < 1e-12,
            "total mass (37)-(39)"
        );
        // Each rotor's spin inertia, blades included, is J_r; the mass matrix's diagonal entry
        // for a spin joint shows it directly.
        let mut data = Data::new(model);
        let q = model.neutral_configuration();
        forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv));
        crba(model, &mut data);
        for (i, r) in built.layout.rotors.iter().enumerate() {
            let j = data.mass_matrix[(r.idx_v, r.idx_v)];
            assert!((j - 6e-5).abs() < 1e-15, "rotor {}: J = {j}", i + 1);
        }
        // The pitch inertia about STR's centre is (44) I_yy + d²(M_S1 + M_S3), plus the rotors'
        // own transverse inertia, which (44) neglects.
        let i_pitch = data.mass_matrix[(1, 1)];
        let eq44 = 0.0081 + 0.09 * 2.0 * 0.035;
        assert!(
            i_pitch > eq44 && i_pitch < eq44 * 1.01,
            "I_yy,tot = {i_pitch}, (44) gives {eq44}"
        );
    }
}

#[test]
fn rotor_one_is_on_plus_x_and_rotor_two_on_plus_y() {
    let vehicle = VehicleParams::paper().build().unwrap();
    let (model, layout) = (&vehicle.model, &vehicle.layout);
    let mut data = Data::new(model);
    let q = model.neutral_configuration();
    forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv));
    for (i, dir) in [Vector3::x(), Vector3::y(), -Vector3::x(), -Vector3::y()]
        .into_iter()
        .enumerate()
    {
        let p = data.world_from_body[layout.rotors[i].body].pos;
        assert!((p - dir * 0.3).norm() < 1e-15, "rotor {} at {p}", i + 1);
        assert!((layout.rotors[i].position - dir * 0.3).norm() < 1e-15);
    }
    // Blade 11's tip segment starts at r = 0.05 + 0.014 + 0.028 along +X.
    let tip_segment = layout.blades[0].hinges.last().unwrap().body;
    let tip = data.world_from_body[tip_segment].pos;
    assert!(
        (tip - Vector3::new(0.392, 0.0, 0.0)).norm() < 1e-15,
        "blade11 tip segment at {tip}"
    );
}

#[test]
fn hexacopter_and_three_bladed_rotor_are_a_parameter_change() {
    let p = VehicleParams {
        rotor_count: 6,
        blade_count: 3,
        blade_structure: BladeStructure::Elastic {
            segments: vec![0.25, 0.25, 0.25, 0.25],
        },
        ..VehicleParams::paper()
    };
    let built = p.build().unwrap();
    let model = &built.model;
    // 6 + 6 spins + 6 × 3 blades × 3 hinges.
    assert_eq!(model.nv, 6 + 6 + 54);
    assert_eq!(model.inputs.len(), 6);
}

fn one_body(mass: f64, inertia: [f64; 3], joint: JointKind) -> ModelDescription {
    ModelDescription {
        name: "t".into(),
        gravity: [0.0, 0.0, -9.81],
        bodies: vec![body(
            "link",
            None,
            joint,
            Placement::IDENTITY,
            mass,
            [0.0; 3],
            inertia,
        )],
        forces: vec![],
    }
}

fn message(e: Error) -> String {
    e.to_string()
}

#[test]
fn bad_mass_inertia_and_axis_are_rejected_naming_the_body_or_joint() {
    for m in [0.0, -1.0, f64::NAN] {
        let e = one_body(m, [1.0; 3], JointKind::Free)
            .compile()
            .unwrap_err();
        assert!(matches!(e, Error::NonPositiveMass { .. }));
        assert!(message(e).contains("body 'link'"));
    }
    let e = one_body(1.0, [1.0, -1.0, 1.0], JointKind::Free)
        .compile()
        .unwrap_err();
    let msg = message(e);
    assert!(
        msg.contains("body 'link'") && msg.contains("positive definite"),
        "{msg}"
    );
    let e = one_body(1.0, [1.0, 1.0, 3.0], JointKind::Free)
        .compile()
        .unwrap_err();
    let msg = message(e);
    assert!(
        msg.contains("body 'link'") && msg.contains("triangle inequality"),
        "{msg}"
    );
    let e = one_body(1.0, [1.0; 3], revolute([0.0; 3]))
        .compile()
        .unwrap_err();
    let msg = message(e);
    assert!(
        msg.contains("joint 'link_joint'") && msg.contains("axis"),
        "{msg}"
    );
    // A thin rod sits on the triangle inequality's edge and is accepted.
    one_body(1.0, [0.0001, 1.0, 1.0], JointKind::Free)
        .compile()
        .unwrap();
}

#[test]
fn unknown_parent_and_cycles_are_rejected() {
    let mut d = one_body(1.0, [1.0; 3], JointKind::Free);
    d.bodies.push(body(
        "arm",
        Some("nobody"),
        revolute([0.0, 0.0, 1.0]),
        Placement::IDENTITY,
        1.0,
        [0.0; 3],
        [1.0; 3],
    ));
    let msg = message(d.compile().unwrap_err());
    assert!(
        msg.contains("joint 'arm_joint'")
            && msg.contains("'nobody' does not exist")
            && msg.contains("link"),
        "{msg}"
    );

    let mut d = one_body(1.0, [1.0; 3], JointKind::Free);
    d.bodies.push(body(
        "a",
        Some("b"),
        revolute([0.0, 0.0, 1.0]),
        Placement::IDENTITY,
        1.0,
        [0.0; 3],
        [1.0; 3],
    ));
    d.bodies.push(body(
        "b",
        Some("a"),
        revolute([0.0, 0.0, 1.0]),
        Placement::IDENTITY,
        1.0,
        [0.0; 3],
        [1.0; 3],
    ));
    let e = d.compile().unwrap_err();
    assert!(matches!(e, Error::Cycle { .. }));
    let mut d = one_body(1.0, [1.0; 3], JointKind::Free);
    d.bodies.push(body(
        "float",
        Some("link"),
        JointKind::Free,
        Placement::IDENTITY,
        1.0,
        [0.0; 3],
        [1.0; 3],
    ));
    let msg = message(d.compile().unwrap_err());
    assert!(
        msg.contains("joint 'float_joint'") && msg.contains("must attach its body to the world"),
        "{msg}"
    );
    let msg = message(e);
    assert!(
        msg.contains("a -> b -> a") || msg.contains("b -> a -> b"),
        "{msg}"
    );
}

#[test]
fn bad_vehicle_parameters_name_their_key() {
    let cases: Vec<(VehicleParams, &str)> = vec![
        (
            VehicleParams {
                blade_chord: 0.0,
                ..VehicleParams::paper()
            },
            "vehicle.blade_chord",
        ),
        (
            VehicleParams {
                blade_length: -0.07,
                ..VehicleParams::paper()
            },
            "vehicle.blade_length",
        ),
        (
            VehicleParams {
                material: Material {
                    density: -1.0,
                    ..Material::builtin("pla").unwrap()
                },
                ..VehicleParams::paper()
            },
            "vehicle.material.density",
        ),
        (
            VehicleParams {
                rotor_mass: 0.003,
                ..VehicleParams::paper()
            },
            "vehicle.rotor_mass",
        ),
        (
            VehicleParams {
                rotor_spin_inertia: 1e-5,
                ..VehicleParams::paper()
            },
            "vehicle.rotor_spin_inertia",
        ),
        (
            VehicleParams {
                blade_structure: BladeStructure::Elastic {
                    segments: vec![0.2, 0.4],
                },
                ..VehicleParams::paper()
            },
            "vehicle.blade_structure.segments",
        ),
        (
            VehicleParams {
                rotor_count: 0,
                ..VehicleParams::paper()
            },
            "vehicle.rotor_count",
        ),
    ];
    for (p, key) in cases {
        let msg = p.build().unwrap_err().to_string();
        assert!(msg.starts_with(key), "expected '{key}' in: {msg}");
    }
}
