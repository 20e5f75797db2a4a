//! `wlmap.Survey`: everything static about a data set (grid, source bins with their n(z), σ_e,
//! cosmology), from which methods build their plans.

use crate::arrays::{vec_to_numpy, vector};
use crate::errors::core_error;
use crate::params::{dict_to_table, from_toml};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wlmap_core::{Cosmology, Grid, RedshiftBin, Survey};

/// A survey: a grid of `ny × nx` pixels of `pixel_arcmin`, source bins (one for 2D data, several
/// for tomography) each with its tabulated true-redshift distribution and galaxy density, the
/// per-component shape noise `sigma_e` and a flat ΛCDM cosmology.
///
/// `bins` is a list of dicts with keys `z` (increasing nodes ≥ 0), `pdf` (n(z) at the nodes,
/// ≥ 0, any normalisation), `n_gal_per_arcmin2` (> 0) and optionally `z_phot_lo`, `z_phot_hi`
/// (the photo-z edges, default the ends of `z`). `cosmology` is a dict with any of `omega_m`,
/// `omega_lambda`, `h`, `w` (default: the paper's 0.264, 0.736, 0.71, −1).
#[pyclass(name = "Survey", module = "wlmap", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PySurvey {
    pub inner: Survey,
}

fn float_item(d: &Bound<'_, PyDict>, key: &str, name: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        Some(v) => Ok(Some(v.extract().map_err(|_| {
            PyTypeError::new_err(format!("{name}.{key}: expected a number, got {v}"))
        })?)),
        None => Ok(None),
    }
}

fn bin_from_dict(d: &Bound<'_, PyDict>, index: usize) -> PyResult<RedshiftBin> {
    let name = format!("bins[{index}]");
    for k in d.keys() {
        let k: String = k.extract()?;
        if !["z", "pdf", "n_gal_per_arcmin2", "z_phot_lo", "z_phot_hi"].contains(&k.as_str()) {
            return Err(PyValueError::new_err(format!(
                "{name}: unknown key `{k}` (expected z, pdf, n_gal_per_arcmin2, z_phot_lo, z_phot_hi)"
            )));
        }
    }
    let get = |k: &str| {
        d.get_item(k)?
            .ok_or_else(|| PyValueError::new_err(format!("{name}: missing key `{k}`")))
    };
    let z = vector(&get("z")?, &format!("{name}.z"))?;
    let pdf = vector(&get("pdf")?, &format!("{name}.pdf"))?;
    let n_gal = float_item(d, "n_gal_per_arcmin2", &name)?
        .ok_or_else(|| PyValueError::new_err(format!("{name}: missing key `n_gal_per_arcmin2`")))?;
    let (z_first, z_last) = (
        z.first().copied().unwrap_or(f64::NAN),
        z.last().copied().unwrap_or(f64::NAN),
    );
    Ok(RedshiftBin {
        z_phot_lo: float_item(d, "z_phot_lo", &name)?.unwrap_or(z_first),
        z_phot_hi: float_item(d, "z_phot_hi", &name)?.unwrap_or(z_last),
        z,
        pdf,
        n_gal_per_arcmin2: n_gal,
    })
}

/// A cosmology from a dict of its parameters (missing ones: the paper's).
pub fn cosmology_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Cosmology> {
    let Some(obj) = obj else {
        return Ok(Cosmology::paper());
    };
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("cosmology: expected a dict"))?;
    let t = dict_to_table(d, Some("cosmology"))?;
    toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| {
            PyValueError::new_err(format!("cosmology: {}", e.to_string().trim()))
        })
}

fn grid(nx: usize, ny: usize, pixel_arcmin: f64) -> PyResult<Grid> {
    Grid::new(nx, ny, pixel_arcmin).map_err(core_error)
}

#[pymethods]
impl PySurvey {
    #[new]
    #[pyo3(signature = (nx, ny, pixel_arcmin, bins, sigma_e = 0.25, cosmology = None))]
    fn new(
        nx: usize,
        ny: usize,
        pixel_arcmin: f64,
        bins: &Bound<'_, PyAny>,
        sigma_e: f64,
        cosmology: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let list = bins
            .cast::<PyList>()
            .map_err(|_| PyTypeError::new_err("bins: expected a list of dicts"))?;
        let mut out = Vec::new();
        for (i, b) in list.iter().enumerate() {
            let d = b.cast::<PyDict>().map_err(|_| {
                PyTypeError::new_err(format!("bins[{i}]: expected a dict, got {b}"))
            })?;
            out.push(bin_from_dict(d, i)?);
        }
        let inner = Survey::new(
            grid(nx, ny, pixel_arcmin)?,
            out,
            sigma_e,
            cosmology_from(cosmology)?,
        )
        .map_err(core_error)?;
        Ok(PySurvey { inner })
    }

