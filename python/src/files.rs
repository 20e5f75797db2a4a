//! FITS files of the project's formats: shear data (`read_shear`, `write_shear`) and
//! reconstructions (`write_map`, `read_map`), the files the command line reads and writes.

use crate::arrays::{to_numpy, vec_to_numpy};
use crate::errors::{guarded, io_error};
use crate::method::{PyPlan, PyReconstruction};
use crate::survey::PySurvey;
use numpy::PyArray3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use wlmap_core::NoiseSigma;
use wlmap_io::{HeaderCard, HeaderValue, Provenance, ShearFile};

/// Shear data read from a file: the cubes, their noise, the survey and the header.
#[pyclass(name = "ShearData", module = "wlmap", frozen)]
pub struct PyShearData {
    /// γ1, `[bin][y][x]`.
    #[pyo3(get)]
    gamma1: Py<PyArray3<f64>>,
    /// γ2, `[bin][y][x]`.
    #[pyo3(get)]
    gamma2: Py<PyArray3<f64>>,
    /// Per-component noise σ: one value per bin (homogeneous noise) or a `[bin][y][x]` array
    /// (`inf` = masked pixel) — what `Plan.reconstruct(noise=…)` takes.
    #[pyo3(get)]
    noise_sigma: Py<PyAny>,
    /// Galaxies per bin and pixel, where the file has them (else None).
    #[pyo3(get)]
    counts: Option<Py<PyArray3<f64>>>,
    /// The survey of the data.
    #[pyo3(get)]
    survey: Py<PySurvey>,
    /// The other primary-header keywords (provenance, halo, WCS), as a dict.
    #[pyo3(get)]
    header: Py<PyDict>,
    /// For binned catalogues, the binning report (galaxies kept and dropped, densities, σ_e);
    /// else None.
    #[pyo3(get)]
    summary: Option<String>,
}

/// Hands a shear file's arrays to numpy.
pub fn shear_data(py: Python<'_>, f: ShearFile, summary: Option<String>) -> PyResult<PyShearData> {
    let noise = match f.data.noise {
        NoiseSigma::PerBin(s) => vec_to_numpy(py, s).into_any().unbind(),
        NoiseSigma::PerPixel(a) => to_numpy(py, a).into_any().unbind(),
    };
    Ok(PyShearData {
        gamma1: to_numpy(py, f.data.gamma1).unbind(),
        gamma2: to_numpy(py, f.data.gamma2).unbind(),
        noise_sigma: noise,
        counts: f.counts.map(|c| to_numpy(py, c).unbind()),
        survey: Py::new(py, PySurvey { inner: f.survey })?,
        header: header_dict(py, &f.header)?.unbind(),
        summary,
    })
}

fn header_value<'py>(py: Python<'py>, v: &HeaderValue) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        HeaderValue::Int(i) => i.into_pyobject(py)?.into_any(),
        HeaderValue::Float(f) => f.into_pyobject(py)?.into_any(),
        HeaderValue::Str(s) => s.into_pyobject(py)?.into_any(),
        HeaderValue::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
    })
}

fn header_text(v: &HeaderValue) -> String {
    match v {
        HeaderValue::Int(i) => i.to_string(),
        HeaderValue::Float(f) => f.to_string(),
        HeaderValue::Str(s) => s.clone(),
        HeaderValue::Bool(b) => b.to_string(),
    }
}

fn header_dict<'py>(py: Python<'py>, cards: &[HeaderCard]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for c in cards {
        d.set_item(&c.key, header_value(py, &c.value)?)?;
    }
    Ok(d)
}

