//! Property test over whole scenarios: random vehicle shapes (2-12 rotors, 1-6 blades, rigid or
//! 2-10 segments), random model choices, and random values within and just outside the ranges
//! of the numeric keys, each run for a few control periods through the same path as a scenario
//! file (TOML value → validation → preparation → run). Every case must end as completed,
//! diverged, or a named error: never a panic, never past a time bound. A fraction of the small
//! vehicles also goes through the linearisation and modal analysis.
//!
//! The case count is `QUADSIM_FUZZ_CASES` (default 10 000); the seed `QUADSIM_FUZZ_SEED`
//! (default 1). A failing case prints its scenario as TOML, ready to save and rerun;
//! `QUADSIM_FUZZ_SLOW=1` prints every case that takes over 0.5 s.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use quadsim_core::math::rng::SplitMix64;
use quadsim_core::scenario::linear::{linearize_scenario, OperatingPoint};
use quadsim_core::scenario::{NoRecorder, Prepared, Status};
use quadsim_io::scenario_file::set_key as set;
use rayon::prelude::*;
use toml::Value;

/// A case that takes longer than this is a hang, not slowness: the largest vehicle here runs its
/// few periods in well under a second.
const TIME_BOUND: Duration = Duration::from_secs(60);

/// Numeric keys with their usual range (lo, hi) and whether they are integers.
const NUMERIC: &[(&str, f64, f64, bool)] = &[
    ("vehicle.structure_mass", 0.1, 5.0, false),
    ("vehicle.arm_length", 0.05, 1.0, false),
    ("vehicle.rotor_mass", 0.01, 0.2, false),
    ("vehicle.rotor_spin_inertia", 1e-5, 1e-3, false),
    ("vehicle.blade_root_radius", 0.0, 0.1, false),
    ("vehicle.blade_length", 0.02, 0.2, false),
    ("vehicle.blade_chord", 0.005, 0.05, false),
    ("vehicle.blade_thickness", 3e-4, 5e-3, false),
    ("vehicle.blade_pitch", 0.02, 0.5, false),
    ("vehicle.hinge_stiffness", 0.01, 1.0, false),
    ("vehicle.hinge_damping", 0.0, 0.01, false),
    ("vehicle.gravity", 0.0, 20.0, false),
    ("aero.air_density", 0.0, 2.0, false),
    ("aero.lift_coefficient_zero", -0.5, 0.5, false),
    ("aero.lift_slope", 0.0, 7.0, false),
    ("aero.profile_drag", 0.0, 0.1, false),
    ("aero.stall_angle", 0.05, 1.5, false),
    ("aero.gauss_points", 1.0, 16.0, true),
    ("aero.structure_drag", 0.0, 0.1, false),
    ("controller.rate_hz", 100.0, 2000.0, false),
    ("controller.max_torque", 0.01, 1.0, false),
    ("controller.gains.k1_theta", -1.0, 2.0, false),
    ("controller.gains.k2_z", -1.0, 2.0, false),
    ("controller.gains.kd1_x", -1.0, 8.0, false),
    ("controller.noise.position", 0.0, 0.01, false),
    ("controller.noise.angular_acceleration", 0.0, 1.0, false),
    ("simulation.dt", 1e-5, 1e-3, false),
    ("simulation.log_rate_hz", 1.0, 1000.0, false),
    ("simulation.divergence_limit", 0.01, 100.0, false),
    ("simulation.settle_band", 0.001, 0.1, false),
];

/// A value inside [lo, hi] most of the time, else just outside it or a degenerate one.
fn number(rng: &mut SplitMix64, lo: f64, hi: f64, integer: bool) -> Value {
    let u = rng.next_f64();
    let x = match (rng.next_f64() * 20.0) as u32 {
        0 => lo - (hi - lo) * 0.01 - 1e-9,
        1 => hi + (hi - lo) * 0.01,
        2 => [0.0, -1.0, 1e300, -0.0][(u * 4.0) as usize % 4],
        3 if !integer => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][(u * 3.0) as usize % 3],
        _ => lo + (hi - lo) * u,
    };
    if integer {
        Value::Integer(x.clamp(-1e9, 1e9).round() as i64)
    } else {
        Value::Float(x)
    }
}

fn pick<'a>(rng: &mut SplitMix64, xs: &[&'a str]) -> &'a str {
    xs[((rng.next_f64() * xs.len() as f64) as usize).min(xs.len() - 1)]
}

fn parse(text: &str) -> Value {
    text.parse::<toml::Table>()
        .map(Value::Table)
        .expect("valid")
}

