//! ROS2, the integrator implicit in the joint spring-dampers: its order, its stability where
//! RK4 fails, and the default integrator's accuracy on the paper's case.

use nalgebra::DVector;
use quadsim_core::integrate::passive::PassiveRun;
use quadsim_core::integrate::IntegratorConfig;
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::rotorcraft::Vehicle;
use quadsim_core::scenario::{IntegratorKind, Prepared, Recorder, Sample, Scenario};
use quadsim_suite::{deflect_flaps, spin_rotors};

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

/// Position, flap angles and torques at every control instant.
#[derive(Default)]
struct Series(Vec<(nalgebra::Vector3<f64>, Vec<f64>, Vec<f64>)>);

impl Recorder for Series {
    fn record(&mut self, s: &Sample) {
        let flaps = s.layout.hinges().map(|h| s.q[h.idx_q]).collect();
        self.0
            .push((s.measurement.pos, flaps, s.torques.total.clone()));
    }
}

#[test]
fn the_default_integrator_meets_the_accuracy_bounds_on_the_papers_case() {
    // The paper's 1 m X with the elastic complete model, paper dampers and the adaptive
    // correction (Figs. 13-14), shortened to the first 3 s (the manoeuvre's bulk).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/paper/fig13_elastic_corrected.toml");
    let (mut s, _) = quadsim_io::scenario_file::load(Some(&path)).unwrap();
    s.simulation.duration = 3.0;
    s.simulation.log_rate_hz = s.controller.rate_hz;
    assert_eq!(
        s.simulation.integrator,
        Scenario::default().simulation.integrator
    );
    let mut reference = s.clone();
    reference.simulation.integrator = IntegratorKind::Rk4;
    reference.simulation.dt = 1e-5;
    let fly = |s: &Scenario| {
        let mut series = Series::default();
        let m = Prepared::new(s).unwrap().run(&mut series, &mut |_| {});
        (series, m)
    };
    let ((a, ma), (b, mb)) = std::thread::scope(|scope| {
        let r = scope.spawn(|| fly(&reference));
        (fly(&s), r.join().unwrap())
    });
    assert_eq!(a.0.len(), b.0.len());
    let mut pos: f64 = 0.0;
    let mut flap: f64 = 0.0;
    for ((pa, fa, _), (pb, fb, _)) in a.0.iter().zip(&b.0) {
        pos = pos.max((pa - pb).norm());
        for (x, y) in fa.iter().zip(fb) {
            flap = flap.max((x - y).abs());
        }
    }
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
