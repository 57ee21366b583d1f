//! `quadsim run`: one scenario, with its MCAP log, CSV, metrics JSON and a summary.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result};
use quadsim_core::scenario::{Metrics, Prepared, Status};
use quadsim_io::app::{divergence_hint, scenario_warnings, setting_text};
use quadsim_io::run_files::run_to_dir;
use quadsim_io::scenario_file;

use super::progress::Progress;

/// Exit code of a run that diverged: distinct from an input error (1) and from clap's usage
/// error (2), so that scripts can tell a finished-but-diverged run from a rejected one.
pub const EXIT_DIVERGED: u8 = 3;

/// Runs the scenario at `path` (or the default) writing into `out`; a diverged run exits
/// [`EXIT_DIVERGED`] after its files are written.
pub fn run(path: Option<&Path>, out: &Path) -> Result<ExitCode> {
    let (scenario, source) = scenario_file::load(path)?;
    for w in scenario_warnings(&scenario) {
        eprintln!("warning: {source}: {w}");
    }
    let prepared = Prepared::new(&scenario).with_context(|| format!("preparing {source}"))?;
    let duration = scenario.simulation.duration;
    let progress = Progress::new(
        (duration * 1000.0) as u64,
        "ms simulated",
        "{bar:40} {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
    );
    let written = run_to_dir(
        &prepared,
        &source,
        out,
        &mut |t| progress.set((t * 1000.0) as u64, ""),
        &mut quadsim_core::scenario::NoRecorder,
    )?;
    progress.finish();
    super::emit(&summary(
        &source,
        &prepared,
        &written.metrics,
        written.wall_time,
    ));
    for f in &written.files {
        super::outln!("wrote {}", f.display());
    }
    if let Status::Diverged { time, .. } = written.metrics.status {
        eprintln!(
            "error: the run diverged at t = {time} s; {}",
            divergence_hint(&prepared, time)
        );
        return Ok(ExitCode::from(EXIT_DIVERGED));
    }
    Ok(ExitCode::SUCCESS)
}

/// The one-screen summary.
pub fn summary(source: &str, prepared: &Prepared, m: &Metrics, wall: f64) -> String {
    let s = &prepared.scenario;
    let hover_speed = prepared.hover_speed();
    let status = match &m.status {
        Status::Completed => "completed".to_string(),
        Status::Diverged { time, reason } => format!("DIVERGED at t = {time:.3} s: {reason}"),
    };
    let f = |a: &[f64]| {
        a.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    format!(
        "quadsim run: {source}\n  model: {} aerodynamics, {} blades of {}, controller {} (acceleration feedback {})\n  step: {}\n  status: {status}, {:.4} s simulated in {wall:.2} s wall ({} steps)\n  tracking error x y z: rms [{}] m, max [{}] m, final [{}] m; settling {}\n  torques: max |CM| [{}] N m (CM_max {}), saturated [{}] s\n  torque oscillation above {:.1} Hz (half the hover rotor frequency, Omega0 = {hover_speed:.1} rad/s): rms [{}] N m\n  blades: max tip deflection {:.3e} m, max flap angle {:.4} rad, stall fraction {:.4}\n",
        setting_text(&s.aero.model),
        match s.vehicle.blade_structure {
            quadsim_core::rotorcraft::vehicle::BladeStructure::Rigid => "rigid",
            quadsim_core::rotorcraft::vehicle::BladeStructure::Elastic { .. } => "elastic",
        },
        s.vehicle.material.name,
        setting_text(&s.controller.kind),
        setting_text(&s.controller.acceleration_feedback),
        prepared.step().describe(s.simulation.integrator),
        m.simulated_time,
        m.steps,
        f(&m.rms_error),
        f(&m.max_error),
        f(&m.final_error),
        m.settling_time.map(|t| format!("{t:.3} s")).unwrap_or_else(|| "not within the band".into()),
        f(&m.max_torque),
        s.controller.max_torque,
        f(&m.saturation_time),
        m.oscillation_cutoff_hz,
        m.torque_oscillation_rms.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(" "),
        m.max_tip_deflection,
        m.max_flap_angle,
        m.stall_fraction
    )
}
