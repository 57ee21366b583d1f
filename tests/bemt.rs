//! Blade-element momentum theory (`aero.inflow = "bemt"`, docs/physics.md §3) against its
//! closed forms: with the losses off, an ideally twisted blade has uniform inflow, equal to
//! momentum theory over the swept annulus; with Prandtl's tip and root losses the thrust falls
//! by what the loss factor predicts, recomputed here annulus by annulus by bisection.

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    gauss_legendre_unit, prandtl_factor, AeroModelKind, AeroOutput, AeroParams, Aerodynamics,
    InflowModel, PrandtlLoss,
};
use quadsim_core::rotorcraft::trim::hover_trim;
use quadsim_core::rotorcraft::vehicle::{BladeTwist, VehicleParams};

fn bemt(model: AeroModelKind, loss: PrandtlLoss) -> AeroParams {
    AeroParams {
        model,
        inflow: InflowModel::Bemt,
        prandtl_loss: Some(loss),
        ..AeroParams::default()
    }
}

/// Evaluates `params` on `vehicle` at the hover trim of `trim_params`; returns the output and
/// the trim's |Ω|.
fn at_trim(
    vehicle: &VehicleParams,
    trim_params: &AeroParams,
    params: &AeroParams,
) -> (AeroOutput, f64) {
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, vehicle, trim_params).unwrap();
    assert!(
        trim.max_residual < 1e-8,
        "trim residual {}",
        trim.max_residual
    );
    let aero = Aerodynamics::new(&built.layout, vehicle, params).unwrap();
    let model = &built.model;
    let mut system =
        System::with_loads(model, &aero, DVector::zeros(model.nv), trim.motor_torques).unwrap();
    system.evaluate(&trim.q, &trim.v);
    (system.loads_out.clone(), trim.rotor_speed)
}

#[test]
fn without_losses_an_ideally_twisted_blade_has_uniform_inflow_equal_to_momentum_theory() {
    let rho = AeroParams::default().air_density;
    // The spread of the annuli's inflow comes from the small-angle steps of the ideal-twist
    // argument (tan φ ≈ φ, the lift's tilt cos φ ≈ 1): it is O(φ²), φ ≤ v_i/(Ω e) at the
    // root. A lower pitch hovers faster, at a smaller φ: spread / φ² must stay put.
    let mut scaled = Vec::new();
    for pitch_deg in [8.0f64, 4.0, 2.0] {
        for model in [AeroModelKind::Simple, AeroModelKind::Complete] {
            let vehicle = VehicleParams {
                blade_pitch: pitch_deg.to_radians(),
                blade_twist: BladeTwist::Ideal,
                ..VehicleParams::paper_rigid()
            };
            let params = bemt(model, PrandtlLoss::None);
            let (out, omega) = at_trim(&vehicle, &params, &params);
            let (e, tip) = (
                vehicle.blade_root_radius,
                vehicle.blade_root_radius + vehicle.blade_length,
            );
            let points = out.point_inflow.len() / 8;
            let rotor0 = &out.point_inflow[..points];
            let (lo, hi) = rotor0
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            let mean = out.rotor_inflow[0];
            let momentum = (out.rotor_thrust[0]
                / (2.0 * rho * std::f64::consts::PI * (tip * tip - e * e)))
                .sqrt();
            let phi_root = hi / (omega * e);
            let spread = (hi - lo) / mean;
            eprintln!("{model:?} pitch {pitch_deg} deg: v_i {lo:.6}..{hi:.6} m/s (spread {spread:.2e}), mean {mean:.6}, momentum {momentum:.6}, phi at root {phi_root:.4} rad");
            assert!(
                spread <= phi_root * phi_root,
                "{model:?} {pitch_deg}: spread {spread}"
            );
            // The area mean of v_i against √(mean v_i²) of momentum: O(spread²) apart.
            assert!(
                (mean - momentum).abs() <= spread * spread * momentum,
                "{model:?} {pitch_deg}: mean {mean} vs momentum {momentum}"
            );
            scaled.push(spread / (phi_root * phi_root));
        }
    }
    let (lo, hi) = scaled
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(
        hi / lo < 1.2,
        "spread / phi^2 from {lo} to {hi}: not the small-angle term"
    );
}

