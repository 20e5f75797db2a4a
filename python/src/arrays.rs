//! The one conversion layer between numpy arrays and ndarray.
//!
//! In: any array-like of real numbers (float64 arrays are read as they are; float32, integer
//! arrays and nested lists are converted to float64 — a documented, exact widening for float32
//! and integers up to 2⁵³); non-contiguous or Fortran-ordered arrays are copied into the
//! row-major `[plane][y][x]` layout the library uses. Complex, boolean, string or object
//! arrays are a `TypeError` naming the argument. Out: owned arrays are handed to numpy without a
//! copy.

use ndarray::{Array1, Array3, ArrayD, ArrayView3, Axis, Dimension, Ix3};
use numpy::{PyArray, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// `obj` as a float64 numpy array (the same object when it already is one).
fn float64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        PyTypeError::new_err(format!("{name}: expected an array of real numbers ({e})"))
    })?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers, got dtype {dtype}"
        )));
    }
    let converted = arr.call_method1("astype", (np.getattr("float64")?,))?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

/// An owned, row-major copy of `obj` as float64 with any number of dimensions.
pub fn array_dyn(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<ArrayD<f64>> {
    let a = float64_array(obj, name)?;
    let ro = a.try_readonly()?;
    Ok(ro.as_array().as_standard_layout().into_owned())
}

/// Calls `f` on `obj` seen as a `[plane][y][x]` float64 cube (a 2-D `[y][x]` map is one plane).
fn with_cube_view<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    f: impl FnOnce(ArrayView3<'_, f64>) -> R,
) -> PyResult<R> {
    let a = float64_array(obj, name)?;
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    let v3 = match v.ndim() {
        2 => v.insert_axis(Axis(0)).into_dimensionality::<Ix3>(),
        3 => v.into_dimensionality::<Ix3>(),
        n => {
            return Err(PyValueError::new_err(format!(
            "{name}: expected a 2-D [y][x] or 3-D [plane][y][x] array, got {n}-D with shape {:?}",
            v.shape()
        )))
        }
    }
    .expect("dimension checked");
    Ok(f(v3))
}

/// A `[plane][y][x]` cube: a 3-D array as it is, a 2-D `[y][x]` map as one plane (a copy).
pub fn cube(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Array3<f64>> {
    with_cube_view(obj, name, |v| v.as_standard_layout().into_owned())
}

/// [`cube`] copied into `buffer` when it has the right shape (memory already mapped and warm:
/// a fresh megabyte-sized allocation per call costs more in page faults than the copy itself),
/// else into a new array.
pub fn cube_into(
    obj: &Bound<'_, PyAny>,
    name: &str,
    buffer: Option<Array3<f64>>,
) -> PyResult<Array3<f64>> {
    with_cube_view(obj, name, |v| match buffer {
        Some(mut b) if b.dim() == v.dim() => {
            // A row-major source is one memcpy; `assign` walks element by element.
            match (v.as_slice(), b.as_slice_mut()) {
                (Some(src), Some(dst)) => dst.copy_from_slice(src),
                _ => b.assign(&v),
            }
            b
        }
        _ => v.as_standard_layout().into_owned(),
    })
}

/// [`cube`] of an array already converted.
pub fn into_cube(a: ArrayD<f64>, name: &str) -> PyResult<Array3<f64>> {
    match a.ndim() {
        2 => {
            let (ny, nx) = (a.shape()[0], a.shape()[1]);
            Ok(a.into_shape_with_order((1, ny, nx)).expect("same size"))
        }
        3 => Ok(a.into_dimensionality::<Ix3>().expect("3-D")),
        n => Err(PyValueError::new_err(format!(
            "{name}: expected a 2-D [y][x] or 3-D [plane][y][x] array, got {n}-D with shape {:?}",
            a.shape()
        ))),
    }
}

/// A 1-D vector (a scalar is a vector of one).
pub fn vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let a = array_dyn(obj, name)?;
    match a.ndim() {
        0 | 1 => Ok(a.iter().copied().collect()),
        n => Err(PyValueError::new_err(format!(
            "{name}: expected a 1-D array, got {n}-D with shape {:?}",
            a.shape()
        ))),
    }
}

/// A boolean array of the given shape (e.g. a validity mask): any array-like of booleans or
/// numbers, non-zero = true.
pub fn bool_cube(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape: (usize, usize, usize),
) -> PyResult<Array3<bool>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj, np.getattr("bool_")?))?;
    let arr = arr.cast_into::<PyArrayDyn<bool>>()?;
    let ro = arr.try_readonly()?;
    let v = ro.as_array();
    let flat: Vec<bool> = v.iter().copied().collect();
    let dims: Vec<usize> = v.shape().to_vec();
    let want2 = [shape.1, shape.2];
    let want3 = [shape.0, shape.1, shape.2];
    if !(dims == want3 || (shape.0 == 1 && dims == want2)) {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {dims:?} does not match the data, {want3:?}"
        )));
    }
    Ok(Array3::from_shape_vec(shape, flat).expect("checked shape"))
}

/// An owned array handed to numpy without a copy.
pub fn to_numpy<'py, T: numpy::Element, D: Dimension>(
    py: Python<'py>,
    a: ndarray::Array<T, D>,
) -> Bound<'py, PyArray<T, D>> {
    PyArray::from_owned_array(py, a)
}

/// A vector as a 1-D numpy array.
pub fn vec_to_numpy<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
) -> Bound<'py, PyArray<T, ndarray::Ix1>> {
    PyArray::from_owned_array(py, Array1::from(v))
}
