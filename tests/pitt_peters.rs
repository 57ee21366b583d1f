//! Pitt-Peters dynamic inflow (`aero.inflow = "pitt_peters"`, docs/physics.md §3): after a
//! step in collective pitch the mean state settles on the uniform (Glauert) inflow with the
//! time constant derived there, τ = M₁₁ R / (4ν₀ − (∂T/∂ν₀)/(ρA)); hover leaves the
//! gradients at zero; forward flight skews the inflow downstream; the linear model carries the
//! states with that time constant.

use nalgebra::DVector;

use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::aero::{
    gauss_legendre_unit, AeroModelKind, AeroParams, Aerodynamics, InflowModel, PittPeters,
};
use quadsim_core::rotorcraft::trim::hover_trim;
use quadsim_core::rotorcraft::vehicle::VehicleParams;

fn params(inflow: InflowModel) -> AeroParams {
    AeroParams {
        model: AeroModelKind::Simple,
        inflow,
        ..AeroParams::default()
    }
}

/// The simple model's rotor thrust in hover at |Ω| `omega` with a uniform induced velocity
/// `nu`, written out from (1)-(3) with U_T = Ωr, U_P = −ν: Σ_blades ∫ ½ρc V C_L(θ − atan(ν/Ωr)) Ωr dr.
fn hover_thrust(vehicle: &VehicleParams, aero: &AeroParams, omega: f64, nu: f64) -> f64 {
    let (e, l) = (vehicle.blade_root_radius, vehicle.blade_length);
    gauss_legendre_unit(aero.quadrature_points())
        .iter()
        .map(|&(x, w)| {
            let r = e + x * l;
            let (u_t, u_p) = (omega * r, -nu);
            let cl = aero.lift_coefficient_zero
                + aero.lift_slope * (vehicle.blade_pitch + u_p.atan2(u_t));
            vehicle.blade_count as f64
                * 0.5
                * aero.air_density
                * vehicle.blade_chord
                * u_t.hypot(u_p)
                * cl
                * u_t
                * w
                * l
        })
        .sum()
}

/// The vehicle's equations under the trim's motor torques `torques`.
fn held<'a>(
    model: &'a quadsim_core::multibody::model::Model,
    aero: &'a Aerodynamics,
    torques: &[f64],
) -> System<'a, Aerodynamics> {
    System::with_loads(model, aero, DVector::zeros(model.nv), torques.to_vec()).unwrap()
}

/// Integrates the inflow states alone (RK4, step `dt`) at the fixed kinematics (q, v), for
/// `steps` steps, calling `each(t, z)` after every step.
fn integrate_inflow(
    system: &mut System<Aerodynamics>,
    q: &DVector<f64>,
    v: &DVector<f64>,
    z: &mut DVector<f64>,
    dt: f64,
    steps: usize,
    mut each: impl FnMut(f64, &DVector<f64>),
) {
    let rate = |system: &mut System<Aerodynamics>, z: &DVector<f64>| {
        system.aux.copy_from(z);
        system.evaluate(q, v);
        DVector::from_column_slice(&system.loads_out.inflow_rate)
    };
    for k in 0..steps {
        let k1 = rate(system, z);
        let k2 = rate(system, &(&*z + &k1 * (dt / 2.0)));
        let k3 = rate(system, &(&*z + &k2 * (dt / 2.0)));
        let k4 = rate(system, &(&*z + &k3 * dt));
        *z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        each((k + 1) as f64 * dt, z);
    }
}

