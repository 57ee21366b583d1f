//! ABA against CRBA + RNEA: two independent solutions of H(q) q̈ + C(q, q̇) = τ + Jᵀ f_ext.

use nalgebra::{DMatrix, DVector};
use quadsim_core::multibody::dynamics::{body_acceleration, crba, forward_dynamics, rnea};
use quadsim_core::multibody::model::lanes::Backward;
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::{Data, Model};
use quadsim_suite::random_state;

/// Relative agreement asked of the two algorithms. Both are backward stable; with H's condition
/// number for these trees (~1e6, blade segments of 1e-7 kg m² against a 0.9 kg body) the
/// expected disagreement is ~1e-16 × 1e6 = 1e-10 at worst.
const TOL: f64 = 1e-10;

fn check_tree(model: &Model, seeds: std::ops::Range<u64>, speed: f64) {
    let mut data = Data::new(model);
    for seed in seeds {
        let (q, v, tau, inputs) = random_state(model, seed, speed);
        forward_dynamics(model, &mut data, &q, &v, &tau, &inputs);
        let qdd_aba = data.qdd.clone();
        let acc_aba: Vec<_> = (0..model.bodies.len())
            .map(|i| body_acceleration(model, &data, i))
            .collect();
        // Total generalised force (caller's plus springs) and external wrenches stay in `data`.
        let tau_total = data.tau.clone();
        crba(model, &mut data);
        rnea(model, &mut data, &DVector::zeros(model.nv));
        let bias = data.rnea_tau.clone();
        let h = data.mass_matrix.clone();
        assert!(
            (&h - h.transpose()).norm() < 1e-15 * h.norm(),
            "H symmetric"
        );
        let chol = h.clone().cholesky().expect("H positive definite");
        let qdd_crba = chol.solve(&(&tau_total - &bias));
        let err = (&qdd_aba - &qdd_crba).norm() / qdd_crba.norm().max(1e-300);
        assert!(err < TOL, "seed {seed}: ABA vs CRBA relative error {err:e}");
        // RNEA with ABA's accelerations returns the applied forces, and the same body
        // accelerations.
        rnea(model, &mut data, &qdd_aba);
        let res = (&data.rnea_tau - &tau_total).norm() / tau_total.norm().max(bias.norm());
        assert!(res < TOL, "seed {seed}: RNEA(ABA) residual {res:e}");
        for (a, b) in acc_aba.iter().zip(&data.acc) {
            let d = (a.to_vector() - b.to_vector()).norm();
            assert!(
                d <= TOL * a.to_vector().norm().max(1.0),
                "body accelerations differ by {d:e}"
            );
        }
    }
}

#[test]
fn aba_matches_crba_rnea_on_the_rigid_paper_quadrotor() {
    let model = VehicleParams::paper_rigid().build().unwrap().model;
    assert_eq!(model.nv, 10);
    check_tree(&model, 0..20, 5.0);
}

#[test]
fn aba_matches_crba_rnea_on_the_elastic_paper_quadrotor() {
    let model = VehicleParams::paper().build().unwrap().model;
    assert_eq!(model.nv, 26);
    check_tree(&model, 100..120, 5.0);
}

#[test]
fn aba_matches_crba_rnea_at_flight_speeds() {
    // Rotor spin ~ ±500 rad/s and fast flapping: the velocity-product terms dominate.
    let model = VehicleParams::paper().build().unwrap().model;
    check_tree(&model, 200..210, 500.0);
}

#[test]
fn aba_at_the_same_state_under_new_forces_equals_a_full_aba_to_the_bit() {
    use quadsim_core::multibody::dynamics::aba_at_same_state;
    let model = VehicleParams::paper().build().unwrap().model;
    let (mut reused, mut fresh) = (Data::new(&model), Data::new(&model));
    for seed in 200..210 {
        let (q, v, tau, inputs) = random_state(&model, seed, 5.0);
        forward_dynamics(&model, &mut reused, &q, &v, &tau, &inputs);
        // Other joint torques and force-element inputs at the same state, as a controller's
        // new command at the same instant.
        let (_, _, tau2, inputs2) = random_state(&model, seed + 1000, 5.0);
        quadsim_core::multibody::forces::apply_force_elements(
            &model,
            &mut reused,
            &q,
            &v,
            &tau2,
            &inputs2,
        );
        aba_at_same_state(&model, &mut reused);
        forward_dynamics(&model, &mut fresh, &q, &v, &tau2, &inputs2);
        assert_ne!(tau, tau2);
        for (a, b) in reused.qdd.iter().zip(fresh.qdd.iter()) {
            assert_eq!(a.to_bits(), b.to_bits(), "seed {seed}: {a} vs {b}");
        }
        for i in 0..model.bodies.len() {
            assert_eq!(
                body_acceleration(&model, &reused, i),
                body_acceleration(&model, &fresh, i),
                "seed {seed}: body accelerations"
            );
        }
    }
}

