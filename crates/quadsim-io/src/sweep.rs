//! Parameter sweeps: a base scenario, axes over any scenario key, a run list with stable ids,
//! parallel runs with rayon, and a `summary.csv` that is appended as runs finish and lets an
//! interrupted sweep resume.
//!
//! **Sweep file** (TOML):
//! ```toml
//! base = "../paper/fig13_elastic_corrected.toml"   # or an inline [base] table (a scenario)
//! mode = "grid"                                    # "grid" | "random" | "latin_hypercube"
//! count = 100                                      # samples, for random / latin_hypercube
//! seed = 1
//! [[axis]]
//! key = "controller.gains.k1_theta"
//! values = [0.3, 0.5, 0.7]
//! [[axis]]
//! key = "controller.gains.k2_theta"
//! range = { from = 0.1, to = 1.0, count = 4, scale = "log" }   # "linear" | "log"
//! ```
//! A grid takes every combination (a range contributes its `count` points); random and
//! Latin-hypercube sampling draw `count` runs, ranges continuously (log-uniformly for `log`),
//! value lists by index.
//!
//! **Run ids** are the 16 hex digits of the FNV-1a hash of the base scenario and the run's
//! assignments (`key=value` joined by `;`, in axis order), so they do not depend on run order,
//! thread count or sampling mode, a resumed sweep finds its finished runs by id, and rows of a
//! sweep with another base are never taken for this one's.
//!
//! Every scenario key can be an axis: the base is completed with the defaults first.
//!
//! **Resume.** Each finished run's row is appended to `summary.csv` and synced to disk at once.
//! On start, the rows already there (and, with `--mcap all`, their complete MCAP files) mark
//! the runs to skip. A line that is not a well-formed row (torn by a kill or power loss, or
//! edited by hand) is moved to `summary.rejected.csv` with a warning and its run redone; CRLF
//! line ends are read. Rows of another sweep with the same columns (another base, other values)
//! are kept in the file but are not part of this sweep's report. MCAP files are written as
//! `.partial` and renamed when complete. An advisory lock on the folder refuses a second sweep
//! into it while one runs.

use std::collections::{BTreeMap, HashSet};
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::metric_table::{metric_columns, metric_values, METRICS_WITHOUT_ROTORS};
use quadsim_core::math::rng::SplitMix64;
use quadsim_core::scenario::Scenario;
use quadsim_core::scenario::{Metrics, NoRecorder, Prepared, Status};
use rayon::prelude::*;
use serde::Deserialize;
use toml::Value;

use crate::recorders::McapRecorder;
use crate::scenario_file::set_key;
use crate::IoError;

/// A range of values along one axis.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of grid points (≥ 2; or 1 for `from` only).
    pub count: usize,
    /// Spacing.
    #[serde(default)]
    pub scale: Scale,
}

/// Spacing of a range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Evenly spaced.
    #[default]
    Linear,
    /// Evenly spaced in log (from and to must be positive).
    Log,
}

/// One axis of a sweep.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// A dotted scenario key.
    pub key: String,
    /// Explicit values (numbers, strings, booleans, tables).
    pub values: Option<Vec<Value>>,
    /// Or a numeric range.
    pub range: Option<Range>,
}

/// Sampling modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Every combination.
    #[default]
    Grid,
    /// Independent uniform draws.
    Random,
    /// Latin-hypercube: each axis stratified into `count` bins, one draw per bin.
    LatinHypercube,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    base: Option<Value>,
    #[serde(default)]
    mode: Mode,
    count: Option<usize>,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default)]
    axis: Vec<Axis>,
}

fn default_seed() -> u64 {
    1
}

/// The most runs one sweep may ask for: beyond it a typo in a `count` would exhaust memory
/// before the first run starts.
pub const MAX_RUNS: usize = 1_000_000;

/// A validated sweep: the base scenario (as TOML) and the list of runs.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The base scenario as a complete TOML table.
    pub base: Value,
    /// The axes' keys, in order.
    pub keys: Vec<String>,
    /// The runs.
    pub runs: Vec<RunSpec>,
    /// The summary's metric columns ([`crate::metric_table`], sized for the largest rotor
    /// count among the runs).
    pub metrics: Arc<[String]>,
}

/// One run of a sweep: its id and its axis values. Its scenario is validated when the sweep is
/// parsed and built again when the run starts ([`Sweep::scenario`]): a plan of a million runs
/// then holds their values, not a million scenarios.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Stable id.
    pub id: String,
    /// Values per axis, in axis order.
    pub values: Vec<Value>,
}

fn err(origin: &str, message: impl Into<String>) -> IoError {
    IoError::Parse {
        origin: origin.to_string(),
        message: message.into(),
    }
}

/// Every leaf key of a TOML table, dotted.
fn leaf_keys(v: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Value::Table(t) = v {
        for (k, x) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match x {
                Value::Table(_) => leaf_keys(x, &key, out),
                _ => out.push(key),
            }
        }
    }
}

fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push(
                (prev[j] + usize::from(ca != cb))
                    .min(prev[j + 1] + 1)
                    .min(cur[j] + 1),
            );
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The valid scenario keys nearest to `key`.
fn nearest_keys(key: &str) -> Vec<String> {
    let mut keys = Vec::new();
    leaf_keys(
        &Value::try_from(Scenario::paper()).expect("scenarios serialise"),
        "",
        &mut keys,
    );
    for extra in [
        "vehicle.hinge_stiffness",
        "vehicle.hinge_damping",
        "simulation.oscillation_cutoff_hz",
        "controller.constant_torques",
    ] {
        keys.push(extra.into());
    }
    keys.sort_by_key(|k| (edit_distance(key, k), k.clone()));
    keys.truncate(3);
    keys
}

