//! The reconstruction file: what `wlmap reconstruct` writes and `wlmap detect` reads.
//!
//! # Layout
//! A standard FITS file. The primary HDU holds the map; images are NAXIS1 = nx, NAXIS2 = ny,
//! NAXIS3 = plane (row-major `[plane][y][x]` = FITS order); a one-plane map is written as a
//! 2-axis image (what astropy users expect of a κ map) and read back as one plane.
//!
//! | HDU | EXTNAME | content |
//! |---|---|---|
//! | 0 | (primary) | image f64: κ (2D methods) or δ cube (3D methods, NAXIS3 = lens planes) |
//! | 1 | `KAPPA_B` | optional image f64, same shape: B-mode map, where the method yields one |
//! | 2 | `SUPPORT` | optional image uint8 (0/1): multiresolution support, see below |
//! | 3 | `SUPPORT_UNION` | optional image uint8 `[plane][y][x]`: only when a union support is given that differs from the OR of `SUPPORT` over scales |
//! | 4 | `PLANES` | binary table, one row per plane: `Z_LO`, `Z_HI` (D), and `NOISESIG` (D) when the map noise σ is known |
//!
//! **`SUPPORT`** carries `SUPPTYPE`:
//! - `'SCALE'` (support per scale, e.g. MRLens): `[scale][y][x]` (NAXIS3 = scale) for a
//!   one-plane map, `[plane][scale][y][x]` (NAXIS4 = plane) otherwise; `NSCALES` = number of
//!   scales. On reading, the union support is the OR over scales (unless `SUPPORT_UNION` is
//!   present).
//! - `'UNION'` (only a union support is known): `[plane][y][x]` like the map.
//!
//! **Primary header**: `QUANTITY` (`'KAPPA'` or `'DELTA'`), `BUNIT = ''` (dimensionless),
//! `SHEARCNV = 'g1=-gt*cos2phi'`, `NPLANES`, `NOISESIG` (one-plane maps with a known finite
//! noise σ; the per-plane values are in `PLANES.NOISESIG`), one `HIERARCH DIAG <NAME>` card
//! per diagnostic in order, with the exact name as comment (`HIERARCH DIAG ITERATIONS = 37.0 /
//! iterations`; non-finite values as the strings `'NaN'`, `'inf'`, `'-inf'`), and
//! `CODEVER` unless the header gives one — these are written from the reconstruction and must
//! not be in the user header. The user header must contain `PIXARCM` (pixel size, arcmin) and
//! should carry `METHOD`, the method's parameters ([`crate::parameter_cards`]`("PARAM", …)`, e.g.
//! `HIERARCH PARAM N_SCALES = 5 / n_scales`), `SEED`, `FIELD`, `REALIS`, `E1SIGN`, `E2SIGN`, `CONFHASH`
//! ([`crate::Provenance`]). Without a `CTYPE1` card, the linear offset WCS for `PIXARCM` is
//! added to every image HDU; with one, the header's WCS is copied to the extensions.

use crate::atomic_write::write_atomically;
use crate::fits_file::{FitsFile, HduKind};
use crate::header::{
    card_name, check_user_header, diagnostic_from_value, diagnostic_value, find_card, named_card,
    raw_value, require_str, user_cards, HeaderCard,
};
use crate::shear_file::{default_code_version, read_named_cube};
use crate::wcs::image_wcs;
use crate::IoError;
use ndarray::{Array3, Array4};
use std::path::Path;
use wlmap_core::{Plane, Quantity, Reconstruction};

/// Prefix of the diagnostic cards (`HIERARCH DIAG ITERATIONS = 37 / iterations`).
const DIAG: &str = "DIAG";

/// Primary keywords written from the reconstruction.
fn is_owned(key: &str) -> bool {
    matches!(
        key,
        "QUANTITY" | "BUNIT" | "SHEARCNV" | "NPLANES" | "NOISESIG"
    ) || key.starts_with("DIAG ")
}

/// FITS shape of a cube: 2 axes for one plane.
fn cube_shape(n: usize, ny: usize, nx: usize) -> Vec<usize> {
    if n == 1 {
        vec![ny, nx]
    } else {
        vec![n, ny, nx]
    }
}

