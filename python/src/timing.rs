//! The Rust side of the overhead benchmark (`python/bench/overhead.py`): the same
//! `Plan::reconstruct` call timed inside Rust on data prepared once, so that the difference to
//! a timed Python call is the cost of the Python layer (conversion, validation, result objects).

use crate::errors::{core_error, guarded};
use crate::method::PyPlan;
use pyo3::prelude::*;
use std::time::Instant;
use wlmap_core::Dimensionality;

/// Seconds of each of `repeats` calls of the plan's `reconstruct` on the given data, timed in
/// Rust with the GIL released (the data are converted and validated once, before timing).
#[pyfunction]
#[pyo3(signature = (plan, gamma1, gamma2, repeats, noise = None))]
pub fn rust_reconstruct_seconds(
    py: Python<'_>,
    plan: &PyPlan,
    gamma1: &Bound<'_, PyAny>,
    gamma2: &Bound<'_, PyAny>,
    repeats: usize,
    noise: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<f64>> {
    let two_d = plan.dimensionality() == Dimensionality::TwoD;
    let data = PyPlan::check_shear(plan.survey_ref(), two_d, gamma1, gamma2, noise, None)?;
    data.validate().map_err(core_error)?;
    py.detach(|| {
        guarded(|| {
            (0..repeats)
                .map(|_| {
                    // The result is dropped inside the timing, as a caller's would be (the
                    // Python call's result is freed at the end of its statement too).
                    let start = Instant::now();
                    std::hint::black_box(plan.plan().reconstruct(&data).map_err(core_error)?);
                    Ok(start.elapsed().as_secs_f64())
                })
                .collect()
        })
    })
}