/// The scenario of `base` with `assignments` applied, validated.
fn scenario_with(
    base: &Value,
    keys: &[String],
    values: &[Value],
    origin: &str,
    locate: &dyn Fn(&str) -> Option<usize>,
) -> Result<Scenario, IoError> {
    let mut v = base.clone();
    for (k, x) in keys.iter().zip(values) {
        set_key(&mut v, k, x.clone());
    }
    crate::scenario_file::from_value(v, origin, locate)
}

fn fnv1a(s: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn range_point(r: &Range, u: f64) -> f64 {
    match r.scale {
        Scale::Linear => r.from + (r.to - r.from) * u,
        Scale::Log => (r.from.ln() + (r.to.ln() - r.from.ln()) * u).exp(),
    }
}

impl Sweep {
    /// The scenario of `run` (one of [`Self::runs`]): the base with the run's axis values,
    /// validated again (it was when the sweep was parsed, so this fails only for a `RunSpec`
    /// made by hand).
    pub fn scenario(&self, run: &RunSpec) -> Result<Scenario, IoError> {
        scenario_with(
            &self.base,
            &self.keys,
            &run.values,
            &format!("sweep run {}", run.id),
            &|_| None,
        )
    }

    /// Reads and validates the sweep file at `path`: every axis key is checked, and every run's
    /// scenario validated, before anything runs.
    pub fn load(path: &Path) -> Result<Self, IoError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| IoError::File {
            path: origin.clone(),
            error,
        })?;
        Self::parse(&text, &origin, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses a sweep from TOML text; `dir` resolves a relative `base` path. Phases: the base,
    /// each axis checked alone, the samples, the runs with their ids.
    pub fn parse(text: &str, origin: &str, dir: &Path) -> Result<Self, IoError> {
        let file: SweepFile =
            toml::from_str(text).map_err(|e| err(origin, e.to_string().trim_end()))?;
        let base = base_table(file.base, origin, dir, text)?;
        if file.axis.is_empty() {
            return Err(err(origin, "a sweep needs at least one [[axis]]"));
        }
        let keys: Vec<String> = file.axis.iter().map(|a| a.key.clone()).collect();
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k) {
                return Err(err(
                    origin,
                    format!("axis key '{k}' appears twice; each key may be one axis only (put all its values in one `values` list)"),
                ));
            }
        }
        if file.mode == Mode::Grid && file.count.is_some() {
            return Err(err(
                origin,
                "count is not allowed with mode = \"grid\" (a grid runs every combination of the axes); remove it, or set mode = \"random\" or \"latin_hypercube\"",
            ));
        }
        for a in &file.axis {
            check_axis(&base, a, origin)?;
        }
        let planned = match file.mode {
            Mode::Grid => file.axis.iter().fold(1usize, |n, a| {
                n.saturating_mul(match (&a.values, &a.range) {
                    (Some(v), _) => v.len(),
                    (None, Some(r)) => r.count,
                    _ => 1,
                })
            }),
            _ => file.count.unwrap_or(0),
        };
        if planned > MAX_RUNS {
            return Err(err(
                origin,
                format!("the sweep asks for {planned} runs; at most {MAX_RUNS} are allowed in one sweep (split it into several)"),
            ));
        }
        let assignments = match file.mode {
            Mode::Grid => grid_assignments(&file.axis),
            mode => sampled_assignments(&file.axis, mode, file.count, file.seed, origin)?,
        };
        // A run's invalid value is cited at its axis in the sweep file, else in [base].
        let locate = |key: &str| {
            let within = |k: &String| {
                key == k || key.starts_with(&format!("{k}.")) || key.starts_with(&format!("{k}["))
            };
            match keys.iter().position(within) {
                Some(i) => crate::scenario_file::line_of(text, &format!("axis[{i}].key")),
                None => crate::scenario_file::line_of(text, &format!("base.{key}")),
            }
        };
        let (runs, rotors) = identified_runs(&base, &keys, assignments, origin, &locate)?;
        let metrics = metric_columns(rotors).into_iter().map(|c| c.name).collect();
        Ok(Self {
            base,
            keys,
            runs,
            metrics,
        })
    }
}

/// The base scenario as a complete TOML table (defaults filled in), so that every scenario key
/// can be an axis, not only the ones the base file happens to set.
fn base_table(base: Option<Value>, origin: &str, dir: &Path, text: &str) -> Result<Value, IoError> {
    let base_scenario = match base {
        None => Scenario::paper(),
        Some(Value::String(p)) => crate::scenario_file::load(Some(&dir.join(&p)))?.0,
        Some(v @ Value::Table(_)) => {
            crate::scenario_file::from_value(v, &format!("{origin} [base]"), &|key| {
                crate::scenario_file::line_of(text, &format!("base.{key}"))
            })?
        }
        Some(other) => {
            return Err(err(
                origin,
                format!(
                    "base = {other} is not allowed; give a scenario file path or a [base] table"
                ),
            ))
        }
    };
    Value::try_from(base_scenario).map_err(|e| err(origin, e.to_string()))
}

