//! `wlmap.study`, `merge`, `report`, `read_results`: detection studies, as `wlmap study`,
//! `wlmap merge` and `wlmap report` run them.

use crate::arrays::vec_to_numpy;
use crate::errors::{guarded, study_error};
use crate::params::dict_to_table;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::{Path, PathBuf};
use wlmap_study::{NoProgress, RunOptions, Study, StudyConfig};

/// The configuration: a TOML file (str or path), a dict of the TOML tables, or a preset.
fn load(
    config: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<(StudyConfig, String)> {
    match (config, preset) {
        (Some(_), Some(_)) => Err(PyTypeError::new_err("give config or preset, not both")),
        (None, Some(name)) => Ok((
            StudyConfig::preset(name).map_err(study_error)?,
            format!("preset {name}"),
        )),
        (Some(c), None) => {
            if let Ok(d) = c.cast::<PyDict>() {
                let text = toml::to_string(&dict_to_table(d, None)?)
                    .map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
                let origin = "config dict".to_string();
                Ok((
                    StudyConfig::from_toml(&text, &origin).map_err(study_error)?,
                    origin,
                ))
            } else if c.is_instance_of::<PyString>() || c.hasattr("__fspath__")? {
                let path: PathBuf = c.extract()?;
                Ok((
                    StudyConfig::from_file(&path).map_err(study_error)?,
                    path.display().to_string(),
                ))
            } else {
                Err(PyTypeError::new_err(
                    "config: expected a path to a TOML file or a dict",
                ))
            }
        }
        (None, None) => Err(PyTypeError::new_err(
            "give config (TOML file or dict) or preset (\"quick\" or \"paper\")",
        )),
    }
}

/// `"I/N"` or `(I, N)` → `(I, N)` with 0 ≤ I < N.
fn shard_of(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Option<(usize, usize)>> {
    let Some(s) = shard else { return Ok(None) };
    let (i, n): (usize, usize) = if let Ok(text) = s.extract::<String>() {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| PyValueError::new_err(format!("shard = {text:?}: expected \"I/N\"")))?;
        let parse = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| PyValueError::new_err(format!("shard = {text:?}: expected \"I/N\"")))
        };
        (parse(i)?, parse(n)?)
    } else {
        s.extract()
            .map_err(|_| PyTypeError::new_err("shard: expected \"I/N\" or (I, N)"))?
    };
    if n == 0 || i >= n {
        return Err(PyValueError::new_err(format!(
            "shard = {i}/{n}: expected 0 ≤ I < N"
        )));
    }
    Ok(Some((i, n)))
}

