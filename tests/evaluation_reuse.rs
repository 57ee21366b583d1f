//! A `System` evaluating the state it evaluated last reuses its kinematics, loads and
//! articulated inertias (the control instant's measurement, then the integrator's first stage):
//! the result must be that of a fresh evaluation, to the bit, whatever the torques, and a
//! changed state must never be served from the reuse.

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{AeroModelKind, AeroParams, Aerodynamics, InflowModel};
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_suite::random_state;

/// The same to the bit, except with a quasi-steady inflow: its Newton solve starts from the
/// last evaluation's inflow and stops within 1e-9 v_i of the root, so two systems with different
/// histories agree to that, not to the bit (the loads, and so q̈, to about 1e-9 relative; 1e-7
/// leaves a margin for the blade dynamics' conditioning).
fn same(inflow: InflowModel, a: &nalgebra::DVector<f64>, b: &nalgebra::DVector<f64>) -> bool {
    if inflow == InflowModel::Uniform {
        (a - b).norm() <= 1e-7 * b.norm()
    } else {
        bits(a, b)
    }
}

/// Equal to the bit, the sign of a zero included.
fn bits(a: &nalgebra::DVector<f64>, b: &nalgebra::DVector<f64>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn a_state_evaluated_again_under_new_torques_gives_a_fresh_evaluations_bits() {
    let vehicle = VehicleParams::paper();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    for inflow in [
        InflowModel::None,
        InflowModel::Uniform,
        InflowModel::PittPeters,
    ] {
        let params = AeroParams {
            model: AeroModelKind::ElasticComplete,
            inflow,
            ..AeroParams::default()
        };
        let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
        let (_, _, tau, inputs) = random_state(model, 1, 1.0);
        let mut reusing = System::with_loads(model, &aero, tau.clone(), inputs.clone()).unwrap();
        for seed in 10..14 {
            let (q, mut v, _, new_inputs) = random_state(model, seed, 1.0);
            for r in &built.layout.rotors {
                v[r.idx_v] = r.spin_sign * 420.0;
            }
            reusing.aux.fill(0.3);
            reusing.inputs.copy_from_slice(&inputs);
            reusing.evaluate(&q, &v);
            // The same state under a new command: served from the reuse.
            reusing.inputs.copy_from_slice(&new_inputs);
            reusing.evaluate(&q, &v);
            let mut fresh = System::with_loads(model, &aero, tau.clone(), new_inputs).unwrap();
            fresh.aux.fill(0.3);
            fresh.evaluate(&q, &v);
            assert!(
                same(inflow, &reusing.data.qdd, &fresh.data.qdd),
                "{inflow:?} seed {seed}"
            );
            // One coordinate a rounding step away is another state: evaluated afresh.
            let mut q2 = q.clone();
            q2[7] = f64::from_bits(q2[7].to_bits() + 1);
            reusing.evaluate(&q2, &v);
            fresh.evaluate(&q2, &v);
            assert!(
                same(inflow, &reusing.data.qdd, &fresh.data.qdd),
                "{inflow:?} seed {seed}"
            );
            // Loads alone (no ABA) at a state, then the full evaluation there: the articulated
            // inertias of the earlier state must not be reused.
            reusing.evaluate_loads(&q, &v);
            reusing.evaluate(&q, &v);
            fresh.evaluate(&q, &v);
            assert!(
                same(inflow, &reusing.data.qdd, &fresh.data.qdd),
                "{inflow:?} seed {seed}"
            );
        }
    }
}

/// An integrator stage of a vehicle without rotor aerodynamics (and of the bare tree) makes only
/// the kinematics the dynamics read: its q̈ must be a full evaluation's to the bit, and a full
/// evaluation of the same state afterwards (a control instant's measurement, served from the
/// reuse) must complete the kinematics into a full evaluation's. With rotor aerodynamics, which
/// read every blade body's pose and velocity, a stage makes them all.
#[test]
fn a_stage_evaluation_makes_the_kinematics_its_loads_read_and_a_full_one_completes_them() {
    let hexacopter = VehicleParams {
        rotor_count: 6,
        ..VehicleParams::paper()
    };
    for vehicle in [VehicleParams::paper(), hexacopter] {
        let built = vehicle.build().unwrap();
        let model = &built.model;
        // The structure and the rotors (the motors' moment pairs read their attitudes); the
        // blade segments not.
        for (i, b) in model.bodies.iter().enumerate() {
            let rotor = built.layout.rotors.iter().any(|r| r.body == i);
            assert_eq!(
                model.stage_posed[i],
                b.parent.is_none() || rotor,
                "{}",
                b.name
            );
        }
        for kind in [AeroModelKind::None, AeroModelKind::ElasticComplete] {
            let params = AeroParams {
                model: kind,
                ..AeroParams::default()
            };
            let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
            for seed in 20..23 {
                let (q, v, tau, inputs) = random_state(model, seed, 5.0);
                let mut staged =
                    System::with_loads(model, &aero, tau.clone(), inputs.clone()).unwrap();
                let mut full = System::with_loads(model, &aero, tau, inputs).unwrap();
                staged.evaluate_stage(&q, &v);
                full.evaluate(&q, &v);
                let what = format!("{kind:?} seed {seed}");
                assert!(bits(&staged.data.qdd, &full.data.qdd), "{what}");
                let untouched = quadsim_core::Data::new(model);
                for i in 0..model.bodies.len() {
                    let pose = staged.data.world_from_body[i];
                    match kind != AeroModelKind::None || model.stage_posed[i] {
                        true => assert_eq!(pose, full.data.world_from_body[i], "{what}: {i}"),
                        false => assert_eq!(pose, untouched.world_from_body[i], "{what}: {i}"),
                    }
                }
                staged.evaluate(&q, &v);
                for i in 0..model.bodies.len() {
                    // A stage leaves a laned body's pose in its parent in its lane alone.
                    assert_eq!(
                        staged.data.parent_from_body[i], full.data.parent_from_body[i],
                        "{what}: body {i}"
                    );
                    assert_eq!(staged.data.world_from_body[i], full.data.world_from_body[i]);
                    assert_eq!(staged.data.vel[i], full.data.vel[i], "{what}: body {i}");
                }
                assert!(bits(&staged.data.qdd, &full.data.qdd), "{what}");
            }
        }
    }
}

/// An integrator's ordinary stage is not kept for reuse, and drops a kept evaluation once it
/// evaluates another state; a kept stage (an FSAL method's last, at the state a run then
/// measures) and the measurement are kept. A stage still reuses a kept evaluation of its own
/// state, and every served evaluation gives a fresh one's q̈ to the bit.
#[test]
fn only_kept_evaluations_serve_a_later_evaluation_of_the_same_state() {
    let vehicle = VehicleParams::paper();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let aero = Aerodynamics::new(&built.layout, &vehicle, &AeroParams::default()).unwrap();
    let (q, v, tau, inputs) = random_state(model, 7, 5.0);
    let (q2, v2, _, _) = random_state(model, 8, 5.0);
    let mut fresh = System::with_loads(model, &aero, tau.clone(), inputs.clone()).unwrap();
    fresh.evaluate(&q, &v);
    let mut system = System::with_loads(model, &aero, tau, inputs).unwrap();
    // A stage is not kept: the measurement of its state evaluates it afresh.
    system.evaluate_stage(&q, &v);
    assert!(!system.evaluate_loads(&q, &v));
    // The measurement is kept; a stage at its state reuses it, and stays kept.
    assert!(system.evaluate_loads(&q, &v));
    system.evaluate_stage(&q, &v);
    assert!(bits(&system.data.qdd, &fresh.data.qdd));
    assert!(system.evaluate_loads(&q, &v));
    // A stage at another state drops it.
    system.evaluate_stage(&q2, &v2);
    assert!(!system.evaluate_loads(&q, &v));
    // A kept stage serves the measurement of its state.
    system.evaluate_stage(&q2, &v2);
    system.evaluate_stage_kept(&q, &v);
    assert!(bits(&system.data.qdd, &fresh.data.qdd));
    assert!(system.evaluate_loads(&q, &v));
    system.evaluate(&q, &v);
    assert!(bits(&system.data.qdd, &fresh.data.qdd));
}