/// The annulus balance at radius r in hover for the simple model (U_T = Ωr, U_P = −v):
/// B ½ρc Δr V C_L(θ + atan2(−v, Ωr)) Ωr = 4πρ F r Δr v², solved by bisection.
fn annulus_inflow(
    vehicle: &VehicleParams,
    params: &AeroParams,
    omega: f64,
    r: f64,
    loss: PrandtlLoss,
) -> (f64, f64) {
    let (e, tip) = (
        vehicle.blade_root_radius,
        vehicle.blade_root_radius + vehicle.blade_length,
    );
    let b = vehicle.blade_count;
    let theta = vehicle.blade_twist.pitch_at(vehicle.blade_pitch, r, e, tip);
    let rho = params.air_density;
    // Thrust per unit annulus width, both sides.
    let blade = |v: f64| {
        let (u_t, u_p) = (omega * r, -v);
        let speed = u_t.hypot(u_p);
        let alpha = theta + u_p.atan2(u_t);
        let cl = params.lift_coefficient_zero + params.lift_slope * alpha;
        b as f64 * 0.5 * rho * vehicle.blade_chord * speed * cl * u_t
    };
    let momentum = |v: f64| {
        let sin_phi = v / v.hypot(omega * r);
        4.0 * std::f64::consts::PI * rho * r * v * v * prandtl_factor(b, r, e, tip, sin_phi, loss)
    };
    let (mut lo, mut hi) = (1e-9, 50.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if momentum(mid) < blade(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let v = 0.5 * (lo + hi);
    (v, blade(v))
}

#[test]
fn prandtl_losses_lower_the_thrust_by_what_the_loss_factor_predicts() {
    let vehicle = VehicleParams::paper_rigid();
    let (e, l) = (vehicle.blade_root_radius, vehicle.blade_length);
    let none = bemt(AeroModelKind::Simple, PrandtlLoss::None);
    let rule = gauss_legendre_unit(none.quadrature_points());
    let mut thrusts = Vec::new();
    for loss in [PrandtlLoss::None, PrandtlLoss::Tip, PrandtlLoss::TipAndRoot] {
        // All three at the lossless trim's state, so only the losses differ.
        let (out, omega) = at_trim(&vehicle, &none, &bemt(AeroModelKind::Simple, loss));
        let expected: f64 = rule
            .iter()
            .map(|&(x, w)| annulus_inflow(&vehicle, &none, omega, e + x * l, loss).1 * w * l)
            .sum();
        let t = out.rotor_thrust[0];
        eprintln!(
            "{loss:?}: T = {t:.6} N, recomputed {expected:.6} N, mean v_i {:.5} m/s",
            out.rotor_inflow[0]
        );
        assert!(
            (t - expected).abs() <= 1e-9 * expected,
            "{loss:?}: {t} vs {expected}"
        );
        thrusts.push(t);
    }
    // Each loss takes thrust away: the tip loss a few per cent on two blades, the root loss of
    // this large cut-out (e/R = 0.42) more.
    assert!(thrusts[1] < thrusts[0] && thrusts[2] < thrusts[1]);
    eprintln!(
        "thrust ratios: tip {:.4}, tip and root {:.4}",
        thrusts[1] / thrusts[0],
        thrusts[2] / thrusts[0]
    );
}

#[test]
fn the_loss_setting_without_bemt_is_refused_by_name() {
    let params = AeroParams {
        inflow: InflowModel::Uniform,
        prandtl_loss: Some(PrandtlLoss::Tip),
        ..AeroParams::default()
    };
    let err = params
        .validate("aero", &VehicleParams::paper())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("aero.prandtl_loss") && err.contains("\"tip\"") && err.contains("bemt"),
        "{err}"
    );
}

#[test]
fn a_twist_that_turns_a_section_past_ninety_degrees_is_refused_by_name() {
    let too_much = VehicleParams {
        blade_twist: BladeTwist::Linear {
            tip_minus_root: -4.0,
        },
        ..VehicleParams::paper_rigid()
    };
    let err = too_much.validate("vehicle").unwrap_err().to_string();
    assert!(
        err.contains("vehicle.blade_twist") && err.contains("root") && err.contains("pi/2"),
        "{err}"
    );
    let no_root = VehicleParams {
        blade_twist: BladeTwist::Ideal,
        blade_root_radius: 0.0,
        ..VehicleParams::paper_rigid()
    };
    let err = no_root.validate("vehicle").unwrap_err().to_string();
    assert!(
        err.contains("vehicle.blade_twist.type") && err.contains("blade_root_radius"),
        "{err}"
    );
    // Within range both are accepted, and the linear twist holds α_s at 0.75 R.
    let fine = BladeTwist::Linear {
        tip_minus_root: -0.2,
    };
    let (e, tip) = (0.05, 0.12);
    assert!((fine.pitch_at(0.15, 0.75 * tip, e, tip) - 0.15).abs() < 1e-15);
    assert!(
        (fine.pitch_at(0.15, tip, e, tip) - fine.pitch_at(0.15, e, e, tip) + 0.2).abs() < 1e-15
    );
    assert!((BladeTwist::Ideal.pitch_at(0.15, 0.75 * tip, e, tip) - 0.15).abs() < 1e-15);
}
