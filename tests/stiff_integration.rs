//! ROS2, the integrator implicit in the joint spring-dampers: its step on a linear hinge and
//! with no hinge, its order, its stability where RK4 fails, and the default integrator's and
//! the default quadrature's accuracy on the paper's case.

use nalgebra::{DVector, Matrix2, Vector2, Vector3};
use quadsim_core::integrate::passive::PassiveRun;
use quadsim_core::integrate::{Dynamics, Integrator, IntegratorConfig};
use quadsim_core::multibody::model::{JointKind, ModelDescription, Placement, SpringDamper};
use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::rotorcraft::Vehicle;
use quadsim_core::scenario::{IntegratorKind, Scenario};
use quadsim_core::Model;
use quadsim_suite::study::{max_diff, paper_case, rms_diff, simulate};
use quadsim_suite::{body, deflect_flaps, spin_rotors};

/// One bar on a hinge about y, its centre of mass `com_below` under the pivot, under `gravity`
/// (m/s² along −z), with the hinge's `spring`.
fn hinged_bar(gravity: f64, com_below: f64, spring: Option<SpringDamper>) -> Model {
    let joint = JointKind::Revolute {
        axis: [0.0, 1.0, 0.0],
        spring,
    };
    ModelDescription {
        name: "bar".into(),
        gravity: [0.0, 0.0, -gravity],
        bodies: vec![body(
            "bar",
            None,
            joint,
            Placement::IDENTITY,
            0.5,
            [0.0, 0.0, -com_below],
            [1e-2, 1e-2, 2e-3],
        )],
        forces: vec![],
    }
    .compile()
    .unwrap()
}

/// One ROS2 step of `h` from (q, v) on a one-joint `model`.
fn one_step(model: &Model, q: f64, v: f64, h: f64) -> (f64, f64) {
    let mut system = System::passive(model, DVector::zeros(1), vec![]).unwrap();
    let (mut q, mut v) = (DVector::from_element(1, q), DVector::from_element(1, v));
    Integrator::new(model, IntegratorConfig::Ros2 { dt: h })
        .advance_to(model, &mut system, 0.0, &mut q, &mut v, h)
        .unwrap();
    (q[0], v[0])
}

#[test]
fn a_step_on_a_lone_sprung_hinge_is_the_methods_stability_function() {
    // With no gravity the hinge is linear, x' = A x, and J is exactly A: one step must be
    // R(hA) x with R(z) = (1 + (1−2γ)z + (γ²−2γ+½)z²)/(1−γz)², whatever the stage node. The
    // eigenvalues are −20.2 and −1980 /s, so at h = 0.01 s hλ = −0.2 (accuracy) and −19.8
    // (L-stability: R = −0.16 there and → 0 as hλ → −∞, where RK4 would amplify 5300-fold).
    let (k, c, inertia) = (400.0, 20.0, 1e-2);
    let spring = SpringDamper {
        stiffness: k,
        damping: c,
        rest_angle: 0.0,
    };
    // The centre of mass on the axis: the hinge's inertia is the bar's I_yy alone.
    let model = hinged_bar(0.0, 0.0, Some(spring));
    let gamma = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    let a = Matrix2::new(0.0, 1.0, -k / inertia, -c / inertia);
    let x0 = Vector2::new(0.1, -0.5);
    for h in [1e-4, 1e-3, 1e-2, 0.1] {
        let ha = a * h;
        let id = Matrix2::identity();
        let n = id + ha * (1.0 - 2.0 * gamma) + ha * ha * (gamma * gamma - 2.0 * gamma + 0.5);
        let d = (id - ha * gamma) * (id - ha * gamma);
        let expected = d.lu().solve(&(n * x0)).unwrap();
        let (q, v) = one_step(&model, x0.x, x0.y, h);
        let err = ((q - expected.x).powi(2) + (v - expected.y).powi(2)).sqrt();
        eprintln!(
            "h {h:e}: step ({q:.6e}, {v:.6e}), R(hA) x ({:.6e}, {:.6e})",
            expected.x, expected.y
        );
        // A handful of roundings on values of order |x0|.
        assert!(
            err <= 1e-13 * x0.norm().max(expected.norm()),
            "h {h}: error {err:e}"
        );
    }
}

/// The paper's elastic tree as dynamics that keep no articulated data ([`Dynamics::articulated`]
/// left at its default), as a caller's own dynamics would be.
struct Opaque<'a>(System<'a>);

impl Dynamics for Opaque<'_> {
    fn acceleration(&mut self, t: f64, q: &DVector<f64>, v: &DVector<f64>, qdd: &mut DVector<f64>) {
        self.0.acceleration(t, q, v, qdd);
    }
}

