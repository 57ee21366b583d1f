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
    validated(scenario, origin, &|key| line_of(text, key))
}

/// Reads and validates a scenario from a TOML value built in memory (a sweep's `[base]` table
/// with a run's axis values set). `locate` gives the line, in the user's own file, that an
/// invalid key comes from; errors never cite lines of the value re-serialised as text, which
/// the user has never seen.
pub fn from_value(
    value: toml::Value,
    origin: &str,
    locate: &dyn Fn(&str) -> Option<usize>,
) -> Result<Scenario, IoError> {
    let scenario: Scenario = value
        .try_into()
        .map_err(|e: toml::de::Error| IoError::Parse {
            origin: origin.to_string(),
            message: e.message().trim_end().to_string(),
        })?;
    validated(scenario, origin, locate)
}

fn validated(
    scenario: Scenario,
    origin: &str,
    locate: &dyn Fn(&str) -> Option<usize>,
) -> Result<Scenario, IoError> {
    scenario.validate().map_err(|error| IoError::Invalid {
        origin: origin.to_string(),
        line: error.key().and_then(locate),
        error: Box::new(error),
    })?;
    Ok(scenario)
}

/// The 1-based line of the dotted `key` (`controller.gains.k1_theta`, `reference.path.points[2]`)
/// in the TOML `text`, or of its deepest ancestor that the text sets.
pub fn line_of(text: &str, key: &str) -> Option<usize> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut span = None;
    'walk: for segment in key.split('.') {
        let mut parts = segment.split('[');
        let name = parts.next()?;
        let Some(next) = item.get(name) else { break };
        item = next;
        span = item.span().or(span);
        for idx in parts {
            let Some(i) = idx
                .trim_end_matches(']')
                .parse::<usize>()
                .ok()
                .and_then(|i| item.get(i))
            else {
                break 'walk;
            };
            item = i;
            span = item.span().or(span);
        }
    }
    span.map(|s| text[..s.start].matches('\n').count() + 1)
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

/// Sets the dotted `key` of `table` to `value`, creating tables on the way.
pub fn set_key(table: &mut toml::Value, key: &str, value: toml::Value) {
    let mut cur = table;
    let parts: Vec<&str> = key.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        let t = cur.as_table_mut().expect("tables on the path");
        cur = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()));
        if !cur.is_table() {
            *cur = toml::Value::Table(Default::default());
        }
    }
    cur.as_table_mut()
        .expect("table")
        .insert(parts[parts.len() - 1].to_string(), value);
}
