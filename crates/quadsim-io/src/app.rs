//! The application layer: what the command line and the Python module both do, written once.
//! They only parse their arguments, call these, and format the results.

use std::path::{Path, PathBuf};

use quadsim_core::rotorcraft::blade::flap_dynamics;
use quadsim_core::rotorcraft::vehicle::BladeStructure;
use quadsim_core::scenario::linear::{linearize_scenario, LinearizedVehicle, OperatingPoint};
use quadsim_core::scenario::step::{choose, method_name, one_step_radius, MANOEUVRE_SPEED};
use quadsim_core::scenario::{IntegratorKind, Prepared, Scenario, SimulationParams};

use crate::linear_export::{linear_json, linear_mat};
use crate::sweep::Sweep;
use crate::IoError;

/// The built-in default sweep (`scenarios/sweeps/default.toml`): the paper quadrotor's pitch
/// gains × blade material on the 1 m X displacement.
pub const DEFAULT_SWEEP: &str = include_str!("../../../scenarios/sweeps/default.toml");

/// Where [`DEFAULT_SWEEP`] comes from, for messages.
pub const DEFAULT_SWEEP_ORIGIN: &str = "built-in default sweep (scenarios/sweeps/default.toml)";

/// The sweep file at `path`, or the built-in default sweep.
pub fn sweep_or_default(path: Option<&Path>) -> Result<Sweep, IoError> {
    match path {
        Some(p) => Sweep::load(p),
        None => default_sweep(),
    }
}

/// The sweep in TOML `text` (relative paths resolved from the working directory), or the
/// built-in default sweep.
pub fn sweep_text_or_default(text: Option<&str>, origin: &str) -> Result<Sweep, IoError> {
    match text {
        Some(t) => Sweep::parse(t, origin, Path::new(".")),
        None => default_sweep(),
    }
}

fn default_sweep() -> Result<Sweep, IoError> {
    Sweep::parse(DEFAULT_SWEEP, DEFAULT_SWEEP_ORIGIN, Path::new("."))
}

/// The worker count for `jobs`: 0 means every core.
pub fn resolve_jobs(jobs: usize) -> usize {
    if jobs == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        jobs
    }
}

/// The operating point called `name` ("hover" or "rest").
pub fn operating_point(name: &str) -> Result<OperatingPoint, IoError> {
    match name {
        "hover" => Ok(OperatingPoint::Hover),
        "rest" => Ok(OperatingPoint::Rest),
        other => Err(IoError::Parse {
            origin: "at".into(),
            message: format!("'{other}' is not an operating point; use 'hover' or 'rest'"),
        }),
    }
}

/// What an operating point is, in words, for reports and file headers.
pub fn operating_point_label(point: OperatingPoint) -> &'static str {
    match point {
        OperatingPoint::Hover => "hover trim",
        OperatingPoint::Rest => "rest: not rotating, vacuum, no gravity",
    }
}

/// The linear model written by [`write_linear_model`].
pub struct LinearFiles {
    /// The model.
    pub model: LinearizedVehicle,
    /// The JSON file.
    pub json: PathBuf,
    /// The MATLAB v5 file.
    pub mat: PathBuf,
}

/// Linearises `scenario` about `point` and writes `out`.json and `out`.mat. A `.json` or `.mat`
/// extension of `out` is replaced; anything else after a dot is part of the name
/// (`run_1.5ms` gives `run_1.5ms.json`).
pub fn write_linear_model(
    scenario: &Scenario,
    point: OperatingPoint,
    out: &Path,
) -> Result<LinearFiles, IoError> {
    let model = linearize_scenario(scenario, point).map_err(|e| IoError::Invalid {
        origin: format!("linearising about {}", operating_point_label(point)),
        line: None,
        error: Box::new(e),
    })?;
    let base = match out.extension().and_then(|e| e.to_str()) {
        Some("json" | "mat") => out.with_extension(""),
        _ => out.to_path_buf(),
    };
    let with_extension = |ext: &str| {
        let mut name = base.clone().into_os_string();
        name.push(format!(".{ext}"));
        PathBuf::from(name)
    };
    let (json, mat) = (with_extension("json"), with_extension("mat"));
    let write = |p: &Path, bytes: &[u8]| {
        std::fs::write(p, bytes).map_err(|error| IoError::File {
            path: p.display().to_string(),
            error,
        })
    };
    write(
        &json,
        linear_json(&model.linear, operating_point_label(point)).as_bytes(),
    )?;
    write(&mat, &linear_mat(&model.linear))?;
    Ok(LinearFiles { model, json, mat })
}