#[test]
fn articulated_solve_with_armature_matches_a_dense_solve_of_h_plus_a() {
    use quadsim_core::multibody::dynamics::{
        factor_articulated, forward_kinematics, solve_articulated,
    };
    // The elastic paper quadrotor (a free root, revolute rotors and flap chains) and the rigid
    // one; an armature on every kind of coordinate, the free joint's included, and none.
    for model in [
        VehicleParams::paper().build().unwrap().model,
        VehicleParams::paper_rigid().build().unwrap().model,
    ] {
        let mut data = Data::new(&model);
        for seed in 300..310 {
            let (q, v, _, _) = random_state(&model, seed, 5.0);
            let (_, _, b, _) = random_state(&model, seed + 1000, 5.0);
            let (_, _, a, _) = random_state(&model, seed + 2000, 5.0);
            // Armatures of the stiff hinges' size against H's entries (1e-7 to 1 kg m²).
            let armature = if seed % 3 == 0 {
                DVector::zeros(model.nv)
            } else {
                a.map(|x| 1e-6 * x.abs())
            };
            forward_kinematics(&model, &mut data, &q, &v);
            crba(&model, &mut data);
            let h = &data.mass_matrix + DMatrix::from_diagonal(&armature);
            let dense = h
                .clone()
                .cholesky()
                .expect("H + A positive definite")
                .solve(&b);
            assert!(factor_articulated(&model, &mut data, &armature));
            let mut x = b.clone();
            solve_articulated(&model, &mut data, &mut x);
            // Both backward stable: within H's condition number (~1e6) times the rounding.
            let err = (&x - &dense).norm() / dense.norm();
            assert!(
                err < TOL,
                "seed {seed}: articulated vs dense relative error {err:e}"
            );
            // Backward stability, the bound that does not depend on the conditioning: the
            // residual within a few hundred ε (2.2e-16) of ‖H‖ ‖x‖ (sums of 26 terms, 21 bodies).
            let res = (&h * &x - &b).norm() / (h.norm() * x.norm());
            assert!(res < 1e-13, "seed {seed}: residual {res:e}");
        }
    }
}

#[test]
fn factors_from_an_evaluations_poses_are_the_factors_from_the_kinematics_to_the_bit() {
    use quadsim_core::multibody::dynamics::{
        aba, factor_articulated, factor_articulated_placed, forward_kinematics, solve_articulated,
    };
    let model = VehicleParams::paper().build().unwrap().model;
    let (mut evaluated, mut own, mut placed) =
        (Data::new(&model), Data::new(&model), Data::new(&model));
    for seed in 400..405 {
        let (q, v, tau, _) = random_state(&model, seed, 5.0);
        let (_, _, b, _) = random_state(&model, seed + 1000, 5.0);
        let armature = b.map(|x| 1e-6 * x.abs());
        // An evaluation at (q, v): kinematics, then ABA (which places the bodies).
        forward_kinematics(&model, &mut evaluated, &q, &v);
        evaluated.tau.copy_from(&tau);
        aba(&model, &mut evaluated);
        forward_kinematics(&model, &mut own, &q, &v);
        assert!(factor_articulated(&model, &mut own, &armature));
        assert!(factor_articulated_placed(
            &model,
            &mut placed,
            &evaluated,
            &armature
        ));
        let (mut x, mut y) = (b.clone(), b.clone());
        solve_articulated(&model, &mut own, &mut x);
        solve_articulated(&model, &mut placed, &mut y);
        assert_eq!(x, y, "seed {seed}");
    }
}

