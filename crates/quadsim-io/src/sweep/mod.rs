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
//! **Run ids** are the 16 hex digits of the FNV-1a hash of the numerics' version
//! ([`quadsim_core::NUMERICS_VERSION`]), the base scenario and the run's assignments
//! (`key=value` joined by `;`, in axis order), so they do not depend on run order, thread count
//! or sampling mode, a resumed sweep finds its finished runs by id, and rows of a sweep with
//! another base, or of a quadsim whose numerics give other results, are never taken for this
//! one's.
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

//!
//! **Memory.** The plan holds 16 bytes per run (and 4 or 8 per sampled axis), resuming 4 more
//! while it reads the summary, and the report only the best rows, so a sweep's memory is
//! nearly flat in its run count (`docs/performance.md`, "Sweeps").

use std::path::Path;
use std::sync::Arc;

use crate::metric_table::metric_columns;
use quadsim_core::scenario::Scenario;
use serde::Deserialize;
use toml::Value;

use crate::scenario_file::set_key;
use crate::IoError;

mod plan;
mod run;
mod summary;
use plan::Plan;
pub use run::{
    panic_message, run_selected, run_sweep, McapPolicy, RunError, SweepOptions, SweepReport,
};
pub use summary::{describe, rejected_path, summary_rows, Row, RowStatus, SweepOutput};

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

/// A validated sweep: the base scenario (as TOML), the axes and the runs' plan.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The base scenario as a complete TOML table.
    pub base: Value,
    /// The axes' keys, in order.
    pub keys: Vec<String>,
    /// The runs, held compactly ([`plan`]); [`Sweep::run`] builds one.
    plan: Plan,
    /// The summary's metric columns ([`crate::metric_table`], sized for the largest rotor
    /// count among the runs).
    pub metrics: Arc<[String]>,
}

/// One run of a sweep: its id and its axis values. Its scenario is validated when the sweep is
/// parsed and built again when the run starts ([`Sweep::scenario`]).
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

/// The 64-bit FNV-1a hash of `s`; run ids are its 16 hex digits.
fn fnv1a(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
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
        let (columns, count) = match file.mode {
            Mode::Grid => plan::grid_columns(&file.axis),
            mode => {
                let n = sample_count(file.count, origin)?;
                (plan::sampled_columns(&file.axis, mode, n, file.seed), n)
            }
        };
        // Ids hash the numerics' version, the base and the assignments, so a resumed sweep
        // never mistakes rows of another base or of other numerics; repeated assignments run
        // once.
        let base_text = toml::to_string(&base).map_err(|e| err(origin, e.to_string()))?;
        let base_hash = format!(
            "{:016x}",
            fnv1a(&format!(
                "numerics {};{base_text}",
                quadsim_core::NUMERICS_VERSION
            ))
        );
        let canon = |texts: &[String]| -> Vec<String> {
            keys.iter()
                .zip(texts)
                .map(|(k, v)| format!("{k}={v}"))
                .collect()
        };
        let plan = Plan::new(columns, count, &|texts| {
            fnv1a(&format!("{base_hash};{}", canon(texts).join(";")))
        });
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
        // Every run's scenario is validated now, so a bad value is reported before anything runs.
        let mut rotors = 0;
        for run in 0..plan.len() {
            let values = plan.values(run);
            let texts: Vec<String> = values.iter().map(Value::to_string).collect();
            let scenario = scenario_with(
                &base,
                &keys,
                &values,
                &format!("{origin} (run {})", canon(&texts).join(", ")),
                &locate,
            )?;
            rotors = rotors.max(scenario.vehicle.rotor_count);
        }
        let metrics = metric_columns(rotors).into_iter().map(|c| c.name).collect();
        Ok(Self {
            base,
            keys,
            plan,
            metrics,
        })
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.plan.len()
    }

    /// Whether the sweep has no runs (never, for a parsed sweep: it has at least one axis).
    pub fn is_empty(&self) -> bool {
        self.plan.len() == 0
    }

    /// Run `index` (`0..len()`, in run order): its id and axis values, built now.
    pub fn run(&self, index: usize) -> RunSpec {
        RunSpec {
            id: self.plan.id(index),
            values: self.plan.values(index),
        }
    }

    /// Every run, in run order, each built when the iterator reaches it.
    pub fn runs(&self) -> impl ExactSizeIterator<Item = RunSpec> + '_ {
        (0..self.len()).map(|i| self.run(i))
    }

    /// The index of the run whose id is `id`, if it is one of this sweep's (a binary search).
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.plan.index_of(id)
    }
}

