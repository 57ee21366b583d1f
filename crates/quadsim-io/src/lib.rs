//! quadsim's file formats, shared by the command line and the Python module: scenario files
//! (TOML), model export (URDF, JSON), linear models (JSON, MATLAB .mat).

pub mod app;
pub mod linear_export;
pub mod mat5;
pub mod metric_table;
pub mod recorders;
pub mod run_files;
pub mod scenario_file;
pub mod sweep;
pub mod urdf;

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
