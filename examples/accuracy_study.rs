//! The integrator accuracy study of `docs/performance.md`: each integrator and step against a
//! reference (RK4 at dt = 1e-5 s) on the paper's 1 m X case (elastic complete, paper dampers,
//! adaptive correction; Figs. 13-14), on the first 20 s of the helix (Figs. 17 and 19), on
//! the rigid simple 1 m X case (Fig. 11), where no joint is sprung, and on the default sweep's
//! model (eq. (6) dampers) at its best gains with its stiffest and softest blades (CFRP, ABS),
//! for the step that sweep may take.
//!
//! ```sh
//! cargo run --release --example accuracy_study -- docs/accuracy.csv
//! cargo run --release --example accuracy_study -- mine.csv my_vehicle.toml   # your own cases
//! ```
//!
//! Scenario files after the CSV path replace the built-in cases: the same integrators and
//! steps against the same reference, for a vehicle of your own (the default step's bounds are
//! the built-in cases'; a stiffer blade or another rotor may need a smaller step).
//!
//! Prints a Markdown table and writes the same rows as CSV. Per run: the largest position error
//! and flap-angle error against the reference at the control instants, the RMS of the
//! control-torque difference, the relative error of the torque-oscillation metric (largest over
//! rotors), the largest rotor-azimuth error (the phase drift that metric depends on,
//! docs/physics.md §6), the observed order of the flap-angle error from the previous (twice larger) step of
//! the same method, the wall time and the real-time factor. Runs go in parallel, so wall times
//! are indicative only; `cargo bench` measures speed.

use std::path::Path;

use quadsim_core::scenario::{IntegratorKind, Scenario, Status};
use quadsim_io::sweep::Sweep;
use quadsim_suite::study::{load, max_diff, paper_case, rms_diff, simulate, Outcome};
use rayon::prelude::*;

fn with(s: &Scenario, kind: IntegratorKind, dt: f64, rtol: f64) -> Scenario {
    let mut s = s.clone();
    s.simulation.integrator = kind;
    s.simulation.dt = Some(dt);
    if kind == IntegratorKind::Dopri5 {
        s.simulation.rtol = rtol;
        s.simulation.atol = rtol;
    }
    // Every control instant is compared.
    s.simulation.log_rate_hz = s.controller.rate_hz;
    s
}

