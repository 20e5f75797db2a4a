//! The package's only use of the method registry (`wlmap_study::registry`): building methods and
//! detectors from a name and a parameter table, and listing them with their parameter docs.

use crate::params::parameter_value;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wlmap_core::{Dimensionality, ParamDoc, Reconstructor};
use wlmap_detect::Detector;
use wlmap_study::registry;

/// Builds the method `name` from its parameters (unknown keys and bad values are
/// `ValueError`s naming them).
pub fn build_method(name: &str, mut table: toml::Table) -> PyResult<Box<dyn Reconstructor>> {
    table.insert("name".into(), toml::Value::String(name.into()));
    registry::build_reconstructor(&table).map_err(PyValueError::new_err)
}

/// Builds the detector `kind` from its parameters.
pub fn build_detector(kind: &str, mut table: toml::Table) -> PyResult<Box<dyn Detector>> {
    table.insert("kind".into(), toml::Value::String(kind.into()));
    registry::build_detector(&table).map_err(PyValueError::new_err)
}

/// `"2D"` or `"3D"`.
pub fn dimensionality_name(d: Dimensionality) -> &'static str {
    match d {
        Dimensionality::TwoD => "2D",
        Dimensionality::ThreeD => "3D",
    }
}

fn parameter_docs<'py>(py: Python<'py>, docs: &[ParamDoc]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for p in docs {
        let d = PyDict::new(py);
        d.set_item("default", parameter_value(py, &p.default)?)?;
        d.set_item("unit", p.unit)?;
        d.set_item("help", p.help)?;
        out.set_item(p.name, d)?;
    }
    Ok(out)
}

/// Every method: `{name: {"summary", "dimensionality", "parameters": {key: {"default", "unit",
/// "help"}}}}`, in the order `wlmap methods` lists them.
pub fn methods(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for m in registry::methods() {
        let d = PyDict::new(py);
        d.set_item("summary", m.summary)?;
        d.set_item("dimensionality", dimensionality_name(m.dimensionality))?;
        d.set_item("parameters", parameter_docs(py, &(m.params)())?)?;
        out.set_item(m.name, d)?;
    }
    Ok(out)
}

/// Every detector: `{kind: {"summary", "parameters": {…}}}`.
pub fn detectors(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for k in registry::detectors() {
        let d = PyDict::new(py);
        d.set_item("summary", k.summary)?;
        d.set_item("parameters", parameter_docs(py, &(k.params)())?)?;
        out.set_item(k.kind, d)?;
    }
    Ok(out)
}
