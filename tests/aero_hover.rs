//! Blade-element aerodynamics and hover trim against the closed forms of docs/physics.md §2 and the
//! forward-flight lift of (10).

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    hover_drag_moment, hover_speed, pressure_centre_radius, representative_radius, AeroModelKind,
    AeroParams, Aerodynamics,
};
use quadsim_core::rotorcraft::trim::hover_trim;
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::rotorcraft::Vehicle;
use quadsim_suite::spin_rotors;

fn aero(model: AeroModelKind) -> AeroParams {
    AeroParams {
        model,
        ..AeroParams::default()
    }
}

#[test]
fn closed_forms_match_physics_md() {
    let v = VehicleParams::paper();
    let a = AeroParams::default();
    let (e, r) = (0.05, 0.12);
    assert!((representative_radius(e, r) - 0.08737).abs() < 5e-6);
    assert!((pressure_centre_radius(e, r) - 0.09409).abs() < 5e-6);
    let omega0 = hover_speed(&a, &v);
    eprintln!(
        "Omega0 = {omega0:.4} rad/s, k = {:.5}",
        a.induced_drag_factor(&v)
    );
    assert!((omega0 - 420.0).abs() < 0.01 * 420.0, "Omega0 = {omega0}");
    assert!((a.induced_drag_factor(&v) - 0.255).abs() < 0.005 * 0.255);
    assert!((hover_drag_moment(&a, &v) - 0.0561).abs() < 1e-12);
    // Section VI: CDM_0 is 51% of CM_max = 0.11 N m.
    assert!((0.0561_f64 / 0.11 - 0.51).abs() < 0.005);
}

#[test]
fn simple_model_hover_trim_balances_weight_and_drag_exactly() {
    let vehicle = VehicleParams::paper_rigid();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let params = aero(AeroModelKind::Simple);
    let trim = hover_trim(&built, &vehicle, &params).unwrap();
    let omega0 = hover_speed(&params, &vehicle);
    assert!(
        (trim.rotor_speed - omega0).abs() < 1e-9 * omega0,
        "trim {} vs closed form {omega0}",
        trim.rotor_speed
    );
    let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
    let mut system = System::with_loads(
        model,
        &aero,
        DVector::zeros(model.nv),
        trim.motor_torques.clone(),
    )
    .unwrap();
    system.evaluate(&trim.q, &trim.v);
    let out = &system.loads_out;
    let weight = vehicle.total_mass() * vehicle.gravity;
    let lift: f64 = out.rotor_thrust.iter().sum();
    assert!(
        (lift - weight).abs() < 1e-6 * weight,
        "lift {lift} N vs weight {weight} N"
    );
    for (i, m) in out.rotor_drag_moment.iter().enumerate() {
        let sigma = vehicle.spin_sign(i);
        assert!(
            (-sigma * m - 0.0561).abs() < 1e-6 * 0.0561,
            "rotor {i}: drag moment {m}"
        );
        assert!((trim.motor_torques[i] - sigma * 0.0561).abs() < 1e-6 * 0.0561);
    }
    let r_cp0 = pressure_centre_radius(0.05, 0.12);
    for r in out.blade_pressure_centres() {
        assert!((r - r_cp0).abs() < 1e-12, "pressure centre {r}");
    }
    // (8): each blade's lift is a uniform lift at the representative radius's speed Ω r_rep0.
    let r_rep = representative_radius(0.05, 0.12);
    let closed_form = 0.5
        * params.air_density
        * vehicle.blade_chord
        * vehicle.blade_length
        * params.hover_lift_coefficient(&vehicle)
        * (trim.rotor_speed * r_rep).powi(2);
    for l in &out.blade_lift {
        assert!(
            (l - closed_form).abs() < 1e-12 * closed_form,
            "blade lift {l} N, (8) at r_rep0 {closed_form} N"
        );
    }
    assert_eq!(out.stalled_points, 0);
    assert!(trim.max_residual < 1e-9, "residual {}", trim.max_residual);
}

#[test]
fn elastic_complete_hover_trims_with_coned_blades() {
    let vehicle = VehicleParams::paper();
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, &vehicle, &aero(AeroModelKind::ElasticComplete)).unwrap();
    let omega0 = hover_speed(&AeroParams::default(), &vehicle);
    eprintln!(
        "elastic complete hover: |Omega| = {:.4} rad/s (simple-model Omega0 {omega0:.4}), flap angles {:?} rad, torque {:.6} N m, {} iterations",
        trim.rotor_speed, trim.flap_angles, trim.motor_torques[0], trim.iterations
    );
    // Lift and weight cone the blades upward; the tilted lift needs a slightly faster rotor.
    assert!(trim.flap_angles.iter().all(|b| *b > 0.0 && *b < 0.1));
    assert!(trim.rotor_speed > omega0 && trim.rotor_speed < 1.01 * omega0);
    assert!(trim.max_residual < 1e-6);
}

