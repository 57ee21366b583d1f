//! Progress for long commands: an indicatif bar on a terminal; otherwise (CI logs, notebooks,
//! `2> file`) one plain line on stderr every few seconds, since a bar there is either invisible
//! or a flood of control codes.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Time between plain progress lines: 5 s, or `QUADSIM_PROGRESS_EVERY_S` seconds (for logs that
/// want more or fewer lines, and for the test of this behaviour).
fn line_every() -> Duration {
    std::env::var("QUADSIM_PROGRESS_EVERY_S")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .map_or(Duration::from_secs(5), Duration::from_secs_f64)
}

/// A progress display over `total` units named `unit` ("ms simulated", "runs").
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// Off a terminal: the start, and when the last line was written.
    plain: Mutex<(Instant, Instant)>,
    every: Duration,
    total: u64,
    unit: &'static str,
}

impl Progress {
    /// A bar with indicatif `template` on a terminal, plain lines elsewhere.
    pub fn new(total: u64, unit: &'static str, template: &str) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(indicatif::ProgressStyle::with_template(template).expect("valid template"));
            b
        });
        let now = Instant::now();
        Self {
            bar,
            plain: Mutex::new((now, now)),
            every: line_every(),
            total,
            unit,
        }
    }

    /// Sets the position to `pos` with the bar's message `msg`.
    pub fn set(&self, pos: u64, msg: &str) {
        if let Some(b) = &self.bar {
            b.set_position(pos);
            b.set_message(msg.to_string());
            return;
        }
        let mut t = self.plain.lock().unwrap_or_else(|e| e.into_inner());
        if t.1.elapsed() >= self.every {
            t.1 = Instant::now();
            eprintln!(
                "progress: {pos}/{} {} ({:.0} %), {msg} {:.0} s elapsed",
                self.total,
                self.unit,
                100.0 * pos as f64 / self.total.max(1) as f64,
                t.0.elapsed().as_secs_f64()
            );
        }
    }

    /// Removes the bar.
    pub fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}
