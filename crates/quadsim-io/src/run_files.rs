//! One run written to a directory: `NAME.mcap`, `NAME.csv`, `NAME.metrics.json`. Shared by
//! `quadsim run` and the Python module.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quadsim_core::scenario::Scenario;
use quadsim_core::scenario::{Metrics, NoRecorder, Prepared, Recorder};

use crate::recorders::{CsvRecorder, McapRecorder, Tee};
use crate::IoError;

/// Key parameters of a run, for the MCAP metadata.
pub fn parameters(s: &Scenario) -> BTreeMap<String, String> {
    let mut p = BTreeMap::new();
    p.insert(
        "aero.model".into(),
        format!("{:?}", s.aero.model).to_lowercase(),
    );
    p.insert(
        "vehicle.blade_structure".into(),
        format!("{:?}", s.vehicle.blade_structure),
    );
    p.insert("vehicle.material".into(), s.vehicle.material.name.clone());
    p.insert(
        "controller.kind".into(),
        format!("{:?}", s.controller.kind).to_lowercase(),
    );
    p.insert(
        "controller.acceleration_feedback".into(),
        format!("{:?}", s.controller.acceleration_feedback),
    );
    for (k, v) in s.controller.gains.entries() {
        p.insert(format!("controller.gains.{k}"), v.to_string());
    }
    p.insert("simulation.dt".into(), s.simulation.dt.to_string());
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
/// scenario in the metrics file.
pub fn run_to_dir(
    prepared: &Prepared,
    source: &str,
    out: &Path,
    progress: &mut dyn FnMut(f64),
) -> Result<RunFiles, IoError> {
    let scenario = &prepared.scenario;
    std::fs::create_dir_all(out).map_err(|e| file_error(out, e))?;
    let name = &scenario.output.name;
    let resolved = toml::to_string(scenario).map_err(|e| IoError::Serialize {
        what: format!("the scenario of {source}"),
        message: e.to_string(),
    })?;
    let mut files = Vec::new();
    let mut mcap = if scenario.output.mcap {
        let p = out.join(format!("{name}.mcap"));
        files.push(p.clone());
        Some(McapRecorder::create(&p, &resolved)?)
    } else {
        None
    };
    let mut csv = if scenario.output.csv {
        let p = out.join(format!("{name}.csv"));
        files.push(p.clone());
        Some(CsvRecorder::create(&p)?)
    } else {
        None
    };
    let mut none = NoRecorder;
    let mut sinks: Vec<&mut dyn Recorder> = vec![&mut none];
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
        m.finish(parameters(scenario), &metrics)?;
    }
    if let Some(c) = csv {
        c.finish()?;
    }
    let metrics_path = out.join(format!("{name}.metrics.json"));
    let json =
        serde_json::json!({ "scenario": source, "wall_time_s": wall_time, "metrics": metrics });
    std::fs::write(
        &metrics_path,
        serde_json::to_string_pretty(&json).expect("metrics serialise") + "\n",
    )
    .map_err(|e| file_error(&metrics_path, e))?;
    files.push(metrics_path);
    Ok(RunFiles {
        metrics,
        wall_time,
        files,
    })
}
