//! `wlmap.Method` → `Method.plan(survey)` → `Plan.reconstruct(gamma1, gamma2, noise=…)` →
//! `Reconstruction`: the two-phase `Reconstructor` → `Plan` of the library, on numpy arrays.

use crate::arrays::{array_dyn, cube_into, into_cube, to_numpy};
use crate::errors::{core_error, guarded};
use crate::params::{kwargs_table, parameter_value};
use crate::registry::{build_method, dimensionality_name};
use crate::survey::{pixel_noise_sigma, PySurvey};
use ndarray::{Array3, Array4};
use numpy::{PyArray3, PyArray4, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Arc, Mutex};
use wlmap_core::{
    Dimensionality, NoiseSigma, Plan, Plane, Quantity, Reconstruction, Reconstructor, ShearMaps,
    Survey,
};

/// A mass-mapping method with validated parameters: `Method("mrlens", k_sigma=3.5)`.
///
/// `name` is one of `wlmap.methods()` (`"ks"`, `"wiener"`, `"mrlens"`, `"glimpse"`); the keyword
/// arguments are its parameters, with the keys and values of `wlmap methods` and
/// `wlmap reconstruct --set key=value`. An unknown key or a value out of range is a
/// `ValueError` naming it.
#[pyclass(name = "Method", module = "wlmap", frozen)]
pub struct PyMethod {
    inner: Arc<dyn Reconstructor>,
}

#[pymethods]
impl PyMethod {
    #[new]
    #[pyo3(signature = (name, **params))]
    fn new(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner = build_method(name, kwargs_table(params)?)?;
        Ok(PyMethod {
            inner: Arc::from(inner),
        })
    }

    /// Registry name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// `"2D"` (κ from the projected data) or `"3D"` (δ on lens planes from the bins).
    #[getter]
    fn dimensionality(&self) -> &'static str {
        dimensionality_name(self.inner.dimensionality())
    }

    /// The parameter values in force (defaults included).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        parameters_dict(py, &self.inner.parameters())
    }

    /// Precomputes everything that depends only on the survey (FFT plans, operators, noise
    /// levels, thresholds). 2D methods plan on `survey.projected()`. The plan is reusable and
    /// may be called from several Python threads at once.
    fn plan(&self, py: Python<'_>, survey: &PySurvey) -> PyResult<PyPlan> {
        let s = survey.inner.clone();
        let method = self.inner.clone();
        let plan = py.detach(|| guarded(|| method.plan(&s).map_err(core_error)))?;
        Ok(PyPlan {
            inner: plan,
            method: self.inner.clone(),
            survey: s,
            buffers: Mutex::new(Vec::new()),
        })
    }

    fn __repr__(&self) -> String {
        let params: Vec<String> = self
            .inner
            .parameters()
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        format!("Method({:?}, {})", self.inner.name(), params.join(", "))
    }
}

fn parameters_dict<'py>(
    py: Python<'py>,
    params: &[(String, String)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in params {
        d.set_item(k, parameter_value(py, v)?)?;
    }
    Ok(d)
}

/// Shear buffers a plan keeps for reuse: one pair per thread calling it at once, up to this.
const MAX_BUFFERS: usize = 8;

/// A method bound to a survey. `reconstruct` releases the GIL while it computes.
#[pyclass(name = "Plan", module = "wlmap", frozen)]
pub struct PyPlan {
    inner: Box<dyn Plan>,
    method: Arc<dyn Reconstructor>,
    survey: Survey,
    /// γ1, γ2 arrays of earlier calls, reused as the destination of the next call's input copy.
    buffers: Mutex<Vec<(Array3<f64>, Array3<f64>)>>,
}

