//! The step loop does not touch the heap: a counting global allocator sees no allocation while
//! RK4 and DOPRI5 advance the elastic quadrotor (forces, springs, blade-element aerodynamics,
//! ABA, manifold updates).

// A global allocator is unsafe by nature; this test file is the only place the workspace
// allows it.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use quadsim_core::aero::{AeroParams, Aerodynamics};
use quadsim_core::integrate::{Integrator, IntegratorConfig};
use quadsim_core::sim;
use quadsim_core::vehicle::VehicleParams;
use quadsim_suite::random_state;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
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
    let model = vehicle.build().unwrap().compile().unwrap();
    let aero = Aerodynamics::new(&model, &vehicle, &AeroParams::default()).unwrap();
    let (mut q, mut v, tau, inputs) = random_state(&model, 5, 2.0);
    let mut system = sim::System::with_aero(&model, &aero, tau, inputs).unwrap();
    for config in [
        IntegratorConfig::Rk4 { dt: 1e-4 },
        IntegratorConfig::Dopri5 {
            rtol: 1e-8,
            atol: 1e-8,
            dt_max: 1e-3,
            dt_min: 1e-10,
        },
    ] {
        let mut stepper = Integrator::new(&model, config);
        // Warm up, then count.
        stepper
            .advance_to(&model, &mut system, 0.0, &mut q, &mut v, 1e-3)
            .unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        stepper
            .advance_to(&model, &mut system, 1e-3, &mut q, &mut v, 2e-2)
            .unwrap();
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{config:?} allocated {} times",
            after - before
        );
        assert!(stepper.stats.steps > 10);
    }
}