#[test]
fn velocities_at_made_poses_are_the_kinematics_to_the_bit() {
    use quadsim_core::multibody::dynamics::{aba, forward_kinematics, forward_velocities};
    let model = VehicleParams::paper().build().unwrap().model;
    let (mut posed, mut full, mut reused) =
        (Data::new(&model), Data::new(&model), Data::new(&model));
    for seed in 500..505 {
        let (q, v, tau, _) = random_state(&model, seed, 5.0);
        let (_, other_v, _, _) = random_state(&model, seed + 1000, 5.0);
        // Poses made at (q, v); velocities wanted at (q, other_v), as the counter-drag does.
        forward_kinematics(&model, &mut posed, &q, &v);
        forward_kinematics(&model, &mut full, &q, &other_v);
        forward_velocities(&model, &mut reused, &posed, &other_v);
        for i in 0..model.bodies.len() {
            assert_eq!(reused.vel[i], full.vel[i], "seed {seed}: body {i} velocity");
            assert_eq!(reused.world_from_body[i], full.world_from_body[i]);
            assert_eq!(reused.parent_from_body[i], full.parent_from_body[i]);
        }
        // And what the rest of the kinematics feeds (the joint rates too): the same dynamics.
        for d in [&mut reused, &mut full] {
            d.tau.copy_from(&tau);
            aba(&model, d);
        }
        assert_eq!(reused.qdd, full.qdd, "seed {seed}");
    }
}

#[test]
fn articulated_factor_refuses_a_matrix_that_is_not_positive_definite() {
    use quadsim_core::multibody::dynamics::{factor_articulated, forward_kinematics};
    let model = VehicleParams::paper().build().unwrap().model;
    let mut data = Data::new(&model);
    let (q, v, _, _) = random_state(&model, 7, 1.0);
    forward_kinematics(&model, &mut data, &q, &v);
    let mut armature = DVector::zeros(model.nv);
    assert!(factor_articulated(&model, &mut data, &armature));
    // A negative armature larger than a flap hinge's own inertia, then a NaN.
    let hinge = model.nv - 1;
    armature[hinge] = -1.0;
    assert!(!factor_articulated(&model, &mut data, &armature));
    armature[hinge] = f64::NAN;
    assert!(!factor_articulated(&model, &mut data, &armature));
}

/// The models of the lane tests: the paper's elastic quadrotor (five groups of four), the rigid
/// one (one group: the rotors), and an elastic hexacopter with 3-segment hinged blades (four
/// rotors in lanes, two on the scalar path, both children of the structure).
fn lane_models() -> Vec<(&'static str, Model)> {
    let hexacopter = VehicleParams {
        rotor_count: 6,
        ..VehicleParams::paper()
    };
    vec![
        ("elastic", VehicleParams::paper().build().unwrap().model),
        ("rigid", VehicleParams::paper_rigid().build().unwrap().model),
        ("hexacopter", hexacopter.build().unwrap().model),
    ]
}

/// The same model with every body on the scalar path.
fn scalar_twin(model: &Model) -> Model {
    let mut scalar = model.clone();
    scalar.lanes = quadsim_core::multibody::model::Lanes::none(model.bodies.len());
    scalar
}

/// Bit equality of two vectors, the sign of a zero included.
fn assert_same_bits(a: &DVector<f64>, b: &DVector<f64>, what: &str) {
    for (i, (x, y)) in a.iter().zip(b.iter()).enumerate() {
        assert_eq!(
            x.to_bits(),
            y.to_bits(),
            "{what}: entry {i}: {x:e} against {y:e}"
        );
    }
}

#[test]
fn the_lane_layout_takes_identical_sibling_subtrees_four_at_a_time() {
    for (name, model) in lane_models() {
        let lanes = &model.lanes;
        let rotors: Vec<usize> = (0..model.bodies.len())
            .filter(|&i| model.bodies[i].parent == Some(0))
            .collect();
        let per_rotor = (model.bodies.len() - 1) / rotors.len();
        // The first four rotors' subtrees, in lanes, j-th body by j-th body; the rest scalar.
        assert_eq!(lanes.groups.len(), per_rotor, "{name}");
        for (j, g) in lanes.groups.iter().enumerate() {
            assert_eq!(
                g.bodies,
                std::array::from_fn(|l| rotors[l] + j),
                "{name}: group {j}"
            );
        }
        for (i, lane) in lanes.lane_of.iter().enumerate() {
            let laned = i >= rotors[0] && i < rotors[0] + 4 * per_rotor;
            assert_eq!(lane.is_some(), laned, "{name}: body {i}");
        }
        // The scalar path's sweeps: its bodies in order, and leaves to root every scalar body
        // and each laned rotor handing over to the structure, in reverse body order.
        let scalar: Vec<usize> = (0..model.bodies.len())
            .filter(|&i| lanes.lane_of[i].is_none())
            .collect();
        assert_eq!(lanes.scalar, scalar, "{name}");
        let backward: Vec<Backward> = (0..model.bodies.len())
            .rev()
            .filter_map(|i| match lanes.lane_of[i] {
                None => Some(Backward::Body(i)),
                Some((group, lane)) if rotors.contains(&i) => Some(Backward::Hand {
                    group,
                    lane,
                    parent: 0,
                }),
                Some(_) => None,
            })
            .collect();
        assert_eq!(lanes.backward, backward, "{name}");
    }
}