/// Checks one axis against the base on its own, so that an error names its key.
fn check_axis(base: &Value, a: &Axis, origin: &str) -> Result<(), IoError> {
    let probe = match (&a.values, &a.range) {
        (Some(v), None) if !v.is_empty() => v[0].clone(),
        (None, Some(r)) => {
            if r.count == 0
                || !(r.from.is_finite() && r.to.is_finite())
                || (r.scale == Scale::Log && (r.from <= 0.0 || r.to <= 0.0))
            {
                return Err(err(origin, format!("axis '{}': range {{ from = {}, to = {}, count = {} }} is not allowed; count must be >= 1 and a log range positive", a.key, r.from, r.to, r.count)));
            }
            Value::Float(r.from)
        }
        _ => {
            return Err(err(
                origin,
                format!(
                    "axis '{}': give exactly one of a non-empty `values` list or a `range`",
                    a.key
                ),
            ))
        }
    };
    let mut probe_table = base.clone();
    set_key(&mut probe_table, &a.key, probe);
    if let Err(e) = probe_table.try_into::<Scenario>() {
        let msg = e.message().to_string();
        if msg.contains("unknown field")
            || msg.contains("unknown variant") && !a.key.contains("model")
        {
            return Err(err(
                origin,
                format!(
                    "axis key '{}' is not a scenario key; nearest valid keys: {}",
                    a.key,
                    nearest_keys(&a.key).join(", ")
                ),
            ));
        }
        return Err(err(origin, format!("axis '{}': {}", a.key, msg.trim_end())));
    }
    Ok(())
}

/// The values of axis `a` on a grid.
fn grid_values(a: &Axis) -> Vec<Value> {
    match (&a.values, &a.range) {
        (Some(v), _) => v.clone(),
        (None, Some(r)) if r.count == 1 => vec![Value::Float(r.from)],
        (None, Some(r)) => (0..r.count)
            .map(|i| Value::Float(range_point(r, i as f64 / (r.count - 1) as f64)))
            .collect(),
        _ => unreachable!("checked above"),
    }
}

/// Every combination of the axes' grid values, the first axis slowest.
fn grid_assignments(axes: &[Axis]) -> Vec<Vec<Value>> {
    let mut out = vec![Vec::new()];
    for a in axes {
        let vals = grid_values(a);
        out = out
            .into_iter()
            .flat_map(|prefix| {
                vals.iter()
                    .map(move |v| [prefix.clone(), vec![v.clone()]].concat())
            })
            .collect();
    }
    out
}

/// `count` random or Latin-hypercube draws over the axes (each axis stratified into `count`
/// bins, one draw per bin, for the hypercube), reproducible from `seed`.
fn sampled_assignments(
    axes: &[Axis],
    mode: Mode,
    count: Option<usize>,
    seed: u64,
    origin: &str,
) -> Result<Vec<Vec<Value>>, IoError> {
    let n = count.ok_or_else(|| {
        err(
            origin,
            "count is required for random and latin_hypercube sampling",
        )
    })?;
    if n == 0 {
        return Err(err(origin, "count = 0 is not allowed; it must be >= 1"));
    }
    let mut rng = SplitMix64::new(seed);
    let mut columns: Vec<Vec<Value>> = Vec::new();
    for a in axes {
        let mut u: Vec<f64> = (0..n)
            .map(|i| {
                if mode == Mode::Random {
                    rng.next_f64()
                } else {
                    (i as f64 + rng.next_f64()) / n as f64
                }
            })
            .collect();
        if mode == Mode::LatinHypercube {
            // Shuffle the strata (Fisher-Yates).
            for i in (1..n).rev() {
                let j = (rng.next_f64() * (i + 1) as f64) as usize;
                u.swap(i, j.min(i));
            }
        }
        columns.push(
            u.iter()
                .map(|&x| match (&a.values, &a.range) {
                    (Some(v), _) => v[((x * v.len() as f64) as usize).min(v.len() - 1)].clone(),
                    (None, Some(r)) => Value::Float(range_point(r, x)),
                    _ => unreachable!("checked above"),
                })
                .collect(),
        );
    }
    Ok((0..n)
        .map(|i| columns.iter().map(|c| c[i].clone()).collect())
        .collect())
}

/// The runs of `assignments` with their stable ids: a hash of the base and of the axis values,
/// so a resumed sweep never mistakes rows of another base; repeated assignments run once. Each
/// run's scenario is validated here; returns the runs and the most rotors among them.
fn identified_runs(
    base: &Value,
    keys: &[String],
    assignments: Vec<Vec<Value>>,
    origin: &str,
    locate: &dyn Fn(&str) -> Option<usize>,
) -> Result<(Vec<RunSpec>, usize), IoError> {
    let mut rotors = 0;
    let mut runs = Vec::with_capacity(assignments.len());
    let mut seen = HashSet::new();
    let base_hash = fnv1a(&toml::to_string(base).map_err(|e| err(origin, e.to_string()))?);
    for values in assignments {
        let canon: Vec<String> = keys
            .iter()
            .zip(&values)
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        let id = fnv1a(&format!("{base_hash};{}", canon.join(";")));
        if !seen.insert(id.clone()) {
            continue;
        }
        let scenario = scenario_with(
            base,
            keys,
            &values,
            &format!("{origin} (run {})", canon.join(", ")),
            locate,
        )?;
        rotors = rotors.max(scenario.vehicle.rotor_count);
        runs.push(RunSpec { id, values });
    }
    Ok((runs, rotors))
}

/// How a sweep run ended, as the summary's `status` column says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RowStatus {
    /// Ran to the end.
    Completed,
    /// Stopped early: non-finite state, error or tilt beyond its limit, or the integrator failed.
    Diverged,
    /// Never ran: the scenario could not be prepared, or its files not written.
    Failed,
}

impl RowStatus {
    /// The word in the summary.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged => "diverged",
            Self::Failed => "failed",
        }
    }

    /// The status written as `word`, if it is one.
    pub fn parse(word: &str) -> Option<Self> {
        [Self::Completed, Self::Diverged, Self::Failed]
            .into_iter()
            .find(|s| s.as_str() == word)
    }
}

