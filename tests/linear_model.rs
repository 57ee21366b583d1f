//! Linearisation about hover and rest: agreement with the nonlinear model and the blade modes.

use nalgebra::{DVector, Quaternion, UnitQuaternion};
use quadsim_core::analysis::linearize::{linearize, modes, LinearModel};
use quadsim_core::integrate::IntegratorConfig;
use quadsim_core::multibody::model::{JointType, Model};
use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{AeroModelKind, AeroParams, Aerodynamics};
use quadsim_core::rotorcraft::blade::flap_modes;
use quadsim_core::rotorcraft::observation::VehicleObservation;
use quadsim_core::rotorcraft::trim::hover_trim;
use quadsim_core::rotorcraft::vehicle::VehicleParams;

/// Tangent-space difference `x − x_ref` in the linear model's coordinates.
fn state_difference(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    q_ref: &DVector<f64>,
    v_ref: &DVector<f64>,
) -> DVector<f64> {
    let nv = model.nv;
    let mut d = DVector::zeros(2 * nv);
    for b in &model.bodies {
        match b.joint {
            JointType::Revolute { .. } => d[b.idx_v] = q[b.idx_q] - q_ref[b.idx_q],
            JointType::Free => {
                let quat = |x: &DVector<f64>| {
                    UnitQuaternion::from_quaternion(Quaternion::new(
                        x[b.idx_q + 3],
                        x[b.idx_q + 4],
                        x[b.idx_q + 5],
                        x[b.idx_q + 6],
                    ))
                };
                let rot = (quat(q_ref).inverse() * quat(q)).scaled_axis();
                for k in 0..3 {
                    d[b.idx_v + k] = rot[k];
                    d[b.idx_v + 3 + k] = q[b.idx_q + k] - q_ref[b.idx_q + k];
                }
            }
        }
    }
    d.rows_mut(nv, nv).copy_from(&(v - v_ref));
    d
}

/// Largest deviation between the nonlinear and the linear response to an input step `du`
/// over `t_end`, both with RK4 at `dt`.
fn step_response_error(
    model: &Model,
    aero: &Aerodynamics,
    lin: &LinearModel,
    du: &[f64],
    t_end: f64,
) -> (f64, f64) {
    let dt = 1e-4;
    let n = (t_end / dt).round() as usize;
    let run = |inputs: Vec<f64>| {
        let mut system = System::with_loads(model, aero, DVector::zeros(model.nv), inputs).unwrap();
        let mut stepper =
            quadsim_core::integrate::Integrator::new(model, IntegratorConfig::Rk4 { dt });
        let (mut q, mut v) = (lin.q0.clone(), lin.v0.clone());
        let mut out = vec![(q.clone(), v.clone())];
        for k in 0..n {
            stepper
                .advance_to(
                    model,
                    &mut system,
                    k as f64 * dt,
                    &mut q,
                    &mut v,
                    (k + 1) as f64 * dt,
                )
                .unwrap();
            out.push((q.clone(), v.clone()));
        }
        out
    };
    let reference = run(lin.u0.clone());
    let stepped = run(lin.u0.iter().zip(du).map(|(u, d)| u + d).collect());
    // The linear model by RK4 on ẋ = A x + B du.
    let bu = &lin.b * DVector::from_column_slice(du);
    let f = |x: &DVector<f64>| &lin.a * x + &bu;
    let mut x = DVector::zeros(lin.a.nrows());
    let (mut worst, mut size): (f64, f64) = (0.0, 0.0);
    for k in 0..=n {
        let (q, v) = &stepped[k];
        let (qr, vr) = &reference[k];
        let dx = state_difference(model, q, v, qr, vr);
        worst = worst.max((&dx - &x).amax());
        size = size.max(dx.amax());
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (0.5 * dt)));
        let k3 = f(&(&x + &k2 * (0.5 * dt)));
        let k4 = f(&(&x + &k3 * dt));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    (worst, size)
}

