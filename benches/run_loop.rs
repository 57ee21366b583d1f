//! One simulated second of the paper's 1 m X case (PVA at 1 kHz, the default ROS2 at one step
//! per control period, 1e-3 s) for the rigid simple, rigid complete and elastic complete
//! models; the rigid simple and elastic complete ones at two steps per period (5e-4 s, the
//! default before the stage node c₂ = ½), whose ratio to the default is what the larger step
//! gains; the elastic complete run with the default before ROS2, RK4 at 1e-4 s, whose ratio
//! is what the stiff integrator gains; the rigid and elastic complete runs with uniform induced
//! inflow, BEMT and Pitt-Peters, whose ratios to the runs without are the inflow models' cost;
//! and the elastic complete run with and without MCAP + CSV logging at the default 100 Hz,
//! whose ratio is the cost of logging.

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use quadsim_core::rotorcraft::aero::{AeroModelKind, InflowModel};
use quadsim_core::rotorcraft::vehicle::BladeStructure;
use quadsim_core::scenario::{IntegratorKind, Scenario};
use quadsim_core::scenario::{NoRecorder, Prepared, Recorder};
use quadsim_io::recorders::{CsvRecorder, McapRecorder, Tee};

fn scenario(rigid: bool, model: AeroModelKind) -> Scenario {
    let mut s = Scenario::paper();
    if rigid {
        s.vehicle.blade_structure = BladeStructure::Rigid;
    }
    s.aero.model = model;
    s.simulation.duration = 1.0;
    s
}

/// The complete model with an induced-inflow model.
fn with_inflow(rigid: bool, inflow: InflowModel) -> Scenario {
    let mut s = scenario(rigid, AeroModelKind::Complete);
    s.aero.inflow = inflow;
    s
}

/// `s` integrated by `integrator` at `dt`.
fn with_step(mut s: Scenario, integrator: IntegratorKind, dt: f64) -> Scenario {
    s.simulation.integrator = integrator;
    s.simulation.dt = Some(dt);
    s
}

fn bench_models(c: &mut Criterion) {
    let mut g = c.benchmark_group("one_simulated_second");
    g.sample_size(10);
    for (name, s) in [
        // The 300× goal: one ROS2 step per 1 kHz control period, the default.
        ("rigid_simple", scenario(true, AeroModelKind::Simple)),
        (
            "rigid_simple_two_steps_per_period",
            with_step(
                scenario(true, AeroModelKind::Simple),
                IntegratorKind::Ros2,
                5e-4,
            ),
        ),
        ("rigid_complete", scenario(true, AeroModelKind::Complete)),
        ("elastic_complete", scenario(false, AeroModelKind::Complete)),
        (
            "elastic_complete_two_steps_per_period",
            with_step(
                scenario(false, AeroModelKind::Complete),
                IntegratorKind::Ros2,
                5e-4,
            ),
        ),
        (
            "rigid_complete_uniform_inflow",
            with_inflow(true, InflowModel::Uniform),
        ),
        (
            "elastic_complete_uniform_inflow",
            with_inflow(false, InflowModel::Uniform),
        ),
        ("rigid_complete_bemt", with_inflow(true, InflowModel::Bemt)),
        (
            "elastic_complete_bemt",
            with_inflow(false, InflowModel::Bemt),
        ),
        (
            "rigid_complete_pitt_peters",
            with_inflow(true, InflowModel::PittPeters),
        ),
        (
            "elastic_complete_pitt_peters",
            with_inflow(false, InflowModel::PittPeters),
        ),
        (
            "elastic_complete_rk4_1e-4",
            with_step(
                scenario(false, AeroModelKind::Complete),
                IntegratorKind::Rk4,
                1e-4,
            ),
        ),
    ] {
        let p = Prepared::new(&s).unwrap();
        g.bench_function(name, |b| b.iter(|| p.run(&mut NoRecorder, &mut |_| {})));
    }
    let p = Prepared::new(&scenario(false, AeroModelKind::Complete)).unwrap();
    let dir = std::env::temp_dir().join(format!("quadsim-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    g.bench_function("elastic_complete_logged_mcap_csv", |b| {
        b.iter(|| {
            let mut mcap = McapRecorder::create(&dir.join("b.mcap"), "").unwrap();
            let mut csv = CsvRecorder::create(&dir.join("b.csv")).unwrap();
            let m = {
                let sinks: Vec<&mut dyn Recorder> = vec![&mut mcap, &mut csv];
                p.run(&mut Tee(sinks), &mut |_| {})
            };
            mcap.finish(Default::default(), &m).unwrap();
            csv.finish().unwrap();
        })
    });
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench_models);
criterion_main!(benches);
