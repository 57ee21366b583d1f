//! The PVA controller closed around the multibody model: signs, hover, the paper's cases.

use quadsim_core::control::reference::{PathSpec, ReferenceSpec, Timing, YawSpec};
use quadsim_core::control::{AccelerationFeedback, AdaptiveSource};
use quadsim_core::rotorcraft::aero::AeroModelKind;
use quadsim_core::rotorcraft::vehicle::BladeStructure;
use quadsim_core::scenario::Scenario;
use quadsim_core::scenario::{Metrics, NoRecorder, Prepared, Recorder, Sample, Status};

fn rigid_simple() -> Scenario {
    let mut s = Scenario::paper();
    s.vehicle.blade_structure = BladeStructure::Rigid;
    s.aero.model = AeroModelKind::Simple;
    s
}

fn quintic(to: [f64; 3], duration: f64) -> ReferenceSpec {
    ReferenceSpec {
        path: PathSpec::Quintic {
            from: [0.0; 3],
            to,
            start: 0.5,
            timing: Timing::Duration(duration),
        },
        yaw: YawSpec::Constant { yaw: 0.0 },
    }
}

/// Final position and metrics.
struct Last {
    pos: [f64; 3],
    yaw: f64,
    lift: Vec<f64>,
}

impl Recorder for Last {
    fn record(&mut self, s: &Sample) {
        self.pos = s.measurement.pos.into();
        self.yaw = s.measurement.euler[0].z;
        self.lift.push(s.aero.rotor_thrust.iter().sum());
    }
}

fn run(s: &Scenario) -> (Metrics, Last) {
    let p = Prepared::new(s).unwrap();
    let mut last = Last {
        pos: [0.0; 3],
        yaw: 0.0,
        lift: Vec::new(),
    };
    let m = p.run(&mut last, &mut |_| {});
    (m, last)
}

#[test]
fn a_plus_one_metre_reference_moves_the_vehicle_that_way() {
    for axis in 0..3 {
        let mut s = rigid_simple();
        let mut to = [0.0; 3];
        to[axis] = 1.0;
        s.reference = quintic(to, 4.0);
        s.simulation.duration = 10.0;
        let (m, last) = run(&s);
        eprintln!(
            "axis {axis}: final position {:?}, rms error {:?}",
            last.pos, m.rms_error
        );
        assert_eq!(m.status, Status::Completed);
        assert!(
            (last.pos[axis] - 1.0).abs() < 0.02,
            "axis {axis}: reached {:?}",
            last.pos
        );
        for other in (0..3).filter(|&o| o != axis) {
            assert!(
                last.pos[other].abs() < 0.01,
                "axis {axis}: drifted on {other}: {:?}",
                last.pos
            );
        }
    }
}

#[test]
fn a_yaw_command_turns_the_vehicle_with_constant_lift() {
    let mut s = rigid_simple();
    s.reference = ReferenceSpec {
        path: PathSpec::Hold { position: [0.0; 3] },
        yaw: YawSpec::Quintic {
            from: 0.0,
            to: 0.3,
            start: 0.5,
            duration: 4.0,
        },
    };
    s.simulation.duration = 12.0;
    let (m, last) = run(&s);
    eprintln!(
        "yaw reached {:.4} rad, rms position error {:?}",
        last.yaw, m.rms_error
    );
    assert!((last.yaw - 0.3).abs() < 0.03, "yaw {}", last.yaw);
    // Lift-keeping pair torques: the total lift stays at the weight (within 1%) while yawing.
    let weight = 0.89 * 9.81;
    assert!(
        last.lift.iter().all(|l| (l - weight).abs() < 0.01 * weight),
        "lift left [{:.4}, {:.4}]",
        last.lift.iter().cloned().fold(f64::INFINITY, f64::min),
        last.lift.iter().cloned().fold(0.0, f64::max)
    );
    assert!(m.max_error[2] < 0.01);
}