impl std::fmt::Display for RowStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a sweep run could not run or keep its log.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario was rejected when preparing the run.
    #[error(transparent)]
    Scenario(#[from] quadsim_core::Error),
    /// Its MCAP log could not be written.
    #[error(transparent)]
    Files(#[from] IoError),
    /// The run panicked: a bug in quadsim, caught so that the sweep goes on.
    #[error("the run panicked: {0} (a quadsim bug: please report it with this run's scenario)")]
    Panic(String),
}

/// One finished run's summary row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run id.
    pub id: String,
    /// How it ended.
    pub status: RowStatus,
    /// Divergence or failure reason.
    pub reason: String,
    /// Axis values, as text.
    pub values: Vec<String>,
    /// Metric values (NaN where a run has none). Written as the shortest decimal that reads
    /// back to the same bits; numbers rather than that text, so that a sweep's rows weigh a
    /// few hundred bytes each, not a few kilobytes.
    pub metrics: Vec<f64>,
    /// Wall time (s).
    pub wall_time: f64,
    /// Names of `metrics`, shared by every row of the sweep.
    pub metric_names: Arc<[String]>,
}

impl Row {
    /// The row as one `summary.csv` line (with its newline); [`Row::from_line`] reads it back.
    pub fn csv(&self) -> String {
        // One row is one line: line breaks inside a reason (a panic message) become spaces.
        let quote = |s: &str| {
            let s = s.replace(['\n', '\r'], " ");
            if s.contains([',', '"']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s
            }
        };
        let mut f = vec![
            quote(&self.id),
            quote(self.status.as_str()),
            quote(&self.reason),
        ];
        f.extend(self.values.iter().map(|v| quote(v)));
        f.extend(self.metrics.iter().map(|x| format!("{x}")));
        f.push(format!("{}", self.wall_time));
        f.join(",") + "\n"
    }

    /// A `summary.csv` line of `sweep` as a row, if it is a well-formed one.
    pub fn from_line(line: &str, sweep: &Sweep) -> Option<Row> {
        parse_row(
            line.trim_end_matches(['\n', '\r']),
            &sweep.keys,
            &sweep.metrics,
        )
    }

    /// The value of metric column `name`.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metric_names
            .iter()
            .position(|c| c == name)
            .map(|i| self.metrics[i])
    }
}

fn header(keys: &[String], metrics: &[String]) -> String {
    let mut h = vec!["run_id".to_string(), "status".into(), "reason".into()];
    h.extend(keys.iter().cloned());
    h.extend(metrics.iter().cloned());
    h.push("wall_time_s".into());
    h.join(",") + "\n"
}

/// Splits one CSV line (with the quoting [`Row`] writes).
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Which runs write an MCAP file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum McapPolicy {
    /// Every run.
    All,
    /// None.
    None,
    /// Diverged or failed runs.
    Failed,
    /// The best K by the ranking metric, rerun after the sweep.
    Best(usize),
}

/// How to run a sweep.
pub struct SweepOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// MCAP policy.
    pub mcap: McapPolicy,
    /// Ranking metric (one of [`Sweep::metrics`]).
    pub rank_by: String,
    /// Set to stop starting new runs (Ctrl-C); runs in flight finish and are recorded.
    pub stop: &'static AtomicBool,
}

/// What a sweep did.
pub struct SweepReport {
    /// This sweep's rows, one per run of [`Sweep::runs`] that has finished (resumed and new).
    pub rows: Vec<Row>,
    /// Rows of other sweeps (another base or other axis values) kept in the same summary, not
    /// part of [`Self::rows`].
    pub other_rows: usize,
    /// Problems met while resuming (lines moved aside), for the user to read.
    pub warnings: Vec<String>,
    /// Worker threads used: `jobs`, at most the number of runs to do.
    pub threads: usize,
    /// Runs skipped because they were already complete.
    pub skipped: usize,
    /// Runs done now.
    pub ran: usize,
    /// Whether it stopped early.
    pub interrupted: bool,
}

fn metrics_row(id: &str, values: &[Value], m: &Metrics, wall: f64, names: &Arc<[String]>) -> Row {
    let (status, reason) = match &m.status {
        Status::Completed => (RowStatus::Completed, String::new()),
        Status::Diverged { time, reason } => {
            (RowStatus::Diverged, format!("at t = {time} s: {reason}"))
        }
    };
    Row {
        id: id.to_string(),
        status,
        reason,
        values: values.iter().map(value_text).collect(),
        metrics: metric_values(m, names.len() - METRICS_WITHOUT_ROTORS),
        wall_time: wall,
        metric_names: names.clone(),
    }
}

fn mcap_path(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(format!("{id}.mcap"))
}

/// Runs one sweep run, writing its MCAP when `with_mcap`.
fn run_one(
    sweep: &Sweep,
    spec: &RunSpec,
    out: &Path,
    with_mcap: bool,
) -> Result<(Metrics, f64), RunError> {
    let started = std::time::Instant::now();
    let scenario = sweep.scenario(spec)?;
    let prepared = Prepared::new(&scenario)?;
    let metrics = if with_mcap {
        let final_path = mcap_path(out, &spec.id);
        let partial = final_path.with_extension("mcap.partial");
        let text = toml::to_string(&scenario).map_err(|e| IoError::Serialize {
            what: format!("the scenario of run {}", spec.id),
            message: e.to_string(),
        })?;
        let mut rec = McapRecorder::create(&partial, &text)?;
        let m = prepared.run(&mut rec, &mut |_| {});
        rec.finish(crate::run_files::parameters(&scenario), &m)?;
        std::fs::rename(&partial, &final_path).map_err(|error| IoError::File {
            path: final_path.display().to_string(),
            error,
        })?;
        m
    } else {
        prepared.run(&mut NoRecorder, &mut |_| {})
    };
    Ok((metrics, started.elapsed().as_secs_f64()))
}

/// The rows read back from an existing `summary.csv`, and what was wrong with the rest.
struct Resumed {
    rows: Vec<Row>,
    warnings: Vec<String>,
}

