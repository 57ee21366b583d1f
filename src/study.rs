//! What the numerical studies in `examples/` share (the integrator accuracy study and the
//! quadrature study of docs/performance.md): a run's time series at every control instant, and
//! their differences from a reference run's.

use std::path::Path;
use std::time::Instant;

use quadsim_core::scenario::{Metrics, Prepared, Recorder, Sample, Scenario};
use quadsim_io::scenario_file;

/// The time series a study compares, at every logged instant: the structure's position, the
/// flap angles, the rotors' azimuths and the control torques.
#[derive(Default)]
pub struct Series {
    /// The structure's position (world, m).
    pub pos: Vec<[f64; 3]>,
    /// Every flap hinge's angle (rad), in the layout's hinge order.
    pub flap: Vec<Vec<f64>>,
    /// Every rotor's spin angle (rad, unwrapped), in the layout's rotor order: the phase of its
    /// 2/rev loads, on which the torque-oscillation metric depends (docs/physics.md §6).
    pub azimuth: Vec<Vec<f64>>,
    /// The control torques held from each instant (N m), one per rotor.
    pub torque: Vec<Vec<f64>>,
}

impl Recorder for Series {
    fn record(&mut self, s: &Sample) {
        let p = s.measurement.pos;
        self.pos.push([p.x, p.y, p.z]);
        self.flap
            .push(s.layout.hinges().map(|h| s.q[h.idx_q]).collect());
        self.azimuth
            .push(s.layout.rotors.iter().map(|r| s.q[r.idx_q]).collect());
        self.torque.push(s.torques.total.clone());
    }
}

/// One study run: its series, metrics and wall time (s).
pub struct Outcome {
    /// The recorded series.
    pub series: Series,
    /// The run's metrics.
    pub metrics: Metrics,
    /// Wall time of the run (s).
    pub wall: f64,
}

/// Runs `s`, recording its series.
pub fn simulate(s: &Scenario) -> Outcome {
    let p = Prepared::new(s).expect("study scenarios are valid");
    let mut series = Series::default();
    let started = Instant::now();
    let metrics = p.run(&mut series, &mut |_| {});
    Outcome {
        series,
        metrics,
        wall: started.elapsed().as_secs_f64(),
    }
}

/// A scenario file, or the program stops with its error (the file, key and value named).
pub fn load(path: &Path) -> Scenario {
    match scenario_file::load(Some(path)) {
        Ok((s, _)) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    }
}

/// The paper scenario `file` of `scenarios/paper/`, shortened to `duration` (s) when given.
pub fn paper_case(file: &str, duration: Option<f64>) -> Scenario {
    let mut s = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/paper")
            .join(file),
    );
    if let Some(d) = duration {
        s.simulation.duration = s.simulation.duration.min(d);
    }
    s
}

/// Largest |a − b| over matching samples.
pub fn max_diff<T: AsRef<[f64]>>(a: &[T], b: &[T]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| {
            x.as_ref()
                .iter()
                .zip(y.as_ref())
                .map(|(p, q)| (p - q).abs())
        })
        .fold(0.0, f64::max)
}

/// RMS of a − b over matching samples and entries.
pub fn rms_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.iter().zip(y) {
            sum += (p - q).powi(2);
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}
