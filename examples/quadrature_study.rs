//! The quadrature study of `docs/performance.md`: how many Gauss-Legendre points per blade
//! element the aerodynamics need. Each case runs with 1, 2, 3, 4, 6 and 8 points against the
//! same case with 16, at its own integrator and step, so the differences are the quadrature's
//! alone. The cases: every paper scenario (the first 10 s), the hexacopter, and the paper's
//! rigid and elastic complete 1 m X cases (Fig. 11, 6 s) with each induced-inflow model.
//!
//! ```sh
//! cargo run --release --example quadrature_study -- docs/quadrature.csv
//! ```
//!
//! Prints a Markdown table and writes the same rows as CSV. Per run: the largest position and
//! flap-angle differences from the 16-point run at the control instants, the RMS of the
//! control-torque difference, and the torque-oscillation metric's largest difference over the
//! rotors relative to the reference's largest (blank where the reference has no oscillation,
//! below 1e-9 N m). The default of [`AeroParams::quadrature_points`] is starred.
//!
//! [`AeroParams::quadrature_points`]: quadsim_core::rotorcraft::aero::AeroParams::quadrature_points

use std::path::Path;

use quadsim_core::rotorcraft::aero::InflowModel;
use quadsim_core::scenario::{Scenario, Status};
use quadsim_suite::study::{load, max_diff, paper_case, rms_diff, simulate};
use rayon::prelude::*;

const POINTS: [usize; 6] = [1, 2, 3, 4, 6, 8];
const REFERENCE_POINTS: usize = 16;

/// `s` with `n` points per element, every control instant logged.
fn with_points(s: &Scenario, n: usize) -> Scenario {
    let mut s = s.clone();
    s.aero.gauss_points = Some(n);
    s.simulation.log_rate_hz = s.controller.rate_hz;
    s
}

fn cases() -> Vec<(String, Scenario)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios/paper"))
        .expect("scenarios/paper exists")
        .map(|e| {
            e.expect("readable entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|f| f.ends_with(".toml"))
        .collect();
    files.sort();
    let mut cases: Vec<(String, Scenario)> = files
        .iter()
        .map(|f| {
            (
                f.trim_end_matches(".toml").to_string(),
                paper_case(f, Some(10.0)),
            )
        })
        .collect();
    let mut hexacopter = load(&root.join("scenarios/vehicles/hexacopter.toml"));
    hexacopter.simulation.duration = hexacopter.simulation.duration.min(10.0);
    cases.push(("hexacopter".into(), hexacopter));
    for file in ["fig11_rigid_complete.toml", "fig11_elastic_complete.toml"] {
        for (name, inflow) in [
            ("uniform", InflowModel::Uniform),
            ("pitt_peters", InflowModel::PittPeters),
            ("bemt", InflowModel::Bemt),
        ] {
            let mut s = paper_case(file, Some(6.0));
            s.aero.inflow = inflow;
            cases.push((
                format!("{}, {name} inflow", file.trim_end_matches(".toml")),
                s,
            ));
        }
    }
    cases
}

fn main() {
    let csv_path = std::env::args().nth(1);
    let mut csv = String::from(
        "case,gauss_points,default,max_position_diff_m,max_flap_diff_rad,torque_rms_diff_Nm,oscillation_rel_diff\n",
    );
    println!("| case | points | max position diff (m) | max flap diff (rad) | torque RMS diff (N m) | oscillation diff |");
    println!("|---|---|---|---|---|---|");
    for (name, base) in cases() {
        let default = base.aero.quadrature_points();
        let mut jobs = vec![with_points(&base, REFERENCE_POINTS)];
        jobs.extend(POINTS.iter().map(|&n| with_points(&base, n)));
        let out: Vec<_> = jobs.par_iter().with_max_len(1).map(simulate).collect();
        let reference = &out[0];
        let osc_ref = &reference.metrics.torque_oscillation_rms;
        let osc_scale = osc_ref.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        for (&n, o) in POINTS.iter().zip(&out[1..]) {
            let star = if n == default { "*" } else { "" };
            if let Status::Diverged { time, reason } = &o.metrics.status {
                println!("| {name} | {n}{star} (diverged at {time} s: {reason}) | | | | |");
                csv.push_str(&format!("\"{name}\",{n},{},,,,\n", n == default));
                continue;
            }
            let osc = if osc_scale > 1e-9 {
                let d = o
                    .metrics
                    .torque_oscillation_rms
                    .iter()
                    .zip(osc_ref)
                    .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
                format!("{:.1e}", d / osc_scale)
            } else {
                String::new()
            };
            let row = (
                max_diff(&o.series.pos, &reference.series.pos),
                max_diff(&o.series.flap, &reference.series.flap),
                rms_diff(&o.series.torque, &reference.series.torque),
            );
            println!(
                "| {name} | {n}{star} | {:.1e} | {:.1e} | {:.1e} | {osc} |",
                row.0, row.1, row.2
            );
            csv.push_str(&format!(
                "\"{name}\",{n},{},{},{},{},{osc}\n",
                n == default,
                row.0,
                row.1,
                row.2
            ));
        }
    }
    if let Some(p) = csv_path {
        std::fs::write(&p, csv).expect("CSV written");
    }
}