/// One summary line as a row, if it is a well-formed one: the column count, a status word, a
/// 16-hex-digit id, and numbers (or NaN) in the metric and wall-time columns.
fn parse_row(line: &str, keys: &[String], names: &Arc<[String]>) -> Option<Row> {
    let n = 3 + keys.len() + names.len() + 1;
    let f = split_csv(line);
    let number = |x: &str| x.parse::<f64>().ok();
    let ok = f.len() == n && f[0].len() == 16 && f[0].bytes().all(|b| b.is_ascii_hexdigit());
    if !ok {
        return None;
    }
    let metrics = f[3 + keys.len()..n - 1]
        .iter()
        .map(|x| number(x))
        .collect::<Option<Vec<f64>>>()?;
    Some(Row {
        id: f[0].clone(),
        status: RowStatus::parse(&f[1])?,
        reason: f[2].clone(),
        values: f[3..3 + keys.len()].to_vec(),
        metrics,
        wall_time: number(&f[n - 1])?,
        metric_names: names.clone(),
    })
}

/// The file next to `summary` that takes the lines it cannot read.
pub fn rejected_path(summary: &Path) -> PathBuf {
    summary.with_file_name("summary.rejected.csv")
}

/// The summary row of one run: its metrics, or `failed` with the reason (a panic included).
fn run_row(sweep: &Sweep, spec: &RunSpec, out: &Path, with_mcap: bool) -> Row {
    match guarded(|| run_one(sweep, spec, out, with_mcap)) {
        Ok((m, wall)) => metrics_row(&spec.id, &spec.values, &m, wall, &sweep.metrics),
        Err(error) => Row {
            id: spec.id.clone(),
            status: RowStatus::Failed,
            reason: error.to_string(),
            values: spec.values.iter().map(value_text).collect(),
            metrics: vec![f64::NAN; sweep.metrics.len()],
            wall_time: 0.0,
            metric_names: sweep.metrics.clone(),
        },
    }
}

/// Runs the runs of `sweep` named by `ids` on `jobs` threads, writing no file; the rows come
/// back in the order of `ids`. What a remote worker of a distributed sweep does with its chunk
/// (the driver records the rows with [`SweepOutput::append`]).
pub fn run_selected(sweep: &Sweep, ids: &[String], jobs: usize) -> Result<Vec<Row>, IoError> {
    let specs: Vec<&RunSpec> = ids
        .iter()
        .map(|id| {
            sweep
                .runs
                .iter()
                .find(|r| &r.id == id)
                .ok_or_else(|| err(id, "not a run of this sweep"))
        })
        .collect::<Result<_, _>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.min(specs.len()).max(1))
        .build()
        .map_err(|e| err("--jobs", e.to_string()))?;
    Ok(pool.install(|| {
        specs
            .par_iter()
            .with_max_len(1)
            .map(|spec| run_row(sweep, spec, Path::new("."), false))
            .collect()
    }))
}

/// A sweep's output folder held for a driver that runs the runs elsewhere (a Dask cluster):
/// the folder's lock, the resumed rows, and appends synced as rows come back, with the same
/// `summary.csv` semantics as [`run_sweep`].
pub struct SweepOutput {
    _lock: std::fs::File,
    summary: PathBuf,
    file: std::fs::File,
    done: HashSet<String>,
    /// Problems met while resuming.
    pub warnings: Vec<String>,
}

impl SweepOutput {
    /// Locks `out` and reads what `summary.csv` already holds for `sweep`.
    pub fn open(sweep: &Sweep, out: &Path) -> Result<Self, IoError> {
        std::fs::create_dir_all(out).map_err(|error| IoError::File {
            path: out.display().to_string(),
            error,
        })?;
        let lock = lock_output(out)?;
        let summary = out.join("summary.csv");
        let Resumed { rows, warnings } = existing_rows(&summary, &sweep.keys, &sweep.metrics)?;
        let file = OpenOptions::new()
            .append(true)
            .open(&summary)
            .map_err(|error| IoError::File {
                path: summary.display().to_string(),
                error,
            })?;
        Ok(Self {
            _lock: lock,
            summary,
            file,
            done: rows.into_iter().map(|r| r.id).collect(),
            warnings,
        })
    }

    /// This sweep's runs not yet in the summary, in run order.
    pub fn todo(&self, sweep: &Sweep) -> Vec<String> {
        sweep
            .runs
            .iter()
            .filter(|r| !self.done.contains(&r.id))
            .map(|r| r.id.clone())
            .collect()
    }

    /// Appends rows (skipping any already recorded, so a chunk retried after a lost worker is
    /// never recorded twice) and syncs the file.
    pub fn append(&mut self, rows: &[Row]) -> Result<(), IoError> {
        for r in rows {
            if self.done.insert(r.id.clone()) {
                self.file
                    .write_all(r.csv().as_bytes())
                    .and_then(|_| self.file.sync_data())
                    .map_err(|error| IoError::File {
                        path: self.summary.display().to_string(),
                        error,
                    })?;
            }
        }
        Ok(())
    }

    /// This sweep's rows in the summary now.
    pub fn rows(&self, sweep: &Sweep) -> Result<Vec<Row>, IoError> {
        let text = std::fs::read_to_string(&self.summary).map_err(|error| IoError::File {
            path: self.summary.display().to_string(),
            error,
        })?;
        let ours: HashSet<&str> = sweep.runs.iter().map(|r| r.id.as_str()).collect();
        Ok(text
            .lines()
            .skip(1)
            .filter_map(|l| parse_row(l, &sweep.keys, &sweep.metrics))
            .filter(|r| ours.contains(r.id.as_str()))
            .collect())
    }
}