impl PyPlan {
    /// The shear data of one call, checked against `survey` (a 2D method, `two_d`, also takes
    /// the projected single bin of a tomographic survey), with the noise model.
    pub fn check_shear(
        survey: &Survey,
        two_d: bool,
        gamma1: &Bound<'_, PyAny>,
        gamma2: &Bound<'_, PyAny>,
        noise: Option<&Bound<'_, PyAny>>,
        buffers: Option<(Array3<f64>, Array3<f64>)>,
    ) -> PyResult<ShearMaps> {
        let (b1, b2) = buffers.unzip();
        let g1 = cube_into(gamma1, "gamma1", b1)?;
        let g2 = cube_into(gamma2, "gamma2", b2)?;
        if g1.dim() != g2.dim() {
            return Err(PyValueError::new_err(format!(
                "gamma1 has shape {:?} but gamma2 has {:?}",
                g1.shape(),
                g2.shape()
            )));
        }
        let (nb, ny, nx) = g1.dim();
        let grid = survey.grid;
        if (ny, nx) != grid.shape2() {
            return Err(PyValueError::new_err(format!(
                "gamma1 has {ny} × {nx} pixels (ny × nx) but the survey grid has {} × {}",
                grid.ny, grid.nx
            )));
        }
        let survey_bins = survey.n_bins();
        if nb != survey_bins && !(two_d && nb == 1) {
            return Err(PyValueError::new_err(format!(
                "gamma1 has {nb} bin(s) but the survey has {survey_bins}{}",
                if two_d {
                    " (a 2D method also takes the projected single bin)"
                } else {
                    ""
                }
            )));
        }
        let noise = noise_model(noise, nb, &g1, survey)?;
        Ok(ShearMaps {
            gamma1: g1,
            gamma2: g2,
            noise,
        })
    }

    /// Validates and reconstructs (the GIL released), as `wlmap reconstruct` does after reading
    /// its input; the shear arrays then go back to the plan's buffers for the next call.
    pub fn run(&self, py: Python<'_>, data: ShearMaps) -> PyResult<Reconstruction> {
        let (rec, data) = py.detach(|| {
            guarded(|| {
                data.validate().map_err(core_error)?;
                let rec = self.inner.reconstruct(&data).map_err(core_error)?;
                Ok((rec, data))
            })
        })?;
        let mut buffers = self.buffers.lock().unwrap_or_else(|e| e.into_inner());
        if buffers.len() < MAX_BUFFERS {
            buffers.push((data.gamma1, data.gamma2));
        }
        Ok(rec)
    }

    /// A pair of shear buffers from earlier calls, if one is free.
    fn take_buffers(&self) -> Option<(Array3<f64>, Array3<f64>)> {
        self.buffers.lock().unwrap_or_else(|e| e.into_inner()).pop()
    }

    /// The Rust plan (for the overhead benchmark).
    pub fn plan(&self) -> &dyn Plan {
        self.inner.as_ref()
    }

    /// The survey the plan was built for.
    pub fn survey_ref(&self) -> &Survey {
        &self.survey
    }

    /// The method's dimensionality.
    pub fn dimensionality(&self) -> Dimensionality {
        self.method.dimensionality()
    }
}

/// The noise σ of the data: `None` → the survey's σ_e/√N per bin (that of simulated data; for
/// the projected single bin of a tomographic survey, that of the projected survey); a number →
/// the same σ in every bin; a 1-D array → one σ per bin; an array of the data's shape → σ per
/// bin and pixel (`inf` = masked pixel, no galaxies).
fn noise_model(
    noise: Option<&Bound<'_, PyAny>>,
    nb: usize,
    g1: &Array3<f64>,
    survey: &Survey,
) -> PyResult<NoiseSigma> {
    let Some(noise) = noise.filter(|n| !n.is_none()) else {
        let s = if nb == survey.n_bins() {
            pixel_noise_sigma(survey)
        } else {
            pixel_noise_sigma(&survey.projected())
        };
        return Ok(NoiseSigma::PerBin(s));
    };
    let a = array_dyn(noise, "noise")?;
    match a.ndim() {
        0 => Ok(NoiseSigma::PerBin(vec![
            a.iter()
                .copied()
                .next()
                .unwrap_or(f64::NAN);
            nb
        ])),
        1 => {
            if a.len() != nb {
                return Err(PyValueError::new_err(format!(
                    "noise has {} value(s) for {nb} bin(s)",
                    a.len()
                )));
            }
            Ok(NoiseSigma::PerBin(a.iter().copied().collect()))
        }
        _ => {
            let sigma = into_cube(a, "noise")?;
            if sigma.dim() != g1.dim() {
                return Err(PyValueError::new_err(format!(
                    "noise has shape {:?} but the shear has {:?}",
                    sigma.shape(),
                    g1.shape()
                )));
            }
            Ok(NoiseSigma::PerPixel(sigma))
        }
    }
}