/// The sample count of a random or Latin-hypercube sweep.
fn sample_count(count: Option<usize>, origin: &str) -> Result<usize, IoError> {
    match count {
        None => Err(err(
            origin,
            "count is required for random and latin_hypercube sampling",
        )),
        Some(0) => Err(err(origin, "count = 0 is not allowed; it must be >= 1")),
        Some(n) => Ok(n),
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

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn parse(text: &str) -> Sweep {
        Sweep::parse(text, "<test>", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The message of the error a sweep file `text` must give.
    fn parse_error(text: &str) -> String {
        match Sweep::parse(text, "<test>", Path::new(".")) {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e.to_string(),
        }
    }

    pub(super) const TWO_AXES: &str = r#"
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
        assert_eq!(s.len(), 6);
        let v: Vec<(String, f64)> = s
            .runs()
            .map(|r| (value_text(&r.values[0]), r.values[1].as_float().unwrap()))
            .collect();
        assert_eq!(v[0].0, "0.3");
        assert_eq!(v[2].0, "0.3");
        assert_eq!(v[3].0, "0.5");
        // Log spacing: the middle point is the geometric mean.
        assert!((v[1].1 - (0.001f64 * 0.01).sqrt()).abs() < 1e-15);
        // The axis value is what the run's scenario gets, bit for bit.
        assert_eq!(s.scenario(&s.run(4)).unwrap().aero.structure_drag, v[4].1);
    }

    fn sampled(mode: &str, count: usize, seed: u64) -> Vec<f64> {
        let text = format!(
            "mode = \"{mode}\"\ncount = {count}\nseed = {seed}\n[[axis]]\nkey = \"aero.structure_drag\"\nrange = {{ from = 0.0, to = 1.0, count = 2 }}\n"
        );
        let s = parse(&text);
        s.runs()
            .map(|r| s.scenario(&r).unwrap().aero.structure_drag)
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
        // until the default integrator became ROS2 at dt = 5e-4 s, 4675e3bf7cf887cc until the
        // default sweep took dt = 1e-3 s, and e93c6ee85720160c until the quadrature's default
        // became 2 points without induced inflow, and 13eac8dc388c45ee until the ids hashed
        // the numerics' version (`quadsim_core::NUMERICS_VERSION`, 1), and 97f0db65803e5400
        // until version 2 (the step chosen when `simulation.dt` is unset).
        let s = crate::app::sweep_or_default(None).unwrap();
        assert_eq!(s.run(0).id, "8a791d701a154194");
        assert_eq!(s.len(), 108);
    }

    #[test]
    fn an_unknown_axis_key_is_named_with_the_nearest_valid_keys() {
        let e = parse_error("[[axis]]\nkey = \"controller.gains.k1_thta\"\nvalues = [1.0]\n");
        assert!(
            e.contains("k1_thta") && e.contains("controller.gains.k1_theta"),
            "{e}"
        );
    }

    #[test]
    fn a_huge_count_is_refused_before_anything_is_allocated() {
        let e = parse_error("mode = \"random\"\ncount = 1000000000000\n[[axis]]\nkey = \"aero.structure_drag\"\nvalues = [0.1]\n");
        assert!(e.contains("at most"), "{e}");
    }

    #[test]
    fn repeated_assignments_run_once_and_every_run_is_found_by_its_id() {
        // A value listed twice on a grid, and 30 random draws from a list of three: each
        // distinct assignment is one run, at its first position.
        let grid = parse("[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.3, 0.3, 0.5]\n");
        let texts: Vec<String> = grid.runs().map(|r| r.values[0].to_string()).collect();
        assert_eq!(texts, ["0.3", "0.5"]);
        let drawn = parse("mode = \"random\"\ncount = 30\nseed = 4\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1, 0.2, 0.3]\n");
        assert_eq!(drawn.len(), 3);
        for s in [&grid, &drawn, &parse(TWO_AXES)] {
            for (i, r) in s.runs().enumerate() {
                assert_eq!(s.index_of(&r.id), Some(i), "{}", r.id);
            }
        }
        let first = drawn.run(0).id;
        let signed = format!("+{}", &first[1..]);
        for not_ours in [
            "0123456789abcdef",
            &first[..15],
            &first.to_uppercase(),
            &signed,
            "zz",
            "",
        ] {
            assert_eq!(drawn.index_of(not_ours), None, "{not_ours}");
        }
    }

    #[test]
    fn sampled_runs_are_the_ones_earlier_versions_drew() {
        // The first ids of a random and a Latin-hypercube sweep, as the version before the
        // compact plan drew them (its `--dry-run`): the same seed gives the same runs, so a
        // sweep resumed with a newer quadsim finds its finished rows. The base names the step
        // and the quadrature that version's defaults gave (an id hashes the scenario with its
        // defaults filled in, so a changed default changes the ids of the runs that rely on it,
        // as it should).
        let text = |mode: &str| {
            format!("mode = \"{mode}\"\ncount = 5\nseed = 3\n[base.aero]\ngauss_points = 4\n[base.simulation]\nduration = 0.2\ndt = 5e-4\n[[axis]]\nkey = \"controller.gains.k1_theta\"\nrange = {{ from = 0.2, to = 0.8, count = 2 }}\n[[axis]]\nkey = \"vehicle.material\"\nvalues = [\"cfrp\", \"pla\", \"nylon\", \"abs\"]\n")
        };
        let first = |mode: &str| -> Vec<String> {
            parse(&text(mode)).runs().take(2).map(|r| r.id).collect()
        };
        // Before the ids hashed the numerics' version these were 32c838560b985ed2,
        // 89fa5f48ba46171d, 85a6ba14d86e67fd and d657f5820f92f089, for the same draws; under
        // version 1, 5260389e53f99852, 78de23ffce5a349d, 748a7ecbec82857d and
        // d77cb8992dc11109: the ids below are those draws' under version 2.
        assert_eq!(first("random"), ["868b9f616fa96c4b", "99afb4379e8e403c"]);
        assert_eq!(
            first("latin_hypercube"),
            ["e7c4dd7ec4939cdc", "229785be6c7a788e"]
        );
    }

    #[test]
    fn repeated_axis_keys_and_a_grid_count_are_refused() {
        let twice = "[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1, 0.2]\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.3, 0.4]\n";
        let e = parse_error(twice);
        assert!(e.contains("appears twice"), "{e}");
        let counted = "count = 5\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1, 0.2]\n";
        let e = parse_error(counted);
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
            let e = parse_error(text);
            assert!(e.contains("at most 1000000"), "{e}");
        }
    }
}