fn bool_bytes<'a>(a: impl IntoIterator<Item = &'a bool>) -> Vec<u8> {
    a.into_iter().map(|&b| u8::from(b)).collect()
}

/// Union over scales, `[plane][scale][y][x]` → `[plane][y][x]`: a pixel is in the support if it
/// is significant at any scale.
fn union_over_scales(per_scale: &Array4<bool>) -> Array3<bool> {
    let (np, _, ny, nx) = per_scale.dim();
    let mut out = Array3::from_elem((np, ny, nx), false);
    for (p, planes) in per_scale.outer_iter().enumerate() {
        for scale in planes.outer_iter() {
            for ((y, x), v) in scale.indexed_iter() {
                out[[p, y, x]] |= *v;
            }
        }
    }
    out
}

/// A support extension to write: EXTNAME, FITS shape (C order), 0/1 bytes, header cards.
type SupportHdu = (&'static str, Vec<usize>, Vec<u8>, Vec<HeaderCard>);

/// Checks the shapes and values of a reconstruction against its map.
fn validate(path: &Path, rec: &Reconstruction) -> Result<(), IoError> {
    let (np, ny, nx) = rec.map.dim();
    if np == 0 || ny == 0 || nx == 0 {
        return Err(IoError::shape(
            path,
            format!("map has shape {:?}; it must not be empty", rec.map.shape()),
        ));
    }
    if rec.planes.len() != np {
        return Err(IoError::shape(
            path,
            format!(
                "map has {np} planes but {} plane ranges are given",
                rec.planes.len()
            ),
        ));
    }
    if let Some(b) = &rec.kappa_b {
        if b.dim() != rec.map.dim() {
            return Err(IoError::shape(
                path,
                format!(
                    "primary map has shape {:?} but KAPPA_B has {:?}",
                    rec.map.shape(),
                    b.shape()
                ),
            ));
        }
    }
    if let Some(s) = &rec.support {
        if s.dim() != rec.map.dim() {
            return Err(IoError::shape(
                path,
                format!(
                    "primary map has shape {:?} but the support has {:?}",
                    rec.map.shape(),
                    s.shape()
                ),
            ));
        }
    }
    if let Some(s) = &rec.support_per_scale {
        let (sp, ns, sy, sx) = s.dim();
        if sp != np || sy != ny || sx != nx || ns == 0 {
            return Err(IoError::shape(
                path,
                format!(
                    "primary map has shape {:?} but the support per scale has {:?} (expected [{np}, n_scales >= 1, {ny}, {nx}])",
                    rec.map.shape(),
                    s.shape()
                ),
            ));
        }
    }
    if let Some(s) = &rec.noise_sigma {
        if s.len() != np {
            return Err(IoError::shape(
                path,
                format!("map has {np} planes but {} noise sigmas are given", s.len()),
            ));
        }
    }
    for (i, (name, _)) in rec.diagnostics.iter().enumerate() {
        if rec.diagnostics[..i].iter().any(|(n, _)| n == name) {
            return Err(IoError::data(
                path,
                format!("diagnostic {name:?} appears twice"),
            ));
        }
    }
    Ok(())
}

/// Writes a reconstruction (layout in the [module documentation](self)) atomically, with the
/// header cards `header` in the primary HDU.
///
/// Errors (nothing is written): shapes that disagree with the map (planes, B mode, supports,
/// noise σ), duplicated diagnostics, a header without a positive numeric `PIXARCM`, header
/// cards that are invalid, duplicated, structural or written from the reconstruction
/// (`QUANTITY`, `NPLANES`, `DIAG …`), a missing destination directory.
pub fn write_reconstruction_fits(
    path: &Path,
    rec: &Reconstruction,
    header: &[HeaderCard],
) -> Result<(), IoError> {
    check_user_header(path, header, is_owned)?;
    validate(path, rec)?;
    let pixel_arcmin = match find_card(header, "PIXARCM").map(|c| c.value.as_f64()) {
        Some(Some(p)) if p > 0.0 => p,
        Some(_) => {
            return Err(IoError::data(
                path,
                "header card PIXARCM must be a number > 0 (pixel size, arcmin)",
            ))
        }
        None => {
            return Err(IoError::data(
                path,
                "the header must contain PIXARCM (pixel size, arcmin)",
            ))
        }
    };
    let (np, ny, nx) = rec.map.dim();
    let shape = cube_shape(np, ny, nx);
    let wcs = image_wcs(header, Some(pixel_arcmin))?;
    let q = rec.quantity.keyword();

    let mut primary = vec![
        HeaderCard::new(
            "QUANTITY",
            q,
            match rec.quantity {
                Quantity::Convergence => "convergence",
                Quantity::DensityContrast => "slab-averaged density contrast",
            },
        )?,
        HeaderCard::new("BUNIT", "", "dimensionless")?,
        HeaderCard::new(
            "SHEARCNV",
            wlmap_core::SHEAR_CONVENTION,
            "shear sign convention",
        )?,
        HeaderCard::new("NPLANES", np as i64, "number of planes")?,
    ];
    if let Some(s) = rec.noise_sigma.as_ref().filter(|_| np == 1) {
        if s[0].is_finite() {
            primary.push(HeaderCard::new("NOISESIG", s[0], "noise sigma of the map")?);
        }
    }
    primary.extend(default_code_version(header)?);
    primary.extend(header.iter().cloned());
    for (name, v) in &rec.diagnostics {
        primary.push(
            named_card(DIAG, name, diagnostic_value(*v))
                .map_err(|e| IoError::data(path, format!("diagnostic {name:?}: {e}")))?,
        );
    }
    primary.extend(
        wcs.iter()
            .filter(|&c| find_card(header, &c.key).is_none())
            .cloned(),
    );

    let ext_cards = |quantity: &str, comment: &str| -> Result<Vec<HeaderCard>, IoError> {
        let mut v = vec![HeaderCard::new("QUANTITY", quantity, comment)?];
        v.extend(wcs.iter().cloned());
        Ok(v)
    };

    // Supports as bytes, with their FITS shapes.
    let mut supports: Vec<SupportHdu> = Vec::new();
    if let Some(ps) = &rec.support_per_scale {
        let ns = ps.dim().1;
        let s_shape = if np == 1 {
            vec![ns, ny, nx]
        } else {
            vec![np, ns, ny, nx]
        };
        let mut cards = ext_cards("SUPPORT", "multiresolution support per scale")?;
        cards.push(HeaderCard::new("SUPPTYPE", "SCALE", "support per scale")?);
        cards.push(HeaderCard::new("NSCALES", ns as i64, "number of scales")?);
        supports.push((
            "SUPPORT",
            s_shape,
            bool_bytes(ps.as_standard_layout().iter()),
            cards,
        ));
        if let Some(u) = &rec.support {
            if *u != union_over_scales(ps) {
                let cards = ext_cards("SUPPORT", "union support")?;
                supports.push(("SUPPORT_UNION", shape.clone(), bool_bytes(u.iter()), cards));
            }
        }
    } else if let Some(u) = &rec.support {
        let mut cards = ext_cards("SUPPORT", "multiresolution support, union over scales")?;
        cards.push(HeaderCard::new("SUPPTYPE", "UNION", "union over scales")?);
        supports.push(("SUPPORT", shape.clone(), bool_bytes(u.iter()), cards));
    }

    write_atomically(path, |tmp| {
        let mut ff = FitsFile::create(tmp, path)?;
        ff.write_image(
            None,
            &shape,
            rec.map.as_standard_layout().as_slice().unwrap_or(&[]),
            &primary,
        )?;
        if let Some(b) = &rec.kappa_b {
            ff.write_image(
                Some("KAPPA_B"),
                &shape,
                b.as_standard_layout().as_slice().unwrap_or(&[]),
                &ext_cards("KAPPA_B", "B-mode map")?,
            )?;
        }
        for (name, s_shape, bytes, cards) in &supports {
            ff.write_image(Some(name), s_shape, bytes, cards)?;
        }
        let mut columns = vec![
            ("Z_LO", "1D".to_string(), ""),
            ("Z_HI", "1D".to_string(), ""),
        ];
        if rec.noise_sigma.is_some() {
            columns.push(("NOISESIG", "1D".to_string(), ""));
        }
        ff.create_table("PLANES", np, &columns)?;
        let lo: Vec<f64> = rec.planes.iter().map(|p| p.z_lo).collect();
        let hi: Vec<f64> = rec.planes.iter().map(|p| p.z_hi).collect();
        ff.write_column(1, 1, &lo)?;
        ff.write_column(2, 1, &hi)?;
        if let Some(s) = &rec.noise_sigma {
            ff.write_column(3, 1, s)?;
        }
        ff.close()
    })
}

/// Reads a reconstruction written by [`write_reconstruction_fits`]: the map, planes, B mode,
/// supports (the union per plane recomputed from `SUPPORT` when it is per scale), noise σ and
/// diagnostics, plus the remaining primary-header cards (`PIXARCM`, provenance, parameters,
/// WCS, `CODEVER`).
///
/// Errors name the file and extension: a missing or unknown `QUANTITY`, a missing `PLANES`
/// table or one whose row count differs from the number of planes, extensions whose shapes
/// disagree with the map, an unknown `SUPPTYPE`.
pub fn read_reconstruction_fits(path: &Path) -> Result<(Reconstruction, Vec<HeaderCard>), IoError> {
    let mut ff = FitsFile::open(path)?;
    let primary = ff.read_cards()?;
    let hdu = "primary HDU";
    if let Some(v) = raw_value(&primary, "SHEARCNV") {
        if v.as_str() != Some(wlmap_core::SHEAR_CONVENTION) {
            return Err(IoError::keyword(
                path,
                hdu,
                "SHEARCNV",
                format!("is {v:?}; wlmap uses '{}'", wlmap_core::SHEAR_CONVENTION),
            ));
        }
    }
    let quantity = match require_str(path, hdu, &primary, "QUANTITY")?.as_str() {
        "KAPPA" => Quantity::Convergence,
        "DELTA" => Quantity::DensityContrast,
        other => {
            return Err(IoError::keyword(
                path,
                hdu,
                "QUANTITY",
                format!("is '{other}'; expected 'KAPPA' or 'DELTA'"),
            ))
        }
    };
    let map = ff.read_cube::<f64>()?;
    let (np, ny, nx) = map.dim();
    let map_shape = format!("{:?}", map.shape());
    let mismatch = |name: &str, shape: &[usize]| {
        IoError::shape(
            path,
            format!("primary map has shape {map_shape} but {name} has {shape:?}"),
        )
    };

    let kappa_b = read_named_cube::<f64>(&mut ff, "KAPPA_B")?;
    if let Some(b) = &kappa_b {
        if b.dim() != map.dim() {
            return Err(mismatch("KAPPA_B", b.shape()));
        }
    }

    let mut support = None;
    let mut support_per_scale = None;
    match ff.move_to_name("SUPPORT")? {
        None => {}
        Some(HduKind::Table) => {
            return Err(IoError::data(
                path,
                "extension SUPPORT is a table; expected an image",
            ))
        }
        Some(HduKind::Image) => {
            let cards = ff.read_cards()?;
            let kind = require_str(path, "extension SUPPORT", &cards, "SUPPTYPE")?;
            let shape = ff.image_shape()?;
            match kind.as_str() {
                "SCALE" => {
                    let dims = match shape.as_slice() {
                        [ns, y, x] if np == 1 => (1, *ns, *y, *x),
                        [p, ns, y, x] => (*p, *ns, *y, *x),
                        _ => (0, 0, 0, 0),
                    };
                    if dims.0 != np || dims.2 != ny || dims.3 != nx || dims.1 == 0 {
                        return Err(mismatch("SUPPORT (per scale)", &shape));
                    }
                    let n = dims.0 * dims.1 * dims.2 * dims.3;
                    let bytes = ff.read_pixels::<u8>(n)?;
                    let ps = Array4::from_shape_vec(dims, bytes.iter().map(|&b| b != 0).collect())
                        .map_err(|e| IoError::shape(path, e.to_string()))?;
                    support = Some(union_over_scales(&ps));
                    support_per_scale = Some(ps);
                }
                "UNION" => {
                    let u = ff.read_cube::<u8>()?;
                    if u.dim() != map.dim() {
                        return Err(mismatch("SUPPORT", u.shape()));
                    }
                    support = Some(u.mapv(|b| b != 0));
                }
                other => {
                    return Err(IoError::keyword(
                        path,
                        "extension SUPPORT",
                        "SUPPTYPE",
                        format!("is '{other}'; expected 'SCALE' or 'UNION'"),
                    ))
                }
            }
        }
    }
    if let Some(u) = read_named_cube::<u8>(&mut ff, "SUPPORT_UNION")? {
        if u.dim() != map.dim() {
            return Err(mismatch("SUPPORT_UNION", u.shape()));
        }
        support = Some(u.mapv(|b| b != 0));
    }

    match ff.move_to_name("PLANES")? {
        None => return Err(IoError::missing_hdu(path, "PLANES")),
        Some(HduKind::Image) => {
            return Err(IoError::data(
                path,
                "extension PLANES is an image; expected a binary table",
            ))
        }
        Some(HduKind::Table) => {}
    }
    let nrows = ff.n_rows()?;
    if nrows != np {
        return Err(IoError::shape(
            path,
            format!("PLANES has {nrows} rows but the map has {np} planes"),
        ));
    }
    let column = |ff: &mut FitsFile, name: &str| -> Result<Option<Vec<f64>>, IoError> {
        match ff.column_number(name)? {
            None => Ok(None),
            Some(c) => {
                let r = ff.column_repeat(c)?;
                if r != 1 {
                    return Err(IoError::column(
                        path,
                        "PLANES",
                        name,
                        format!("has {r} elements per row; expected 1"),
                    ));
                }
                ff.read_column::<f64>(c, 1, np).map(Some)
            }
        }
    };
    let lo = column(&mut ff, "Z_LO")?
        .ok_or_else(|| IoError::column(path, "PLANES", "Z_LO", "missing"))?;
    let hi = column(&mut ff, "Z_HI")?
        .ok_or_else(|| IoError::column(path, "PLANES", "Z_HI", "missing"))?;
    let noise_sigma = column(&mut ff, "NOISESIG")?;
    ff.close()?;

    let planes = lo
        .iter()
        .zip(&hi)
        .map(|(&z_lo, &z_hi)| Plane { z_lo, z_hi })
        .collect();
    let mut diagnostics = Vec::new();
    for c in &primary {
        if let Some(name) = card_name(&c.key, &c.comment, DIAG) {
            let v = diagnostic_from_value(&c.value).ok_or_else(|| {
                IoError::keyword(
                    path,
                    hdu,
                    &c.key,
                    format!("is {:?}; expected a number", c.value),
                )
            })?;
            diagnostics.push((name, v));
        }
    }
    let header = user_cards(primary, is_owned);
    Ok((
        Reconstruction {
            quantity,
            planes,
            map,
            kappa_b,
            support,
            support_per_scale,
            noise_sigma,
            diagnostics,
        },
        header,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fits_file::RawCard;
    use crate::header::HeaderValue;

    fn header() -> Vec<HeaderCard> {
        vec![
            HeaderCard::new("PIXARCM", 1.0 / 3.0, "pixel size (arcmin)").unwrap(),
            HeaderCard::new("METHOD", "mrlens", "").unwrap(),
            HeaderCard::new("PARAM N_SCALES", 5i64, "n_scales").unwrap(),
            HeaderCard::new("PARAM THRESHOLD_SIGMA", 3.0, "threshold_sigma").unwrap(),
            HeaderCard::new("CODEVER", "0.1.0-test", "").unwrap(),
        ]
    }

    fn kappa(np: usize, ny: usize, nx: usize) -> Array3<f64> {
        Array3::from_shape_fn((np, ny, nx), |(p, y, x)| {
            ((p * 13 + y * 5 + x) as f64).sin() / 9.0
        })
    }

    fn round_trip(rec: &Reconstruction, hdr: &[HeaderCard]) -> (Reconstruction, Vec<HeaderCard>) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rec.fits");
        write_reconstruction_fits(&path, rec, hdr).unwrap();
        read_reconstruction_fits(&path).unwrap()
    }

    #[test]
    fn plain_kappa_map_round_trips() {
        let rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 1.0,
            }],
            kappa(1, 6, 7),
        );
        let (back, hdr) = round_trip(&rec, &header());
        assert_eq!(back, rec);
        // The user header comes back; the linear WCS added by the writer comes after it.
        assert_eq!(&hdr[..5], &header()[..]);
        assert_eq!(
            find_card(&hdr, "CTYPE1").unwrap().value,
            HeaderValue::Str("OFFSET".into())
        );
        assert_eq!(
            find_card(&hdr, "CDELT2").unwrap().value,
            HeaderValue::Float(1.0 / 3.0)
        );
    }

    #[test]
    fn mrlens_style_map_with_support_per_scale_round_trips() {
        let (ns, ny, nx) = (4, 8, 6);
        let ps =
            Array4::from_shape_fn((1, ns, ny, nx), |(_, s, y, x)| (s + 2 * y + 3 * x) % 7 == 0);
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 2.5,
            }],
            kappa(1, ny, nx),
        );
        rec.kappa_b = Some(kappa(1, ny, nx).mapv(|v| -v / 2.0));
        rec.support = Some(union_over_scales(&ps));
        rec.support_per_scale = Some(ps);
        rec.noise_sigma = Some(vec![0.0123]);
        rec.diagnostics = vec![
            ("iterations".into(), 37.0),
            ("final_residual".into(), 1.5e-7),
            ("alpha[2]".into(), f64::NAN),
            ("lipschitz".into(), f64::INFINITY),
        ];
        let (back, _) = round_trip(&rec, &header());
        assert_eq!(back.diagnostics.len(), 4);
        assert!(back.diagnostics[2].1.is_nan());
        assert_eq!(back.diagnostics[2].0, "alpha[2]");
        let mut back_cmp = back.clone();
        let mut rec_cmp = rec.clone();
        back_cmp.diagnostics.remove(2);
        rec_cmp.diagnostics.remove(2);
        assert_eq!(back_cmp, rec_cmp);
    }

    #[test]
    fn glimpse_style_cube_round_trips_with_planes() {
        let (np, ny, nx) = (5, 6, 4);
        let planes: Vec<Plane> = (0..np)
            .map(|p| Plane {
                z_lo: 0.1 * p as f64,
                z_hi: 0.1 * (p + 1) as f64,
            })
            .collect();
        let mut rec = Reconstruction::new(Quantity::DensityContrast, planes, kappa(np, ny, nx));
        rec.support = Some(kappa(np, ny, nx).mapv(|v| v > 0.05));
        rec.noise_sigma = Some((0..np).map(|p| 0.3 + p as f64 / 7.0).collect());
        rec.diagnostics = vec![("iterations".into(), 200.0)];
        let (back, _) = round_trip(&rec, &header());
        assert_eq!(back, rec);
    }

    #[test]
    fn cube_with_support_per_scale_and_a_different_union_round_trips() {
        let (np, ns, ny, nx) = (3, 2, 4, 5);
        let ps = Array4::from_shape_fn((np, ns, ny, nx), |(p, s, y, x)| (p + s + y * x) % 3 == 0);
        let mut rec = Reconstruction::new(
            Quantity::DensityContrast,
            (0..np)
                .map(|p| Plane {
                    z_lo: p as f64,
                    z_hi: p as f64 + 1.0,
                })
                .collect(),
            kappa(np, ny, nx),
        );
        // A union support restricted by the method (not the plain OR over scales).
        rec.support = Some(Array3::from_elem((np, ny, nx), false));
        rec.support_per_scale = Some(ps);
        let (back, _) = round_trip(&rec, &header());
        assert_eq!(back, rec);
    }

    fn raw(ff: &mut FitsFile) -> Vec<RawCard> {
        ff.read_cards().unwrap()
    }

    #[test]
    fn file_layout_follows_the_conventions() {
        let (ny, nx) = (6, 7);
        let ps = Array4::from_shape_fn((1, 3, ny, nx), |(_, s, y, x)| (s + y + x) % 4 == 0);
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 1.0,
            }],
            kappa(1, ny, nx),
        );
        rec.support = Some(union_over_scales(&ps));
        rec.support_per_scale = Some(ps.clone());
        rec.noise_sigma = Some(vec![0.25]);
        rec.diagnostics = vec![("iterations".into(), 12.0)];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.fits");
        write_reconstruction_fits(&path, &rec, &header()).unwrap();
        let mut ff = FitsFile::open(&path).unwrap();
        let p = raw(&mut ff);
        let get = |c: &[RawCard], k: &str| raw_value(c, k).cloned();
        assert_eq!(get(&p, "NAXIS"), Some(HeaderValue::Int(2)));
        assert_eq!(get(&p, "NAXIS1"), Some(HeaderValue::Int(nx as i64)));
        assert_eq!(get(&p, "NAXIS2"), Some(HeaderValue::Int(ny as i64)));
        assert_eq!(get(&p, "BITPIX"), Some(HeaderValue::Int(-64)));
        assert_eq!(get(&p, "QUANTITY"), Some(HeaderValue::Str("KAPPA".into())));
        assert_eq!(
            get(&p, "SHEARCNV"),
            Some(HeaderValue::Str("g1=-gt*cos2phi".into()))
        );
        assert_eq!(get(&p, "NOISESIG"), Some(HeaderValue::Float(0.25)));
        assert_eq!(get(&p, "METHOD"), Some(HeaderValue::Str("mrlens".into())));
        assert_eq!(get(&p, "PARAM N_SCALES"), Some(HeaderValue::Int(5)));
        assert_eq!(get(&p, "DIAG ITERATIONS"), Some(HeaderValue::Float(12.0)));
        assert_eq!(get(&p, "CTYPE2"), Some(HeaderValue::Str("OFFSET".into())));
        assert_eq!(ff.move_to_name("SUPPORT").unwrap(), Some(HduKind::Image));
        let s = raw(&mut ff);
        assert_eq!(get(&s, "BITPIX"), Some(HeaderValue::Int(8)));
        assert_eq!(get(&s, "NAXIS"), Some(HeaderValue::Int(3)));
        assert_eq!(get(&s, "NAXIS3"), Some(HeaderValue::Int(3)));
        assert_eq!(get(&s, "SUPPTYPE"), Some(HeaderValue::Str("SCALE".into())));
        let bytes = ff.read_pixels::<u8>(3 * ny * nx).unwrap();
        assert_eq!(bytes[nx + 2], u8::from(ps[[0, 0, 1, 2]]));
        assert!(ff.move_to_name("SUPPORT_UNION").unwrap().is_none());
        assert_eq!(ff.move_to_name("PLANES").unwrap(), Some(HduKind::Table));
        let t = raw(&mut ff);
        assert_eq!(get(&t, "TTYPE1"), Some(HeaderValue::Str("Z_LO".into())));
        assert_eq!(get(&t, "TTYPE2"), Some(HeaderValue::Str("Z_HI".into())));
        assert_eq!(get(&t, "TTYPE3"), Some(HeaderValue::Str("NOISESIG".into())));
    }

    #[test]
    fn writer_checks_shapes_and_the_pixel_scale() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.fits");
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 1.0,
            }],
            kappa(1, 4, 4),
        );
        let e = write_reconstruction_fits(&path, &rec, &[]).unwrap_err();
        assert!(e.to_string().contains("PIXARCM"), "{e}");
        rec.kappa_b = Some(kappa(1, 4, 3));
        let e = write_reconstruction_fits(&path, &rec, &header()).unwrap_err();
        assert!(e.to_string().contains("KAPPA_B has [1, 4, 3]"), "{e}");
        rec.kappa_b = None;
        rec.planes.push(Plane {
            z_lo: 1.0,
            z_hi: 2.0,
        });
        let e = write_reconstruction_fits(&path, &rec, &header()).unwrap_err();
        assert!(e.to_string().contains("2 plane ranges"), "{e}");
        rec.planes.pop();
        rec.diagnostics = vec![("x".into(), 1.0), ("x".into(), 2.0)];
        assert!(write_reconstruction_fits(&path, &rec, &header()).is_err());
        rec.diagnostics = vec![];
        let mut h = header();
        h.push(HeaderCard::new("QUANTITY", "KAPPA", "").unwrap());
        let e = write_reconstruction_fits(&path, &rec, &h).unwrap_err();
        assert!(e.to_string().contains("QUANTITY"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn missing_planes_table_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("noplanes.fits");
        write_atomically(&path, |tmp| {
            let mut ff = FitsFile::create(tmp, &path)?;
            let cards = vec![HeaderCard::new("QUANTITY", "KAPPA", "").unwrap()];
            ff.write_image(None, &[2, 2], &[0.0; 4], &cards)?;
            ff.close()
        })
        .unwrap();
        let e = read_reconstruction_fits(&path).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}: extension PLANES missing", path.display())
        );
    }

    #[test]
    fn failure_in_the_middle_of_a_fits_write_keeps_the_previous_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rec.fits");
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 1.0,
            }],
            kappa(1, 4, 4),
        );
        rec.support = Some(kappa(1, 4, 4).mapv(|v| v > 0.0));
        write_reconstruction_fits(&path, &rec, &header()).unwrap();
        let before = std::fs::read(&path).unwrap();
        // Half a file: the primary image is written, then the writer fails.
        let e = write_atomically(&path, |tmp| {
            let mut ff = FitsFile::create(tmp, &path)?;
            ff.write_image(None, &[4, 4], &[1.0; 16], &[])?;
            Err(IoError::data(
                &path,
                "injected failure after the primary HDU",
            ))
        })
        .unwrap_err();
        assert!(e.to_string().contains("injected"));
        assert_eq!(std::fs::read(&path).unwrap(), before);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let (back, _) = read_reconstruction_fits(&path).unwrap();
        assert_eq!(back, rec);
    }

    fn craft(path: &Path, quantity: &str, map: &[usize], support: Option<&[usize]>, rows: usize) {
        write_atomically(path, |tmp| {
            let mut ff = FitsFile::create(tmp, path)?;
            let n: usize = map.iter().product();
            ff.write_image(
                None,
                map,
                &vec![0.0; n],
                &[HeaderCard::new("QUANTITY", quantity, "")?],
            )?;
            if let Some(s) = support {
                let n: usize = s.iter().product();
                ff.write_image(
                    Some("SUPPORT"),
                    s,
                    &vec![1u8; n],
                    &[HeaderCard::new("SUPPTYPE", "UNION", "")?],
                )?;
            }
            ff.create_table(
                "PLANES",
                rows,
                &[("Z_LO", "1D".into(), ""), ("Z_HI", "1D".into(), "")],
            )?;
            ff.close()
        })
        .unwrap();
    }

    #[test]
    fn malformed_reconstruction_files_are_rejected_with_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.fits");
        let msg = |path: &Path| {
            let e = read_reconstruction_fits(path).unwrap_err().to_string();
            e[path.display().to_string().len() + 2..].to_string()
        };
        craft(&path, "KAPPA", &[4, 5], None, 1);
        assert!(read_reconstruction_fits(&path).is_ok());
        craft(&path, "SHEAR", &[4, 5], None, 1);
        assert_eq!(
            msg(&path),
            "primary HDU: keyword QUANTITY is 'SHEAR'; expected 'KAPPA' or 'DELTA'"
        );
        craft(&path, "DELTA", &[3, 4, 5], None, 2);
        assert_eq!(msg(&path), "PLANES has 2 rows but the map has 3 planes");
        craft(&path, "KAPPA", &[4, 5], Some(&[4, 4]), 1);
        assert_eq!(
            msg(&path),
            "primary map has shape [1, 4, 5] but SUPPORT has [1, 4, 4]"
        );
    }
}