/// Reads the rows already in `summary.csv` and rewrites the file with exactly those, so appends
/// continue from a clean line. CRLF line ends are read. A line that is not a well-formed row
/// (edited by hand, or torn by a kill mid-write) is moved to `summary.rejected.csv` with a
/// warning, and its run is redone; every well-formed row is kept, also those of other sweeps
/// (another base or other axis values) that share the columns.
fn existing_rows(path: &Path, keys: &[String], names: &Arc<[String]>) -> Result<Resumed, IoError> {
    let head = header(keys, names);
    let file_error = |error| IoError::File {
        path: path.display().to_string(),
        error,
    };
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            std::fs::write(path, &head).map_err(file_error)?;
            return Ok(Resumed {
                rows: Vec::new(),
                warnings: Vec::new(),
            });
        }
        Err(e) => return Err(file_error(e)),
    };
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or("").trim_end_matches(['\n', '\r']);
    if first != head.trim_end() {
        let shown: String = first.chars().take(120).collect();
        return Err(err(
            &path.display().to_string(),
            format!("summary.csv has another sweep's columns (its first line is '{shown}', this sweep's would be '{}'); use another --out directory", head.trim_end()),
        ));
    }
    let (mut rows, mut rejected, mut warnings) = (Vec::new(), Vec::new(), Vec::new());
    for (i, line) in lines.enumerate() {
        let body = line.trim_end_matches('\n').trim_end_matches('\r');
        if body.is_empty() {
            continue;
        }
        match parse_row(body, keys, names).filter(|_| line.ends_with('\n')) {
            Some(r) => rows.push(r),
            None => rejected.push((i + 2, body)),
        }
    }
    if !rejected.is_empty() {
        let aside = rejected_path(path);
        let mut out = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&aside)
            .map_err(|error| IoError::File {
                path: aside.display().to_string(),
                error,
            })?;
        let mut text = String::new();
        for (_, body) in &rejected {
            text.push_str(body);
            text.push('\n');
        }
        out.write_all(text.as_bytes())
            .and_then(|_| out.sync_data())
            .map_err(|error| IoError::File {
                path: aside.display().to_string(),
                error,
            })?;
        let numbers: Vec<String> = rejected.iter().map(|(n, _)| n.to_string()).collect();
        warnings.push(format!(
            "{}: {} line(s) that are not well-formed rows (line {}; a hand edit, or a line cut short by a kill) moved to {}; their runs are redone",
            path.display(),
            rejected.len(),
            numbers.join(", "),
            aside.display()
        ));
    }
    // A run redone (its MCAP was missing) has a newer row: keep the last one of each id.
    let mut last = std::collections::HashMap::new();
    for (i, r) in rows.iter().enumerate() {
        last.insert(r.id.clone(), i);
    }
    let rows: Vec<Row> = rows
        .into_iter()
        .enumerate()
        .filter(|(i, r)| last[&r.id] == *i)
        .map(|(_, r)| r)
        .collect();
    let mut clean = head;
    for r in &rows {
        clean.push_str(&r.csv());
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, clean)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(file_error)?;
    Ok(Resumed { rows, warnings })
}

/// Holds an exclusive advisory lock on `out/.quadsim-sweep.lock` for the sweep's lifetime, so a
/// second sweep into the same folder is refused instead of appending to a summary the first
/// one rewrites. The OS drops the lock when the process ends, also on a kill.
fn lock_output(out: &Path) -> Result<std::fs::File, IoError> {
    let path = out.join(".quadsim-sweep.lock");
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|error| IoError::File {
            path: path.display().to_string(),
            error,
        })?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(err(
            &out.display().to_string(),
            format!("another quadsim sweep is writing into this folder (it holds {}); wait for it to finish, or give another --out", path.display()),
        )),
        Err(std::fs::TryLockError::Error(error)) => Err(IoError::File {
            path: path.display().to_string(),
            error,
        }),
    }
}

/// Turns a panic inside one run into that run's error: the last line of defence, so that a bug
/// met by one parameter set fails its row and the sweep goes on.
fn guarded<T>(f: impl FnOnce() -> Result<T, RunError>) -> Result<T, RunError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|payload| Err(RunError::Panic(panic_message(&*payload))))
}

/// The message a panic carried (`panic!` with a literal gives `&str`, with arguments `String`).
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into())
}