#[test]
fn after_a_collective_step_the_mean_inflow_settles_on_uniform_inflow_with_the_derived_time_constant(
) {
    let before = VehicleParams::paper_rigid();
    let pp = params(InflowModel::PittPeters);
    let built = before.build().unwrap();
    let trim = hover_trim(&built, &before, &pp).unwrap();
    let omega = trim.rotor_speed;
    // The step: +0.02° of collective at the trim's speed, the vehicle held there.
    let after = VehicleParams {
        blade_pitch: before.blade_pitch + 0.02f64.to_radians(),
        ..before.clone()
    };
    let built_after = after.build().unwrap();
    let aero = Aerodynamics::new(&built_after.layout, &after, &pp).unwrap();
    let model = &built_after.model;
    let mut system = held(model, &aero, &trim.motor_torques);
    let mut z = aero.hover_states(&trim.rotor_inflow);
    let nu_start = z[0];
    // Where it must settle: the uniform model's inflow after the step, at the same state.
    let uniform =
        Aerodynamics::new(&built_after.layout, &after, &params(InflowModel::Uniform)).unwrap();
    let mut usys = held(model, &uniform, &trim.motor_torques);
    usys.evaluate(&trim.q, &trim.v);
    let nu_end = usys.loads_out.rotor_inflow[0];

    // The derived time constant, with ∂T/∂ν₀ of the written-out thrust.
    let rho = pp.air_density;
    let radius = after.blade_root_radius + after.blade_length;
    let area = std::f64::consts::PI * radius * radius;
    let h = 1e-6;
    let dtdnu = (hover_thrust(&after, &pp, omega, nu_end + h)
        - hover_thrust(&after, &pp, omega, nu_end - h))
        / (2.0 * h);
    let m11 = PittPeters::MASS[0];
    let tau = m11 * radius / (4.0 * nu_end - dtdnu / (rho * area));
    let tau_momentum_only = m11 / (4.0 * (nu_end / (omega * radius)) * omega);
    eprintln!("nu {nu_start:.6} -> {nu_end:.6} m/s; tau = {:.4} ms (0.849/(4 lambda Omega) = {:.4} ms at fixed thrust)", tau * 1e3, tau_momentum_only * 1e3);

    let dt = tau / 400.0;
    let mut crossing = None;
    let mut last = (0.0, nu_start);
    let mut gradients: f64 = 0.0;
    integrate_inflow(&mut system, &trim.q, &trim.v, &mut z, dt, 6000, |t, z| {
        let remaining = (z[0] - nu_end) / (nu_start - nu_end);
        let target = (-1.0f64).exp();
        let prev = (last.1 - nu_end) / (nu_start - nu_end);
        if crossing.is_none() && remaining <= target && prev > target {
            crossing = Some(last.0 + (t - last.0) * (prev - target) / (prev - remaining));
        }
        last = (t, z[0]);
        for r in 0..4 {
            gradients = gradients.max(z[3 * r + 1].abs()).max(z[3 * r + 2].abs());
        }
    });
    let measured = crossing.expect("the inflow passes 1/e of its step");
    eprintln!("1/e time {:.4} ms; final {:.9} vs uniform {nu_end:.9}; largest gradient {gradients:.2e} m/s", measured * 1e3, z[0]);
    // 15 time constants later the rest of the step is e^-15 of 0.2 %: the settled value.
    assert!(
        (z[0] - nu_end).abs() <= 1e-6 * nu_end,
        "{} vs {nu_end}",
        z[0]
    );
    assert!(
        (measured - tau).abs() <= 0.01 * tau,
        "time constant {measured} vs {tau}"
    );
    // A hover's loads are symmetric over the disc: no gradient builds up.
    assert!(gradients < 1e-9 * nu_end, "gradients {gradients}");
    for r in 1..4 {
        assert!((z[3 * r] - z[0]).abs() < 1e-12 * z[0]);
    }
}

#[test]
fn forward_flight_skews_the_inflow_downstream_as_pitt_peters_predicts() {
    let vehicle = VehicleParams::paper_rigid();
    let pp = AeroParams {
        model: AeroModelKind::Complete,
        inflow: InflowModel::PittPeters,
        ..AeroParams::default()
    };
    let built = vehicle.build().unwrap();
    let trim = hover_trim(&built, &vehicle, &pp).unwrap();
    let aero = Aerodynamics::new(&built.layout, &vehicle, &pp).unwrap();
    let model = &built.model;
    let mut system = held(model, &aero, &trim.motor_torques);
    let mut v = trim.v.clone();
    // Flying +x at 5 m/s: the air crosses every disc toward −x.
    v[built.layout.structure.idx_v + 3] = 5.0;
    let mut z = aero.hover_states(&trim.rotor_inflow);
    integrate_inflow(&mut system, &trim.q, &v, &mut z, 2e-5, 5000, |_, _| {});
    // Steady: the rates vanish.
    system.aux.copy_from(&z);
    system.evaluate(&trim.q, &v);
    let rate = system
        .loads_out
        .inflow_rate
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(rate < 1e-6, "inflow still changing at {rate} m/s^2");
    for r in 0..4 {
        let (nu0, nux, nuy) = (z[3 * r], z[3 * r + 1], z[3 * r + 2]);
        // Downstream is −x: the inflow is larger at the disc's rear, ν_c = −ν_x > 0.
        let nu_c = -nux;
        assert!(
            nu_c > 0.0,
            "rotor {}: the rear of the disc must see more inflow",
            r + 1
        );
        // The steady state ν = L̃ V⁻¹ F / (ρA), written out again in wind axes (c = −x,
        // s = −y here) from the thrust and the disc moments the loads report.
        let out = &system.loads_out;
        let (t, fx, fy) = (
            out.rotor_thrust[r],
            out.rotor_disc_moment[2 * r],
            out.rotor_disc_moment[2 * r + 1],
        );
        let (mu, lambda) = (5.0f64, nu0);
        let v_t = mu.hypot(lambda);
        let v_m = (mu * mu + lambda * (lambda + nu0)) / v_t;
        let cos_chi = lambda / v_t;
        let kappa = 15.0 * std::f64::consts::PI / 64.0 * mu / (v_t + lambda);
        let (l_cc, l_ss) = (4.0 * cos_chi / (1.0 + cos_chi), 4.0 / (1.0 + cos_chi));
        let rho_a = pp.air_density * std::f64::consts::PI * 0.12 * 0.12;
        let (g0, gc, gs) = (t / v_t / rho_a, -fx / v_m / rho_a, -fy / v_m / rho_a);
        let expected = (0.5 * g0 - kappa * gc, kappa * g0 + l_cc * gc, l_ss * gs);
        eprintln!(
            "rotor {}: nu0 {nu0:.4}, nu_c {nu_c:.4}, nu_s {:.4} m/s; steady state {:.4}, {:.4}, {:.4}; moment-free nu_c/nu0 {:.4}, here {:.4}",
            r + 1,
            -nuy,
            expected.0,
            expected.1,
            expected.2,
            2.0 * kappa * v_t / v_m,
            nu_c / nu0
        );
        for (got, want) in [(nu0, expected.0), (nu_c, expected.1), (-nuy, expected.2)] {
            assert!(
                (got - want).abs() <= 1e-6 * nu0,
                "rotor {}: {got} vs {want}",
                r + 1
            );
        }
        // Forward flight relieves the induced velocity (translational lift).
        assert!(nu0 < trim.rotor_inflow[r]);
    }
}