#[test]
fn odd_rotor_count_cannot_hover_and_says_so() {
    let vehicle = VehicleParams {
        rotor_count: 3,
        ..VehicleParams::paper_rigid()
    };
    let built = vehicle.build().unwrap();
    let e = hover_trim(&built, &vehicle, &aero(AeroModelKind::Simple))
        .unwrap_err()
        .to_string();
    assert!(e.contains("yaw"), "{e}");
}

/// Lift on blade 11 and on rotor 1 in level flight at `speed` along +X, rotor angle `psi`.
fn forward_flight_lift(
    vehicle: &Vehicle,
    aero: &Aerodynamics,
    psi: f64,
    speed: f64,
    omega: f64,
) -> (f64, f64) {
    let model = &vehicle.model;
    let mut q = model.neutral_configuration();
    let mut v = DVector::zeros(model.nv);
    let rotor1 = &vehicle.layout.rotors[0];
    q[rotor1.idx_q] = psi;
    v[rotor1.idx_v] = omega;
    v[3] = speed; // structure body-axes velocity, level attitude
    let mut system =
        System::with_loads(model, aero, DVector::zeros(model.nv), vec![0.0; 4]).unwrap();
    system.evaluate(&q, &v);
    let out = &system.loads_out;
    (out.blade_lift[0], out.blade_lift[0] + out.blade_lift[1])
}

#[test]
fn forward_flight_lift_varies_once_per_rev_per_blade_and_twice_per_rotor() {
    let vehicle = VehicleParams::paper_rigid();
    let built = vehicle.build().unwrap();
    let params = AeroParams {
        structure_drag: 0.0,
        ..aero(AeroModelKind::Complete)
    };
    let complete = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
    let simple = Aerodynamics::new(
        &built.layout,
        &vehicle,
        &AeroParams {
            model: AeroModelKind::Simple,
            ..params.clone()
        },
    )
    .unwrap();
    let (omega, speed) = (420.0, 5.0);
    let (e, r): (f64, f64) = (0.05, 0.12);
    let k = 0.5 * 1.225 * 0.02 * 5.7 * vehicle.blade_pitch;
    // (10) integrated along the span: L(ψ) = K ∫ (Ωr − V sin ψ)² dr for the CCW rotor 1, since
    // U_P = 0 in level flight (α_i = 0). The advancing side is ψ = 270°.
    let exact = |psi: f64| {
        let s = speed * psi.sin();
        k * (omega * omega * (r.powi(3) - e.powi(3)) / 3.0 - omega * s * (r * r - e * e)
            + s * s * (r - e))
    };
    let mut peak = (0.0, f64::NEG_INFINITY);
    for n in 0..72 {
        let psi = n as f64 * 5f64.to_radians();
        let (blade, rotor) = forward_flight_lift(&built, &complete, psi, speed, omega);
        assert!(
            (blade - exact(psi)).abs() < 1e-10 * exact(psi),
            "psi {psi}: {blade} vs {}",
            exact(psi)
        );
        // Two blades half a turn apart: the ΩV terms cancel, V² sin² ψ stays: twice per rev.
        let two = exact(psi) + exact(psi + std::f64::consts::PI);
        assert!((rotor - two).abs() < 1e-10 * two);
        if blade > peak.1 {
            peak = (psi, blade);
        }
        let (b_simple, _) = forward_flight_lift(&built, &simple, psi, speed, omega);
        let hover = forward_flight_lift(&built, &simple, 0.0, 0.0, omega).0;
        assert!(
            (b_simple - hover).abs() < 1e-12 * hover,
            "the simple model ignores V and azimuth"
        );
    }
    assert!(
        (peak.0 - 270f64.to_radians()).abs() < 1e-9,
        "peak at {} deg",
        peak.0.to_degrees()
    );
    let amplitude = 0.5 * (exact(1.5 * std::f64::consts::PI) - exact(0.5 * std::f64::consts::PI));
    eprintln!(
        "blade lift 1/rev amplitude at V = {speed} m/s: {amplitude:.4} N about a mean of {:.4} N",
        k * omega * omega * (r.powi(3) - e.powi(3)) / 3.0
    );
    assert!((amplitude - k * 2.0 * omega * speed * (r * r - e * e) / 2.0).abs() < 1e-12);
}

