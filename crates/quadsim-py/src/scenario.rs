//! `quadsim.Scenario`, the argument every function takes (or a path, or TOML text), and the
//! conversions between Python values and TOML.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quadsim_core::scenario::Scenario as CoreScenario;
use quadsim_io::scenario_file;

use crate::{io_err, to_py, ScenarioError};

/// A scenario: every section of a scenario file, validated. Build it from a file, TOML text or a
/// dict; `replace` sets dotted keys (the same keys as sweep axes). Scenarios pickle.
#[pyclass(frozen, module = "quadsim._core", name = "Scenario")]
#[derive(Clone)]
pub struct Scenario {
    pub inner: CoreScenario,
}

/// A Python value as TOML: dicts, lists and tuples, bools, ints, floats, strings.
pub fn to_toml(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            // None is an unset optional key, as `to_dict` writes it.
            if v.is_none() {
                continue;
            }
            let k: String = k
                .extract()
                .map_err(|_| ScenarioError::new_err(format!("{at}: keys must be strings")))?;
            let here = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            t.insert(k, to_toml(&v, &here)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("tolist")? {
        let list = if obj.hasattr("tolist")? {
            obj.call_method0("tolist")?
        } else {
            obj.clone()
        };
        let items: Vec<toml::Value> = list
            .try_iter()?
            .enumerate()
            .map(|(i, x)| to_toml(&x?, &format!("{at}[{i}]")))
            .collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(items));
    }
    Err(ScenarioError::new_err(format!(
        "{at} = {} is not allowed; scenario values are numbers, strings, booleans, lists and dicts",
        obj.repr()?
    )))
}

impl Scenario {
    fn from_value(value: toml::Value, origin: &str) -> PyResult<Self> {
        let inner = scenario_file::from_value(value, origin, &|_| None).map_err(io_err)?;
        Ok(Self { inner })
    }

    fn value(&self) -> toml::Value {
        toml::Value::try_from(&self.inner).expect("a scenario serialises")
    }
}

#[pymethods]
impl Scenario {
    /// The built-in default (the paper's 1 m X displacement, elastic blades), or the scenario
    /// in TOML `toml`.
    #[new]
    #[pyo3(signature = (toml=None))]
    fn new(toml: Option<&str>) -> PyResult<Self> {
        match toml {
            None => Ok(Self {
                inner: CoreScenario::paper(),
            }),
            Some(t) => Self::from_toml(t),
        }
    }

    /// The scenario file at `path`.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let (inner, _) = scenario_file::load(Some(&path)).map_err(io_err)?;
        Ok(Self { inner })
    }

    /// The scenario in TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let inner = scenario_file::parse(text, "<toml>").map_err(io_err)?;
        Ok(Self { inner })
    }

    /// The scenario in a dict shaped like the file (`{"vehicle": {"rotor_count": 6}}`); a
    /// value None leaves an optional key unset.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::from_value(to_toml(d.as_any(), "")?, "<dict>")
    }

    /// Any scenario argument (a `Scenario`, a dict, a path, TOML text, or None for the
    /// default) as a `Scenario`, as every function taking a scenario reads it.
    #[staticmethod]
    #[pyo3(signature = (obj=None))]
    fn coerce(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self {
            inner: scenario_arg(obj)?,
        })
    }

    /// Every key resolved, as nested dicts (None for an unset optional key).
    fn to_dict(&self, py: Python<'_>) -> PyResult<PyObject> {
        let json = serde_json::to_value(&self.inner).expect("a scenario serialises");
        to_py(py, &json)
    }

    /// Every key resolved, as TOML text (what `quadsim scenario show` prints, without comments).
    fn to_toml(&self) -> String {
        toml::to_string(&self.inner).expect("a scenario serialises")
    }

    /// A copy with dotted keys set, validated: `s.replace(**{"controller.gains.k1_z": 0.2})`.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut v = self.value();
        if let Some(c) = changes {
            for (k, x) in c.iter() {
                let key: String = k.extract()?;
                scenario_file::set_key(&mut v, &key, to_toml(&x, &key)?);
            }
        }
        Self::from_value(v, "<replace>")
    }

    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(PyObject, (String,))> {
        let py = slf.py();
        let ctor = py.get_type::<Scenario>().getattr("from_toml")?.unbind();
        Ok((ctor, (slf.get().to_toml(),)))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .downcast::<Scenario>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "<quadsim.Scenario: {} rotors, {} aerodynamics, {} controller, {} s>",
            s.vehicle.rotor_count,
            quadsim_io::app::setting_text(&s.aero.model),
            quadsim_io::app::setting_text(&s.controller.kind),
            s.simulation.duration
        )
    }
}

/// A scenario argument: a `Scenario`, a dict shaped like the file, a path (`str` naming an
/// existing file, or `os.PathLike`), TOML text, or `None` for the built-in default.
pub fn scenario_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<CoreScenario> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(CoreScenario::paper());
    };
    if let Ok(s) = obj.downcast::<Scenario>() {
        return Ok(s.get().inner.clone());
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        return Ok(Scenario::from_dict(d)?.inner);
    }
    if let Ok(text) = obj.extract::<String>() {
        let looks_like_path = !text.contains('\n') && std::path::Path::new(&text).is_file();
        return if looks_like_path {
            Ok(Scenario::from_file(text.into())?.inner)
        } else {
            Ok(Scenario::from_toml(&text)?.inner)
        };
    }
    if let Ok(path) = obj.extract::<std::path::PathBuf>() {
        return Ok(Scenario::from_file(path)?.inner);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "a scenario must be a quadsim.Scenario, a dict, a path, TOML text or None; got {}",
        obj.get_type().name()?
    )))
}

/// The sweep file (TOML text) of `scenario` as the base and `axes` (a dict: dotted key -> a list
/// of values, or a dict `{"from", "to", "count", "scale"}` for a range), with `mode` ("grid",
/// "random" or "latin_hypercube"), `count` and `seed`: what `quadsim.sweep` runs.
#[pyfunction]
#[pyo3(signature = (scenario, axes, mode="grid", count=None, seed=None))]
pub fn sweep_text(
    scenario: Option<&Bound<'_, PyAny>>,
    axes: &Bound<'_, PyDict>,
    mode: &str,
    count: Option<i64>,
    seed: Option<i64>,
) -> PyResult<String> {
    let base = toml::Value::try_from(scenario_arg(scenario)?).expect("a scenario serialises");
    let mut file = toml::Table::new();
    file.insert("base".into(), base);
    file.insert("mode".into(), toml::Value::String(mode.into()));
    if let Some(c) = count {
        file.insert("count".into(), toml::Value::Integer(c));
    }
    if let Some(s) = seed {
        file.insert("seed".into(), toml::Value::Integer(s));
    }
    let mut list = Vec::new();
    for (k, spec) in axes.iter() {
        let key: String = k.extract()?;
        let mut axis = toml::Table::new();
        axis.insert("key".into(), toml::Value::String(key.clone()));
        let field = if spec.downcast::<PyDict>().is_ok() {
            "range"
        } else {
            "values"
        };
        axis.insert(field.into(), to_toml(&spec, &key)?);
        list.push(toml::Value::Table(axis));
    }
    file.insert("axis".into(), toml::Value::Array(list));
    toml::to_string(&toml::Value::Table(file)).map_err(|e| ScenarioError::new_err(e.to_string()))
}