#[test]
fn simple_model_hover_holds_position_within_a_millimetre_for_ten_seconds() {
    let mut s = rigid_simple();
    s.reference = ReferenceSpec {
        path: PathSpec::Hold {
            position: [0.0, 0.0, 2.0],
        },
        yaw: YawSpec::Constant { yaw: 0.0 },
    };
    s.simulation.duration = 10.0;
    let (m, _) = run(&s);
    eprintln!("hover max error {:?}", m.max_error);
    assert!(m.max_error.iter().all(|e| *e < 1e-3), "{:?}", m.max_error);
}

#[test]
fn papers_one_metre_x_displacement_settles_below_cm_max() {
    let s = rigid_simple();
    let (m, last) = run(&s);
    eprintln!(
        "1 m X (rigid simple): settling {:?} s, max torque {:?}, rms {:?}",
        m.settling_time, m.max_torque, m.rms_error
    );
    assert!(m.settling_time.is_some() && m.settling_time.unwrap() < 8.0);
    assert!((last.pos[0] - 1.0).abs() < 0.02);
    assert!(
        m.max_torque.iter().all(|t| *t < 0.11),
        "torques {:?}",
        m.max_torque
    );
    assert!(m.saturation_time.iter().all(|t| *t == 0.0));
}

/// Peak torques and saturation time over 4 s, step against smooth reference of `d` metres.
fn step_and_smooth(d: f64) -> (Metrics, Metrics) {
    let mut smooth = rigid_simple();
    smooth.reference = ReferenceSpec {
        path: PathSpec::Quintic {
            from: [0.0; 3],
            to: [d, 0.0, 0.0],
            start: 0.5,
            timing: Timing::Limits {
                max_speed: 1.0,
                max_acceleration: 0.5,
            },
        },
        yaw: YawSpec::Constant { yaw: 0.0 },
    };
    smooth.simulation.duration = 4.0;
    let mut step = smooth.clone();
    step.reference.path = PathSpec::Step {
        from: [0.0; 3],
        to: [d, 0.0, 0.0],
        start: 0.5,
    };
    (run(&step).0, run(&smooth).0)
}

#[test]
fn a_step_saturates_where_the_smooth_reference_does_not() {
    // With Table 1's gains the step's first kick is CM_3 ≈ CDM_0 + k1θ k1x d: below CM_max up
    // to d ≈ 21 m. (Figs. 8-9 show 1 and 5 m steps saturating; the paper notes steps need
    // other gains, which it does not give. Reported in the issue note.)
    let (step, smooth) = step_and_smooth(1.0);
    assert!(step.saturation_time.iter().all(|t| *t == 0.0) && step.max_torque[2] < 0.06);
    assert!(smooth.max_torque.iter().all(|t| *t < 0.062));
    let (step, smooth) = step_and_smooth(25.0);
    eprintln!(
        "25 m: step max torque {:?} (saturated {:?} s), smooth {:?}",
        step.max_torque, step.saturation_time, smooth.max_torque
    );
    assert!(
        step.saturation_time.iter().any(|t| *t > 0.0),
        "the 25 m step saturates"
    );
    assert!(
        smooth.saturation_time.iter().all(|t| *t == 0.0)
            && smooth.max_torque.iter().all(|t| *t < 0.08)
    );
}

