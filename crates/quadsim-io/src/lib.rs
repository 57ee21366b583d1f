//! quadsim's file formats and application layer, shared by the command line and the Python
//! module.
//!
//! - [`app`]: what both front ends do (scenario or default, the default sweep, the job count,
//!   the linear-model files).
//! - [`scenario_file`]: scenario TOML with file, line, key and range in every error.
//! - [`sweep`]: sweep files, run ids, parallel resumable sweeps and their summary.
//! - [`metric_table`]: the one table of summary metrics, their units and meanings.
//! - [`recorders`]: MCAP (Foxglove schemas) and CSV recorders; [`run_files`]: one run's files.
//! - [`urdf`], [`model_json`]: model export; [`linear_export`], [`mat5`]: linear models as JSON and
//!   MATLAB v5 .mat.
//!
//! ```
//! // The built-in default sweep: 108 runs with stable ids.
//! let sweep = quadsim_io::app::sweep_or_default(None).unwrap();
//! assert_eq!(sweep.len(), 108);
//! assert!(sweep.metrics.iter().any(|m| m == "torque_osc_4_Nm"));
//! // A scenario with a value out of range names the key and its line.
//! let e = quadsim_io::scenario_file::parse("[vehicle]\narm_length = -1.0\n", "inline").unwrap_err();
//! assert!(e.to_string().contains("line 2") && e.to_string().contains("vehicle.arm_length"));
//! ```

pub mod app;
pub mod arrays;
pub mod linear_export;
pub mod mat5;
mod mcap_messages;
pub mod metric_table;
pub mod recorders;
pub mod run_files;
pub mod scenario_file;
pub mod scenario_keys;
pub mod sweep;
pub mod urdf;
mod writer_thread;

use quadsim_core::Model;

/// Errors of reading and writing files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    File {
        /// The file.
        path: String,
        /// The OS error.
        error: std::io::Error,
    },
    /// A scenario's TOML is malformed, has an unknown key or a value of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// The file (or `<string>`).
        origin: String,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// An MCAP log could not be written.
    #[error("{path}: MCAP log: {message}")]
    Log {
        /// The log file.
        path: String,
        /// The MCAP writer's message.
        message: String,
    },
    /// A scenario could not be turned into TOML (a value TOML cannot hold, such as NaN).
    #[error("{what}: cannot be written as TOML: {message}")]
    Serialize {
        /// What was being written.
        what: String,
        /// The serialiser's message.
        message: String,
    },
    /// A scenario's values are out of range.
    #[error("{origin}{}: {error}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Invalid {
        /// The file (or `<string>`).
        origin: String,
        /// The line of the offending key, when it is in the file (a default is not).
        line: Option<usize>,
        /// The core's error, naming the key.
        error: Box<quadsim_core::Error>,
    },
}

/// The model description plus its compiled totals, as pretty JSON.
pub fn model_json(model: &Model) -> String {
    let value = serde_json::json!({
        "format": "quadsim-model",
        "version": 1,
        "units": "SI: m, kg, kg m^2, rad, N m/rad, N m s/rad; quaternions [w, x, y, z]",
        "nq": model.nq,
        "nv": model.nv,
        "total_mass": model.total_mass(),
        "description": model.description,
    });
    serde_json::to_string_pretty(&value).expect("model descriptions serialise") + "\n"
}
