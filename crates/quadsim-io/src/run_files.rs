//! One run written to a directory: `NAME.mcap`, `NAME.csv`, `NAME.metrics.json`. Shared by
//! `quadsim run` and the Python module.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quadsim_core::scenario::{Metrics, Prepared, Recorder};

use crate::app::setting_text;
use crate::recorders::{CsvRecorder, McapRecorder, Tee};
use crate::IoError;

/// Key parameters of a run, for the MCAP metadata: the scenario's, the step it took (its
/// `simulation.dt`, or the one chosen when that is unset), and the quadsim and numerics
/// versions that ran it ([`quadsim_core::NUMERICS_VERSION`]), so that a log says what produced
/// it.
pub fn parameters(prepared: &Prepared) -> BTreeMap<String, String> {
    let s = &prepared.scenario;
    let mut p = BTreeMap::new();
    p.insert("quadsim.version".into(), env!("CARGO_PKG_VERSION").into());
    p.insert(
        "quadsim.numerics".into(),
        quadsim_core::NUMERICS_VERSION.to_string(),
    );
    p.insert("aero.model".into(), setting_text(&s.aero.model));
    p.insert(
        "vehicle.blade_structure".into(),
        setting_text(&s.vehicle.blade_structure),
    );
    p.insert("vehicle.material".into(), s.vehicle.material.name.clone());
    p.insert("controller.kind".into(), setting_text(&s.controller.kind));
    p.insert(
        "controller.acceleration_feedback".into(),
        setting_text(&s.controller.acceleration_feedback),
    );
    for (k, v) in s.controller.gains.entries() {
        p.insert(format!("controller.gains.{k}"), v.to_string());
    }
    p.insert("simulation.dt".into(), prepared.step().dt.to_string());
    p.insert(
        "simulation.dt_rule".into(),
        prepared.step().describe(s.simulation.integrator),
    );
    p.insert(
        "simulation.duration".into(),
        s.simulation.duration.to_string(),
    );
    p
}

/// What a run wrote.
pub struct RunFiles {
    /// The metrics.
    pub metrics: Metrics,
    /// Wall time of the simulation (s).
    pub wall_time: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

fn file_error(path: &Path, error: std::io::Error) -> IoError {
    IoError::File {
        path: path.display().to_string(),
        error,
    }
}

/// Runs `prepared` and writes its files into `out` (created if needed); `source` names the
/// scenario in the metrics file; `extra` gets every sample too. The files appear together at the end (written as `.partial`
/// and renamed).
pub fn run_to_dir(
    prepared: &Prepared,
    source: &str,
    out: &Path,
    progress: &mut dyn FnMut(f64),
    extra: &mut dyn Recorder,
) -> Result<RunFiles, IoError> {
    let scenario = &prepared.scenario;
    std::fs::create_dir_all(out).map_err(|e| file_error(out, e))?;
    let name = &scenario.output.name;
    let resolved = toml::to_string(scenario).map_err(|e| IoError::Serialize {
        what: format!("the scenario of {source}"),
        message: e.to_string(),
    })?;
    // Every file is written as NAME.EXT.partial and renamed once all are complete, so a run
    // killed midway leaves .partial files beside the previous run's, never a mix of two runs.
    let finals: Vec<PathBuf> = [
        scenario.output.mcap.then_some("mcap"),
        scenario.output.csv.then_some("csv"),
        Some("metrics.json"),
    ]
    .into_iter()
    .flatten()
    .map(|ext| out.join(format!("{name}.{ext}")))
    .collect();
    let partial = |p: &Path| {
        let mut s = p.as_os_str().to_owned();
        s.push(".partial");
        PathBuf::from(s)
    };
    let mut mcap = if scenario.output.mcap {
        Some(McapRecorder::create(&partial(&finals[0]), &resolved)?)
    } else {
        None
    };
    let mut csv = if scenario.output.csv {
        Some(CsvRecorder::create(&partial(&finals[finals.len() - 2]))?)
    } else {
        None
    };
    let mut sinks: Vec<&mut dyn Recorder> = vec![extra];
    if let Some(m) = mcap.as_mut() {
        sinks.push(m);
    }
    if let Some(c) = csv.as_mut() {
        sinks.push(c);
    }
    let started = std::time::Instant::now();
    let metrics = prepared.run(&mut Tee(sinks), progress);
    let wall_time = started.elapsed().as_secs_f64();
    if let Some(m) = mcap {
        m.finish(parameters(prepared), &metrics)?;
    }
    if let Some(c) = csv {
        c.finish()?;
    }
    let metrics_path = &finals[finals.len() - 1];
    let json = serde_json::json!({
        "scenario": source,
        "quadsim": { "version": env!("CARGO_PKG_VERSION"), "numerics": quadsim_core::NUMERICS_VERSION },
        "step": {
            "dt_s": prepared.step().dt,
            "rule": prepared.step().describe(prepared.scenario.simulation.integrator),
        },
        "wall_time_s": wall_time,
        "metrics": metrics,
    });
    std::fs::write(
        partial(metrics_path),
        serde_json::to_string_pretty(&json).expect("metrics serialise") + "\n",
    )
    .map_err(|e| file_error(metrics_path, e))?;
    for f in &finals {
        std::fs::rename(partial(f), f).map_err(|e| file_error(f, e))?;
    }
    let files = finals;
    Ok(RunFiles {
        metrics,
        wall_time,
        files,
    })
}