#[test]
fn elastic_complete_torques_oscillate_and_the_adaptive_correction_cuts_it() {
    let base = Scenario::paper();
    let (plain, _) = run(&base);
    let mut adaptive = base.clone();
    adaptive.controller.acceleration_feedback = AccelerationFeedback::Adaptive {
        tolerance: 0.1,
        max_weight: 1.0,
        source: AdaptiveSource::Online,
    };
    let (corr, _) = run(&adaptive);
    let mut lowpass = base.clone();
    lowpass.controller.acceleration_feedback = AccelerationFeedback::LowPass { cutoff_hz: 10.0 };
    let (lp, _) = run(&lowpass);
    let simple = rigid_simple();
    let (sm, _) = run(&simple);
    eprintln!(
        "torque oscillation RMS above {:.1} Hz (rotors 1-4):\n  rigid simple {:?}\n  elastic complete {:?}\n  adaptive {:?}\n  low-pass 10 Hz {:?}\n  tracking rms x: {:.4} / {:.4} / {:.4}",
        plain.oscillation_cutoff_hz, sm.torque_oscillation_rms, plain.torque_oscillation_rms, corr.torque_oscillation_rms, lp.torque_oscillation_rms,
        plain.rms_error[0], corr.rms_error[0], lp.rms_error[0]
    );
    for i in 0..4 {
        // The blade loads add oscillation at the rotor frequencies on every rotor ...
        assert!(
            plain.torque_oscillation_rms[i] > 2.0 * sm.torque_oscillation_rms[i],
            "rotor {i}"
        );
        // ... and the adaptive correction of (36), which acts on the angular accelerations
        // only, removes part of it on every rotor: most on the roll pair, less on the pitch
        // pair, whose remainder comes through the height loop's measured z̈.
        assert!(
            corr.torque_oscillation_rms[i] < 0.8 * plain.torque_oscillation_rms[i],
            "rotor {i}"
        );
    }
    assert!(corr.torque_oscillation_rms[1] < 0.4 * plain.torque_oscillation_rms[1]);
    // The trajectory is the same (Section VII: "leading to the same trajectory").
    assert!((corr.rms_error[0] - plain.rms_error[0]).abs() < 0.2 * plain.rms_error[0]);
    assert!(corr.max_torque.iter().all(|t| *t < 0.11));
}

#[test]
fn sensor_noise_is_seeded_and_repeatable() {
    let mut s = rigid_simple();
    s.simulation.duration = 2.0;
    s.controller.noise.attitude = 1e-4;
    s.controller.noise.position = 1e-4;
    let (a, _) = run(&s);
    let (b, _) = run(&s);
    assert_eq!(a, b, "same seed, same run");
    s.controller.noise.seed = 7;
    let (c, _) = run(&s);
    assert_ne!(a.rms_error, c.rms_error);
    let (clean, _) = run(&Scenario {
        controller: Default::default(),
        ..s.clone()
    });
    assert!(a.rms_error != clean.rms_error);
}