#[test]
fn the_linear_model_carries_the_inflow_states_with_their_time_constant() {
    use quadsim_core::scenario::linear::{linearize_scenario, OperatingPoint};
    use quadsim_core::scenario::Scenario;
    let mut s = Scenario::paper();
    s.vehicle.blade_structure = quadsim_core::rotorcraft::vehicle::BladeStructure::Rigid;
    s.aero.model = AeroModelKind::Simple;
    s.aero.inflow = InflowModel::PittPeters;
    let lin = linearize_scenario(&s, OperatingPoint::Hover)
        .unwrap()
        .linear;
    let nv = lin.v0.len();
    assert_eq!(lin.a.nrows(), 2 * nv + 12);
    assert_eq!(lin.state_names[2 * nv], "rotor1_inflow.mean");
    assert_eq!(lin.state_names[2 * nv + 11], "rotor4_inflow.y");
    assert!(
        lin.error_estimate < 1e-6,
        "error estimate {}",
        lin.error_estimate
    );
    // ∂ν̇₀/∂ν₀ = −1/τ of the derivation, with ∂T/∂ν₀ of the written-out thrust.
    let vehicle = &s.vehicle;
    // At hover only the rotors turn: the largest velocity is |Ω|.
    let omega = lin.v0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let nu = lin.z0[0];
    let rho = s.aero.air_density;
    let radius = vehicle.blade_root_radius + vehicle.blade_length;
    let area = std::f64::consts::PI * radius * radius;
    let h = 1e-6;
    let dtdnu = (hover_thrust(vehicle, &s.aero, omega, nu + h)
        - hover_thrust(vehicle, &s.aero, omega, nu - h))
        / (2.0 * h);
    let tau = PittPeters::MASS[0] * radius / (4.0 * nu - dtdnu / (rho * area));
    let a00 = lin.a[(2 * nv, 2 * nv)];
    eprintln!("A[nu0, nu0] = {a00:.4} /s, -1/tau = {:.4} /s", -1.0 / tau);
    assert!((a00 + 1.0 / tau).abs() <= 1e-4 / tau);
    // The inflow is fast (τ ≈ 4 ms) next to the vehicle's motion: the vehicle's own modes are
    // the quasi-steady (uniform) model's. The open-loop hover has one divergent mode with
    // either (the two-bladed rotors' frozen azimuth; docs/physics.md §4).
    let slowest_unstable = |inflow: InflowModel| {
        let mut s = s.clone();
        s.aero.inflow = inflow;
        let l = linearize_scenario(&s, OperatingPoint::Hover).unwrap();
        l.modes()
            .unwrap()
            .iter()
            .map(|m| m.eigenvalue.re)
            .fold(f64::MIN, f64::max)
    };
    let (pp, uniform) = (
        slowest_unstable(InflowModel::PittPeters),
        slowest_unstable(InflowModel::Uniform),
    );
    eprintln!("largest real part: Pitt-Peters {pp:.6} /s, uniform {uniform:.6} /s");
    assert!((pp - uniform).abs() <= 1e-3 * uniform.abs());
}
