//! The application layer: what the command line and the Python module both do, written once.
//! They only parse their arguments, call these, and format the results.

use std::path::{Path, PathBuf};

use quadsim_core::scenario::linear::{linearize_scenario, LinearizedVehicle, OperatingPoint};
use quadsim_core::scenario::Scenario;

use crate::linear_export::{linear_json, linear_mat};
use crate::sweep::Sweep;
use crate::{scenario_file, IoError};

/// The built-in default sweep (`scenarios/sweeps/default.toml`): the paper quadrotor's pitch
/// gains × blade material on the 1 m X displacement.
pub const DEFAULT_SWEEP: &str = include_str!("../../../scenarios/sweeps/default.toml");

/// Where [`DEFAULT_SWEEP`] comes from, for messages.
pub const DEFAULT_SWEEP_ORIGIN: &str = "built-in default sweep (scenarios/sweeps/default.toml)";

/// The scenario in TOML `text` (named `origin` in errors), or the paper's default scenario.
pub fn scenario_or_default(text: Option<&str>, origin: &str) -> Result<Scenario, IoError> {
    match text {
        Some(t) => scenario_file::parse(t, origin),
        None => Ok(Scenario::paper()),
    }
}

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

/// Linearises `scenario` about `point` and writes `out`.json and `out`.mat (any extension of
/// `out` is replaced).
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
    let base = out.with_extension("");
    let (json, mat) = (base.with_extension("json"), base.with_extension("mat"));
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
