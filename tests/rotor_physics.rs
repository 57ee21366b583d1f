//! The rotor physics beyond the paper (docs/physics.md §3) against closed forms: uniform
//! inflow against momentum theory in hover and climb, its induced power, hover trim and the
//! pitch calibration with it; the Viterna-Corrigan post-stall polar; and the paper's 1 m X
//! closed loop with every combination.

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    hover_speed, AeroModelKind, AeroOutput, AeroParams, Aerodynamics, InflowModel, PostStall,
    Viterna,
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
fn the_paper_1m_x_runs_with_every_inflow_in_every_aero_model() {
    for inflow in [
        InflowModel::Uniform,
        InflowModel::Bemt,
        InflowModel::PittPeters,
    ] {
        for (model, elastic, calibrate, post_stall) in [
            (AeroModelKind::Simple, false, false, PostStall::Clip),
            (AeroModelKind::Complete, false, true, PostStall::Viterna),
            (AeroModelKind::ElasticComplete, true, true, PostStall::Clip),
            (
                AeroModelKind::ElasticComplete,
                true,
                false,
                PostStall::Viterna,
            ),
        ] {
            let mut s = Scenario::paper();
            if !elastic {
                s.vehicle.blade_structure = BladeStructure::Rigid;
            }
            s.aero = uniform(model);
            s.aero.inflow = inflow;
            s.aero.post_stall = post_stall;
            if calibrate {
                s.aero.calibrate = quadsim_core::rotorcraft::aero::Calibration::PitchForOmega0;
            }
            let m = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
            eprintln!(
                "{inflow:?} {model:?} calibrated {calibrate}: {:?}, RMS {:?} m, max |CM| {:?}",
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
}

/// The paper's polar: C_L0 = 0, C_Lα = 5.7, c_d = 0.03, k = 0.255, stall at 12°, and
/// C_D,max = 1.11 + 0.018 · 3.5 for its blade of aspect ratio 3.5.
const POLAR: (f64, f64, f64, f64) = (5.7, 0.03, 0.255, 0.2094395102393195);
const CD_MAX: f64 = 1.11 + 0.018 * 3.5;

#[test]
fn the_viterna_polar_is_continuous_around_the_circle_and_matches_its_closed_form() {
    let (cla, cd0, k, stall) = POLAR;
    for cl0 in [0.0, 0.25] {
        let polar = Viterna::new(cl0, cla, cd0, k, stall, CD_MAX);
        let f = |a: f64| polar.coefficients(a);
        // Continuity: over 0.001° steps no coefficient jumps by more than its largest slope
        // (|dC/dα| < 10 /rad here) allows.
        let n = 360_000;
        let step = std::f64::consts::TAU / n as f64;
        let mut prev = f(-std::f64::consts::PI);
        for i in 1..=n {
            let a = -std::f64::consts::PI + i as f64 * step;
            let now = f(a);
            assert!(
                (now.0 - prev.0).abs() < 10.0 * step,
                "C_L jumps at {:.4} deg (C_L0 {cl0})",
                a.to_degrees()
            );
            assert!(
                (now.1 - prev.1).abs() < 10.0 * step,
                "C_D jumps at {:.4} deg",
                a.to_degrees()
            );
            prev = now;
        }
        // Linear within stall, on both sides.
        for a in [-0.9 * stall, 0.0, 0.5 * stall, stall] {
            let cl = cl0 + cla * a;
            let (l, d) = f(a);
            assert!((l - cl).abs() < 1e-12 && (d - (cd0 + k * cl * cl)).abs() < 1e-12);
        }
        // The closed form between stall and 90°, written out again here.
        let (cls, cds) = (cl0 + cla * stall, cd0 + k * (cl0 + cla * stall).powi(2));
        let a2 = (cls - CD_MAX * stall.sin() * stall.cos()) * stall.sin() / stall.cos().powi(2);
        let b2 = (cds - CD_MAX * stall.sin().powi(2)) / stall.cos();
        for deg in [20.0f64, 45.0, 70.0, 90.0] {
            let a = deg.to_radians();
            let (l, d) = f(a);
            let cl = CD_MAX / 2.0 * (2.0 * a).sin() + a2 * a.cos().powi(2) / a.sin();
            let cd = CD_MAX * a.sin().powi(2) + b2 * a.cos();
            assert!(
                (l - cl).abs() < 1e-12 && (d - cd).abs() < 1e-12,
                "{deg} deg"
            );
        }
        // C_L vanishes and C_D peaks at 90°; drag rises past stall instead of being held.
        let (l90, d90) = f(std::f64::consts::FRAC_PI_2);
        assert!(l90.abs() < 1e-12 && (d90 - CD_MAX).abs() < 1e-12);
        assert!(f(0.5).1 > f(stall).1 && f(1.0).1 > f(0.5).1);
        // Reverse flow: the same at +180° and −180°; flow from the trailing edge has the
        // linear polar's slope again.
        let (lp, dp) = f(std::f64::consts::PI);
        let (lm, dm) = f(-std::f64::consts::PI + 1e-12);
        assert!((lp - lm).abs() < 1e-9 && (dp - dm).abs() < 1e-9);
        assert!((lp + cl0).abs() < 1e-12);
    }
}

/// The linear model at hover with uniform inflow (and the pitch calibration): the
/// finite-difference error stays small and the heave motion is damped, less than without
/// inflow, since climbing lowers the induced velocity and gives back part of the incidence
/// (the classic momentum-theory reduction of heave damping).
#[test]
fn hover_linear_models_with_inflow_and_the_heave_damping() {
    use quadsim_core::scenario::linear::{linearize_scenario, OperatingPoint};
    let heave = |inflow: InflowModel, calibrate: bool| {
        let mut s = Scenario::paper();
        s.vehicle.blade_structure = BladeStructure::Rigid;
        s.aero.inflow = inflow;
        if calibrate {
            s.aero.calibrate = quadsim_core::rotorcraft::aero::Calibration::PitchForOmega0;
        }
        let lin = linearize_scenario(&s, OperatingPoint::Hover)
            .unwrap()
            .linear;
        assert!(
            lin.error_estimate < 1e-6,
            "error estimate {}",
            lin.error_estimate
        );
        let i = lin
            .state_names
            .iter()
            .position(|n| n.ends_with("vz") || n.ends_with("v_z") || n == "str.vz")
            .unwrap_or_else(|| panic!("no vertical velocity in {:?}", lin.state_names));
        lin.a[(i, i)]
    };
    let (none, uniform, calibrated, bemt) = (
        heave(InflowModel::None, false),
        heave(InflowModel::Uniform, false),
        heave(InflowModel::Uniform, true),
        heave(InflowModel::Bemt, true),
    );
    eprintln!("heave damping Z_w: no inflow {none:.4} /s, uniform {uniform:.4} /s, uniform calibrated {calibrated:.4} /s, BEMT calibrated {bemt:.4} /s");
    assert!(none < 0.0 && uniform < 0.0 && calibrated < 0.0 && bemt < 0.0);
    assert!(uniform > none, "inflow reduces the heave damping");
}

#[test]
fn the_dc_motor_follows_its_torque_speed_line_and_its_limits() {
    use quadsim_core::rotorcraft::motor::DcMotor;
    let m = DcMotor::paper_example();
    let (kt, r, vs, imax, cf) = (
        m.torque_constant,
        m.resistance,
        m.supply_voltage,
        m.current_limit,
        m.friction,
    );
    // Full command: the current limit at low speed, then the back-EMF line τ = K_t (V_s − K_t ω)/R − c_f.
    let corner = (vs - imax * r) / kt;
    for omega in [
        1.0,
        100.0,
        0.5 * corner,
        0.99 * corner,
        1.01 * corner,
        420.0,
        500.0,
        0.999 * vs / kt,
    ] {
        let s = m.limit(1.0, omega);
        let line = kt * (vs - kt * omega) / r - cf;
        let expected = line.min(kt * imax - cf);
        assert!(
            (s.torque - expected).abs() < 1e-12,
            "ω {omega}: {} vs {expected}",
            s.torque
        );
        assert_eq!(s.at_current_limit, omega < corner, "ω {omega}");
        assert_eq!(s.at_voltage_limit, omega > corner, "ω {omega}");
    }
    // A command inside the limits passes unchanged, with current (τ + c_f)/K_t.
    let s = m.limit(0.0561, 420.0);
    assert!((s.torque - 0.0561).abs() < 1e-15 && (s.current - (0.0561 + cf) / kt).abs() < 1e-12);
    assert!(!s.at_current_limit && !s.at_voltage_limit);
    // The paper's hover: 2.9 A at 9.3 V, a 20 % voltage margin.
    let volts = s.current * r + kt * 420.0;
    assert!(
        (volts - 9.27).abs() < 0.01 && (s.current - 2.905).abs() < 0.001,
        "{volts} V, {} A",
        s.current
    );
}

#[test]
fn a_command_step_through_the_esc_shows_its_time_constant() {
    use quadsim_core::rotorcraft::motor::{DcMotor, Motors};
    let m = DcMotor::paper_example();
    let dt = 1e-3;
    let mut motors = Motors::new(m, dt, &[0.0]);
    let mut at_tau = f64::NAN;
    for k in 1..=100 {
        let mut t = [0.05];
        motors.apply(&mut t, &[100.0], &[1.0], dt);
        // First order, exact for a held command: τ_k = 0.05 (1 − e^{−k Δt/τ_esc}) less friction.
        let expected = 0.05 * (1.0 - (-(k as f64) * dt / m.esc_time_constant).exp());
        assert!((t[0] - expected).abs() < 1e-15, "step {k}");
        if k == 20 {
            at_tau = t[0];
        }
    }
    // At t = τ_esc = 20 ms it has covered 1 − 1/e = 63.2 % of the step.
    assert!((at_tau / 0.05 - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
}

#[test]
fn the_paper_1m_x_flies_on_the_example_dc_motor_and_a_weak_motor_is_refused() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text =
        std::fs::read_to_string(root.join("scenarios/rotor_physics/fig13_dc_motor.toml")).unwrap();
    let s = quadsim_io::scenario_file::parse(&text, "fig13_dc_motor.toml").unwrap();
    let motor = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
    let mut ideal_s = s.clone();
    ideal_s.vehicle.motor = quadsim_core::rotorcraft::motor::MotorModel::Ideal;
    let ideal = Prepared::new(&ideal_s)
        .unwrap()
        .run(&mut NoRecorder, &mut |_| {});
    let mm = motor.motor.clone().expect("motor metrics");
    eprintln!("DC motor: RMS {:?} m (ideal {:?}), max current {:?} A, at current limit {:?} s, at voltage limit {:?} s", motor.rms_error, ideal.rms_error, mm.max_current, mm.current_limit_time, mm.voltage_limit_time);
    assert_eq!(motor.status, quadsim_core::scenario::Status::Completed);
    assert!(ideal.motor.is_none());
    // The ESC lag costs a little tracking, not the manoeuvre.
    assert!(motor.rms_error[0] < 1.5 * ideal.rms_error[0]);
    for i in 0..4 {
        assert!(mm.max_current[i] > 2.5 && mm.max_current[i] < 10.0);
        assert_eq!(mm.current_limit_time[i], 0.0);
    }
    let mut weak = s;
    if let quadsim_core::rotorcraft::motor::MotorModel::Dc(m) = &mut weak.vehicle.motor {
        m.supply_voltage = 8.0;
    }
    let e = Prepared::new(&weak).err().expect("refused").to_string();
    assert!(
        e.contains("vehicle.motor") && e.contains("to hover") && e.contains("voltage"),
        "{e}"
    );
}

#[test]
fn ground_effect_thrust_ratio_matches_cheeseman_bennett() {
    use quadsim_core::rotorcraft::aero::{ground_effect_factor, GroundPlane};
    let vehicle = VehicleParams::paper_rigid();
    let free = AeroParams {
        model: AeroModelKind::Simple,
        ..AeroParams::default()
    };
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, &vehicle, &free).unwrap();
    let thrust = |params: &AeroParams, height: f64| {
        let aero = Aerodynamics::new(&built.layout, &vehicle, params).unwrap();
        let model = &built.model;
        let mut system = System::with_loads(
            model,
            &aero,
            DVector::zeros(model.nv),
            trim.motor_torques.clone(),
        )
        .unwrap();
        let mut q = trim.q.clone();
        q[built.layout.structure.idx_q + 2] = height;
        system.evaluate(&q, &trim.v);
        let hub = system.data.world_from_body[built.layout.rotors[0].body]
            .pos
            .z;
        (system.loads_out.rotor_thrust[0], hub)
    };
    for z_over_r in [1.0, 2.0, 4.0] {
        let ground = AeroParams {
            ground: Some(GroundPlane { height: 0.0 }),
            ..free.clone()
        };
        // Put the hub at z = (z/R) R above the ground (the hub may sit off the structure's origin).
        let (_, hub0) = thrust(&free, 0.0);
        let h = z_over_r * 0.12 - hub0;
        let (t_ige, hub) = thrust(&ground, h);
        let (t_oge, _) = thrust(&free, h);
        let exact = 1.0 / (1.0 - 1.0 / (16.0 * z_over_r * z_over_r));
        eprintln!(
            "z/R = {:.3}: T/T_inf = {:.6}, closed form {exact:.6}",
            hub / 0.12,
            t_ige / t_oge
        );
        assert!((t_ige / t_oge - exact).abs() < 1e-12);
        assert!((ground_effect_factor(z_over_r * 0.12, 0.12) - exact).abs() < 1e-15);
    }
    // Held below z/R = 0.5.
    assert_eq!(ground_effect_factor(0.01, 0.12), 4.0 / 3.0);
}

#[test]
fn the_takeoff_and_land_scenario_trims_in_ground_effect_and_flies() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenarios/rotor_physics/takeoff_and_land.toml"))
        .unwrap();
    let s = quadsim_io::scenario_file::parse(&text, "takeoff_and_land.toml").unwrap();
    let p = Prepared::new(&s).unwrap();
    let mut free = s.clone();
    free.aero.ground = None;
    let omega_free = Prepared::new(&free).unwrap().hover_speed();
    // In ground effect the start hover needs less speed: T ∝ Ω², so by √(factor) at z/R = 0.83.
    let sim = p.simulation();
    let omega_ige = sim.measurement().rotor_speed[0].abs();
    let factor = quadsim_core::rotorcraft::aero::ground_effect_factor(0.1, 0.12);
    eprintln!("start hover {omega_ige:.3} rad/s in ground effect, {omega_free:.3} free; factor {factor:.4}");
    assert!((omega_ige * factor.sqrt() - omega_free).abs() < 1e-6 * omega_free);
    let m = p.run(&mut NoRecorder, &mut |_| {});
    eprintln!(
        "{:?}, RMS {:?} m, final {:?} m",
        m.status, m.rms_error, m.final_error
    );
    assert_eq!(m.status, quadsim_core::scenario::Status::Completed);
    assert!(m.rms_error[2] < 0.05 && m.final_error[2].abs() < 0.01);
}