#[test]
fn a_step_factored_from_its_own_kinematics_is_the_step_from_the_evaluations_poses() {
    // ROS2 factors W from the poses its first stage left in a System's data; dynamics that
    // keep none get the kinematics made for the factorisation instead: the same bits.
    let vehicle = VehicleParams::paper().build().unwrap();
    let model = &vehicle.model;
    let mut q0 = model.neutral_configuration();
    let mut v0 = DVector::zeros(model.nv);
    spin_rotors(&vehicle.layout, &mut v0, 50.0);
    v0[0] = 0.5;
    deflect_flaps(&vehicle.layout, &mut q0, 0.05);
    fn five_steps(
        model: &Model,
        dynamics: &mut impl Dynamics,
        (q, v): (&DVector<f64>, &DVector<f64>),
    ) -> (DVector<f64>, DVector<f64>) {
        let (mut q, mut v) = (q.clone(), v.clone());
        Integrator::new(model, IntegratorConfig::Ros2 { dt: 1e-3 })
            .advance_to(model, dynamics, 0.0, &mut q, &mut v, 5e-3)
            .unwrap();
        (q, v)
    }
    let inputs = vec![0.02, -0.01, 0.0, 0.01];
    let system = || System::passive(model, DVector::zeros(model.nv), inputs.clone()).unwrap();
    let a = five_steps(model, &mut system(), (&q0, &v0));
    let b = five_steps(model, &mut Opaque(system()), (&q0, &v0));
    assert_ne!(a.0, q0, "the steps moved the tree");
    assert_eq!(a, b);
}

#[test]
fn without_a_sprung_joint_a_step_is_the_explicit_midpoint_rule() {
    // A pendulum (nonlinear, no spring: W = I): xₙ₊₁ = xₙ + h F(xₙ + (h/2) F(xₙ)).
    let model = hinged_bar(9.81, 0.3, None);
    let mut system = System::passive(&model, DVector::zeros(1), vec![]).unwrap();
    let mut accel = |q: f64, v: f64| {
        let mut qdd = DVector::zeros(1);
        system.acceleration(
            0.0,
            &DVector::from_element(1, q),
            &DVector::from_element(1, v),
            &mut qdd,
        );
        qdd[0]
    };
    let (q0, v0, h) = (0.7, -1.3, 0.02);
    let (qm, vm) = (q0 + 0.5 * h * v0, v0 + 0.5 * h * accel(q0, v0));
    let expected = (q0 + h * vm, v0 + h * accel(qm, vm));
    let (q, v) = one_step(&model, q0, v0, h);
    eprintln!(
        "step ({q:.15}, {v:.15}), midpoint ({:.15}, {:.15})",
        expected.0, expected.1
    );
    assert!((q - expected.0).abs() <= 1e-15 && (v - expected.1).abs() <= 1e-14);
}

/// The paper's elastic quadrotor (paper dampers), tumbling slowly with spinning rotors and
/// deflected flaps, after `duration`: the state as one vector.
fn flapping(vehicle: &Vehicle, integrator: IntegratorConfig, duration: f64) -> DVector<f64> {
    let model = &vehicle.model;
    let mut q = model.neutral_configuration();
    let mut v = DVector::zeros(model.nv);
    spin_rotors(&vehicle.layout, &mut v, 50.0);
    v[0] = 0.5;
    v[1] = -0.3;
    deflect_flaps(&vehicle.layout, &mut q, 0.05);
    let run = PassiveRun {
        q0: q,
        v0: v,
        inputs: vec![0.02, -0.01, 0.0, 0.01],
        integrator,
        ..PassiveRun::at_rest(model, 1e-4, duration)
    };
    let traj = run.simulate(model).expect("stable run");
    let (q, v) = (traj.q.last().unwrap(), traj.v.last().unwrap());
    DVector::from_iterator(q.len() + v.len(), q.iter().chain(v.iter()).copied())
}

#[test]
fn ros2_error_falls_fourfold_when_dt_halves_on_the_stiff_elastic_tree() {
    let vehicle = VehicleParams::paper().build().unwrap();
    let reference = flapping(&vehicle, IntegratorConfig::Rk4 { dt: 5e-6 }, 0.05);
    let errors: Vec<f64> = [4e-4, 2e-4, 1e-4]
        .iter()
        .map(|&dt| (flapping(&vehicle, IntegratorConfig::Ros2 { dt }, 0.05) - &reference).norm())
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        eprintln!("ROS2 error ratio {ratio:.2} ({:.3e} -> {:.3e})", w[0], w[1]);
        // Order 2: 2² = 4, within ±25 % for the higher-order terms at these coarse steps, where
        // the overdamped flap mode has |λ|h ≈ 2.5-10.
        assert!((3.0..=5.0).contains(&ratio), "ratio {ratio}");
    }
}

