//! Induced inflow (docs/physics.md §3) against momentum theory: the uniform model in hover and
//! climb, its induced power, and hover trim, the pitch calibration and the closed loop with it.

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    hover_speed, AeroModelKind, AeroOutput, AeroParams, Aerodynamics, InflowModel,
};
use quadsim_core::rotorcraft::trim::hover_trim;
use quadsim_core::rotorcraft::vehicle::{BladeStructure, VehicleParams};
use quadsim_core::scenario::{NoRecorder, Prepared, Scenario};

/// The paper's disc: tip radius R = e + l_b = 0.12 m.
const DISC_AREA: f64 = std::f64::consts::PI * 0.12 * 0.12;

fn uniform(model: AeroModelKind) -> AeroParams {
    AeroParams {
        model,
        inflow: InflowModel::Uniform,
        ..AeroParams::default()
    }
}

/// Trims `vehicle` with `params`, then evaluates it there with the structure moving at `climb`
/// m/s up; returns the loads' output and the trim's |Ω|.
fn evaluate(vehicle: &VehicleParams, params: &AeroParams, climb: f64) -> (AeroOutput, f64) {
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, vehicle, params).unwrap();
    let aero = Aerodynamics::new(&built.layout, vehicle, params).unwrap();
    let model = &built.model;
    let mut system =
        System::with_loads(model, &aero, DVector::zeros(model.nv), trim.motor_torques).unwrap();
    let mut v = trim.v.clone();
    // The free joint's linear velocity is in body axes; the structure is level at the trim.
    v[built.layout.structure.idx_v + 5] = climb;
    system.evaluate(&trim.q, &v);
    (system.loads_out.clone(), trim.rotor_speed)
}

#[test]
fn uniform_inflow_in_hover_is_momentum_theory_and_its_power_is_t_vi() {
    let rho = AeroParams::default().air_density;
    for (model, vehicle) in [
        (AeroModelKind::Simple, VehicleParams::paper_rigid()),
        (AeroModelKind::Complete, VehicleParams::paper_rigid()),
        (AeroModelKind::ElasticComplete, VehicleParams::paper()),
    ] {
        let (out, omega) = evaluate(&vehicle, &uniform(model), 0.0);
        for r in 0..4 {
            let (t, vi) = (out.rotor_thrust[r], out.rotor_inflow[r]);
            let momentum = (t / (2.0 * rho * DISC_AREA)).sqrt();
            eprintln!("{model:?} rotor {r}: T = {t:.5} N, v_i = {vi:.6} m/s, momentum {momentum:.6}, |Omega| = {omega:.3}");
            assert!(
                (vi - momentum).abs() <= 1e-6 * momentum,
                "{model:?}: v_i {vi} vs {momentum}"
            );
            // Ω × (the lift's moment about the axis) = −T v_i: the induced power. Exact for
            // uniform inflow in still air, where each section's lift tilts by v_i / V.
            let omega_r = omega * vehicle.spin_sign(r);
            let p_induced = -omega_r * out.rotor_lift_moment[r];
            assert!(
                (p_induced - t * vi).abs() <= 1e-6 * t * vi,
                "{model:?}: induced power {p_induced} W vs T v_i = {} W",
                t * vi
            );
        }
    }
}

#[test]
fn uniform_inflow_in_axial_climb_follows_the_momentum_climb_solution() {
    let rho = AeroParams::default().air_density;
    let vehicle = VehicleParams::paper_rigid();
    let (hover, _) = evaluate(&vehicle, &uniform(AeroModelKind::Complete), 0.0);
    for climb in [0.5, 2.0, 5.0] {
        let (out, _) = evaluate(&vehicle, &uniform(AeroModelKind::Complete), climb);
        let (t, vi) = (out.rotor_thrust[0], out.rotor_inflow[0]);
        // v_i = −V_c/2 + √((V_c/2)² + T/(2ρA)) at the thrust the blades give there.
        let exact = -climb / 2.0 + ((climb / 2.0).powi(2) + t / (2.0 * rho * DISC_AREA)).sqrt();
        eprintln!("climb {climb} m/s: T = {t:.5} N, v_i = {vi:.6} m/s, momentum {exact:.6}");
        assert!(
            (vi - exact).abs() <= 1e-6 * exact,
            "climb {climb}: v_i {vi} vs {exact}"
        );
        // Climbing lowers the blades' incidence: less thrust and less inflow than in hover.
        assert!(t < hover.rotor_thrust[0] && vi < hover.rotor_inflow[0]);
    }
}

#[test]
fn hover_trim_with_inflow_needs_more_speed_and_the_pitch_calibration_restores_omega0() {
    let vehicle = VehicleParams::paper_rigid();
    let params = uniform(AeroModelKind::Complete);
    let built = vehicle.build().unwrap();
    let omega0 = hover_speed(&params, &vehicle);
    let trim = hover_trim(&built, &vehicle, &params).unwrap();
    eprintln!(
        "Omega0 without inflow {omega0:.3} rad/s, with uniform inflow {:.3}",
        trim.rotor_speed
    );
    assert!(
        trim.rotor_speed > 1.3 * omega0,
        "inflow lowers α, so hover needs more speed"
    );
    assert!(trim.max_residual < 1e-8);

    let mut s = Scenario::paper();
    s.vehicle.blade_structure = BladeStructure::Rigid;
    s.aero = params;
    s.aero.calibrate = quadsim_core::rotorcraft::aero::Calibration::PitchForOmega0;
    let p = Prepared::new(&s).unwrap();
    let pitch = p.scenario.vehicle.blade_pitch;
    let built = p.scenario.vehicle.build().unwrap();
    let trim = hover_trim(&built, &p.scenario.vehicle, &p.scenario.aero).unwrap();
    eprintln!(
        "calibrated pitch {:.4} deg: hover at {:.6} rad/s",
        pitch.to_degrees(),
        trim.rotor_speed
    );
    assert!((trim.rotor_speed - omega0).abs() < 1e-6 * omega0);
    assert!(pitch > vehicle.blade_pitch);
}

#[test]
fn the_paper_1m_x_runs_with_uniform_inflow_in_every_aero_model() {
    for (model, elastic, calibrate) in [
        (AeroModelKind::Simple, false, false),
        (AeroModelKind::Complete, false, true),
        (AeroModelKind::ElasticComplete, true, true),
        (AeroModelKind::ElasticComplete, true, false),
    ] {
        let mut s = Scenario::paper();
        if !elastic {
            s.vehicle.blade_structure = BladeStructure::Rigid;
        }
        s.aero = uniform(model);
        if calibrate {
            s.aero.calibrate = quadsim_core::rotorcraft::aero::Calibration::PitchForOmega0;
        }
        let m = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
        eprintln!(
            "{model:?} calibrated {calibrate}: {:?}, RMS {:?} m, max |CM| {:?}",
            m.status, m.rms_error, m.max_torque
        );
        assert_eq!(
            m.status,
            quadsim_core::scenario::Status::Completed,
            "{model:?}"
        );
        assert!(m.rms_error[0] < 0.05);
        // The counter-drag holds the induced torque too, so height is kept (0.3 mm here; it was
        // 0.15 m when only the drag moment was fed forward).
        assert!(m.rms_error[2] < 0.005, "z RMS {}", m.rms_error[2]);
    }
}
