//! The step loop does not touch the heap: a global allocator that counts each thread's
//! allocations sees none while RK4 and DOPRI5 advance the elastic quadrotor (forces, springs,
//! blade-element aerodynamics, ABA, manifold updates), and a whole closed-loop run allocates the
//! same amount whatever its length.

// A global allocator is unsafe by nature; this test file is the only place the workspace
// allows it.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use quadsim_core::integrate::{Integrator, IntegratorConfig};
use quadsim_core::multibody::system as sim;
use quadsim_core::rotorcraft::aero::{AeroParams, Aerodynamics};
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_suite::random_state;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the test harness's own threads do not count.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn integrating_the_elastic_quadrotor_allocates_nothing() {
    let vehicle = VehicleParams::paper();
    let built = vehicle.build().unwrap();
    let model = &built.model;
    let aero = Aerodynamics::new(&built.layout, &vehicle, &AeroParams::default()).unwrap();
    let (mut q, mut v, tau, inputs) = random_state(model, 5, 2.0);
    let mut system = sim::System::with_loads(model, &aero, tau, inputs).unwrap();
    for config in [
        IntegratorConfig::Rk4 { dt: 1e-4 },
        IntegratorConfig::Ros2 { dt: 5e-4 },
        IntegratorConfig::Dopri5 {
            rtol: 1e-8,
            atol: 1e-8,
            dt_max: 1e-3,
            dt_min: 1e-10,
        },
    ] {
        let mut stepper = Integrator::new(model, config);
        // Warm up, then count.
        stepper
            .advance_to(model, &mut system, 0.0, &mut q, &mut v, 1e-3)
            .unwrap();
        let before = allocations();
        stepper
            .advance_to(model, &mut system, 1e-3, &mut q, &mut v, 2e-2)
            .unwrap();
        let after = allocations();
        assert_eq!(
            after - before,
            0,
            "{config:?} allocated {} times",
            after - before
        );
        assert!(stepper.stats.steps > 10);
    }
}

/// Allocations made on this thread by one closed-loop run of `duration` seconds, sampled at
/// every control instant and, when `logged`, written into a CSV file and an MCAP log (the MCAP
/// log's serialisation and compression run on its writer thread, whose allocations do not count
/// here).
fn run_allocations(duration: f64, logged: bool) -> usize {
    use quadsim_core::control::{AccelerationFeedback, AdaptiveSource};
    use quadsim_core::scenario::{NoRecorder, Prepared, Recorder};
    use quadsim_io::recorders::{CsvRecorder, McapRecorder, Tee};
    let mut s = quadsim_core::scenario::Scenario::paper();
    s.simulation.duration = duration;
    // A sample at every control instant: a per-sample allocation would add a thousand a second.
    s.simulation.log_rate_hz = 1000.0;
    // Every per-step path: elastic complete aero, model-matched counter-drag, adaptive
    // correction with the rigid-simple model, sensor noise.
    s.controller.acceleration_feedback = AccelerationFeedback::Adaptive {
        tolerance: 0.1,
        max_weight: 1.0,
        source: AdaptiveSource::Online,
    };
    s.controller.noise.attitude = 1e-5;
    let p = Prepared::new(&s).unwrap();
    let before = allocations();
    let m = if logged {
        let dir = std::env::temp_dir().join(format!("quadsim-no-alloc-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut csv = CsvRecorder::create(&dir.join(format!("{duration}.csv"))).unwrap();
        let mut mcap = McapRecorder::create(&dir.join(format!("{duration}.mcap")), "").unwrap();
        let m = p.run(
            &mut Tee(vec![&mut csv as &mut dyn Recorder, &mut mcap]),
            &mut |_| {},
        );
        csv.finish().unwrap();
        mcap.finish(Default::default(), &m).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        m
    } else {
        p.run(&mut NoRecorder, &mut |_| {})
    };
    let count = allocations() - before;
    assert!(m.max_torque[0] > 0.0);
    count
}

#[test]
fn the_closed_loop_allocates_per_run_not_per_step() {
    // One more simulated second is 1000 control steps and 10 000 RK4 steps: any allocation on
    // the per-step path would add thousands. What is left is per run (setup, the FFT of the
    // torque history, whose plan depends on its length).
    let (short, long) = (run_allocations(0.5, false), run_allocations(1.5, false));
    eprintln!("allocations per run: {short} (0.5 s), {long} (1.5 s)");
    assert!(long.abs_diff(short) < 200, "{short} vs {long}");
}

#[test]
fn a_logged_run_allocates_per_run_not_per_sample() {
    // One more simulated second is a thousand CSV rows and MCAP ticks; the MCAP recorder's
    // batches come back from its writer thread for reuse, so what is left is per run and per
    // batch still in flight.
    let (short, long) = (run_allocations(0.5, true), run_allocations(1.5, true));
    eprintln!("allocations per logged run: {short} (0.5 s), {long} (1.5 s)");
    assert!(long.abs_diff(short) < 200, "{short} vs {long}");
}