#[pymethods]
impl PyPlan {
    /// Reconstructs one realisation: `gamma1`, `gamma2` are `[bin][y][x]` (or `[y][x]` for one
    /// bin) arrays of the survey's grid; a 2D method also takes the bins of a tomographic survey
    /// (projected galaxy-weighted, as the command line does). `noise` is the per-component σ:
    /// None (the survey's σ_e/√N per bin), a number, one value per bin, or an array of the
    /// data's shape (σ per pixel, `inf` = masked). Returns a `Reconstruction`.
    #[pyo3(signature = (gamma1, gamma2, noise = None))]
    fn reconstruct(
        &self,
        py: Python<'_>,
        gamma1: &Bound<'_, PyAny>,
        gamma2: &Bound<'_, PyAny>,
        noise: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyReconstruction> {
        let two_d = self.dimensionality() == Dimensionality::TwoD;
        let buffers = self.take_buffers();
        let data = PyPlan::check_shear(&self.survey, two_d, gamma1, gamma2, noise, buffers)?;
        let rec = self.run(py, data)?;
        PyReconstruction::new(
            py,
            rec,
            self.method.name(),
            self.method.parameters(),
            self.survey.grid.pixel_arcmin,
        )
    }

    /// Per-plane pixel noise σ of the output map for pure-noise input, where the method knows it.
    #[getter]
    fn map_noise_sigma(&self) -> Option<Vec<f64>> {
        self.inner.map_noise_sigma()
    }

    /// The method's name.
    #[getter]
    fn method(&self) -> &str {
        self.method.name()
    }

    /// The survey the plan was built for.
    #[getter]
    fn survey(&self) -> PySurvey {
        PySurvey {
            inner: self.survey.clone(),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan({:?}, {} × {} pixels, {} bin(s))",
            self.method.name(),
            self.survey.grid.ny,
            self.survey.grid.nx,
            self.survey.n_bins()
        )
    }
}

/// A reconstructed map with everything a detector or a file writer needs.
#[pyclass(name = "Reconstruction", module = "wlmap", frozen)]
pub struct PyReconstruction {
    /// The map, `[plane][y][x]` float64: κ (2D methods, one plane) or δ (3D methods).
    #[pyo3(get)]
    map: Py<PyArray3<f64>>,
    /// The multiresolution support (union over scales), `[plane][y][x]` bool, or None.
    #[pyo3(get)]
    support: Option<Py<PyArray3<bool>>>,
    /// The support per scale, `[plane][scale][y][x]` bool, or None.
    #[pyo3(get)]
    support_per_scale: Option<Py<PyArray4<bool>>>,
    /// The B-mode map where the method yields one, or None.
    #[pyo3(get)]
    kappa_b: Option<Py<PyArray3<f64>>>,
    /// `"kappa"` or `"delta"`.
    quantity: Quantity,
    planes: Vec<Plane>,
    noise_sigma: Option<Vec<f64>>,
    diagnostics: Vec<(String, f64)>,
    /// The method's registry name.
    #[pyo3(get)]
    method: String,
    parameters: Vec<(String, String)>,
    /// Pixel side of the map, arcmin.
    #[pyo3(get)]
    pixel_arcmin: f64,
}

impl PyReconstruction {
    /// Hands the arrays of `rec` to numpy (no copy).
    pub fn new(
        py: Python<'_>,
        rec: Reconstruction,
        method: &str,
        parameters: Vec<(String, String)>,
        pixel_arcmin: f64,
    ) -> PyResult<Self> {
        Ok(PyReconstruction {
            map: to_numpy(py, rec.map).unbind(),
            support: rec.support.map(|s| to_numpy(py, s).unbind()),
            support_per_scale: rec.support_per_scale.map(|s| to_numpy(py, s).unbind()),
            kappa_b: rec.kappa_b.map(|k| to_numpy(py, k).unbind()),
            quantity: rec.quantity,
            planes: rec.planes,
            noise_sigma: rec.noise_sigma,
            diagnostics: rec.diagnostics,
            method: method.to_string(),
            parameters,
            pixel_arcmin,
        })
    }

