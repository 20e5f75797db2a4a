//! Generic arrays in `.npy` or `.fits` files (maps, label images), chosen by file extension.
//!
//! Arrays are `[plane][y][x]`; a 2D file is one plane. In FITS, NAXIS1 = x, NAXIS2 = y,
//! NAXIS3 = plane (the row-major buffer is FITS order). `wlmap clumpfind` reads maps and writes
//! label images with these functions.

use crate::atomic_write::write_atomically;
use crate::fits_file::{FitsFile, FitsPixel, HduKind};
use crate::header::{check_user_header, HeaderCard};
use crate::npy_file::{read_npy, write_npy, NpyElement};
use crate::shear_file::default_code_version;
use crate::IoError;
use ndarray::{Array3, ArrayD, Axis, Ix3};
use std::path::Path;

/// File formats for arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArrayFormat {
    /// NumPy `.npy`.
    Npy,
    /// FITS image (`.fits`, `.fit`, `.fts`).
    Fits,
}

impl ArrayFormat {
    /// The format of `path` from its extension (case-insensitive).
    pub fn of_path(path: &Path) -> Result<ArrayFormat, IoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("npy") => Ok(ArrayFormat::Npy),
            Some("fits" | "fit" | "fts") => Ok(ArrayFormat::Fits),
            _ => Err(IoError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Element types [`write_array`] can write: `f64` maps (FITS BITPIX −64, npy `<f8`), `i32`
/// labels (BITPIX 32, `<i4`) and `u32` labels (BITPIX 32 with `BZERO = 2147483648`, the FITS
/// unsigned convention that astropy reads as uint32; npy `<u4`).
pub trait ArrayElement: FitsPixel + NpyElement {}
impl ArrayElement for f64 {}
impl ArrayElement for i32 {}
impl ArrayElement for u32 {}

/// Reads a 2D or 3D array as `[plane][y][x]` `f64`: a 2D file gives one plane.
///
/// - `.npy`: element types f64, f32, i64, i32, i16, u32, u16, u8 and bool are converted to f64
///   (C or Fortran order, either endianness).
/// - `.fits`/`.fit`/`.fts`: the primary HDU if it holds an image with ≥ 2 axes, else the first
///   image extension that does; any BITPIX, with `BSCALE`/`BZERO` applied by cfitsio. Extra
///   trailing FITS axes of length 1 (NAXIS4 = 1) are dropped.
pub fn read_array(path: &Path) -> Result<Array3<f64>, IoError> {
    match ArrayFormat::of_path(path)? {
        ArrayFormat::Npy => to_cube(path, read_npy(path)?),
        ArrayFormat::Fits => read_fits_array(path),
    }
}

fn to_cube(path: &Path, a: ArrayD<f64>) -> Result<Array3<f64>, IoError> {
    let shape = a.shape().to_vec();
    let a = match a.ndim() {
        2 => a.insert_axis(Axis(0)),
        3 => a,
        _ => {
            return Err(IoError::shape(
                path,
                format!("array has shape {shape:?}; expected 2 or 3 dimensions"),
            ))
        }
    };
    let a = a
        .into_dimensionality::<Ix3>()
        .map_err(|e| IoError::shape(path, e.to_string()))?;
    Ok(a.as_standard_layout().into_owned())
}

fn read_fits_array(path: &Path) -> Result<Array3<f64>, IoError> {
    let mut ff = FitsFile::open(path)?;
    let n = ff.n_hdus()?;
    for i in 0..n {
        if ff.move_to_index(i)? != HduKind::Image {
            continue;
        }
        let mut shape = ff.image_shape()?;
        if shape.len() < 2 {
            continue;
        }
        // Drop leading (C-order) axes of length 1 beyond the third: NAXIS4 = 1, …
        while shape.len() > 3 && shape[0] == 1 {
            shape.remove(0);
        }
        let dims = match shape.as_slice() {
            [ny, nx] => (1, *ny, *nx),
            [np, ny, nx] => (*np, *ny, *nx),
            _ => {
                return Err(IoError::shape(
                    path,
                    format!(
                        "{} has shape {shape:?}; expected a 2- or 3-axis image",
                        ff.hdu_label()
                    ),
                ))
            }
        };
        let data = ff.read_pixels::<f64>(dims.0 * dims.1 * dims.2)?;
        ff.close()?;
        return Array3::from_shape_vec(dims, data).map_err(|e| IoError::shape(path, e.to_string()));
    }
    Err(IoError::data(path, "no image HDU with 2 or more axes"))
}

/// Writes a `[plane][y][x]` array atomically as `.npy` or FITS (by extension); one plane is
/// written as a 2D array. For FITS the `header` cards go into the primary HDU (with `CODEVER`
/// added unless present; structural keywords are refused); `.npy` has no header, so `header`
/// is ignored there.
///
/// ```
/// use ndarray::Array3;
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("labels.fits");
/// let labels = Array3::<i32>::from_shape_fn((1, 4, 5), |(_, y, x)| (x + y) as i32);
/// wlmap_io::write_array(&path, &labels, &[]).unwrap();
/// let back = wlmap_io::read_array(&path).unwrap();
/// assert_eq!(back[[0, 3, 4]], 7.0);
/// ```
pub fn write_array<T: ArrayElement>(
    path: &Path,
    a: &Array3<T>,
    header: &[HeaderCard],
) -> Result<(), IoError> {
    let format = ArrayFormat::of_path(path)?;
    let (np, ny, nx) = a.dim();
    let shape: Vec<usize> = if np == 1 {
        vec![ny, nx]
    } else {
        vec![np, ny, nx]
    };
    match format {
        ArrayFormat::Npy => write_atomically(path, |tmp| {
            let file = std::fs::File::create(tmp).map_err(|e| IoError::io(path, e))?;
            let mut w = std::io::BufWriter::new(file);
            let view = if np == 1 {
                a.index_axis(Axis(0), 0).into_dyn()
            } else {
                a.view().into_dyn()
            };
            write_npy(&mut w, view).map_err(|e| IoError::io(path, e))?;
            let file = w
                .into_inner()
                .map_err(|e| IoError::io(path, e.into_error()))?;
            drop(file);
            Ok(())
        }),
        ArrayFormat::Fits => {
            check_user_header(path, header, |_| false)?;
            let mut cards: Vec<HeaderCard> = default_code_version(header)?.into_iter().collect();
            cards.extend(header.iter().cloned());
            let data = a.as_standard_layout();
            write_atomically(path, |tmp| {
                let mut ff = FitsFile::create(tmp, path)?;
                ff.write_image(None, &shape, data.as_slice().unwrap_or(&[]), &cards)?;
                ff.close()
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fits_file::RawCard;
    use crate::header::{raw_value, HeaderValue};
    use ndarray::Array2;

    fn cube(np: usize, ny: usize, nx: usize) -> Array3<f64> {
        Array3::from_shape_fn((np, ny, nx), |(p, y, x)| {
            (p * 100 + y * 10 + x) as f64 / 3.0
        })
    }

    #[test]
    fn arrays_round_trip_in_both_formats_and_dimensions() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["a.npy", "a.fits", "a.FIT"] {
            for a in [cube(1, 4, 5), cube(3, 4, 5)] {
                let path = dir.path().join(name);
                write_array(&path, &a, &[]).unwrap();
                assert_eq!(read_array(&path).unwrap(), a, "{name}");
            }
        }
    }

    #[test]
    fn file_names_are_taken_literally_not_as_cfitsio_syntax() {
        // cfitsio's ffopen would read "[1]" as an HDU selector and "!" as "overwrite".
        let dir = tempfile::tempdir().unwrap();
        let a = cube(2, 3, 4);
        for name in ["map[1] (copy).fits", "!bang.fits"] {
            let path = dir.path().join(name);
            write_array(&path, &a, &[]).unwrap();
            assert!(path.exists(), "{name}");
            assert_eq!(read_array(&path).unwrap(), a, "{name}");
        }
    }

    #[test]
    fn one_plane_is_written_as_a_2d_array() {
        let dir = tempfile::tempdir().unwrap();
        let npy = dir.path().join("m.npy");
        write_array(&npy, &cube(1, 4, 5), &[]).unwrap();
        let a: ArrayD<f64> = read_npy(&npy).unwrap();
        assert_eq!(a.shape(), &[4, 5]);
        let fits = dir.path().join("m.fits");
        let hdr = [HeaderCard::new("PIXARCM", 1.0, "").unwrap()];
        write_array(&fits, &cube(1, 4, 5), &hdr).unwrap();
        let mut ff = FitsFile::open(&fits).unwrap();
        let c: Vec<RawCard> = ff.read_cards().unwrap();
        assert_eq!(raw_value(&c, "NAXIS"), Some(&HeaderValue::Int(2)));
        assert_eq!(raw_value(&c, "NAXIS1"), Some(&HeaderValue::Int(5)));
        assert_eq!(raw_value(&c, "PIXARCM"), Some(&HeaderValue::Float(1.0)));
        assert!(raw_value(&c, "CODEVER").is_some());
    }

    #[test]
    fn label_images_round_trip_as_integers() {
        let dir = tempfile::tempdir().unwrap();
        let labels = Array3::<u32>::from_shape_fn((1, 3, 4), |(_, y, x)| {
            if x == 3 {
                u32::MAX
            } else {
                (y * 4 + x) as u32
            }
        });
        for name in ["l.fits", "l.npy"] {
            let path = dir.path().join(name);
            write_array(&path, &labels, &[]).unwrap();
            let back = read_array(&path).unwrap();
            assert_eq!(back, labels.mapv(f64::from), "{name}");
        }
        let path = dir.path().join("l.fits");
        let mut ff = FitsFile::open(&path).unwrap();
        let c = ff.read_cards().unwrap();
        assert_eq!(raw_value(&c, "BITPIX"), Some(&HeaderValue::Int(32)));
        assert_eq!(raw_value(&c, "BZERO"), Some(&HeaderValue::Int(2147483648)));
        let signed = Array3::<i32>::from_elem((2, 2, 2), -5);
        write_array(&path, &signed, &[]).unwrap();
        assert_eq!(read_array(&path).unwrap(), signed.mapv(f64::from));
    }

    #[test]
    fn npy_inputs_of_other_types_and_orders_are_converted() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.npy");
        let save = |a: ndarray::ArrayViewD<'_, f32>| {
            write_npy(std::fs::File::create(&path).unwrap(), a).unwrap()
        };
        let f32s = Array2::<f32>::from_shape_fn((3, 2), |(y, x)| (y * 2 + x) as f32 * 0.5);
        save(f32s.view().into_dyn());
        assert_eq!(
            read_array(&path).unwrap(),
            f32s.mapv(f64::from).insert_axis(Axis(0))
        );
        let i32s =
            Array3::<i32>::from_shape_fn((2, 2, 3), |(p, y, x)| (p * 6 + y * 3 + x) as i32 - 4);
        write_npy(
            std::fs::File::create(&path).unwrap(),
            i32s.view().into_dyn(),
        )
        .unwrap();
        assert_eq!(read_array(&path).unwrap(), i32s.mapv(f64::from));
        // Fortran order (what numpy writes for a transposed array): same logical array.
        let header = "{'descr': '<f8', 'fortran_order': True, 'shape': (3, 4), }\n";
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for x in 0..4 {
            for y in 0..3 {
                bytes.extend_from_slice(&((y * 4 + x) as f64).to_le_bytes());
            }
        }
        std::fs::write(&path, bytes).unwrap();
        let back = read_array(&path).unwrap();
        assert_eq!(back[[0, 2, 1]], 9.0);
    }

    #[test]
    fn unsupported_inputs_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_array(&dir.path().join("x.txt")).unwrap_err();
        assert!(matches!(e, IoError::UnsupportedFormat { .. }));
        let path = dir.path().join("v.npy");
        let v = ndarray::Array1::<f64>::zeros(4).into_dyn();
        write_npy(std::fs::File::create(&path).unwrap(), v.view()).unwrap();
        let e = read_array(&path).unwrap_err();
        assert!(e.to_string().contains("[4]"), "{e}");
        let missing = dir.path().join("nope.fits");
        let e = read_array(&missing).unwrap_err();
        assert!(e.to_string().contains("nope.fits"), "{e}");
        let garbage = dir.path().join("g.fits");
        std::fs::write(&garbage, b"not a fits file at all").unwrap();
        let e = read_array(&garbage).unwrap_err();
        assert!(e.to_string().contains("g.fits"), "{e}");
        let bad_npy = dir.path().join("g.npy");
        std::fs::write(&bad_npy, b"\x93NUMPY garbage").unwrap();
        assert!(read_array(&bad_npy).is_err());
        // A header announcing 10^12 elements must be refused before anything is allocated.
        let mut huge = Vec::new();
        let small = ndarray::Array2::<f64>::zeros((2, 3)).into_dyn();
        write_npy(&mut huge, small.view()).unwrap();
        let at = huge.windows(6).position(|w| w == b"(2, 3)").unwrap();
        huge.splice(at..at + 6, b"(1000000, 1000000)".iter().copied());
        std::fs::write(&bad_npy, &huge).unwrap();
        let e = read_array(&bad_npy).unwrap_err();
        assert!(e.to_string().contains("1000000000000 elements"), "{e}");
    }

    #[test]
    fn corrupt_fits_dimensions_are_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.fits");
        write_array(&path, &cube(2, 3, 4), &[]).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        let key = b"NAXIS1  = ";
        let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len();
        bytes[at..at + 20].copy_from_slice(format!("{:>20}", 2_000_000_000u64).as_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let e = read_array(&path).unwrap_err();
        assert!(e.to_string().contains("claims"), "{e}");
    }

    #[test]
    fn fits_array_is_found_in_the_first_image_extension() {
        // A shear file has an empty primary HDU: read_array takes GAMMA1.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ext.fits");
        let a = cube(2, 3, 4);
        write_atomically(&path, |tmp| {
            let mut ff = FitsFile::create(tmp, &path)?;
            ff.write_image::<f64>(None, &[], &[], &[])?;
            ff.write_image(Some("MAP"), &[2, 3, 4], a.as_slice().unwrap(), &[])?;
            ff.close()
        })
        .unwrap();
        assert_eq!(read_array(&path).unwrap(), a);
    }
}
