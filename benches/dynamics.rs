//! One forward-dynamics evaluation (kinematics + force elements + ABA) of the paper's rigid
//! (10 DOF) and elastic (26 DOF) quadrotor, the elastic one again with every body on ABA's scalar
//! path (`elastic_26dof_scalar`: the lane groups' gain, measured in the same run), the bare
//! elastic tree's evaluation as an integrator's stage makes it and in full
//! (`bare_tree_evaluation`: the stage's gain, the same), and one RK4 step of the elastic one, plus
//! CRBA for scale. Compare the figures only within one run: the machine is shared.

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use quadsim_core::integrate::{Integrator, IntegratorConfig};
use quadsim_core::multibody::dynamics::{crba, forward_dynamics, forward_kinematics};
use quadsim_core::multibody::model::Lanes;
use quadsim_core::multibody::system::System;
use quadsim_core::rotorcraft::vehicle::VehicleParams;
use quadsim_core::Data;
use quadsim_suite::random_state;

fn bench_forward_dynamics(c: &mut Criterion) {
    let mut group = c.benchmark_group("forward_dynamics");
    for (name, params, lanes) in [
        ("rigid_10dof", VehicleParams::paper_rigid(), true),
        ("elastic_26dof", VehicleParams::paper(), true),
        ("elastic_26dof_scalar", VehicleParams::paper(), false),
    ] {
        let mut built = params.build().unwrap();
        if !lanes {
            built.model.lanes = Lanes::none(built.model.bodies.len());
        }
        let model = &built.model;
        let mut data = Data::new(model);
        let (q, v, tau, inputs) = random_state(model, 1, 5.0);
        group.bench_function(name, |b| {
            b.iter(|| {
                forward_dynamics(
                    model,
                    &mut data,
                    black_box(&q),
                    black_box(&v),
                    &tau,
                    &inputs,
                );
                black_box(data.qdd[0])
            })
        });
    }
    group.finish();
}

/// A bare tree's evaluation as an integrator's stage makes it (only the kinematics ABA and the
/// force elements read) against a full one, alternating two states so that neither is served
/// from the system's reuse of its last state.
fn bench_stage_evaluation(c: &mut Criterion) {
    let model = VehicleParams::paper().build().unwrap().model;
    let (q, v, tau, inputs) = random_state(&model, 1, 5.0);
    let (q2, v2, _, _) = random_state(&model, 2, 5.0);
    let mut system = System::passive(&model, tau, inputs).unwrap();
    let mut group = c.benchmark_group("bare_tree_evaluation");
    for (name, stage) in [("elastic_26dof_stage", true), ("elastic_26dof_full", false)] {
        let mut second = false;
        group.bench_function(name, |b| {
            b.iter(|| {
                second = !second;
                let (q, v) = if second { (&q2, &v2) } else { (&q, &v) };
                match stage {
                    true => system.evaluate_stage(black_box(q), black_box(v)),
                    false => system.evaluate(black_box(q), black_box(v)),
                }
                black_box(system.data.qdd[0])
            })
        });
    }
    group.finish();
}

fn bench_crba_and_step(c: &mut Criterion) {
    let model = VehicleParams::paper().build().unwrap().model;
    let (q, v, tau, inputs) = random_state(&model, 1, 5.0);
    let mut data = Data::new(&model);
    c.bench_function("crba_elastic_26dof", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(&q), black_box(&v));
            crba(&model, &mut data);
            black_box(data.mass_matrix[(0, 0)])
        })
    });
    let mut system = System::passive(&model, tau, inputs).unwrap();
    let dt = 1e-4;
    let mut stepper = Integrator::new(&model, IntegratorConfig::Rk4 { dt });
    let (mut qs, mut vs): (DVector<f64>, DVector<f64>) = (q.clone(), v.clone());
    let mut t = 0.0;
    c.bench_function("rk4_step_elastic_26dof", |b| {
        b.iter(|| {
            stepper
                .advance_to(&model, &mut system, t, &mut qs, &mut vs, t + dt)
                .unwrap();
            t += dt;
            black_box(qs[0])
        })
    });
}

criterion_group!(
    benches,
    bench_forward_dynamics,
    bench_stage_evaluation,
    bench_crba_and_step
);
criterion_main!(benches);