/// One random scenario, as the TOML table a user could have written.
fn case(rng: &mut SplitMix64) -> Value {
    let mut s = Value::Table(Default::default());
    let rotors = 2 + (rng.next_f64() * 11.0) as i64;
    let blades = 1 + (rng.next_f64() * 6.0) as i64;
    let segments = (rng.next_f64() * 11.0) as usize;
    set(&mut s, "vehicle.rotor_count", Value::Integer(rotors));
    set(&mut s, "vehicle.blade_count", Value::Integer(blades));
    let structure = if segments < 2 {
        parse("type = \"rigid\"")
    } else {
        let raw: Vec<f64> = (0..segments).map(|_| 0.2 + rng.next_f64()).collect();
        let sum: f64 = raw.iter().sum();
        let mut fractions: Vec<f64> = raw.iter().map(|x| x / sum).collect();
        let head: f64 = fractions[..segments - 1].iter().sum();
        fractions[segments - 1] = 1.0 - head;
        let mut t = toml::Table::new();
        t.insert("type".into(), Value::String("elastic".into()));
        t.insert(
            "segments".into(),
            Value::Array(fractions.into_iter().map(Value::Float).collect()),
        );
        Value::Table(t)
    };
    set(&mut s, "vehicle.blade_structure", structure);
    let elastic = segments >= 2;
    let models: &[&str] = if elastic {
        &["none", "simple", "complete", "elastic_complete"]
    } else {
        &["none", "simple", "complete"]
    };
    let model = pick(rng, models);
    set(&mut s, "aero.model", Value::String(model.into()));
    set(
        &mut s,
        "aero.drag_model",
        Value::String(pick(rng, &["rotor_moment", "in_plane"]).into()),
    );
    let kind = if rotors % 2 == 0 && rotors >= 4 && rng.next_f64() < 0.7 {
        "pva"
    } else {
        "none"
    };
    set(&mut s, "controller.kind", Value::String(kind.into()));
    let feedback = match pick(rng, &["measured", "low_pass", "adaptive"]) {
        "low_pass" => "type = \"low_pass\"\ncutoff_hz = 30.0",
        "adaptive" => "type = \"adaptive\"\ntolerance = 0.05\nmax_weight = 0.9",
        _ => "type = \"measured\"",
    };
    set(&mut s, "controller.acceleration_feedback", parse(feedback));
    // DOPRI5 only on rigid or coarse blades: short hinged segments make modes of 1e5-1e6 /s,
    // and an explicit adaptive method then takes microsecond steps (30 s of wall time for 5 ms
    // simulated on 10 segments: slow, bounded, and why ROS2 is the default).
    let integrators: &[&str] = if segments <= 3 {
        &["ros2", "rk4", "dopri5"]
    } else {
        &["ros2", "rk4"]
    };
    set(
        &mut s,
        "simulation.integrator",
        Value::String(pick(rng, integrators).into()),
    );
    if rng.next_f64() < 0.3 {
        let w: Vec<Value> = (0..3)
            .map(|_| Value::Float(4.0 * rng.next_f64() - 2.0))
            .collect();
        set(&mut s, "aero.wind", Value::Array(w));
    }
    // One to four numeric keys off their defaults.
    let mut rate = 1000.0;
    for _ in 0..1 + (rng.next_f64() * 4.0) as usize {
        let (key, lo, hi, integer) =
            NUMERIC[((rng.next_f64() * NUMERIC.len() as f64) as usize).min(NUMERIC.len() - 1)];
        let v = number(rng, lo, hi, integer);
        if key == "controller.rate_hz" {
            rate = v.as_float().unwrap_or(rate);
        }
        set(&mut s, key, v);
    }
    // A few control periods (and at most the step's control period, else the dt check fires
    // first every time).
    let periods = 2.0 + (rng.next_f64() * 4.0).floor();
    let duration = if rate.is_finite() && rate > 0.0 {
        periods / rate
    } else {
        0.004
    };
    set(&mut s, "simulation.duration", Value::Float(duration));
    if s.get("simulation").and_then(|t| t.get("dt")).is_none() && rate.is_finite() && rate > 0.0 {
        set(
            &mut s,
            "simulation.dt",
            Value::Float((1.0 / rate).min(5e-4)),
        );
    }
    if kind == "none" && rng.next_f64() < 0.5 {
        let torques = (0..rotors)
            .map(|i| Value::Float(if i % 2 == 0 { 0.05 } else { -0.05 }))
            .collect();
        set(&mut s, "controller.constant_torques", Value::Array(torques));
    }
    s
}

