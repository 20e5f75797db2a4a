//! Python values → TOML values: the keyword arguments of methods, detectors, binning and study
//! configurations become the same TOML tables the command line's `--set key=value` and
//! configuration files give, so every key is parsed and checked by the same code.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// One Python value as TOML: bool, int, float, str, list/tuple, dict (str keys), numpy scalars
/// and arrays (through `.tolist()`), `os.PathLike` (as its path string). `None` is refused:
/// leaving a key out is how a default is chosen.
pub fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if obj.is_none() {
        return Err(PyValueError::new_err(format!(
            "`{key}` = None: leave the key out to get its default"
        )));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let v: i64 = obj.extract().map_err(|_| {
            PyValueError::new_err(format!("`{key}` = {obj}: integer out of the 64-bit range"))
        })?;
        return Ok(toml::Value::Integer(v));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(toml::Value::Table(dict_to_table(d, Some(key))?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_toml(&item?, &format!("{key}[{i}]"))?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy scalars and arrays: their Python equivalents.
    if obj.hasattr("dtype")? && obj.hasattr("tolist")? {
        return to_toml(&obj.call_method0("tolist")?, key);
    }
    if obj.hasattr("__fspath__")? {
        return to_toml(&obj.call_method0("__fspath__")?, key);
    }
    Err(PyTypeError::new_err(format!(
        "`{key}`: a {} is not a configuration value (expected bool, int, float, str, list or dict)",
        obj.get_type().name()?
    )))
}

/// A dict with string keys as a TOML table; `prefix` names the enclosing key in messages.
pub fn dict_to_table(d: &Bound<'_, PyDict>, prefix: Option<&str>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{}keys must be strings, got {k}",
                prefix.map(|p| format!("`{p}`: ")).unwrap_or_default()
            ))
        })?;
        let name = match prefix {
            Some(p) => format!("{p}.{k}"),
            None => k.clone(),
        };
        t.insert(k, to_toml(&v, &name)?);
    }
    Ok(t)
}

/// Keyword arguments (`**params`) as a TOML table (empty when none are given).
pub fn kwargs_table(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<toml::Table> {
    kwargs.map_or(Ok(toml::Table::new()), |d| dict_to_table(d, None))
}

/// A TOML value as a Python object (for parameter listings and diagnostics).
pub fn from_toml<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| from_toml(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, from_toml(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A parameter value as printed in headers (`"3.5"`, `"clean"`, `"[64, 64]"`) parsed back to a
/// Python value where it is a TOML value, else kept as the string.
pub fn parameter_value<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => match t.remove("v") {
            Some(v) => from_toml(py, &v),
            None => Ok(text.into_pyobject(py)?.into_any()),
        },
        Err(_) => Ok(text.into_pyobject(py)?.into_any()),
    }
}
