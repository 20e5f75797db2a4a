//! # wlmap-python
//!
//! The Python package `wlmap` (extension module `wlmap._wlmap`): every method, the detectors,
//! the simulator, the catalogue binning, the study and the FITS formats of wlmap on numpy
//! arrays. A thin layer: arguments are converted (`arrays`, `params`), checked against the
//! survey, handed to the library crates with the GIL released, and the results handed back to
//! numpy without a copy; every error becomes a Python exception naming the key and value
//! (`errors`), and no panic crosses into the interpreter.
//!
//! ```python
//! import wlmap
//! sim = wlmap.simulate(field=51, realisation=0, seed=20150101)
//! plan = wlmap.Method("mrlens", k_sigma=3.5).plan(sim.survey)
//! rec = plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma)
//! peaks = wlmap.detect(rec, "support-clumps")
//! ```

use pyo3::prelude::*;

mod arrays;
mod catalogue;
mod detect;
mod errors;
mod files;
mod method;
mod params;
mod registry;
mod simulate;
mod study;
mod survey;
mod timing;

/// Every registered method with its summary, dimensionality and parameters (key → default,
/// unit, help): the listing of `wlmap methods`.
#[pyfunction]
fn methods(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    registry::methods(py)
}

/// Every registered detector with its summary and parameters.
#[pyfunction]
fn detectors(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    registry::detectors(py)
}

/// Test hook of the panic guard: panics inside the guard that every computation runs under, so
/// the tests can check that a bug in the library surfaces as a `RuntimeError` rather than an
/// abort of the interpreter.
#[pyfunction]
fn _panic_inside_guard(py: Python<'_>) -> PyResult<()> {
    py.detach(|| errors::guarded(|| panic!("deliberate panic (test of the guard)")))
}

#[pymodule]
fn _wlmap(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", wlmap_core::CODE_VERSION)?;
    m.add("SHEAR_CONVENTION", wlmap_core::SHEAR_CONVENTION)?;
    m.add_class::<survey::PySurvey>()?;
    m.add_class::<simulate::PySimulation>()?;
    m.add_class::<method::PyMethod>()?;
    m.add_class::<method::PyPlan>()?;
    m.add_class::<method::PyReconstruction>()?;
    m.add_class::<files::PyShearData>()?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    m.add_function(wrap_pyfunction!(detectors, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(detect::detect, m)?)?;
    m.add_function(wrap_pyfunction!(detect::clumpfind, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::bin_catalogue, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_shear, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_shear, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_map, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_map, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    m.add_function(wrap_pyfunction!(study::merge, m)?)?;
    m.add_function(wrap_pyfunction!(study::report, m)?)?;
    m.add_function(wrap_pyfunction!(study::read_results, m)?)?;
    m.add_function(wrap_pyfunction!(timing::rust_reconstruct_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_inside_guard, m)?)?;
    Ok(())
}