/// A scenario setting as the scenario file writes it: `"elastic_complete"` for a model choice,
/// `adaptive (tolerance = 0.05, max_weight = 0.9)` for a tagged table, rather than Rust's
/// `Debug` text, so that a summary reads in the user's own words.
pub fn setting_text<T: serde::Serialize>(x: &T) -> String {
    fn text(v: &serde_json::Value) -> String {
        match v {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Object(m) => {
                let fields: Vec<String> = m
                    .iter()
                    .filter(|(k, _)| k.as_str() != "type")
                    .map(|(k, v)| format!("{k} = {}", text(v)))
                    .collect();
                match (m.get("type"), fields.is_empty()) {
                    (Some(t), true) => text(t),
                    (Some(t), false) => format!("{} ({})", text(t), fields.join(", ")),
                    (None, _) => format!("{{ {} }}", fields.join(", ")),
                }
            }
            other => other.to_string(),
        }
    }
    serde_json::to_value(x)
        .map(|v| text(&v))
        .unwrap_or_else(|e| format!("<{e}>"))
}

/// Things in a valid scenario that are probably not what the user meant.
pub fn scenario_warnings(s: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    let end = s.reference.end_time();
    if end > s.simulation.duration {
        out.push(format!(
            "the reference comes to rest at t = {end} s, after the run ends (simulation.duration = {} s): the run stops before the manoeuvre is over",
            s.simulation.duration
        ));
    }
    out
}

/// Why a run diverged, as far as can be told, for the user:
///
/// - With RK4 or ROS2 and elastic blades, the step is judged by the method's amplification on
///   the blades' linearised flap dynamics at the hover speed (or a start state's faster
///   rotors) and at [`MANOEUVRE_SPEED`] × it ([`quadsim_core::scenario::step`]): a spectral radius above 1
///   names the step, whenever the run diverged, with the step that is chosen when
///   `simulation.dt` is unset. This is ROS2's case with light hinge dampers on a fast rotor:
///   implicit in the hinges' springs and dampers, it is explicit in the rotor's centrifugal
///   stiffening of the blades.
/// - Otherwise a divergence in the first control periods is still most often the step (a stiff
///   part the flap analysis does not hold: the structure, the inflow states), and a later one
///   most often the controller.
pub fn divergence_hint(prepared: &Prepared, time: f64) -> String {
    let s = &prepared.scenario;
    let dt = prepared.step().dt;
    let kind = s.simulation.integrator;
    let method = one_step_radius(kind).map(|radius| (method_name(kind), radius));
    let elastic = !matches!(s.vehicle.blade_structure, BladeStructure::Rigid);
    let step_hint = match method {
        Some((name, radius)) if elastic => {
            let hover = prepared.fastest_rotor_speed();
            let worst = [hover, MANOEUVRE_SPEED * hover]
                .into_iter()
                .filter_map(|w| {
                    flap_dynamics(&s.vehicle, w)
                        .ok()
                        .map(|sys| (w, radius(&sys, dt)))
                })
                .reduce(|a, b| if b.1 > a.1 { b } else { a });
            let unset = Scenario {
                simulation: SimulationParams {
                    dt: None,
                    ..s.simulation.clone()
                },
                ..s.clone()
            };
            let suggested = choose(&unset, hover).map(|c| c.dt);
            worst.map(|(w, rho)| {
                let why = if kind == IntegratorKind::Ros2 {
                    ", implicit in the hinges' springs and dampers but not in the rotor's centrifugal stiffening of the blades,"
                } else {
                    ""
                };
                let advice = match suggested {
                    Ok(h) if rho > 1.0 => format!(": try simulation.dt = {h:.3e} s, the largest whole fraction of the control period that is stable there (the step taken when simulation.dt is unset)"),
                    _ => String::new(),
                };
                (
                    rho > 1.0,
                    format!("one {name} step of {dt:e} s{why} has a spectral radius of {rho:.3} on the blades' flap dynamics at {w:.1} rad/s ({}){advice}", if rho > 1.0 { "above 1: unstable" } else { "stable" }),
                )
            })
        }
        _ => None,
    };
    let early = time <= 20.0 / s.controller.rate_hz;
    match step_hint {
        Some((true, hint)) => format!("most likely simulation.dt = {dt} s is too large for the blades' flap dynamics: {hint}"),
        _ if !early => format!("it ran for {time} s first{}, so the step is probably not the cause: most likely the controller cannot hold this reference (check controller.gains, controller.max_torque and the reference's speed), or the model is unstable at this state", if step_hint.is_some() { ", and the step is stable on the blades' flap dynamics" } else { "" }),
        Some((false, hint)) => format!("it diverged within the first {} control periods, although {hint}: most likely simulation.dt = {dt} s is too large for another stiff part of the model; try a smaller simulation.dt", (time * s.controller.rate_hz).round()),
        None => format!("it diverged within the first {} control periods: most likely simulation.dt = {dt} s is too large for the model's fastest mode; try a smaller simulation.dt", (time * s.controller.rate_hz).round()),
    }
}
