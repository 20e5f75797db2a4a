//! `wlmap.detect` (the study's detectors on a reconstruction) and `wlmap.clumpfind` (ClumpFind
//! on any 2D map or 3D cube): catalogues as dicts of numpy columns.

use crate::arrays::{bool_cube, cube, to_numpy, vec_to_numpy};
use crate::errors::{core_error, guarded};
use crate::method::PyReconstruction;
use crate::params::kwargs_table;
use crate::registry::build_detector;
use ndarray::Axis;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wlmap_detect::{clumpfind_2d, clumpfind_3d, ClumpFindOptions, Levels, Variant};

/// Runs the detector `kind` (`"support-clumps"`, `"clumps"`, `"snr-clumps"`; parameters as in
/// `wlmap methods`) on a reconstruction and returns its catalogue as a dict of numpy columns,
/// one row per detection: `x`, `y` (centroid, 0-based pixels), `peak_x`, `peak_y` (peak pixel),
/// `peak`, `npix`, `sum`, and for 3D maps `plane`, `z`, `peak_plane`, `peak_z`. The GIL is
/// released while it runs.
#[pyfunction]
#[pyo3(signature = (reconstruction, kind, **params))]
pub fn detect<'py>(
    py: Python<'py>,
    reconstruction: &PyReconstruction,
    kind: &str,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let detector = build_detector(kind, kwargs_table(params)?)?;
    let rec = reconstruction.to_rust(py)?;
    let volumetric = rec.n_planes() > 1 || rec.quantity == wlmap_core::Quantity::DensityContrast;
    let dets = py.detach(|| guarded(|| detector.detect(&rec).map_err(core_error)))?;
    let out = PyDict::new(py);
    let col =
        |f: &dyn Fn(&wlmap_detect::Detection) -> f64| -> Vec<f64> { dets.iter().map(f).collect() };
    out.set_item("x", vec_to_numpy(py, col(&|d| d.x)))?;
    out.set_item("y", vec_to_numpy(py, col(&|d| d.y)))?;
    if volumetric {
        out.set_item(
            "plane",
            vec_to_numpy(py, col(&|d| d.plane.unwrap_or(f64::NAN))),
        )?;
        out.set_item("z", vec_to_numpy(py, col(&|d| d.z.unwrap_or(f64::NAN))))?;
    }
    let ints = |f: &dyn Fn(&wlmap_detect::Detection) -> usize| -> Vec<i64> {
        dets.iter().map(|d| f(d) as i64).collect()
    };
    out.set_item("peak_x", vec_to_numpy(py, ints(&|d| d.peak_x)))?;
    out.set_item("peak_y", vec_to_numpy(py, ints(&|d| d.peak_y)))?;
    if volumetric {
        out.set_item(
            "peak_plane",
            vec_to_numpy(py, ints(&|d| d.peak_plane.unwrap_or(0))),
        )?;
        out.set_item(
            "peak_z",
            vec_to_numpy(py, col(&|d| d.peak_z.unwrap_or(f64::NAN))),
        )?;
    }
    out.set_item("peak", vec_to_numpy(py, col(&|d| d.peak)))?;
    out.set_item("npix", vec_to_numpy(py, ints(&|d| d.npix)))?;
    out.set_item("sum", vec_to_numpy(py, col(&|d| d.sum)))?;
    Ok(out)
}

fn split_variant(split: &str) -> PyResult<Variant> {
    match split {
        "fof" => Ok(Variant::Apj),
        "nearest-peak" | "nearest_peak" => Ok(Variant::Idl),
        other => Err(PyValueError::new_err(format!(
            "split = {other:?}: expected \"fof\" (friends of friends, ApJ) or \"nearest-peak\" (IDL)"
        ))),
    }
}

/// ClumpFind (CLFIND, CUPID-exact semantics) on a 2D `[y][x]` map or a 3D `[plane][y][x]` cube.
///
/// Levels: `tlow` and `delta` (T_low, T_low + ΔT, … up to the maximum), or an explicit list
/// `levels`. The project mode (default) uses the nearest-peak (IDL) split, full connectivity,
/// keeps edge clumps and needs T_low > 0 (value-weighted centroids); `min_pixels` defaults to 20
/// in 2D and 6 in 3D. `cupid=True` is the CUPID-compatibility preset (fof split, edge and thin
/// clumps rejected, background-subtracted centroids, beam-based default `min_pixels`).
/// `split` (`"fof"` or `"nearest-peak"`), `connectivity` (4/8 in 2D, 6/18/26 in 3D),
/// `allow_edge` and `reject_thin` override the mode. `valid` is an optional mask of the array's
/// shape (False = masked pixel); NaN and ±inf pixels are always invalid.
///
/// Returns `(labels, catalogue)`: an int32 label array of the input's shape (0 = no clump,
/// 1 … N by decreasing peak) and a dict of numpy columns (`id`, `npix`, `peak`, `peak_x`,
/// `peak_y`, `centroid_x`, `centroid_y`, `sum`, `bbox_x_min`, …, `touches_edge`, and the plane
/// axis for cubes).
#[pyfunction]
#[pyo3(signature = (array, tlow = None, delta = None, *, levels = None, min_pixels = None,
    connectivity = None, split = None, allow_edge = None, reject_thin = None, cupid = false,
    valid = None))]