    /// The library's reconstruction, from the arrays as they are now (a copy).
    pub fn to_rust(&self, py: Python<'_>) -> PyResult<Reconstruction> {
        fn owned<T: numpy::Element + Clone, D: ndarray::Dimension>(
            a: &Py<numpy::PyArray<T, D>>,
            py: Python<'_>,
        ) -> PyResult<ndarray::Array<T, D>> {
            Ok(a.bind(py)
                .try_readonly()?
                .as_array()
                .as_standard_layout()
                .into_owned())
        }
        let map: Array3<f64> = owned(&self.map, py)?;
        let support: Option<Array3<bool>> =
            self.support.as_ref().map(|s| owned(s, py)).transpose()?;
        let per_scale: Option<Array4<bool>> = self
            .support_per_scale
            .as_ref()
            .map(|s| owned(s, py))
            .transpose()?;
        let kappa_b = self.kappa_b.as_ref().map(|k| owned(k, py)).transpose()?;
        Ok(Reconstruction {
            quantity: self.quantity,
            planes: self.planes.clone(),
            map,
            kappa_b,
            support,
            support_per_scale: per_scale,
            noise_sigma: self.noise_sigma.clone(),
            diagnostics: self.diagnostics.clone(),
        })
    }

    /// The method parameters, as `(key, value)` text (for headers).
    pub fn parameter_pairs(&self) -> &[(String, String)] {
        &self.parameters
    }

    /// The method's registry name.
    pub fn method_name(&self) -> &str {
        &self.method
    }

    /// Pixel side, arcmin.
    pub fn pixel_side(&self) -> f64 {
        self.pixel_arcmin
    }
}

#[pymethods]
impl PyReconstruction {
    /// `"kappa"` (convergence, 2D methods) or `"delta"` (density contrast, 3D methods).
    #[getter]
    fn quantity(&self) -> &'static str {
        match self.quantity {
            Quantity::Convergence => "kappa",
            Quantity::DensityContrast => "delta",
        }
    }

    /// The redshift range of each plane, a `(planes, 2)` array of `(z_lo, z_hi)`.
    #[getter]
    fn planes<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let a = ndarray::Array2::from_shape_fn((self.planes.len(), 2), |(i, j)| {
            if j == 0 {
                self.planes[i].z_lo
            } else {
                self.planes[i].z_hi
            }
        });
        to_numpy(py, a)
    }

    /// Per-plane pixel noise σ of the map for pure-noise input, where the method knows it
    /// (else None).
    #[getter]
    fn noise_sigma<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        self.noise_sigma
            .clone()
            .map(|s| crate::arrays::vec_to_numpy(py, s))
    }

    /// Named diagnostics (iterations, residuals, thresholds, …), in the method's order.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.diagnostics {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The method parameters in force.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        parameters_dict(py, &self.parameters)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let shape = numpy::PyUntypedArrayMethods::shape(self.map.bind(py)).to_vec();
        format!(
            "Reconstruction(method={:?}, quantity={:?}, shape={shape:?})",
            self.method,
            self.quantity()
        )
    }
}
