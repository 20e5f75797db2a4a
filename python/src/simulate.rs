//! `wlmap.simulate`: one cluster field of the paper's protocol, noiseless or one noise
//! realisation — the same draws, bit for bit, as `wlmap simulate`.

use crate::arrays::{to_numpy, vec_to_numpy};
use crate::errors::{core_error, guarded};
use crate::survey::{pixel_noise_sigma, PySurvey};
use ndarray::{Array3, Axis};
use numpy::{PyArray1, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use wlmap_core::NoiseSigma;
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

/// The simulator of the paper's survey for `field` (field 1 when only the survey is wanted),
/// with an optional fixed concentration and sub-pixel sampling.
pub fn paper_simulator(field: Option<&FieldSpec>) -> PyResult<FieldSimulator> {
    simulator(field, None, 1)
}

fn simulator(
    field: Option<&FieldSpec>,
    concentration: Option<f64>,
    supersample: usize,
) -> PyResult<FieldSimulator> {
    let mut config = SimConfig::paper();
    if let Some(c) = concentration {
        config.concentration = wlmap_sim::fixed_concentration(c).map_err(core_error)?;
    }
    config.supersample = supersample;
    let field = match field {
        Some(f) => *f,
        None => FieldSpec::paper(1).map_err(core_error)?,
    };
    FieldSimulator::new(&config, &field).map_err(core_error)
}

/// A simulated field: the shear cubes, their noise and survey, and the halo.
#[pyclass(name = "Simulation", module = "wlmap", frozen)]
pub struct PySimulation {
    /// γ1, `[bin][y][x]` (float64).
    #[pyo3(get)]
    gamma1: Py<PyArray3<f64>>,
    /// γ2, `[bin][y][x]`.
    #[pyo3(get)]
    gamma2: Py<PyArray3<f64>>,
    /// Per-component noise σ of each bin (what a realisation has, also for noiseless data).
    #[pyo3(get)]
    noise_sigma: Py<PyArray1<f64>>,
    /// The true convergence of each bin, `[bin][y][x]` (one plane for projected data).
    #[pyo3(get)]
    kappa_true: Py<PyArray3<f64>>,
    /// The survey of the data (30 bins, or the projected single bin).
    #[pyo3(get)]
    survey: Py<PySurvey>,
    /// Field id (part of every seed).
    #[pyo3(get)]
    field: u32,
    /// Halo virial mass, h⁻¹ M☉.
    #[pyo3(get)]
    mass_msun_h: f64,
    /// Halo redshift.
    #[pyo3(get)]
    redshift: f64,
    /// Halo concentration r_vir / r_s.
    #[pyo3(get)]
    concentration: f64,
    /// Physical virial radius, h⁻¹ Mpc.
    #[pyo3(get)]
    r_vir: f64,
    /// Halo centre (x, y), 0-based pixels.
    #[pyo3(get)]
    position: (f64, f64),
    /// Master seed of the noise (None for noiseless data).
    #[pyo3(get)]
    seed: Option<u64>,
    /// Noise realisation (None for noiseless data).
    #[pyo3(get)]
    realisation: Option<u64>,
}

#[pymethods]
impl PySimulation {
    fn __repr__(&self, py: Python<'_>) -> String {
        let bins = numpy::PyUntypedArrayMethods::shape(self.gamma1.bind(py))[0];
        let noise = match (self.seed, self.realisation) {
            (Some(s), Some(r)) => format!("realisation={r}, seed={s}"),
            _ => "noiseless".into(),
        };
        format!(
            "Simulation(field={}, mass_msun_h={:e}, redshift={}, bins={bins}, {noise})",
            self.field, self.mass_msun_h, self.redshift
        )
    }
}

/// Simulates the shear of a cluster field (the paper's protocol: truncated NFW halo at pixel
/// (32, 32) of a 64 × 64 grid of 1′ pixels, 30 galaxies/arcmin² in 30 equal-count photo-z bins,
/// σ_e = 0.25 per component).
///
/// Give `field` (a paper field id, 1 … 96) or `mass` (h⁻¹ M☉) and `redshift` (in (0, 2));
/// with both, `field` only sets the id used in the seeds. Noise realisation `realisation` of
/// master seed `seed` is bit-identical to `wlmap simulate --realisation R --seed S`;
/// `noiseless=True` gives the signal alone; `projected=True` the 2D data (galaxy-weighted mean
/// of the bins). `concentration` fixes c instead of c(M, z); `supersample` averages the profile
/// over n × n sub-pixels.
#[pyfunction]
#[pyo3(signature = (field = None, mass = None, redshift = None, realisation = 0, seed = 20150101,
    noiseless = false, projected = false, concentration = None, supersample = 1))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    field: Option<u32>,
    mass: Option<f64>,
    redshift: Option<f64>,
    realisation: u64,
    seed: u64,
    noiseless: bool,
    projected: bool,
    concentration: Option<f64>,
    supersample: usize,
) -> PyResult<PySimulation> {
    let spec = match (field, mass, redshift) {
        (Some(id), None, None) => FieldSpec::paper(id).map_err(core_error)?,
        (id, Some(m), Some(z)) => {
            FieldSpec::new(id.unwrap_or(0), m, z, (32.0, 32.0)).map_err(core_error)?
        }
        (_, Some(_), None) => return Err(PyValueError::new_err("mass needs redshift")),
        (_, None, Some(_)) => return Err(PyValueError::new_err("redshift needs mass")),
        (None, None, None) => {
            return Err(PyValueError::new_err(
                "give field=ID (1 … 96) or mass=M and redshift=Z",
            ))
        }
    };
    let (sim, data) = py.detach(|| {
        guarded(|| {
            let sim = simulator(Some(&spec), concentration, supersample)?;
            let data = if noiseless {
                sim.noiseless().clone()
            } else {
                sim.realisation(seed, realisation)
            };
            Ok((sim, data))
        })
    })?;
    let (data, survey, kappa_true) = if projected {
        let truth = sim.truth_kappa_2d().insert_axis(Axis(0));
        (data.projected(), sim.survey().projected(), truth)
    } else {
        let (ny, nx) = sim.survey().grid.shape2();
        let mut truth = Array3::zeros((sim.survey().n_bins(), ny, nx));
        for (b, mut plane) in truth.axis_iter_mut(Axis(0)).enumerate() {
            plane.assign(&sim.truth_kappa(b));
        }
        (data, sim.survey().clone(), truth)
    };
    let sigma = match &data.noise {
        NoiseSigma::PerBin(s) => s.clone(),
        NoiseSigma::PerPixel(_) => pixel_noise_sigma(&survey),
    };
    let halo = sim.halo();
    Ok(PySimulation {
        gamma1: to_numpy(py, data.gamma1).unbind(),
        gamma2: to_numpy(py, data.gamma2).unbind(),
        noise_sigma: vec_to_numpy(py, sigma).unbind(),
        kappa_true: to_numpy(py, kappa_true).unbind(),
        survey: Py::new(py, PySurvey { inner: survey })?,
        field: spec.id,
        mass_msun_h: spec.mass_msun_h,
        redshift: spec.z,
        concentration: halo.c,
        r_vir: halo.r_vir,
        position: spec.position,
        seed: (!noiseless).then_some(seed),
        realisation: (!noiseless).then_some(realisation),
    })
}
