//! The behaviour guard: every metric of every paper scenario (`scenarios/paper/`) and of every run
//! of the default sweep (`scenarios/sweeps/default.toml`) equals the committed baseline in
//! `tests/baseline/` to 1e-9 relative. Wall times are not metrics and are not stored.
//!
//! A refactor must leave this test green untouched. A change that moves the physics on purpose
//! regenerates the baseline with `QUADSIM_WRITE_BASELINE=1 cargo test --release --test
//! metrics_baseline` and says why, with the evidence, in its commit.
//!
//! Why 1e-9: the runs are deterministic and every metric is a pure function of the scenario; a
//! refactor that reorders floating-point sums moves metrics by a few ulps amplified over an 8 s
//! closed loop (seen: below 1e-12), while a real change of behaviour moves them by far more.
//!
//! **Relative to what.** A metric that is a vector (a per-axis error, a per-rotor torque) is
//! compared component by component against 1e-9 of the vector's largest component, as a
//! norm-wise relative error, and every number against at least [`ABSOLUTE_FLOOR`]. Why: some
//! components are zero in the physics and rounding in the numbers, and rounding has no
//! relative size: an X manoeuvre's lateral error (1e-9 m beside the 4e-2 m along X), a rigid
//! blade's tip deflection (1e-17 m). Component by component, a change that only reorders sums
//! moved those by 1e-5 relative and more (stop 24's sines, twice), and the baseline had to be
//! regenerated for rounding alone; against their vector's size, or a femtometre, they are the
//! same, and a change of behaviour still moves every metric by far more.

use std::path::{Path, PathBuf};

use quadsim_core::scenario::{NoRecorder, Prepared};
use quadsim_io::{scenario_file, sweep::Sweep};
use rayon::prelude::*;
use serde_json::{Map, Value};

const RELATIVE_TOLERANCE: f64 = 1e-9;

/// The smallest difference that counts, in the metrics' SI units (m, rad, N m, s): a
/// femtometre, below anything the physics resolves and above the rounding of quantities that
/// are zero in it.
const ABSOLUTE_FLOOR: f64 = 1e-15;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The metrics of every named scenario, as JSON, computed in parallel.
fn metrics_of(scenarios: Vec<(String, quadsim_core::scenario::Scenario)>) -> Map<String, Value> {
    scenarios
        .into_par_iter()
        .map(|(name, s)| {
            let m = Prepared::new(&s)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .run(&mut NoRecorder, &mut |_| {});
            (name, serde_json::to_value(m).expect("metrics serialise"))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

fn paper_metrics() -> Map<String, Value> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios/paper"))
        .expect("scenarios/paper exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    metrics_of(
        files
            .iter()
            .map(|f| {
                let (s, _) = scenario_file::load(Some(f)).unwrap_or_else(|e| panic!("{e}"));
                let name = f.file_stem().expect("file name").to_string_lossy().into();
                (name, s)
            })
            .collect(),
    )
}

/// The default sweep's runs, named by their axis values (stable under changes to the run id).
fn sweep_metrics() -> Map<String, Value> {
    let sweep = Sweep::load(&root().join("scenarios/sweeps/default.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    metrics_of(
        sweep
            .runs()
            .map(|r| {
                let label = sweep
                    .keys
                    .iter()
                    .zip(&r.values)
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(" ");
                (label, sweep.scenario(&r).unwrap())
            })
            .collect(),
    )
}

/// Every difference between `expected` and `actual` beyond the tolerance, with its JSON path.
fn differences(path: &str, expected: &Value, actual: &Value, out: &mut Vec<String>) {
    compare(path, expected, actual, 0.0, out);
}

/// [`differences`], a number being measured against `scale` (its vector's largest
/// component, or zero) as well as against itself.
fn compare(path: &str, expected: &Value, actual: &Value, scale: f64, out: &mut Vec<String>) {
    match (expected, actual) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            let size = a.abs().max(b.abs()).max(scale);
            // False for NaN on either side: a difference.
            let within = (a - b).abs() <= (RELATIVE_TOLERANCE * size).max(ABSOLUTE_FLOOR);
            if !within {
                out.push(format!("{path}: baseline {a:e}, now {b:e}"));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            for (k, va) in a {
                match b.get(k) {
                    Some(vb) => compare(&format!("{path}.{k}"), va, vb, 0.0, out),
                    None => out.push(format!("{path}.{k}: missing now")),
                }
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                out.push(format!("{path}.{k}: not in the baseline"));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            // A vector of numbers: its largest component, on either side, is every
            // component's scale.
            let scale = a
                .iter()
                .chain(b)
                .filter_map(Value::as_f64)
                .fold(0.0, |m: f64, x| m.max(x.abs()));
            for (i, (va, vb)) in a.iter().zip(b).enumerate() {
                compare(&format!("{path}[{i}]"), va, vb, scale, out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{path}: baseline {a}, now {b}")),
    }
}

fn check_against(file: &Path, actual: Map<String, Value>) {
    let actual = Value::Object(actual);
    if std::env::var_os("QUADSIM_WRITE_BASELINE").is_some() {
        let text = serde_json::to_string_pretty(&actual).expect("serialisable") + "\n";
        std::fs::write(file, text).expect("baseline written");
        return;
    }
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (write it with QUADSIM_WRITE_BASELINE=1)",
            file.display()
        )
    });
    let expected: Value = serde_json::from_str(&text).expect("baseline is JSON");
    let mut diffs = Vec::new();
    differences("", &expected, &actual, &mut diffs);
    assert!(
        diffs.is_empty(),
        "{} metrics differ from {}:\n{}",
        diffs.len(),
        file.display(),
        diffs.join("\n")
    );
}

#[test]
fn paper_scenarios_match_the_baseline() {
    check_against(
        &root().join("tests/baseline/paper_scenarios.json"),
        paper_metrics(),
    );
}

#[test]
fn default_sweep_matches_the_baseline() {
    check_against(
        &root().join("tests/baseline/default_sweep.json"),
        sweep_metrics(),
    );
}

#[test]
fn the_comparison_ignores_rounding_of_zero_components_and_catches_real_changes() {
    // A run's metrics: the along-track and lateral errors of an X manoeuvre (the lateral one
    // rounding), a rigid blade's tip deflection (rounding) and a torque.
    let metrics = |along: f64, lateral: f64, tip: f64, torque: f64| {
        serde_json::json!({
            "max_error": [along, lateral, 9.0e-5],
            "max_tip_deflection": tip,
            "torque": torque,
        })
    };
    let base = metrics(0.04, 2.5e-9, 1.5e-17, 0.0562);
    let count = |now: Value| {
        let mut out = Vec::new();
        differences("", &base, &now, &mut out);
        out.len()
    };
    // Rounding that moves the zero components by 1e-5 and 60 % of themselves: the same.
    assert_eq!(count(metrics(0.04, 2.50002e-9, 6e-18, 0.0562)), 0);
    // A change of behaviour: the along-track error by 1e-7, the torque by 1e-8 of itself.
    assert_eq!(count(metrics(0.040000004, 2.5e-9, 1.5e-17, 0.0562)), 1);
    assert_eq!(count(metrics(0.04, 2.5e-9, 1.5e-17, 0.0562000006)), 1);
    // A lateral error that moves by more than 1e-9 of the vector, and a deflection that grows
    // beyond 1e-15 m.
    assert_eq!(count(metrics(0.04, 1e-10, 2e-15, 0.0562)), 2);
}
