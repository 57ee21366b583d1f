//! Blade-element momentum theory (`aero.inflow = "bemt"`, docs/physics.md §3) against its
//! closed forms: with the losses off, an ideally twisted blade has uniform inflow, equal to
//! momentum theory over the swept annulus; with Prandtl's tip and root losses the thrust falls
//! by what the loss factor predicts, recomputed here annulus by annulus by bisection.

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    gauss_legendre_unit, graded, prandtl_factor, AeroModelKind, AeroOutput, AeroParams,
    Aerodynamics, EndGrading, InflowModel, PrandtlLoss,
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
        // The rigid blade is one element from the root cut-out to the tip: its points are
        // graded at the ends where the loss factor vanishes.
        let grading = match loss {
            PrandtlLoss::None => EndGrading::None,
            PrandtlLoss::Tip => EndGrading::Outer,
            PrandtlLoss::TipAndRoot => EndGrading::Both,
        };
        let expected: f64 = graded(&rule, grading)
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

#[test]
fn the_default_quadrature_puts_bemts_hover_speed_at_its_converged_value() {
    // Prandtl's loss factor vanishes like √(distance) at the tip and the root cut-out, and so
    // does the annulus thrust: the points there are graded, so that the default count
    // converges (docs/performance.md, "The quadrature"). Measured against 16 graded points:
    // 1.4e-5 on the rigid blade (one element, graded at both ends), 2.4e-8 on the elastic one
    // (three elements), where the ungraded 4-point rule of the earlier default erred by 6.5e-3
    // and 1.9e-3. The bound 1e-4 keeps the thrust within 2e-4 of its converged value.
    let complete = |points: Option<usize>| AeroParams {
        gauss_points: points,
        ..bemt(AeroModelKind::Complete, PrandtlLoss::TipAndRoot)
    };
    assert_eq!(complete(None).quadrature_points(), 8);
    for vehicle in [VehicleParams::paper_rigid(), VehicleParams::paper()] {
        let built = vehicle.build().unwrap();
        let speed = |p: &AeroParams| hover_trim(&built, &vehicle, p).unwrap().rotor_speed;
        let (default, converged) = (speed(&complete(None)), speed(&complete(Some(16))));
        let coarse = speed(&complete(Some(4)));
        let rel = |x: f64| (x - converged).abs() / converged;
        eprintln!(
            "{:?}: Ω0 default {default:.6}, 4 points {coarse:.6}, 16 points {converged:.6} rad/s",
            vehicle.blade_structure
        );
        assert!(
            rel(default) < 1e-4,
            "{:?}: {:e}",
            vehicle.blade_structure,
            rel(default)
        );
        // And the count matters: 4 points are coarser (graded, 1.3e-3 and 5e-5).
        assert!(rel(coarse) > rel(default));
    }
}