#[test]
fn ros2_is_stable_at_a_millisecond_where_rk4_diverges_at_a_fifth_of_it() {
    let vehicle = VehicleParams::paper().build().unwrap();
    let run = |integrator| {
        let model = &vehicle.model;
        let mut q = model.neutral_configuration();
        deflect_flaps(&vehicle.layout, &mut q, 0.05);
        PassiveRun {
            q0: q,
            integrator,
            sample_dt: 0.01,
            ..PassiveRun::at_rest(model, 1e-3, 0.2)
        }
        .simulate(model)
    };
    assert!(
        run(IntegratorConfig::Rk4 { dt: 2e-4 }).is_err(),
        "RK4 is unstable here"
    );
    let traj = run(IntegratorConfig::Ros2 { dt: 1e-3 }).expect("ROS2 is stable");
    // The released flaps fall back to the rest angle under their springs and dampers; with the
    // vehicle in free fall no other load acts on them, so they settle near zero.
    let last = traj.q.last().unwrap();
    let beta = vehicle
        .layout
        .hinges()
        .map(|h| last[h.idx_q].abs())
        .fold(0.0, f64::max);
    assert!(beta < 1e-3, "largest flap angle after 0.2 s: {beta}");
}

#[test]
fn the_default_integrator_meets_the_accuracy_bounds_on_the_papers_case() {
    // The paper's 1 m X with the elastic complete model, paper dampers and the adaptive
    // correction (Figs. 13-14), shortened to the first 3 s (the manoeuvre's bulk).
    let mut s = paper_case("fig13_elastic_corrected.toml", Some(3.0));
    s.simulation.log_rate_hz = s.controller.rate_hz;
    assert_eq!(
        s.simulation.integrator,
        Scenario::default().simulation.integrator
    );
    let mut reference = s.clone();
    reference.simulation.integrator = IntegratorKind::Rk4;
    reference.simulation.dt = Some(1e-5);
    let (a, b) = std::thread::scope(|scope| {
        let r = scope.spawn(|| simulate(&reference));
        (simulate(&s), r.join().unwrap())
    });
    assert_eq!(a.series.pos.len(), b.series.pos.len());
    let pos = a
        .series
        .pos
        .iter()
        .zip(&b.series.pos)
        .map(|(p, q)| (Vector3::from(*p) - Vector3::from(*q)).norm())
        .fold(0.0, f64::max);
    let flap = max_diff(&a.series.flap, &b.series.flap);
    let (ma, mb) = (&a.metrics, &b.metrics);
    let osc = ma
        .torque_oscillation_rms
        .iter()
        .zip(&mb.torque_oscillation_rms)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "default vs RK4 1e-5: position {pos:.2e} m, flap {flap:.2e} rad, oscillation {:.3}%",
        100.0 * osc
    );
    // The bounds of docs/performance.md.
    assert!(pos <= 1e-3 && flap <= 1e-3 && osc <= 0.02);
}

#[test]
fn the_default_quadrature_flies_the_papers_case_as_sixteen_points_do() {
    // The paper's 1 m X, elastic complete (Figs. 13-14), first 3 s, with the default rule (2
    // points without induced inflow) and with 16.
    let mut s = paper_case("fig13_elastic_corrected.toml", Some(3.0));
    s.simulation.log_rate_hz = s.controller.rate_hz;
    assert_eq!(s.aero.quadrature_points(), 2);
    let mut reference = s.clone();
    reference.aero.gauss_points = Some(16);
    let (a, b) = std::thread::scope(|scope| {
        let r = scope.spawn(|| simulate(&reference));
        (simulate(&s), r.join().unwrap())
    });
    let pos = max_diff(&a.series.pos, &b.series.pos);
    let flap = max_diff(&a.series.flap, &b.series.flap);
    let torque = rms_diff(&a.series.torque, &b.series.torque);
    eprintln!(
        "2 vs 16 points: position {pos:.2e} m, flap {flap:.2e} rad, torque rms {torque:.2e} N m"
    );
    // docs/performance.md, "The quadrature": 1e-14 m, 1e-14 rad and 3e-14 N m measured over
    // 10 s, rounding; 1e-9 is a millionth of the default integrator's own error here
    // (1.3e-5 m, 8e-6 rad) and would still see a rule that integrates the loads' cubic wrongly.
    assert!(pos <= 1e-9 && flap <= 1e-9 && torque <= 1e-9);
}

/// The paper's 1 m X (elastic complete) with `extra` TOML, for `duration` s, with `dt` given
/// (or unset).
fn x_case(extra: &str, dt: Option<f64>, duration: f64) -> Scenario {
    let mut s = quadsim_io::scenario_file::parse(extra, "<test>").expect("a valid case");
    s.simulation.dt = dt;
    s.simulation.duration = duration;
    s
}