/// Runs the sweep with `opts`, calling `on_row` as each run finishes.
pub fn run_sweep(
    sweep: &Sweep,
    opts: &SweepOptions,
    on_row: &(dyn Fn(&Row) + Sync),
) -> Result<SweepReport, IoError> {
    if !sweep.metrics.contains(&opts.rank_by) {
        return Err(err(
            "--rank-by",
            format!(
                "'{}' is not a metric; metrics: {}",
                opts.rank_by,
                sweep.metrics.join(", ")
            ),
        ));
    }
    std::fs::create_dir_all(opts.out.join("runs")).map_err(|error| IoError::File {
        path: opts.out.display().to_string(),
        error,
    })?;
    let _lock = lock_output(&opts.out)?;
    let summary_path = opts.out.join("summary.csv");
    let Resumed {
        rows: previous,
        warnings,
    } = existing_rows(&summary_path, &sweep.keys, &sweep.metrics)?;
    let ours: HashSet<&str> = sweep.runs.iter().map(|r| r.id.as_str()).collect();
    let other_rows = previous
        .iter()
        .filter(|r| !ours.contains(r.id.as_str()))
        .count();
    let done: HashSet<String> = previous
        .iter()
        .filter(|r| ours.contains(r.id.as_str()))
        .filter(|r| opts.mcap != McapPolicy::All || mcap_path(&opts.out, &r.id).exists())
        .map(|r| r.id.clone())
        .collect();
    let mut rows: Vec<Row> = previous
        .into_iter()
        .filter(|r| done.contains(&r.id))
        .collect();
    let todo: Vec<&RunSpec> = sweep
        .runs
        .iter()
        .filter(|r| !done.contains(&r.id))
        .collect();
    let skipped = sweep.runs.len() - todo.len();
    let file = OpenOptions::new()
        .append(true)
        .open(&summary_path)
        .map_err(|error| IoError::File {
            path: summary_path.display().to_string(),
            error,
        })?;
    let sink = Mutex::new((file, Vec::<Row>::new()));
    let ran = AtomicUsize::new(0);
    // More threads than runs would only be started and joined.
    let threads = opts.jobs.min(todo.len()).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| err("--jobs", e.to_string()))?;
    let write_error: Mutex<Option<IoError>> = Mutex::new(None);
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|spec| {
            if opts.stop.load(Ordering::SeqCst) {
                return;
            }
            let with_mcap = opts.mcap == McapPolicy::All;
            let mut row = run_row(sweep, spec, &opts.out, with_mcap);
            if opts.mcap == McapPolicy::Failed && row.status != RowStatus::Completed {
                if let Err(e) = guarded(|| run_one(sweep, spec, &opts.out, true)) {
                    row.reason.push_str(&format!(" (MCAP not written: {e})"));
                }
            }
            let mut guard = sink.lock().expect("no panics while holding the lock");
            let line = row.csv();
            if let Err(error) = guard
                .0
                .write_all(line.as_bytes())
                .and_then(|_| guard.0.sync_data())
            {
                write_error
                    .lock()
                    .expect("lock")
                    .get_or_insert(IoError::File {
                        path: summary_path.display().to_string(),
                        error,
                    });
            }
            on_row(&row);
            guard.1.push(row);
            ran.fetch_add(1, Ordering::SeqCst);
        })
    });
    if let Some(e) = write_error.into_inner().expect("lock") {
        return Err(e);
    }
    rows.extend(sink.into_inner().expect("lock").1);
    let ran = ran.into_inner();
    let interrupted = skipped + ran < sweep.runs.len();
    if let (McapPolicy::Best(k), false) = (opts.mcap, interrupted) {
        for row in ranked(&rows, &opts.rank_by).into_iter().take(k) {
            if let Some(spec) = sweep.runs.iter().find(|s| s.id == row.id) {
                if !mcap_path(&opts.out, &spec.id).exists() {
                    guarded(|| run_one(sweep, spec, &opts.out, true))
                        .map_err(|e| err(&spec.id, e.to_string()))?;
                }
            }
        }
    }
    Ok(SweepReport {
        rows,
        other_rows,
        warnings,
        threads,
        skipped,
        ran,
        interrupted,
    })
}

/// Rows ordered best first by `metric` (lower is better; diverged and failed runs last).
pub fn ranked<'a>(rows: &'a [Row], metric: &str) -> Vec<&'a Row> {
    let mut v: Vec<&Row> = rows.iter().collect();
    let key = |r: &Row| {
        (
            r.status != RowStatus::Completed,
            r.metric(metric)
                .filter(|x| x.is_finite())
                .unwrap_or(f64::INFINITY),
        )
    };
    v.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(a.id.cmp(&b.id))
    });
    v
}

