//! `wlmap.bin_catalogue`: a galaxy shape catalogue (numpy columns or a table) binned onto a
//! grid, with the keys and code of `wlmap catalog bin` (`docs/real-data.md`).

use crate::arrays::vector;
use crate::errors::{guarded, io_error};
use crate::files::{shear_data, PyShearData};
use crate::params::kwargs_table;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wlmap_io::{CatalogConfig, CatalogTable};

/// The per-galaxy columns that may be given as arrays: argument name and configuration key.
const COLUMNS: [(&str, &str); 11] = [
    ("ra", "ra_column"),
    ("dec", "dec_column"),
    ("e1", "e1_column"),
    ("e2", "e2_column"),
    ("weight", "weight_column"),
    ("z", "z_phot_column"),
    ("z_err", "z_err_column"),
    ("z_true", "z_true_column"),
    ("m", "m_column"),
    ("c1", "c1_column"),
    ("c2", "c2_column"),
];

fn config(table: toml::Table) -> PyResult<CatalogConfig> {
    let cfg: CatalogConfig =
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| {
                PyValueError::new_err(format!(
                    "binning configuration: {}",
                    e.to_string().trim().replace('\n', " ")
                ))
            })?;
    cfg.validate()
        .map_err(|e| PyValueError::new_err(format!("binning configuration: {e}")))?;
    Ok(cfg)
}

/// Bins a shear catalogue onto a grid (per-pixel weighted mean shear, counts and noise σ,
/// `inf` = no galaxy; optional photo-z bins; TAN WCS), as `wlmap catalog bin` does.
///
/// Either numpy columns — `ra`, `dec` (degrees unless `position_unit`), `e1`, `e2`, and
/// optionally `weight`, `z` (photo-z), `z_err`, `z_true`, `m`, `c1`, `c2` — or a table as the
/// first argument (an astropy `Table`, a pandas `DataFrame`, a dict of columns), whose columns
/// are found by the `*_column` keys (default `ra`, `dec`, `e1`, `e2`). `e1_sign` and `e2_sign`
/// (±1) are required: no shear sign is implied. Every other key of `docs/real-data.md`
/// (`pixel_arcmin`, `nx`, `ny`, `centre_ra_deg`, `n_z_bins`, `z_edges`, `orientation`, …) is a
/// keyword argument. Returns a `ShearData` whose `summary` is the binning report.
#[pyfunction]
#[pyo3(signature = (ra, dec = None, e1 = None, e2 = None, weight = None, z = None, *,
    e1_sign, e2_sign, z_err = None, z_true = None, m = None, c1 = None, c2 = None, **keys))]
#[allow(clippy::too_many_arguments)]
pub fn bin_catalogue(
    py: Python<'_>,
    ra: &Bound<'_, PyAny>,
    dec: Option<&Bound<'_, PyAny>>,
    e1: Option<&Bound<'_, PyAny>>,
    e2: Option<&Bound<'_, PyAny>>,
    weight: Option<&Bound<'_, PyAny>>,
    z: Option<&Bound<'_, PyAny>>,
    e1_sign: i64,
    e2_sign: i64,
    z_err: Option<&Bound<'_, PyAny>>,
    z_true: Option<&Bound<'_, PyAny>>,
    m: Option<&Bound<'_, PyAny>>,
    c1: Option<&Bound<'_, PyAny>>,
    c2: Option<&Bound<'_, PyAny>>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyShearData> {
    let mut table = kwargs_table(keys)?;
    if table.contains_key("hdu") {
        return Err(PyValueError::new_err(
            "hdu: only files have extensions; give the table itself",
        ));
    }
    table.insert("e1_sign".into(), toml::Value::Integer(e1_sign));
    table.insert("e2_sign".into(), toml::Value::Integer(e2_sign));
    let arrays = [Some(ra), dec, e1, e2, weight, z, z_err, z_true, m, c1, c2];
    // A table: a first argument with named columns (and no other column given as an array).
    let is_table = ra.hasattr("colnames")? || ra.hasattr("columns")? || ra.cast::<PyDict>().is_ok();
    let columns: Vec<(String, Vec<f64>)> = if is_table {
        if let Some(((name, _), _)) = COLUMNS
            .iter()
            .zip(&arrays)
            .skip(1)
            .find(|(_, a)| a.is_some())
        {
            return Err(PyTypeError::new_err(format!(
                "{name}: with a table, columns are named by the `*_column` keys, not given as arrays"
            )));
        }
        let cfg = config(table.clone())?;
        let mut out = Vec::new();
        for (_, name) in cfg.used_columns() {
            let col = ra
                .get_item(name)
                .map_err(|_| PyValueError::new_err(format!("table has no column `{name}`")))?;
            out.push((name.to_string(), vector(&col, name)?));
        }
        out
    } else {
        let mut out = Vec::new();
        for ((arg, key), a) in COLUMNS.iter().zip(arrays) {
            if table.contains_key(*key) {
                return Err(PyTypeError::new_err(format!(
                    "{key}: column names apply to tables; give `{arg}` as an array"
                )));
            }
            match a {
                Some(a) => {
                    table.insert((*key).into(), toml::Value::String((*arg).into()));
                    out.push(((*arg).to_string(), vector(a, arg)?));
                }
                None if ["dec", "e1", "e2"].contains(arg) => {
                    return Err(PyTypeError::new_err(format!(
                        "bin_catalogue: `{arg}` is required (or give a table as the first argument)"
                    )))
                }
                None => {}
            }
        }
        out
    };
    let cfg = config(table)?;
    let binned = py.detach(|| {
        guarded(|| {
            let t = CatalogTable::from_columns("catalogue", columns).map_err(io_error)?;
            let cat = wlmap_io::catalog_from_table(&t, &cfg).map_err(io_error)?;
            wlmap_io::bin_catalog(&cat, &cfg).map_err(io_error)
        })
    })?;
    let warnings = py.import("warnings")?;
    for w in &binned.report.warnings {
        warnings.call_method1("warn", (w.as_str(),))?;
    }
    shear_data(py, binned.shear, Some(binned.report.summary()))
}