#[test]
fn the_lanes_give_the_scalar_paths_bits() {
    use quadsim_core::multibody::dynamics::{
        aba, aba_at_same_state, factor_articulated, factor_articulated_placed, forward_kinematics,
        solve_articulated,
    };
    // Lanes and scalar path take the same operations in the same order (crate::math::lanes):
    // every result equal to the bit, on the three trees, at random states and forces.
    for (name, model) in lane_models() {
        let scalar = scalar_twin(&model);
        let (mut dl, mut ds) = (Data::new(&model), Data::new(&scalar));
        for seed in 600..606 {
            let what = format!("{name}, seed {seed}");
            let (q, v, tau, inputs) = random_state(&model, seed, 5.0);
            forward_dynamics(&model, &mut dl, &q, &v, &tau, &inputs);
            forward_dynamics(&scalar, &mut ds, &q, &v, &tau, &inputs);
            assert_same_bits(&dl.qdd, &ds.qdd, &format!("{what}: q̈"));
            for i in 0..model.bodies.len() {
                // The kinematics, made in lanes for the laned bodies.
                assert_eq!(
                    dl.parent_from_body[i], ds.parent_from_body[i],
                    "{what}: body {i}"
                );
                assert_eq!(
                    dl.world_from_body[i], ds.world_from_body[i],
                    "{what}: body {i}"
                );
                assert_eq!(dl.vel[i], ds.vel[i], "{what}: body {i} velocity");
                let (al, as_) = (
                    body_acceleration(&model, &dl, i),
                    body_acceleration(&scalar, &ds, i),
                );
                assert_eq!(al, as_, "{what}: body {i} acceleration");
            }
            // New forces at the same state.
            let (_, _, tau2, _) = random_state(&model, seed + 1000, 5.0);
            dl.tau.copy_from(&tau2);
            ds.tau.copy_from(&tau2);
            aba_at_same_state(&model, &mut dl);
            aba_at_same_state(&scalar, &mut ds);
            assert_same_bits(&dl.qdd, &ds.qdd, &format!("{what}: q̈ at the same state"));
            // The factors of H + A, from the kinematics and from an evaluation's poses.
            let (_, _, a, _) = random_state(&model, seed + 2000, 5.0);
            let armature = a.map(|x| 1e-6 * x.abs());
            let (_, _, b, _) = random_state(&model, seed + 3000, 5.0);
            let (mut fl, mut fs) = (Data::new(&model), Data::new(&scalar));
            forward_kinematics(&model, &mut fl, &q, &v);
            forward_kinematics(&scalar, &mut fs, &q, &v);
            assert!(factor_articulated(&model, &mut fl, &armature));
            assert!(factor_articulated(&scalar, &mut fs, &armature));
            let (mut xl, mut xs) = (b.clone(), b.clone());
            solve_articulated(&model, &mut fl, &mut xl);
            solve_articulated(&scalar, &mut fs, &mut xs);
            assert_same_bits(&xl, &xs, &format!("{what}: solve"));
            forward_kinematics(&model, &mut dl, &q, &v);
            dl.tau.copy_from(&tau);
            aba(&model, &mut dl);
            assert!(factor_articulated_placed(&model, &mut fl, &dl, &armature));
            let mut xp = b.clone();
            solve_articulated(&model, &mut fl, &mut xp);
            assert_same_bits(&xp, &xs, &format!("{what}: solve from placed poses"));
        }
    }
}

#[test]
fn a_lane_pivot_that_is_not_positive_is_refused() {
    use quadsim_core::multibody::dynamics::{factor_articulated, forward_kinematics};
    // A negative armature on one laned flap hinge (the last rotor's) makes its pivot negative:
    // the factorisation says so, as on the scalar path.
    let model = VehicleParams::paper().build().unwrap().model;
    let hinge = model.lanes.groups[4].bodies[3];
    assert!(model.lanes.lane_of[hinge].is_some());
    let mut data = Data::new(&model);
    let (q, v, _, _) = random_state(&model, 700, 5.0);
    forward_kinematics(&model, &mut data, &q, &v);
    let mut armature = DVector::zeros(model.nv);
    armature[model.bodies[hinge].idx_v] = -1.0;
    assert!(!factor_articulated(&model, &mut data, &armature));
    armature[model.bodies[hinge].idx_v] = 0.0;
    assert!(factor_articulated(&model, &mut data, &armature));
}