#[test]
fn linear_step_response_matches_the_nonlinear_model_to_second_order() {
    // Three-bladed rotors have azimuth-independent inertia, so hover is time-invariant and the
    // linear model is exact to first order (see the linearize module docs).
    let vehicle = VehicleParams {
        blade_count: 3,
        rotor_mass: 0.04,
        rotor_spin_inertia: 8e-5,
        ..VehicleParams::paper_rigid()
    };
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let params = AeroParams {
        model: AeroModelKind::Simple,
        ..AeroParams::default()
    };
    let trim = hover_trim(&built, &vehicle, &params).unwrap();
    let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
    let mut system = System::with_loads(
        model,
        &aero,
        DVector::zeros(model.nv),
        trim.motor_torques.clone(),
    )
    .unwrap();
    let observation = VehicleObservation {
        model,
        layout: &built.layout,
    };
    let lin = linearize(
        &mut system,
        &observation,
        &trim.q,
        &trim.v,
        &DVector::zeros(0),
        &trim.motor_torques,
    );
    eprintln!(
        "finite-difference error estimate {:.2e}",
        lin.error_estimate
    );
    assert!(lin.error_estimate < 1e-6);
    // A pitch-and-heave step: rotor 3 harder, rotor 1 softer, all a little more collective.
    let direction = [0.3, 0.1, 1.0, 0.1];
    let mut errors = Vec::new();
    for eps in [4e-3, 2e-3, 1e-3] {
        let du: Vec<f64> = direction
            .iter()
            .enumerate()
            .map(|(i, d)| eps * d * vehicle.spin_sign(i))
            .collect();
        let (err, size) = step_response_error(model, &aero, &lin, &du, 0.05);
        eprintln!("step {eps:e} N m: response {size:.3e}, linear-model error {err:.3e}");
        assert!(err < 0.05 * size);
        errors.push(err);
    }
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        // Second order: the error quarters when the step halves (±15%).
        assert!((3.4..=4.6).contains(&ratio), "ratio {ratio}");
    }
}

/// Flap-labelled and zero-frequency modes of the vehicle at rest (no gravity, no air, no
/// hinge damping), and the clamped blade's frequencies.
fn modes_at_rest(
    vehicle: &VehicleParams,
) -> (
    Vec<quadsim_core::analysis::linearize::Mode>,
    usize,
    Vec<f64>,
) {
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let params = AeroParams {
        model: AeroModelKind::None,
        structure_drag: 0.0,
        ..AeroParams::default()
    };
    let aero = Aerodynamics::new(&built.layout, vehicle, &params).unwrap();
    let mut system =
        System::with_loads(model, &aero, DVector::zeros(model.nv), vec![0.0; 4]).unwrap();
    let observation = VehicleObservation {
        model,
        layout: &built.layout,
    };
    let lin = linearize(
        &mut system,
        &observation,
        &model.neutral_configuration(),
        &DVector::zeros(model.nv),
        &DVector::zeros(0),
        &[0.0; 4],
    );
    let all = modes(&lin, &built.layout).unwrap();
    // Zero eigenvalues of A come in Jordan pairs, which rounding splits into ±√ε ≈ 1e-5;
    // 1e-3 rad/s is far below any physical frequency here (the lowest flap mode is 233 rad/s).
    let rigid = lin
        .a
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.norm() < 1e-3)
        .count();
    let flap = all
        .into_iter()
        .filter(|m| m.label.starts_with("flap"))
        .collect();
    let clamped = flap_modes(vehicle, 0.0)
        .unwrap()
        .iter()
        .map(|m| m.frequency)
        .collect();
    (flap, rigid, clamped)
}

fn nearest(f: f64, set: &[f64]) -> f64 {
    set.iter()
        .map(|c| (f - c).abs() / c)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn eigenvalues_at_rest_match_the_clamped_blade_frequencies() {
    let base = VehicleParams {
        gravity: 0.0,
        hinge_damping: Some(0.0),
        ..VehicleParams::paper()
    };
    // With a structure a million times heavier the hubs are clamped, and the vehicle's flap
    // modes must be the clamped blade's, computed independently (blade model, prescribed hub).
    let heavy = VehicleParams {
        structure_mass: 1e6,
        structure_inertia: [1e6; 3],
        ..base.clone()
    };
    let (flap, rigid, clamped) = modes_at_rest(&heavy);
    assert_eq!(flap.len(), 16, "one mode per hinge");
    assert_eq!(
        rigid, 20,
        "a double zero for each free DOF: structure (6) and rotor spins (4)"
    );
    for m in &flap {
        assert!(
            nearest(m.natural_frequency, &clamped) < 1e-6,
            "{} at {} vs {clamped:?}",
            m.label,
            m.natural_frequency
        );
        assert!(m.damping_ratio.abs() < 1e-6);
    }
    // On the real 0.75 kg structure the hubs rock with the blades: flap modes that load the
    // structure move up, by a few percent at most.
    let (flap, _, clamped) = modes_at_rest(&base);
    let shifts: Vec<f64> = flap
        .iter()
        .map(|m| {
            m.natural_frequency / clamped[if m.natural_frequency > 800.0 { 1 } else { 0 }] - 1.0
        })
        .collect();
    eprintln!(
        "flap frequencies on the real structure (rad/s): {:?}",
        flap.iter()
            .map(|m| (m.label.clone(), m.natural_frequency))
            .collect::<Vec<_>>()
    );
    assert!(
        shifts.iter().all(|s| (-1e-9..0.05).contains(s)),
        "shifts {shifts:?}"
    );
}