/// The default sweep's run at its best gains (k1θ = 0.3, k2θ = 0.4, k3θ = 0.005) with `material`.
fn sweep_case(material: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sweeps/default.toml");
    let sweep = Sweep::load(&path).expect("the default sweep");
    let want = ["0.3", "0.4", "0.005", material];
    let run = sweep
        .runs()
        .find(|r| {
            r.values
                .iter()
                .zip(want)
                .all(|(v, w)| v.to_string().trim_matches('"') == w)
        })
        .expect("the sweep has this run");
    sweep.scenario(&run).expect("validated with the sweep")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let csv_path = args.first().cloned();
    let cases: Vec<(String, Scenario)> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|f| (f.clone(), load(Path::new(f))))
            .collect()
    } else {
        vec![
            (
                "1 m X (Figs. 13-14)".into(),
                paper_case("fig13_elastic_corrected.toml", None),
            ),
            (
                "helix, first 20 s (Figs. 17, 19)".into(),
                paper_case("fig17_helix.toml", Some(20.0)),
            ),
            (
                "1 m X, rigid simple (Fig. 11)".into(),
                paper_case("fig11_rigid_simple.toml", None),
            ),
            ("default sweep, best run, CFRP".into(), sweep_case("cfrp")),
            ("default sweep, best gains, ABS".into(), sweep_case("abs")),
        ]
    };
    let variants: Vec<(String, IntegratorKind, f64, f64)> = [
        ("RK4", IntegratorKind::Rk4, 1e-4, 0.0),
        ("RK4", IntegratorKind::Rk4, 5e-5, 0.0),
        ("DOPRI5 rtol 1e-6", IntegratorKind::Dopri5, 1e-3, 1e-6),
        ("ROS2", IntegratorKind::Ros2, 1e-3, 0.0),
        ("ROS2", IntegratorKind::Ros2, 5e-4, 0.0),
        ("ROS2", IntegratorKind::Ros2, 2.5e-4, 0.0),
        ("ROS2", IntegratorKind::Ros2, 1.25e-4, 0.0),
        ("ROS2", IntegratorKind::Ros2, 6.25e-5, 0.0),
    ]
    .into_iter()
    .map(|(n, k, dt, r)| (n.to_string(), k, dt, r))
    .collect();
    let mut csv = String::from(
        "case,integrator,dt_s,max_position_error_m,max_flap_error_rad,torque_rms_error_Nm,oscillation_rel_error,max_azimuth_error_rad,observed_order_flap,wall_s,real_time_factor\n",
    );
    println!("| case | integrator | dt (s) | max position error (m) | max flap error (rad) | torque RMS error (N m) | oscillation error | max azimuth error (rad) | observed order (flap) | wall (s) | × real time |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, base) in &cases {
        let mut jobs: Vec<Scenario> = vec![with(base, IntegratorKind::Rk4, 1e-5, 0.0)];
        jobs.extend(variants.iter().map(|(_, k, dt, r)| with(base, *k, *dt, *r)));
        let out: Vec<Outcome> = jobs.par_iter().with_max_len(1).map(simulate).collect();
        let reference = &out[0];
        let osc_ref = &reference.metrics.torque_oscillation_rms;
        let mut previous: Option<(&str, f64, f64)> = None;
        for ((label, _, dt, _), o) in variants.iter().zip(&out[1..]) {
            // A run that stopped early has no errors to compare: say where and why it stopped.
            if let Status::Diverged { time, reason } = &o.metrics.status {
                println!(
                    "| {name} | {label} (diverged at {time} s: {reason}) | {dt:.3e} | | | | | | | {:.2} | |",
                    o.wall
                );
                csv.push_str(&format!(
                    "\"{name}\",{label} (diverged),{dt},,,,,,,{},\n",
                    o.wall
                ));
                previous = None;
                continue;
            }
            let osc = o
                .metrics
                .torque_oscillation_rms
                .iter()
                .zip(osc_ref)
                .map(|(a, b)| ((a - b) / b).abs())
                .fold(0.0, f64::max);
            let row = (
                max_diff(&o.series.pos, &reference.series.pos),
                max_diff(&o.series.flap, &reference.series.flap),
                rms_diff(&o.series.torque, &reference.series.torque),
                osc,
                max_diff(&o.series.azimuth, &reference.series.azimuth),
                o.wall,
                o.metrics.simulated_time / o.wall,
            );
            // Order from the previous row when it is the same method at twice the step.
            let order = match previous {
                Some((l, d, e)) if l == label && (d / dt - 2.0).abs() < 1e-9 && row.1 > 0.0 => {
                    format!("{:.2}", (e / row.1).log2())
                }
                _ => String::new(),
            };
            previous = Some((label, *dt, row.1));
            println!(
                "| {name} | {label} | {dt:.3e} | {:.2e} | {:.2e} | {:.2e} | {:.2}% | {:.1e} | {order} | {:.2} | {:.1} |",
                row.0, row.1, row.2, 100.0 * row.3, row.4, row.5, row.6
            );
            csv.push_str(&format!(
                "\"{name}\",{label},{dt},{},{},{},{},{},{order},{},{}\n",
                row.0, row.1, row.2, row.3, row.4, row.5, row.6
            ));
        }
        println!(
            "| {name} | reference: RK4 | 1.000e-5 | | | | | | | {:.2} | {:.2} |",
            reference.wall,
            reference.metrics.simulated_time / reference.wall
        );
    }
    if let Some(p) = csv_path {
        std::fs::write(&p, csv).expect("CSV written");
    }
}