#[test]
fn one_steps_amplification_on_the_blade_predicts_which_runs_diverge() {
    // ROS2 at 1e-3 s with the eq. (6) dampers, the rotors spun up by a lower blade pitch
    // (measured before this analysis existed: pitch 0.12, 494 rad/s, completes; pitch 0.085,
    // 587 rad/s, diverges at 0.09 s). The spectral radius of one step on the clamped blade's
    // linearised flap dynamics at the hover speed says which, and the vehicle's own run agrees.
    use quadsim_core::rotorcraft::blade::flap_dynamics;
    use quadsim_core::scenario::{NoRecorder, Prepared, Status};
    for (pitch, unstable) in [(0.12, false), (0.085, true)] {
        let s = x_case(
            &format!("[vehicle]\nflap_damper_rule = \"eq6\"\nblade_pitch = {pitch}\n"),
            Some(1e-3),
            0.5,
        );
        let p = Prepared::new(&s).unwrap();
        let rho = flap_dynamics(&s.vehicle, p.hover_speed())
            .unwrap()
            .ros2_spectral_radius(1e-3);
        eprintln!(
            "pitch {pitch}: hover {:.1} rad/s, radius {rho:.4}",
            p.hover_speed()
        );
        assert_eq!(rho > 1.0, unstable, "pitch {pitch}: radius {rho}");
        let m = p.run(&mut NoRecorder, &mut |_| {});
        assert_eq!(
            matches!(m.status, Status::Diverged { .. }),
            unstable,
            "pitch {pitch}: {:?}",
            m.status
        );
    }
}

#[test]
fn an_unset_step_is_the_control_period_where_that_is_stable_and_a_stable_fraction_elsewhere() {
    use quadsim_core::scenario::{NoRecorder, Prepared, Status, StepRule};
    let step = |s: &Scenario| Prepared::new(s).unwrap().step().clone();
    // The paper's vehicle with ROS2, and rigid blades (no flap dynamics): one control period,
    // so every scenario that leaves dt unset and ran before runs as it did (the metrics
    // baseline holds them to 1e-9).
    for extra in [
        "",
        "[vehicle]\nblade_structure = { type = \"rigid\" }\n[aero]\nmodel = \"simple\"\n",
    ] {
        let st = step(&x_case(extra, None, 1.0));
        assert_eq!(
            (st.dt, &st.rule),
            (1e-3, &StepRule::ControlPeriod),
            "{extra}"
        );
    }
    // DOPRI5 takes the period as its largest step and adapts below it.
    let st = step(&x_case(
        "[simulation]\nintegrator = \"dopri5\"\n",
        None,
        1.0,
    ));
    assert_eq!(st.rule, StepRule::ControlPeriod);
    // RK4 on the paper's blade: one step's amplification is 1e4 at 1 ms (its overdamped second
    // flap mode, −2.5e4 /s) and below 1 from 9 steps per period on, 1.1e-4 s: the 1e-4 s the
    // accuracy study's reference runs at, found by the analysis.
    let st = step(&x_case("[simulation]\nintegrator = \"rk4\"\n", None, 1.0));
    let StepRule::Stability {
        steps_per_period,
        radius,
        radius_at_period,
        ..
    } = st.rule
    else {
        panic!("{st:?}")
    };
    assert_eq!(steps_per_period, 9);
    assert!(
        radius <= 1.0 && radius_at_period > 1e3,
        "{radius} {radius_at_period}"
    );
    // ROS2 with the eq. (6) dampers and Pitt-Peters inflow (hover 594 rad/s): 1 ms diverges
    // within 0.13 s (docs/performance.md); unset, the step is half of it and the run completes.
    let inflow = "[vehicle]\nflap_damper_rule = \"eq6\"\n[aero]\ninflow = \"pitt_peters\"\n";
    let s = x_case(inflow, None, 0.5);
    let p = Prepared::new(&s).unwrap();
    assert_eq!(p.step().dt, 5e-4, "{:?}", p.step());
    assert_eq!(
        p.run(&mut NoRecorder, &mut |_| {}).status,
        Status::Completed
    );
    let p = Prepared::new(&x_case(inflow, Some(1e-3), 0.5)).unwrap();
    assert!(matches!(
        p.run(&mut NoRecorder, &mut |_| {}).status,
        Status::Diverged { .. }
    ));
    // A start state spinning the rotors faster than the hover (here with no aerodynamics, whose
    // hover speed is the paper's 420 rad/s) is judged at its own speed.
    let spun = "[vehicle]\nflap_damper_rule = \"eq6\"\n[aero]\nmodel = \"none\"\n[controller]\nkind = \"none\"\n[initial]\ntype = \"state\"\nrotor_speeds = [640.0, -640.0, 640.0, -640.0]\n";
    let p = Prepared::new(&x_case(spun, None, 0.1)).unwrap();
    assert_eq!(
        (p.fastest_rotor_speed(), p.step().dt),
        (640.0, 5e-4),
        "{:?}",
        p.step()
    );
}
