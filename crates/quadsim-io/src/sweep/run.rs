//! Running a sweep: rayon workers over the plan's runs, each row appended to the summary as it
//! finishes, and a tally that keeps the counts and only the best rows for the report (so the
//! report holds the same few rows for ten runs or a million).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use quadsim_core::scenario::{Metrics, NoRecorder, Prepared, Status};
use rayon::prelude::*;
use toml::Value;

use super::summary::{append_to, lock_output, resume, Resumed, Row, RowStatus};
use super::{err, value_text, RunSpec, Sweep};
use crate::metric_table::{metric_values, METRICS_WITHOUT_ROTORS};
use crate::recorders::McapRecorder;
use crate::IoError;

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
    /// How many of the best rows the report keeps (at least K of `McapPolicy::Best(K)`).
    pub keep_best: usize,
    /// Set to stop starting new runs (Ctrl-C); runs in flight finish and are recorded.
    pub stop: &'static AtomicBool,
}

/// What a sweep did.
pub struct SweepReport {
    /// The best rows of this sweep (resumed and new) by the ranking metric, best first: at
    /// most [`SweepOptions::keep_best`] (or the K of `McapPolicy::Best(K)`, if larger). Every
    /// row is in the summary ([`super::summary_rows`] reads them back).
    pub best: Vec<Row>,
    /// This sweep's rows, one per run of the sweep that has finished (resumed and new).
    pub rows: usize,
    /// How many of them diverged or failed.
    pub bad: usize,
    /// Rows of other sweeps (another base or other axis values) kept in the same summary, not
    /// counted in [`Self::rows`].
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

/// The counts of a sweep's rows and the best `k` of them, kept in rank order as rows come in.
struct Tally {
    k: usize,
    /// The ranking metric's column.
    metric: usize,
    best: Vec<Row>,
    rows: usize,
    bad: usize,
}

impl Tally {
    fn new(k: usize, metric: usize) -> Self {
        Self {
            k,
            metric,
            // Grown as rows come, not reserved: k is the user's `--top`, possibly far above the
            // run count.
            best: Vec::new(),
            rows: 0,
            bad: 0,
        }
    }