#[test]
fn a_diverging_run_is_recorded_with_its_time_and_reason() {
    let mut s = rigid_simple();
    s.controller.gains.k1_theta = -50.0;
    let (m, _) = run(&s);
    match &m.status {
        Status::Diverged { time, reason } => {
            eprintln!("diverged at {time} s: {reason}");
            assert!(*time > 0.0 && *time < 8.0 && !reason.is_empty());
            assert!((m.simulated_time - time).abs() < 1e-12);
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn no_aerodynamics_and_no_controller_is_a_free_fall() {
    let mut s = Scenario::paper();
    s.aero.model = AeroModelKind::None;
    s.aero.structure_drag = 0.0;
    s.controller.kind = quadsim_core::control::ControllerKind::None;
    s.reference = ReferenceSpec {
        path: PathSpec::Hold { position: [0.0; 3] },
        yaw: YawSpec::Constant { yaw: 0.0 },
    };
    s.simulation.duration = 1.0;
    let (m, last) = run(&s);
    assert_eq!(m.status, Status::Completed);
    assert!(
        (last.pos[2] + 0.5 * 9.81).abs() < 1e-9,
        "fell to {}",
        last.pos[2]
    );
}

#[test]
fn model_matched_counter_drag_equals_eq33_for_the_simple_model() {
    let mut a = rigid_simple();
    a.simulation.duration = 3.0;
    let mut b = a.clone();
    b.controller.counter_drag = quadsim_core::control::CounterDrag::Hover;
    let (ma, _) = run(&a);
    let (mb, _) = run(&b);
    for k in 0..3 {
        assert!((ma.rms_error[k] - mb.rms_error[k]).abs() < 1e-9 + 1e-6 * mb.rms_error[k]);
    }
}

#[test]
fn dopri5_and_rk4_fly_the_same_closed_loop() {
    let mut rk4 = rigid_simple();
    rk4.simulation.duration = 4.0;
    rk4.simulation.integrator = quadsim_core::scenario::IntegratorKind::Rk4;
    rk4.simulation.dt = Some(5e-4);
    let mut dp = rk4.clone();
    dp.simulation.integrator = quadsim_core::scenario::IntegratorKind::Dopri5;
    dp.simulation.dt = Some(1e-3);
    dp.simulation.rtol = 1e-9;
    dp.simulation.atol = 1e-9;
    let (a, la) = run(&rk4);
    let (b, lb) = run(&dp);
    eprintln!(
        "RK4 {} steps, DOPRI5 {} steps; final x {} vs {}",
        a.steps, b.steps, la.pos[0], lb.pos[0]
    );
    // Both integrate the same zero-order-hold closed loop to well below the tracking error.
    assert!(
        (la.pos[0] - lb.pos[0]).abs() < 1e-7,
        "{} vs {}",
        la.pos[0],
        lb.pos[0]
    );
    assert!((a.rms_error[0] - b.rms_error[0]).abs() < 1e-7);
    assert!(
        b.steps < a.steps,
        "the adaptive integrator takes fewer steps"
    );
}

/// The shipped hexacopter (`scenarios/vehicles/hexacopter.toml`: six rotors, three CFRP blades
/// of four segments each, PVA control), as shipped.
fn hexacopter_under_pva() -> Scenario {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/vehicles/hexacopter.toml");
    quadsim_io::scenario_file::load(Some(&path)).unwrap().0
}

#[test]
fn the_hexacopter_flies_the_one_metre_x_displacement_and_reports_six_rotors() {
    let s = hexacopter_under_pva();
    let (m, last) = run(&s);
    eprintln!(
        "hexacopter 1 m X: {:?}, rms {:?} m, final {:?} m, max torque {:?} N m",
        m.status, m.rms_error, m.final_error, m.max_torque
    );
    assert_eq!(m.status, Status::Completed);
    // Every per-rotor metric has six entries, and every rotor worked.
    assert_eq!(m.max_torque.len(), 6);
    assert_eq!(m.torque_oscillation_rms.len(), 6);
    assert!(m.max_torque.iter().all(|t| *t > 0.0 && *t < 0.11));
    // It arrives: within 2 cm of the target at the end (the rigid-simple quadrotor's bound in
    // papers_one_metre_x_displacement_settles_below_cm_max), on every axis.
    assert!(
        last.pos[0] > 0.98 && last.pos[0] < 1.02,
        "x = {}",
        last.pos[0]
    );
    assert!(
        m.final_error.iter().all(|e| e.abs() < 0.02),
        "{:?}",
        m.final_error
    );
}

#[test]
fn an_odd_rotor_count_is_refused_by_the_pva_controller() {
    let mut s = hexacopter_under_pva();
    s.vehicle.rotor_count = 5;
    let e = Prepared::new(&s).err().unwrap().to_string();
    assert!(
        e.contains("vehicle.rotor_count") && e.contains("even"),
        "{e}"
    );
}

/// The paper's vehicle, elastic complete, with the adaptive correction (online, tolerance 0.05 m,
/// largest weight 0.9): the controller with the most state.
fn elastic_adaptive() -> Scenario {
    let mut s = Scenario::paper();
    s.aero.model = AeroModelKind::ElasticComplete;
    s.controller.acceleration_feedback = AccelerationFeedback::Adaptive {
        tolerance: 0.05,
        max_weight: 0.9,
        source: AdaptiveSource::Online,
    };
    s
}

/// The run loop is the stepping API driven by the built-in controller: stepping by hand gives
/// the same metrics bit for bit, and holding the controller's own torques from outside gives the
/// same states bit for bit (the path a user's own controller takes), for the elastic model with
/// the adaptive correction.
#[test]
fn stepping_by_hand_and_with_given_torques_is_the_run() {
    let mut s = elastic_adaptive();
    s.simulation.duration = 1.2;
    let p = Prepared::new(&s).unwrap();
    let whole = p.run(&mut quadsim_core::scenario::NoRecorder, &mut |_| {});
    let mut builtin = p.simulation();
    let mut own = p.simulation();
    let mut none = quadsim_core::scenario::NoRecorder;
    loop {
        let more = builtin.step(None, &mut none).unwrap();
        let torques = builtin.torques().total.clone();
        own.step(Some(&torques), &mut none).unwrap();
        assert_eq!(own.state(), builtin.state(), "t = {}", builtin.time());
        if !more {
            break;
        }
    }
    assert_eq!(format!("{:?}", builtin.metrics()), format!("{whole:?}"));
    assert!(matches!(own.status(), Some(Status::Completed)));
    // Wrong torques are named errors.
    let mut sim = p.simulation();
    assert!(sim.step(Some(&[0.0; 3]), &mut none).is_err());
    assert!(sim
        .step(Some(&[0.0, f64::NAN, 0.0, 0.0]), &mut none)
        .is_err());
}

/// `[initial] type = "state"`: the named parts land where the measurement reads them back, and a
/// run started from another run's (q, v, held torques) at instant k continues it exactly (a held
/// position and measured feedback make the closed loop time-invariant, so the clock offset does
/// not matter).
#[test]
fn a_run_started_from_another_runs_state_continues_it() {
    use quadsim_core::scenario::{InitialState, NoRecorder, StateOverrides};
    let mut s = rigid_simple();
    s.reference = ReferenceSpec {
        path: PathSpec::Hold {
            position: [0.0, 0.0, 1.0],
        },
        yaw: YawSpec::Constant { yaw: 0.0 },
    };
    s.initial = InitialState::State(Box::new(StateOverrides {
        position: Some([0.1, -0.2, 1.05]),
        attitude: Some([0.05, -0.03, 0.2]),
        velocity: Some([0.3, 0.1, -0.2]),
        ..Default::default()
    }));
    s.simulation.duration = 1.0;
    let p = Prepared::new(&s).unwrap();
    let a = p.simulation();
    let m = a.measurement();
    assert!((m.pos - nalgebra::Vector3::new(0.1, -0.2, 1.05)).norm() < 1e-12);
    assert!((m.euler[0] - nalgebra::Vector3::new(0.05, -0.03, 0.2)).norm() < 1e-12);
    assert!((m.vel - nalgebra::Vector3::new(0.3, 0.1, -0.2)).norm() < 1e-12);
    // Continue from instant 300.
    let mut a = p.simulation();
    for _ in 0..300 {
        assert!(a.step(None, &mut NoRecorder).unwrap());
    }
    let (q, v) = a.state();
    let mut s2 = s.clone();
    s2.initial = InitialState::State(Box::new(StateOverrides {
        q: Some(q.as_slice().to_vec()),
        v: Some(v.as_slice().to_vec()),
        torques: Some(a.torques().total.clone()),
        ..Default::default()
    }));
    let p2 = Prepared::new(&s2).unwrap();
    let mut b = p2.simulation();
    for _ in 0..200 {
        a.step(None, &mut NoRecorder).unwrap();
        b.step(None, &mut NoRecorder).unwrap();
    }
    let (qa, va) = a.state();
    let (qb, vb) = b.state();
    // The continuation is the same run to rounding, not to the bit: the two differ by 7e-18
    // after the first interval (measured), and the closed loop carries that over 200 intervals.
    // So the bound is relative to the state's largest entries (the rotor speeds, ~440 rad/s,
    // where 1e-14 is about 80 ulps; 1.7e-12 rad/s measured, 2.8e-13 before ABA's packed
    // inertias changed the rounding).
    let (dq, dv) = ((qa - qb).amax(), (va - vb).amax());
    assert!(
        dq <= 1e-14 * qa.amax().max(1.0) && dv <= 1e-14 * va.amax(),
        "{dq} {dv}"
    );
    // Wrong lengths are named.
    s2.initial = InitialState::State(Box::new(StateOverrides {
        rotor_speeds: Some(vec![1.0; 3]),
        ..Default::default()
    }));
    let e = Prepared::new(&s2).err().unwrap().to_string();
    assert!(
        e.contains("initial.rotor_speeds") && e.contains("one per rotor"),
        "{e}"
    );
}

/// A caller's controller built on a PVA loop of its own (`PvaLoop`, as `quadsim.Pva` has it)
/// stepping the run with its torques is the built-in run exactly: noise, the adaptive rule and
/// the model counter-drag included.
#[test]
fn calling_the_builtin_pva_from_outside_is_the_builtin_run() {
    let mut s = elastic_adaptive();
    s.controller.noise.position = 1e-4;
    s.controller.noise.angular_acceleration = 0.05;
    s.controller.counter_drag = quadsim_core::control::CounterDrag::Model;
    s.simulation.duration = 1.0;
    let p = Prepared::new(&s).unwrap();
    let whole = p.run(&mut quadsim_core::scenario::NoRecorder, &mut |_| {});
    // The controller from a preparation of its own, as quadsim.Pva builds it.
    let own = Prepared::new(&s).unwrap();
    let mut pva = quadsim_core::scenario::PvaLoop::new(&own).expect("a PVA scenario");
    let mut out = quadsim_core::control::TorqueBreakdown::zeros(4);
    let mut sim = p.simulation();
    let mut none = quadsim_core::scenario::NoRecorder;
    loop {
        let (q, v) = sim.state();
        let held = sim.torques().total.clone();
        pva.update(
            sim.time(),
            q,
            v,
            sim.aux_state(),
            sim.measurement(),
            sim.reference(),
            &held,
            // No evaluation's poses, as quadsim.Pva: the counter-drag makes its own, to the
            // same bits as the built-in loop's reused ones.
            None,
            &mut out,
        );
        if !sim.step(Some(&out.total), &mut none).unwrap() {
            break;
        }
    }
    let (a, b) = (sim.metrics(), whole);
    assert_eq!(a.rms_error, b.rms_error);
    assert_eq!(a.max_torque, b.max_torque);
    assert_eq!(a.torque_oscillation_rms, b.torque_oscillation_rms);
    assert_eq!(a.simulated_time, b.simulated_time);
}

/// The recorded reading of (36) on the rigid-simple vehicle itself: its recording is the
/// vehicle's own measured acceleration at every instant, so the correction adds nothing and
/// the run is the measured-feedback run (to rounding: `m + w (r − m)` with r = m).
#[test]
fn the_recorded_adaptive_reading_on_the_rigid_simple_vehicle_changes_nothing() {
    let mut s = Scenario::paper();
    s.vehicle.blade_structure = BladeStructure::Rigid;
    s.aero.model = AeroModelKind::Simple;
    s.simulation.duration = 2.0;
    s.controller.acceleration_feedback = AccelerationFeedback::Measured;
    let plain = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
    s.controller.acceleration_feedback = AccelerationFeedback::Adaptive {
        tolerance: 0.1,
        max_weight: 1.0,
        source: AdaptiveSource::Recorded,
    };
    let recorded = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
    for k in 0..3 {
        assert!((recorded.rms_error[k] - plain.rms_error[k]).abs() <= 1e-12);
    }
    for (a, b) in recorded.max_torque.iter().zip(&plain.max_torque) {
        assert!((a - b).abs() <= 1e-12, "{a} vs {b}");
    }
}