#[test]
fn in_plane_drag_gives_the_same_hover_moment_and_an_h_force_in_forward_flight() {
    use quadsim_core::rotorcraft::aero::DragModel;
    let vehicle = VehicleParams::paper_rigid();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let moment = AeroParams {
        structure_drag: 0.0,
        ..aero(AeroModelKind::Complete)
    };
    let in_plane = AeroParams {
        drag_model: DragModel::InPlane,
        ..moment.clone()
    };
    let (am, ai) = (
        Aerodynamics::new(&built.layout, &vehicle, &moment).unwrap(),
        Aerodynamics::new(&built.layout, &vehicle, &in_plane).unwrap(),
    );
    let eval = |a: &Aerodynamics, speed: f64| {
        let mut q = model.neutral_configuration();
        let mut v = DVector::zeros(model.nv);
        spin_rotors(&built.layout, &mut v, 420.0);
        // Rotors at different azimuths.
        for (i, r) in built.layout.rotors.iter().enumerate() {
            q[r.idx_q] = 0.3 * (i + 1) as f64;
        }
        v[3] = speed;
        let mut s = System::with_loads(model, a, DVector::zeros(model.nv), vec![0.0; 4]).unwrap();
        s.evaluate(&q, &v);
        // Net aerodynamic force on the vehicle in world axes.
        let f: nalgebra::Vector3<f64> = (0..model.bodies.len())
            .map(|b| s.data.world_from_body[b].rot * s.data.f_ext[b].lin)
            .sum();
        (s.loads_out.rotor_drag_moment.clone(), f)
    };
    let (m_moment, _) = eval(&am, 0.0);
    let (m_plane, f_hover) = eval(&ai, 0.0);
    for (a, b) in m_moment.iter().zip(&m_plane) {
        assert!(
            (a - b).abs() < 1e-12 * a.abs(),
            "hover drag moment {a} vs {b}"
        );
    }
    assert!(
        f_hover.x.abs() < 1e-12 && f_hover.y.abs() < 1e-12,
        "no H-force in hover with two blades: {f_hover}"
    );
    let (_, f_fwd) = eval(&ai, 5.0);
    let (_, f_fwd_moment) = eval(&am, 5.0);
    eprintln!(
        "H-force at 5 m/s: {:.4e} N (in-plane drag) vs {:.4e} N (rotor-moment drag)",
        f_fwd.x, f_fwd_moment.x
    );
    assert!(
        f_fwd.x < 0.0 && f_fwd.x < f_fwd_moment.x,
        "the in-plane drag opposes the flight"
    );
}

#[test]
fn fast_descent_stalls_the_blades_and_counts_them() {
    let vehicle = VehicleParams::paper_rigid();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let a = Aerodynamics::new(&built.layout, &vehicle, &aero(AeroModelKind::Complete)).unwrap();
    let state = |descent: f64| {
        let q = model.neutral_configuration();
        let mut v = DVector::zeros(model.nv);
        spin_rotors(&built.layout, &mut v, 420.0);
        v[5] = -descent;
        let mut s = System::with_loads(model, &a, DVector::zeros(model.nv), vec![0.0; 4]).unwrap();
        s.evaluate(&q, &v);
        (
            s.loads_out.stalled_points,
            s.loads_out.total_points,
            s.loads_out.blade_lift[0],
        )
    };
    let (stalled, total, _) = state(0.0);
    // Eight blades of one element each.
    let points = aero(AeroModelKind::Complete).quadrature_points();
    assert_eq!((stalled, total), (0, 8 * points));
    // Descending at 8 m/s: α = 9.5° + atan(8 / (420 r)) passes 12° everywhere (at the tip
    // atan(8/50.4) = 9.0°), so every point is stalled and C_L is held at its 12° value.
    let (stalled, total, lift) = state(8.0);
    assert_eq!(stalled, total);
    let (e, r): (f64, f64) = (0.05, 0.12);
    // ∫ V² dr with V² = (Ωr)² + 8², lift along the rotor axis is L cos α_i at each point, so check
    // the lift magnitude.
    let cl = 5.7 * 12f64.to_radians();
    let exact = 0.5
        * 1.225
        * 0.02
        * cl
        * (420.0f64.powi(2) * (r.powi(3) - e.powi(3)) / 3.0 + 64.0 * (r - e));
    assert!((lift - exact).abs() < 1e-9 * exact, "{lift} vs {exact}");
}

#[test]
fn hexacopter_trims_too() {
    let vehicle = VehicleParams {
        rotor_count: 6,
        ..VehicleParams::paper()
    };
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, &vehicle, &AeroParams::default()).unwrap();
    assert!(trim.max_residual < 1e-6);
    assert_eq!(trim.motor_torques.len(), 6);
}
