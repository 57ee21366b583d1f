//! Reading scenario files, with errors that name the file, the key and the line.

use std::path::Path;

use quadsim_core::scenario::Scenario;

use crate::IoError;

/// Parses and validates a scenario from TOML text; `origin` names it in errors.
///
/// TOML syntax errors, unknown keys and wrong types come from the `toml` crate with the line,
/// column and key; range errors come from the core with the dotted key.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, IoError> {
    let scenario: Scenario = toml::from_str(text).map_err(|e| IoError::Parse {
        origin: origin.to_string(),
        message: e.to_string().trim_end().to_string(),
    })?;
    scenario.validate().map_err(|error| IoError::Invalid {
        origin: origin.to_string(),
        error: Box::new(error),
    })?;
    Ok(scenario)
}

/// Loads a scenario from `path`, or the built-in default when `path` is `None`. Returns the
/// scenario and a description of where it came from.
pub fn load(path: Option<&Path>) -> Result<(Scenario, String), IoError> {
    let Some(path) = path else {
        return Ok((
            Scenario::paper(),
            "built-in default scenario (the paper's quadrotor)".into(),
        ));
    };
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| IoError::File {
        path: origin.clone(),
        error,
    })?;
    Ok((parse(&text, &origin)?, origin))
}