    /// The rank order: completed runs first, then by the metric (lower is better; a missing or
    /// non-finite value last), then by id, so that ties are broken the same way in any thread
    /// count and any arrival order.
    fn before(&self, a: &Row, b: &Row) -> std::cmp::Ordering {
        let key = |r: &Row| {
            let x = r.metrics[self.metric];
            (
                r.status != RowStatus::Completed,
                if x.is_finite() { x } else { f64::INFINITY },
            )
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(a.id.cmp(&b.id))
    }

    fn add(&mut self, row: Row) {
        self.rows += 1;
        self.bad += usize::from(row.status != RowStatus::Completed);
        let at = self
            .best
            .partition_point(|r| self.before(r, &row) == std::cmp::Ordering::Less);
        if at < self.k {
            self.best.insert(at, row);
            self.best.truncate(self.k);
        }
    }
}

pub(super) fn metrics_row(
    id: &str,
    values: &[Value],
    m: &Metrics,
    wall: f64,
    names: &Arc<[String]>,
) -> Row {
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

pub(super) fn mcap_path(out: &Path, id: &str) -> PathBuf {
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
        rec.finish(crate::run_files::parameters(&prepared), &m)?;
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
/// (the driver records the rows with [`super::SweepOutput::append`]).
pub fn run_selected(sweep: &Sweep, ids: &[String], jobs: usize) -> Result<Vec<Row>, IoError> {
    let specs: Vec<RunSpec> = ids
        .iter()
        .map(|id| {
            sweep
                .index_of(id)
                .map(|i| sweep.run(i))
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
    let Some(metric) = sweep.metrics.iter().position(|m| *m == opts.rank_by) else {
        return Err(err(
            "--rank-by",
            format!(
                "'{}' is not a metric; metrics: {}",
                opts.rank_by,
                sweep.metrics.join(", ")
            ),
        ));
    };
    std::fs::create_dir_all(opts.out.join("runs")).map_err(|error| IoError::File {
        path: opts.out.display().to_string(),
        error,
    })?;
    let _lock = lock_output(&opts.out)?;
    let summary_path = opts.out.join("summary.csv");
    let best_k = match opts.mcap {
        McapPolicy::Best(k) => k,
        _ => 0,
    };
    let mut tally = Tally::new(opts.keep_best.max(best_k), metric);
    // A run is done when the summary has its row (and, with `--mcap all`, its complete log).
    let mut done = vec![false; sweep.len()];
    let Resumed {
        warnings,
        other_rows,
    } = resume(&summary_path, sweep, &mut |i, row| {
        if opts.mcap != McapPolicy::All || mcap_path(&opts.out, &row.id).exists() {
            done[i] = true;
            tally.add(row);
        }
    })?;
    let skipped = tally.rows;
    let todo = sweep.len() - skipped;
    let file = append_to(&summary_path)?;
    let sink = Mutex::new((file, tally));
    let ran = AtomicUsize::new(0);
    // More threads than runs would only be started and joined.
    let threads = opts.jobs.min(todo).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| err("--jobs", e.to_string()))?;
    let write_error: Mutex<Option<IoError>> = Mutex::new(None);
    pool.install(|| {
        (0..sweep.len())
            .into_par_iter()
            .with_max_len(1)
            .filter(|&i| !done[i])
            .for_each(|i| {
                if opts.stop.load(Ordering::SeqCst) {
                    return;
                }
                let spec = sweep.run(i);
                let with_mcap = opts.mcap == McapPolicy::All;
                let mut row = run_row(sweep, &spec, &opts.out, with_mcap);
                if opts.mcap == McapPolicy::Failed && row.status != RowStatus::Completed {
                    if let Err(e) = guarded(|| run_one(sweep, &spec, &opts.out, true)) {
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
                guard.1.add(row);
                ran.fetch_add(1, Ordering::SeqCst);
            })
    });
    if let Some(e) = write_error.into_inner().expect("lock") {
        return Err(e);
    }
    let tally = sink.into_inner().expect("lock").1;
    let ran = ran.into_inner();
    let interrupted = skipped + ran < sweep.len();
    if !interrupted {
        for row in tally.best.iter().take(best_k) {
            if let Some(i) = sweep.index_of(&row.id) {
                let spec = sweep.run(i);
                if !mcap_path(&opts.out, &spec.id).exists() {
                    guarded(|| run_one(sweep, &spec, &opts.out, true))
                        .map_err(|e| err(&spec.id, e.to_string()))?;
                }
            }
        }
    }
    Ok(SweepReport {
        best: tally.best,
        rows: tally.rows,
        bad: tally.bad,
        other_rows,
        warnings,
        threads,
        skipped,
        ran,
        interrupted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadsim_core::math::rng::SplitMix64;

    /// A row with `value` in the ranking column, or diverged.
    fn row(id: usize, value: f64, diverged: bool) -> Row {
        let names: Arc<[String]> = vec!["m".to_string()].into();
        Row {
            id: format!("{id:016x}"),
            status: if diverged {
                RowStatus::Diverged
            } else {
                RowStatus::Completed
            },
            reason: String::new(),
            values: Vec::new(),
            metrics: vec![value],
            wall_time: 0.0,
            metric_names: names,
        }
    }

    #[test]
    fn the_tally_keeps_the_best_rows_of_a_full_sort_in_any_arrival_order() {
        // Ties, a NaN, an infinity and diverged runs among 200 rows; the kept rows must be the
        // first k of the whole list ranked (completed first, then by value, then by id).
        let rows: Vec<Row> = (0..200)
            .map(|i| {
                let value = match i % 7 {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    _ => ((i * 37) % 11) as f64,
                };
                row(i, value, i % 5 == 0)
            })
            .collect();
        let reference = Tally::new(0, 0);
        let mut sorted = rows.clone();
        sorted.sort_by(|a, b| reference.before(a, b));
        let mut rng = SplitMix64::new(11);
        // usize::MAX: a `--top` far above the run count reserves nothing.
        for k in [0, 1, 10, 200, 300, usize::MAX] {
            let mut order = rows.clone();
            for i in (1..order.len()).rev() {
                order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
            }
            let mut tally = Tally::new(k, 0);
            for r in order {
                tally.add(r);
            }
            // Ids, not rows: a NaN metric makes a row unequal to itself.
            let ids = |rows: &[Row]| rows.iter().map(|r| r.id.clone()).collect::<Vec<_>>();
            assert_eq!(ids(&tally.best), ids(&sorted[..k.min(200)]), "k = {k}");
            assert_eq!((tally.rows, tally.bad), (200, 40));
        }
    }
}