/// Runs a detection study (or shard `shard` of it, `"I/N"`) into the results directory `out`:
/// one task file per (field, block of realisations), written atomically; a rerun skips the
/// tasks already done. `config` is a TOML file or a dict of its tables; `preset` a built-in
/// configuration (`"quick"`, `"paper"`). `threads` defaults to all cores. The GIL is released
/// while it runs. Returns `{"computed", "skipped", "shard_tasks", "total_tasks"}`.
#[pyfunction]
#[pyo3(signature = (config = None, out = None, *, preset = None, threads = None, shard = None))]
pub fn study<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    preset: Option<&str>,
    threads: Option<usize>,
    shard: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (config, origin) = load(config, preset)?;
    let out =
        out.ok_or_else(|| PyTypeError::new_err("study: out (the results directory) is required"))?;
    let shard = shard_of(shard)?;
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads = 0: must be ≥ 1"));
    }
    let summary = py.detach(|| {
        guarded(|| {
            let study = Study::new(config, &origin).map_err(study_error)?;
            study
                .run(&out, &RunOptions { shard, threads }, &NoProgress)
                .map_err(study_error)
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("computed", summary.computed)?;
    d.set_item("skipped", summary.skipped)?;
    d.set_item("shard_tasks", summary.shard_tasks)?;
    d.set_item("total_tasks", summary.total_tasks)?;
    Ok(d)
}

/// Checks that the results directories (one, or one per shard) hold every task of one study
/// and combines them exactly into `out/results.json` (`out` defaults to the first directory).
/// Returns the path written.
#[pyfunction]
#[pyo3(signature = (dirs, out = None))]
pub fn merge(py: Python<'_>, dirs: &Bound<'_, PyAny>, out: Option<PathBuf>) -> PyResult<PathBuf> {
    let dirs: Vec<PathBuf> = match dirs.extract::<PathBuf>() {
        Ok(one) => vec![one],
        Err(_) => dirs.extract()?,
    };
    let first = dirs
        .first()
        .cloned()
        .ok_or_else(|| PyValueError::new_err("merge: no results directory given"))?;
    let out = out.unwrap_or(first);
    py.detach(|| {
        guarded(|| {
            let refs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
            wlmap_study::merge(&refs, &out).map_err(study_error)?;
            Ok(out.join("results.json"))
        })
    })
}

/// Writes `detection_rates.csv`, `false_detections.csv`, `figures/*.png` and `report.md` of the
/// merged study in `dir` into `out` (default `dir`). Returns the paths written.
#[pyfunction]
#[pyo3(signature = (dir, out = None))]
pub fn report(py: Python<'_>, dir: PathBuf, out: Option<PathBuf>) -> PyResult<Vec<PathBuf>> {
    let out = out.unwrap_or_else(|| dir.clone());
    py.detach(|| {
        guarded(|| {
            let results = wlmap_study::read_results(&dir).map_err(study_error)?;
            wlmap_study::write_report(&results, &out).map_err(study_error)
        })
    })
}

/// The tables of a merged study (`dir/results.json`) as dicts of numpy columns (pandas-ready:
/// `pandas.DataFrame(t["detection_rates"])`): `"detection_rates"` (field, mass_msun_h, z_cl,
/// method, realisations, detected, rate, ci_low, ci_high, mean_true, false_rate,
/// false_rate_zcut, paper_rate; NaN where a value does not apply) and `"false_detections"`
/// (method, zcut, fields, mean, mu_fit, sigma_fit, median, mad, paper_mu_fit, paper_sigma_fit,
/// paper_median, paper_mad) — the columns of the report's CSV files, unrounded.
#[pyfunction]
pub fn read_results(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let tables = py.detach(|| {
        guarded(|| {
            let results = wlmap_study::read_results(&dir).map_err(study_error)?;
            wlmap_study::report_tables(&results).map_err(study_error)
        })
    })?;
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let rates = PyDict::new(py);
    let r = &tables.detection_rates;
    let f =
        |g: &dyn Fn(&wlmap_study::DetectionRate) -> f64| -> Vec<f64> { r.iter().map(g).collect() };
    let i = |g: &dyn Fn(&wlmap_study::DetectionRate) -> u64| -> Vec<i64> {
        r.iter().map(|x| g(x) as i64).collect()
    };
    rates.set_item("field", vec_to_numpy(py, i(&|x| u64::from(x.field))))?;
    rates.set_item("mass_msun_h", vec_to_numpy(py, f(&|x| x.mass_msun_h)))?;
    rates.set_item("z_cl", vec_to_numpy(py, f(&|x| x.z_cl)))?;
    rates.set_item(
        "method",
        r.iter().map(|x| x.method.clone()).collect::<Vec<_>>(),
    )?;
    rates.set_item("realisations", vec_to_numpy(py, i(&|x| x.realisations)))?;
    rates.set_item("detected", vec_to_numpy(py, i(&|x| x.detected)))?;
    rates.set_item("rate", vec_to_numpy(py, f(&|x| x.rate)))?;
    rates.set_item("ci_low", vec_to_numpy(py, f(&|x| x.ci_low)))?;
    rates.set_item("ci_high", vec_to_numpy(py, f(&|x| x.ci_high)))?;
    rates.set_item("mean_true", vec_to_numpy(py, f(&|x| x.mean_true)))?;
    rates.set_item("false_rate", vec_to_numpy(py, f(&|x| x.false_rate)))?;
    rates.set_item(
        "false_rate_zcut",
        vec_to_numpy(py, f(&|x| nan(x.false_rate_zcut))),
    )?;
    rates.set_item("paper_rate", vec_to_numpy(py, f(&|x| nan(x.paper_rate))))?;

    let falses = PyDict::new(py);
    let s = &tables.false_detections;
    let g =
        |h: &dyn Fn(&wlmap_study::FalseSummary) -> f64| -> Vec<f64> { s.iter().map(h).collect() };
    // The paper's values are quoted without the z cut only (as in false_detections.csv).
    let paper = |x: &wlmap_study::FalseSummary| if x.zcut { None } else { x.paper };
    falses.set_item(
        "method",
        s.iter().map(|x| x.label.clone()).collect::<Vec<_>>(),
    )?;
    falses.set_item("zcut", vec_to_numpy(py, s.iter().map(|x| x.zcut).collect()))?;
    falses.set_item(
        "fields",
        vec_to_numpy(py, s.iter().map(|x| x.fields as i64).collect()),
    )?;
    falses.set_item("mean", vec_to_numpy(py, g(&|x| x.mean)))?;
    falses.set_item("mu_fit", vec_to_numpy(py, g(&|x| x.mu_fit)))?;
    falses.set_item("sigma_fit", vec_to_numpy(py, g(&|x| x.sigma_fit)))?;
    falses.set_item("median", vec_to_numpy(py, g(&|x| x.median)))?;
    falses.set_item("mad", vec_to_numpy(py, g(&|x| x.mad)))?;
    falses.set_item(
        "paper_mu_fit",
        vec_to_numpy(py, g(&|x| nan(paper(x).map(|p| p.0)))),
    )?;
    falses.set_item(
        "paper_sigma_fit",
        vec_to_numpy(py, g(&|x| nan(paper(x).map(|p| p.1)))),
    )?;
    falses.set_item(
        "paper_median",
        vec_to_numpy(py, g(&|x| nan(paper(x).map(|p| p.2)))),
    )?;
    falses.set_item(
        "paper_mad",
        vec_to_numpy(py, g(&|x| nan(paper(x).map(|p| p.3)))),
    )?;

    let out = PyDict::new(py);
    out.set_item("detection_rates", rates)?;
    out.set_item("false_detections", falses)?;
    Ok(out)
}