/// The parameter names and values of a row, for tables.
pub fn describe(keys: &[String], row: &Row) -> BTreeMap<String, String> {
    keys.iter()
        .cloned()
        .zip(row.values.iter().cloned())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Sweep {
        Sweep::parse(text, "<test>", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
    }

    const TWO_AXES: &str = r#"
[base.simulation]
duration = 1.0
[[axis]]
key = "controller.gains.k1_theta"
values = [0.3, 0.5]
[[axis]]
key = "aero.structure_drag"
range = { from = 0.001, to = 0.01, count = 3, scale = "log" }
"#;

    #[test]
    fn a_grid_is_every_combination_first_axis_slowest() {
        let s = parse(TWO_AXES);
        assert_eq!(s.runs.len(), 6);
        let v: Vec<(String, f64)> = s
            .runs
            .iter()
            .map(|r| (value_text(&r.values[0]), r.values[1].as_float().unwrap()))
            .collect();
        assert_eq!(v[0].0, "0.3");
        assert_eq!(v[2].0, "0.3");
        assert_eq!(v[3].0, "0.5");
        // Log spacing: the middle point is the geometric mean.
        assert!((v[1].1 - (0.001f64 * 0.01).sqrt()).abs() < 1e-15);
        // The axis value is what the run's scenario gets, bit for bit.
        assert_eq!(s.scenario(&s.runs[4]).unwrap().aero.structure_drag, v[4].1);
    }

    fn sampled(mode: &str, count: usize, seed: u64) -> Vec<f64> {
        let text = format!(
            "mode = \"{mode}\"\ncount = {count}\nseed = {seed}\n[[axis]]\nkey = \"aero.structure_drag\"\nrange = {{ from = 0.0, to = 1.0, count = 2 }}\n"
        );
        let s = parse(&text);
        s.runs
            .iter()
            .map(|r| s.scenario(r).unwrap().aero.structure_drag)
            .collect()
    }

    #[test]
    fn random_samples_lie_in_the_range_and_repeat_with_the_seed() {
        let a = sampled("random", 50, 7);
        assert_eq!(a.len(), 50);
        assert!(a.iter().all(|x| (0.0..1.0).contains(x)));
        assert_eq!(a, sampled("random", 50, 7));
        assert_ne!(a, sampled("random", 50, 8));
    }

    #[test]
    fn latin_hypercube_hits_each_stratum_exactly_once() {
        let n = 40;
        let x = sampled("latin_hypercube", n, 3);
        let mut hits = vec![0; n];
        for v in &x {
            hits[(v * n as f64) as usize] += 1;
        }
        assert!(hits.iter().all(|h| *h == 1), "{hits:?}");
    }

    #[test]
    fn run_ids_are_stable_across_versions() {
        // The id hashes the complete base scenario (defaults filled in) and the axis values; this
        // one is the first run of the built-in default sweep. It changes only when the scenario
        // a run simulates changes: then a resumed sweep must rerun it. It was 5a99116caa050795
        // until the default integrator became ROS2 at dt = 5e-4 s, and 4675e3bf7cf887cc until
        // the default sweep took dt = 1e-3 s.
        let s = crate::app::sweep_or_default(None).unwrap();
        assert_eq!(s.runs[0].id, "e93c6ee85720160c");
        assert_eq!(s.runs.len(), 108);
    }

    #[test]
    fn an_unknown_axis_key_is_named_with_the_nearest_valid_keys() {
        let e = Sweep::parse(
            "[[axis]]\nkey = \"controller.gains.k1_thta\"\nvalues = [1.0]\n",
            "<test>",
            Path::new("."),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("k1_thta") && e.contains("controller.gains.k1_theta"),
            "{e}"
        );
    }

    #[test]
    fn a_huge_count_is_refused_before_anything_is_allocated() {
        let e = Sweep::parse(
            "mode = \"random\"\ncount = 1000000000000\n[[axis]]\nkey = \"aero.structure_drag\"\nvalues = [0.1]\n",
            "<test>",
            Path::new("."),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("at most"), "{e}");
    }

    #[test]
    fn resume_drops_a_torn_last_line_and_keeps_every_complete_row() {
        let s = parse(TWO_AXES);
        let dir = std::env::temp_dir().join(format!("quadsim-resume-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.csv");
        let metrics = Metrics {
            status: Status::Completed,
            simulated_time: 1.0,
            rms_error: [0.1, 0.0, 0.0],
            max_error: [0.2, 0.0, 0.0],
            final_error: [0.0; 3],
            rms_yaw_error: 0.0,
            settling_time: Some(0.5),
            max_torque: vec![0.05; 4],
            saturation_time: vec![0.0; 4],
            torque_oscillation_rms: vec![1e-4; 4],
            oscillation_cutoff_hz: 33.0,
            max_tip_deflection: 0.0,
            max_flap_angle: 0.0,
            stall_fraction: 0.0,
            max_pitch_acceleration: 0.0,
            steps: 1,
            evaluations: 4,
            motor: None,
        };
        let rows: Vec<Row> = s.runs[..2]
            .iter()
            .map(|r| metrics_row(&r.id, &r.values, &metrics, 1.5, &s.metrics))
            .collect();
        let mut text = header(&s.keys, &s.metrics);
        for r in &rows {
            text.push_str(&r.csv());
        }
        let complete = text.clone();
        text.push_str(&rows[0].csv()[..20]); // killed mid-write
        std::fs::write(&path, text).unwrap();
        let back = existing_rows(&path, &s.keys, &s.metrics).unwrap();
        assert_eq!(back.rows, rows);
        assert_eq!(back.rows[1].metric("rms_x_m"), Some(0.1));
        // The file is rewritten with exactly the complete rows, so appends start on a clean line,
        // and the torn fragment is kept aside with a warning naming it.
        assert_eq!(std::fs::read_to_string(&path).unwrap(), complete);
        let aside = std::fs::read_to_string(rejected_path(&path)).unwrap();
        assert_eq!(aside, format!("{}\n", &rows[0].csv()[..20]));
        assert!(
            back.warnings[0].contains("summary.rejected.csv"),
            "{:?}",
            back.warnings
        );

        // A malformed line in the middle (an extra column) and CRLF line ends: that line moves
        // aside, every well-formed row around it is kept.
        let mut rows3: Vec<Row> = s.runs[..3]
            .iter()
            .map(|r| metrics_row(&r.id, &r.values, &metrics, 1.5, &s.metrics))
            .collect();
        let mut text = header(&s.keys, &s.metrics).replace('\n', "\r\n");
        for (i, r) in rows3.iter().enumerate() {
            let line = r.csv();
            let line = if i == 0 {
                line.replace('\n', ",extra\n")
            } else {
                line
            };
            text.push_str(&line.replace('\n', "\r\n"));
        }
        std::fs::write(&path, text).unwrap();
        let back = existing_rows(&path, &s.keys, &s.metrics).unwrap();
        rows3.remove(0);
        assert_eq!(back.rows, rows3);
        assert!(back.warnings[0].contains("line 2"), "{:?}", back.warnings);
        let aside = std::fs::read_to_string(rejected_path(&path)).unwrap();
        assert!(aside.lines().last().unwrap().ends_with(",extra"), "{aside}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn repeated_axis_keys_and_a_grid_count_are_refused() {
        let twice = "[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1, 0.2]\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.3, 0.4]\n";
        let e = Sweep::parse(twice, "<t>", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears twice"), "{e}");
        let counted = "count = 5\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1, 0.2]\n";
        let e = Sweep::parse(counted, "<t>", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not allowed with mode = \"grid\""), "{e}");
    }

    #[test]
    fn huge_counts_are_refused_before_anything_is_built() {
        for text in [
            "[[axis]]\nkey = \"aero.structure_drag\"\nrange = { from = 0.0, to = 1.0, count = 1000000000 }\n",
            "mode = \"random\"\ncount = 1000000000\n[[axis]]\nkey = \"aero.structure_drag\"\nrange = { from = 0.0, to = 1.0, count = 2 }\n",
        ] {
            // Refused from the counts alone: nothing is built, so this returns at once rather
            // than allocating a billion runs.
            let e = Sweep::parse(text, "<t>", Path::new(".")).unwrap_err().to_string();
            assert!(e.contains("at most 1000000"), "{e}");
        }
    }
}