#[derive(Debug)]
enum Outcome {
    Rejected,
    NotPrepared,
    Completed,
    Diverged,
}

fn run_case(value: &Value, with_modes: bool) -> Result<Outcome, String> {
    let scenario = match quadsim_io::scenario_file::from_value(value.clone(), "<fuzz>", &|_| None) {
        Ok(s) => s,
        Err(e) => {
            let msg = e.to_string();
            return if msg.len() > "<fuzz>: ".len() + 10 {
                Ok(Outcome::Rejected)
            } else {
                Err(format!("an error without a message: '{msg}'"))
            };
        }
    };
    let prepared = match Prepared::new(&scenario) {
        Ok(p) => p,
        Err(e) => {
            return if e.to_string().len() > 20 {
                Ok(Outcome::NotPrepared)
            } else {
                Err(format!("an error without a message: '{e}'"))
            };
        }
    };
    if with_modes {
        for point in [OperatingPoint::Rest, OperatingPoint::Hover] {
            if let Ok(l) = linearize_scenario(&scenario, point) {
                // Either way it must end: modes or a named error.
                let _ = l.modes();
            }
        }
    }
    let metrics = prepared.run(&mut NoRecorder, &mut |_| {});
    Ok(match metrics.status {
        Status::Completed => Outcome::Completed,
        Status::Diverged { reason, .. } if !reason.is_empty() => Outcome::Diverged,
        Status::Diverged { .. } => return Err("diverged without a reason".into()),
    })
}

#[test]
fn random_scenarios_end_as_completed_diverged_or_a_named_error() {
    let cases: usize = std::env::var("QUADSIM_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let seed: u64 = std::env::var("QUADSIM_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let counts: [AtomicUsize; 4] = Default::default();
    let modes_checked = AtomicUsize::new(0);
    // The panics caught below are failures, reported with their case; keep the default hook's
    // backtrace noise out of the log.
    std::panic::set_hook(Box::new(|_| {}));
    let failures: Vec<String> = (0..cases)
        .into_par_iter()
        .filter_map(|i| {
            let mut rng = SplitMix64::new(seed.wrapping_mul(0x9E37_79B9).wrapping_add(i as u64));
            let value = case(&mut rng);
            let small = value["vehicle"]["rotor_count"].as_integer().unwrap_or(0)
                * value["vehicle"]["blade_count"].as_integer().unwrap_or(0)
                <= 12;
            let with_modes = small && i % 10 == 0;
            let started = Instant::now();
            let result = catch_unwind(AssertUnwindSafe(|| run_case(&value, with_modes)));
            let took = started.elapsed();
            let text = toml::to_string(&value).unwrap_or_default();
            if std::env::var("QUADSIM_FUZZ_SLOW").is_ok() && took.as_secs_f64() > 0.5 {
                eprintln!(
                    "SLOW {took:?} {:?} modes={with_modes}\n{text}",
                    result
                        .as_ref()
                        .map(|r| r.as_ref().map(|o| format!("{o:?}")))
                );
            }
            match result {
                Ok(Ok(o)) if took <= TIME_BOUND => {
                    let slot = match o {
                        Outcome::Rejected => 0,
                        Outcome::NotPrepared => 1,
                        Outcome::Completed => 2,
                        Outcome::Diverged => 3,
                    };
                    counts[slot].fetch_add(1, Ordering::Relaxed);
                    if with_modes {
                        modes_checked.fetch_add(1, Ordering::Relaxed);
                    }
                    None
                }
                Ok(Ok(_)) => Some(format!("case {i} took {took:?}:\n{text}")),
                Ok(Err(e)) => Some(format!("case {i}: {e}:\n{text}")),
                Err(p) => Some(format!(
                    "case {i} panicked: {}\n{text}",
                    quadsim_io::sweep::panic_message(&*p)
                )),
            }
        })
        .collect();
    let _ = std::panic::take_hook();
    let c: Vec<usize> = counts.iter().map(|a| a.load(Ordering::Relaxed)).collect();
    println!(
        "{cases} cases: {} rejected at validation, {} not prepared (named error), {} completed, {} diverged; modes computed for {}",
        c[0],
        c[1],
        c[2],
        c[3],
        modes_checked.load(Ordering::Relaxed)
    );
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed; the first:\n{}",
        failures.len(),
        failures
            .iter()
            .take(3)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n---\n")
    );
    // The generator must reach every outcome, or it tests less than it claims.
    assert!(c.iter().all(|&n| n > 0), "outcomes {c:?}");
}
