//! Conservation laws of the unforced, undamped tree integrated by RK4.

use nalgebra::DVector;
use quadsim_core::integrate::passive::PassiveRun;
use quadsim_core::integrate::IntegratorConfig;
use quadsim_core::multibody::dynamics::forward_kinematics;
use quadsim_core::multibody::energy::{energy, momentum};
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::rotorcraft::Vehicle;
use quadsim_core::Data;
use quadsim_suite::{deflect_flaps, spin_rotors, SplitMix64};

/// Hover speed of the paper preset, Ω0 ≈ 420 rad/s (docs/physics.md §2).
const HOVER_SPEED: f64 = 420.0;

fn undamped_elastic(gravity: f64) -> Vehicle {
    VehicleParams {
        hinge_damping: Some(0.0),
        gravity,
        ..VehicleParams::paper()
    }
    .build()
    .unwrap()
}

/// Largest |E(t) − E(0)| / |E(0)| over a 1 s free flight with rotors at hover speed and every
/// blade hinge released from 0.05 rad.
fn energy_drift(vehicle: &Vehicle, dt: f64) -> f64 {
    let model = &vehicle.model;
    let mut q = model.neutral_configuration();
    let mut v = DVector::zeros(model.nv);
    spin_rotors(&vehicle.layout, &mut v, HOVER_SPEED);
    deflect_flaps(&vehicle.layout, &mut q, 0.05);
    let run = PassiveRun {
        q0: q,
        v0: v,
        integrator: IntegratorConfig::Rk4 { dt },
        sample_dt: 0.01,
        ..PassiveRun::at_rest(model, dt, 1.0)
    };
    let traj = run.simulate(model).unwrap();
    let mut data = Data::new(model);
    let e_of = |data: &mut Data, q: &DVector<f64>, v: &DVector<f64>| {
        forward_kinematics(model, data, q, v);
        energy(model, data, q)
    };
    let e0 = e_of(&mut data, &traj.q[0], &traj.v[0]);
    assert!(
        e0.spring > 0.0 && e0.kinetic > 20.0,
        "the case stores spring and spin energy"
    );
    let mut worst: f64 = 0.0;
    let mut fell = 0.0;
    for (q, v) in traj.q.iter().zip(&traj.v) {
        let e = e_of(&mut data, q, v);
        worst = worst.max((e.total() - e0.total()).abs() / e0.total().abs());
        fell = e.gravity - e0.gravity;
    }
    // Free fall for 1 s: ½ M g² t² of potential energy is released (0.89 kg → 42.8 J).
    let expected = -0.5 * model.total_mass() * 9.81f64.powi(2);
    assert!(
        (fell - expected).abs() < 1e-3 * expected.abs(),
        "fell {fell} J, expected {expected} J"
    );
    worst
}

#[test]
fn rk4_conserves_energy_of_the_spinning_flapping_elastic_quadrotor() {
    let model = undamped_elastic(9.81);
    let coarse = energy_drift(&model, 1e-4);
    let fine = energy_drift(&model, 5e-5);
    eprintln!("relative energy drift: dt=1e-4 s: {coarse:.3e}, dt=5e-5 s: {fine:.3e}");
    assert!(coarse < 1e-6, "drift {coarse:e} at dt = 1e-4 s");
    assert!(
        coarse / fine >= 10.0,
        "drift fell only {}x when dt halved",
        coarse / fine
    );
}

/// Largest relative change of the total linear and angular momentum over 0.5 s of free,
/// gravity-free motion: random tumbling, spinning rotors, flapping blades, and constant motor
/// torques (action-reaction pairs, which cannot change the total either). Changes are measured
/// against the sum of the bodies' own momentum magnitudes, since the alternating rotor spins
/// nearly cancel in the total.
fn momentum_drift(vehicle: &Vehicle, dt: f64) -> (f64, f64) {
    let mut rng = SplitMix64::new(7);
    let model = &vehicle.model;
    let mut q = model.neutral_configuration();
    let mut v = DVector::from_fn(model.nv, |_, _| rng.uniform(-2.0, 2.0));
    spin_rotors(&vehicle.layout, &mut v, HOVER_SPEED);
    deflect_flaps(&vehicle.layout, &mut q, 0.03);
    let run = PassiveRun {
        q0: q,
        v0: v,
        inputs: vec![0.05, -0.03, 0.02, 0.01],
        integrator: IntegratorConfig::Rk4 { dt },
        sample_dt: 0.01,
        ..PassiveRun::at_rest(model, dt, 0.5)
    };
    let traj = run.simulate(model).unwrap();
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &traj.q[0], &traj.v[0]);
    let h0 = momentum(model, &data);
    let (mut lin_scale, mut ang_scale) = (0.0, 0.0);
    for (i, b) in model.bodies.iter().enumerate() {
        let hi = data.world_from_body[i].act_force(&b.inertia.mul_motion(&data.vel[i]));
        lin_scale += hi.lin.norm();
        ang_scale += hi.ang.norm();
    }
    let (mut dl, mut da): (f64, f64) = (0.0, 0.0);
    for (q, v) in traj.q.iter().zip(&traj.v) {
        forward_kinematics(model, &mut data, q, v);
        let h = momentum(model, &data);
        dl = dl.max((h.lin - h0.lin).norm() / lin_scale);
        da = da.max((h.ang - h0.ang).norm() / ang_scale);
    }
    (dl, da)
}

#[test]
fn linear_and_angular_momentum_are_conserved_without_gravity() {
    let model = undamped_elastic(0.0);
    let (dl, da) = momentum_drift(&model, 1e-4);
    let (dl2, da2) = momentum_drift(&model, 5e-5);
    eprintln!(
        "momentum drift dt=1e-4: linear {dl:.3e} angular {da:.3e}; dt=5e-5: {dl2:.3e} {da2:.3e}"
    );
    // The drift is RK4's truncation error, not a leak in the model: it is small and falls at
    // least 10x (RK4: ~16x) when dt halves.
    assert!(
        dl < 1e-9 && da < 1e-7,
        "momentum drift linear {dl:e}, angular {da:e}"
    );
    assert!(
        dl / dl2 >= 10.0 && da / da2 >= 10.0,
        "drift did not converge: {dl:e}->{dl2:e}, {da:e}->{da2:e}"
    );
}