    /// All sources at one redshift `z_source` (a single lens-source plane), `n_gal_per_arcmin2`
    /// galaxies per arcmin².
    #[staticmethod]
    #[pyo3(signature = (nx, ny, pixel_arcmin, z_source, n_gal_per_arcmin2, sigma_e = 0.25, cosmology = None))]
    fn single_plane(
        nx: usize,
        ny: usize,
        pixel_arcmin: f64,
        z_source: f64,
        n_gal_per_arcmin2: f64,
        sigma_e: f64,
        cosmology: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if !(z_source.is_finite() && z_source > 0.0) {
            return Err(PyValueError::new_err(format!(
                "z_source = {z_source}: must be finite and > 0"
            )));
        }
        let inner = Survey::new(
            grid(nx, ny, pixel_arcmin)?,
            vec![RedshiftBin::single_plane(z_source, n_gal_per_arcmin2)],
            sigma_e,
            cosmology_from(cosmology)?,
        )
        .map_err(core_error)?;
        Ok(PySurvey { inner })
    }

    /// The paper's simulated survey: 64 × 64 pixels of 1′, 30 galaxies/arcmin² in 30 equal-count
    /// photo-z bins, σ_e = 0.25 (the survey of `wlmap.simulate()`).
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        let sim = crate::simulate::paper_simulator(None)?;
        Ok(PySurvey {
            inner: sim.survey().clone(),
        })
    }

    /// The single-bin (2D) view of the same galaxies (galaxy-weighted mean n(z)).
    fn projected(&self) -> Self {
        PySurvey {
            inner: self.inner.projected(),
        }
    }

    /// Pixels along x.
    #[getter]
    fn nx(&self) -> usize {
        self.inner.grid.nx
    }

    /// Pixels along y.
    #[getter]
    fn ny(&self) -> usize {
        self.inner.grid.ny
    }

    /// Pixel side in arcmin.
    #[getter]
    fn pixel_arcmin(&self) -> f64 {
        self.inner.grid.pixel_arcmin
    }

    /// Intrinsic ellipticity dispersion per component.
    #[getter]
    fn sigma_e(&self) -> f64 {
        self.inner.sigma_e
    }

    /// Number of source bins.
    #[getter]
    fn n_bins(&self) -> usize {
        self.inner.n_bins()
    }

    /// The source bins, as dicts of `z`, `pdf` (numpy arrays), `n_gal_per_arcmin2`,
    /// `z_phot_lo`, `z_phot_hi`, `z_mean`.
    #[getter]
    fn bins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for b in &self.inner.bins {
            let d = PyDict::new(py);
            d.set_item("z", vec_to_numpy(py, b.z.clone()))?;
            d.set_item("pdf", vec_to_numpy(py, b.pdf.clone()))?;
            d.set_item("n_gal_per_arcmin2", b.n_gal_per_arcmin2)?;
            d.set_item("z_phot_lo", b.z_phot_lo)?;
            d.set_item("z_phot_hi", b.z_phot_hi)?;
            d.set_item("z_mean", b.mean_z())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The cosmology as a dict (`omega_m`, `omega_lambda`, `h`, `w`).
    #[getter]
    fn cosmology<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = toml::Value::try_from(self.inner.cosmology)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        from_toml(py, &v)
    }

    /// Per-component noise σ of one pixel of each bin with the expected galaxy count,
    /// σ_e / √(n_gal θ_pix²): the noise of simulated data, and the default `noise` of
    /// `Plan.reconstruct`.
    #[getter]
    fn pixel_noise_sigma<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec_to_numpy(py, pixel_noise_sigma(&self.inner))
    }

    fn __repr__(&self) -> String {
        let g = self.inner.grid;
        format!(
            "Survey(nx={}, ny={}, pixel_arcmin={}, bins={}, sigma_e={})",
            g.nx,
            g.ny,
            g.pixel_arcmin,
            self.inner.n_bins(),
            self.inner.sigma_e
        )
    }
}

/// σ_e/√N per bin.
pub fn pixel_noise_sigma(s: &Survey) -> Vec<f64> {
    (0..s.n_bins()).map(|b| s.pixel_noise_sigma(b)).collect()
}