#[allow(clippy::too_many_arguments)]
pub fn clumpfind<'py>(
    py: Python<'py>,
    array: &Bound<'py, PyAny>,
    tlow: Option<f64>,
    delta: Option<f64>,
    levels: Option<Vec<f64>>,
    min_pixels: Option<usize>,
    connectivity: Option<u32>,
    split: Option<&str>,
    allow_edge: Option<bool>,
    reject_thin: Option<bool>,
    cupid: bool,
    valid: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let levels = match (levels, tlow, delta) {
        (Some(list), None, None) => Levels::Explicit(list),
        (None, Some(tlow), Some(delta)) => Levels::Linear { tlow, delta },
        (Some(_), _, _) => {
            return Err(PyTypeError::new_err(
                "give levels, or tlow and delta, not both",
            ))
        }
        _ => return Err(PyTypeError::new_err("give tlow and delta, or levels")),
    };
    let ndim_in: usize = array.getattr("ndim").and_then(|n| n.extract()).unwrap_or(0);
    let values = cube(array, "array")?;
    let mask = valid
        .map(|v| bool_cube(v, "valid", values.dim()))
        .transpose()?;
    let options = ClumpFindOptions {
        levels,
        min_pixels,
        connectivity,
        split: split.map(split_variant).transpose()?,
        allow_edge,
        reject_thin,
        cupid,
    };
    let result = py.detach(|| {
        guarded(|| {
            let params = options.params(values.view()).map_err(core_error)?;
            if values.dim().0 == 1 {
                clumpfind_2d(
                    values.index_axis(Axis(0), 0),
                    mask.as_ref().map(|m| m.index_axis(Axis(0), 0)),
                    &params,
                )
            } else {
                clumpfind_3d(values.view(), mask.as_ref().map(|m| m.view()), &params)
            }
            .map_err(core_error)
        })
    })?;
    let labels = result.labels.mapv(|l| l as i32);
    let labels = if ndim_in == 2 {
        to_numpy(py, labels.index_axis_move(Axis(0), 0)).into_any()
    } else {
        to_numpy(py, labels).into_any()
    };
    let three = result.ndim == 3;
    let axes: &[(usize, &str)] = if three {
        &[(0, "x"), (1, "y"), (2, "plane")]
    } else {
        &[(0, "x"), (1, "y")]
    };
    let c = &result.clumps;
    let out = PyDict::new(py);
    out.set_item(
        "id",
        vec_to_numpy(py, c.iter().map(|k| i64::from(k.id)).collect()),
    )?;
    out.set_item(
        "npix",
        vec_to_numpy(py, c.iter().map(|k| k.npix as i64).collect()),
    )?;
    out.set_item(
        "peak",
        vec_to_numpy(py, c.iter().map(|k| k.peak_value).collect()),
    )?;
    for &(i, a) in axes {
        out.set_item(
            format!("peak_{a}"),
            vec_to_numpy(py, c.iter().map(|k| k.peak_pos[i] as i64).collect()),
        )?;
    }
    for &(i, a) in axes {
        out.set_item(
            format!("centroid_{a}"),
            vec_to_numpy(py, c.iter().map(|k| k.centroid[i]).collect()),
        )?;
    }
    out.set_item("sum", vec_to_numpy(py, c.iter().map(|k| k.sum).collect()))?;
    for &(i, a) in axes {
        out.set_item(
            format!("bbox_{a}_min"),
            vec_to_numpy(py, c.iter().map(|k| k.bbox_min[i] as i64).collect()),
        )?;
        out.set_item(
            format!("bbox_{a}_max"),
            vec_to_numpy(py, c.iter().map(|k| k.bbox_max[i] as i64).collect()),
        )?;
    }
    out.set_item(
        "touches_edge",
        vec_to_numpy(py, c.iter().map(|k| k.touches_edge).collect()),
    )?;
    Ok((labels, out))
}