/// Header cards from a dict of keyword → value (int, float, str, bool).
fn cards_from(header: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<HeaderCard>> {
    let mut out = Vec::new();
    for (k, v) in header.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        let value = if v.is_instance_of::<pyo3::types::PyBool>() {
            HeaderValue::Bool(v.extract()?)
        } else if let Ok(i) = v.extract::<i64>() {
            HeaderValue::Int(i)
        } else if let Ok(f) = v.extract::<f64>() {
            HeaderValue::Float(f)
        } else if let Ok(s) = v.extract::<String>() {
            HeaderValue::Str(s)
        } else {
            return Err(PyValueError::new_err(format!(
                "header[{key:?}] = {v}: expected int, float, str or bool"
            )));
        };
        out.push(HeaderCard::new(&key, value, "").map_err(io_error)?);
    }
    Ok(out)
}

/// Reads a shear file (the format `wlmap simulate` and `wlmap catalog bin` write).
#[pyfunction]
pub fn read_shear(py: Python<'_>, path: PathBuf) -> PyResult<PyShearData> {
    let f = py.detach(|| guarded(|| wlmap_io::read_shear_fits(&path).map_err(io_error)))?;
    shear_data(py, f, None)
}

/// Writes shear data of `survey` to a FITS shear file that `wlmap reconstruct` reads; `noise`
/// as in `Plan.reconstruct`, `header` extra primary keywords (e.g. `{"SEED": 1}`).
#[pyfunction]
#[pyo3(signature = (path, gamma1, gamma2, survey, noise = None, header = None))]
pub fn write_shear(
    py: Python<'_>,
    path: PathBuf,
    gamma1: &Bound<'_, PyAny>,
    gamma2: &Bound<'_, PyAny>,
    survey: &PySurvey,
    noise: Option<&Bound<'_, PyAny>>,
    header: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let data = PyPlan::check_shear(&survey.inner, false, gamma1, gamma2, noise, None)?;
    let file = ShearFile {
        survey: survey.inner.clone(),
        data,
        counts: None,
        header: cards_from(header)?,
    };
    py.detach(|| guarded(|| wlmap_io::write_shear_fits(&path, &file).map_err(io_error)))
}

/// Writes a reconstruction to FITS as `wlmap reconstruct` does (map, support, planes, B mode;
/// `METHOD`, every parameter and diagnostic in the header), atomically; `header` adds primary
/// keywords.
#[pyfunction]
#[pyo3(signature = (path, reconstruction, header = None))]
pub fn write_map(
    py: Python<'_>,
    path: PathBuf,
    reconstruction: &PyReconstruction,
    header: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let rec = reconstruction.to_rust(py)?;
    let mut cards = cards_from(header)?;
    cards.extend(
        Provenance {
            method: Some(reconstruction.method_name().to_string()),
            ..Provenance::default()
        }
        .cards()
        .map_err(io_error)?,
    );
    cards.extend(
        wlmap_io::parameter_cards("PARAM", reconstruction.parameter_pairs()).map_err(io_error)?,
    );
    cards.push(
        HeaderCard::new(
            "PIXARCM",
            reconstruction.pixel_side(),
            "pixel side [arcmin]",
        )
        .map_err(io_error)?,
    );
    py.detach(|| {
        guarded(|| wlmap_io::write_reconstruction_fits(&path, &rec, &cards).map_err(io_error))
    })
}

/// Reads a reconstruction file (`wlmap reconstruct`'s output or `write_map`'s).
#[pyfunction]
pub fn read_map(py: Python<'_>, path: PathBuf) -> PyResult<PyReconstruction> {
    let (rec, header) =
        py.detach(|| guarded(|| wlmap_io::read_reconstruction_fits(&path).map_err(io_error)))?;
    let method = wlmap_io::find_card(&header, "METHOD")
        .and_then(|c| c.value.as_str().map(str::to_string))
        .unwrap_or_default();
    let params: Vec<(String, String)> = wlmap_io::prefixed_values(&header, "PARAM")
        .iter()
        .map(|(k, v)| (k.clone(), header_text(v)))
        .collect();
    let pixel_arcmin = wlmap_io::find_card(&header, "PIXARCM")
        .and_then(|c| c.value.as_f64())
        .unwrap_or(f64::NAN);
    PyReconstruction::new(py, rec, &method, params, pixel_arcmin)
}
