//! The shear-data file: what `wlmap simulate` writes and `wlmap reconstruct` reads.
//!
//! # Layout
//! A standard FITS file (readable by astropy, cfitsio, ds9). Images are float64 with
//! NAXIS1 = nx, NAXIS2 = ny, NAXIS3 = number of bins (1 for projected data), so the row-major
//! `[bin][y][x]` buffer is exactly FITS order and FITS pixel (1, 1) is wlmap pixel (0, 0).
//!
//! | HDU | EXTNAME | content |
//! |---|---|---|
//! | 0 | (primary) | no data (NAXIS = 0); survey keywords below + the user's cards |
//! | 1 | `GAMMA1` | image f64 `[bin][y][x]`: γ1 (γ1 = −γ_t cos 2φ) |
//! | 2 | `GAMMA2` | image f64 `[bin][y][x]`: γ2 (γ2 = −γ_t sin 2φ) |
//! | 3 | `NOISE` | image f64 `[bin][y][x]`: noise σ **per component** of each pixel; `+inf` = masked pixel (no galaxies) |
//! | 4 | `BINS` | binary table, one row per bin (below) |
//! | 5 | `COUNTS` | optional image f64 `[bin][y][x]`: galaxies per pixel (may be non-integer, e.g. weighted) |
//!
//! Readers find extensions by `EXTNAME` (case-insensitive), not by position.
//!
//! **Primary header** (written from the data; a user header must not contain these):
//! `QUANTITY = 'SHEAR'`, `BUNIT = ''` (dimensionless), `SHEARCNV = 'g1=-gt*cos2phi'`,
//! `PIXARCM` (pixel side, arcmin), `NBINS`, `SIGMA_E` (shape noise per component), `OMEGA_M`,
//! `OMEGA_L`, `H`, `W` (cosmology). Floats are written with the shortest decimal that
//! round-trips, so a file read back gives the [`Survey`] bit-identically. `CODEVER` is added
//! unless the header gives one. Then the user's cards, e.g. the [`crate::Provenance`] keys
//! (`METHOD`, `SEED`, `FIELD`, `REALIS`, `E1SIGN`, `E2SIGN`, `CONFHASH`) and, for simulations,
//! the suggested `MASS` (h⁻¹ M☉), `ZHALO` (halo redshift), `CONC` (concentration).
//!
//! **Image headers**: `QUANTITY` (`GAMMA1`, `GAMMA2`, `SIGMA_GAMMA`, `NGAL`), `BUNIT` (`''`, or
//! `'count'` for COUNTS), and a WCS: the user's if the header has `CTYPE1` (real data,
//! `RA---TAN`…), else the linear offset WCS of simulated data (`CTYPEi = 'OFFSET'`,
//! `CUNITi = 'arcmin'`, `CRPIXi = 1`, `CRVALi = 0`, `CDELTi = PIXARCM`).
//!
//! **`BINS` table**, one row per bin in bin order:
//!
//! | column | TFORM | unit | meaning |
//! |---|---|---|---|
//! | `ZPHOT_LO` | D | | lower photo-z edge; `-inf` for an open first bin (IEEE ∞ is legal in binary tables) |
//! | `ZPHOT_HI` | D | | upper photo-z edge; `+inf` for an open last bin |
//! | `ZMEAN` | D | | mean true redshift ∫ z p(z) dz (informational; not read back) |
//! | `NGAL` | D | arcmin-2 | galaxies of the bin per arcmin² |
//! | `NZ` | J | | number of tabulated nodes `n_b` of this bin |
//! | `Z` | `<NZMAX>D` | | true-redshift nodes; entries past `n_b` are NaN padding |
//! | `PDF` | `<NZMAX>D` | | p(z) at the nodes; entries past `n_b` are NaN padding |
//!
//! `NZMAX` is the largest `n_b`; with astropy, `t['Z'][b][:t['NZ'][b]]` is bin b's table.
//!
//! **Noise**: [`NoiseSigma::PerBin`] is written as a constant image per bin; on reading, a bin
//! whose σ is the same finite value at every pixel for *every* bin gives `PerBin`, anything else
//! `PerPixel` (so `PerPixel` data that happen to be uniform read back as the equivalent
//! `PerBin`).
//!
//! Reading validates everything: shapes agree, σ > 0 (or +inf), shear finite where σ is finite
//! (masked pixels may hold anything, NaN included), the survey and the bins
//! ([`Survey::validate`], [`ShearMaps::validate`]).

use crate::atomic_write::write_atomically;
use crate::fits_file::{FitsFile, HduKind};
use crate::header::{
    check_user_header, raw_value, require_f64, require_str, user_cards, HeaderCard,
};
use crate::wcs::image_wcs;
use crate::IoError;
use ndarray::Array3;
use std::path::Path;
use wlmap_core::{Cosmology, Grid, NoiseSigma, RedshiftBin, ShearMaps, Survey};

/// A shear-data file in memory: the survey (grid, bins, σ_e, cosmology), one realisation of
/// binned shear with its noise, optional galaxy counts, and the other header cards.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearFile {
    /// Everything static about the data (grid from the image shape and `PIXARCM`).
    pub survey: Survey,
    /// γ1, γ2 and their noise, `[bin][y][x]`.
    pub data: ShearMaps,
    /// Galaxies per bin and pixel, `[bin][y][x]` (extension `COUNTS`), if known.
    pub counts: Option<Array3<f64>>,
    /// Primary-header cards other than those written from the data (provenance, halo
    /// parameters, a real-data WCS, `CODEVER`, …).
    pub header: Vec<HeaderCard>,
}

/// Primary keywords written from the survey; a user header must not contain them.
const OWNED: [&str; 10] = [
    "QUANTITY", "BUNIT", "SHEARCNV", "PIXARCM", "NBINS", "SIGMA_E", "OMEGA_M", "OMEGA_L", "H", "W",
];

fn is_owned(key: &str) -> bool {
    OWNED.contains(&key)
}

/// Checks `SHEARCNV` in a header read from `path`: wlmap data must be in its own convention.
pub(crate) fn check_shear_convention(
    path: &Path,
    cards: &[crate::fits_file::RawCard],
) -> Result<(), IoError> {
    let conv = require_str(path, "primary HDU", cards, "SHEARCNV")?;
    if conv != wlmap_core::SHEAR_CONVENTION {
        return Err(IoError::keyword(
            path,
            "primary HDU",
            "SHEARCNV",
            format!(
                "is '{conv}'; wlmap data use '{}'",
                wlmap_core::SHEAR_CONVENTION
            ),
        ));
    }
    Ok(())
}

/// The `CODEVER` card to add unless the header has one.
pub(crate) fn default_code_version(header: &[HeaderCard]) -> Result<Option<HeaderCard>, IoError> {
    if header.iter().any(|c| c.key == "CODEVER") {
        Ok(None)
    } else {
        HeaderCard::new("CODEVER", wlmap_core::CODE_VERSION, "wlmap version").map(Some)
    }
}

/// `v` as written by `{}` when that is short (0 and 10⁻⁴ ≤ |v| < 10⁶), else in exponent form,
/// for error messages (a corrupt value of 10³⁰⁰ would otherwise print 300 digits).
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes a shear-data file (layout in the [module documentation](self)) atomically: to a
/// temporary file in the destination directory, renamed onto `path` only when complete.
///
/// Errors (nothing is written): invalid survey or data, shapes that disagree with the survey
/// grid and bins, counts that are not finite and ≥ 0, header cards that are invalid, duplicated,
/// structural, or written from the data (`PIXARCM`, `SIGMA_E`, … see the layout), a missing
/// destination directory.
pub fn write_shear_fits(path: &Path, f: &ShearFile) -> Result<(), IoError> {
    check_user_header(path, &f.header, is_owned)?;
    let s = &f.survey;
    s.validate().map_err(|e| IoError::validation(path, e))?;
    f.data
        .validate()
        .map_err(|e| IoError::validation(path, e))?;
    let (nb, ny, nx) = f.data.gamma1.dim();
    if nb != s.n_bins() || (ny, nx) != (s.grid.ny, s.grid.nx) {
        return Err(IoError::shape(
            path,
            format!(
                "GAMMA1 has shape [{nb}, {ny}, {nx}] but the survey has {} bins on a {} x {} grid",
                s.n_bins(),
                s.grid.ny,
                s.grid.nx
            ),
        ));
    }
    if let Some(c) = &f.counts {
        if c.dim() != (nb, ny, nx) {
            return Err(IoError::shape(
                path,
                format!(
                    "COUNTS has shape {:?} but GAMMA1 has [{nb}, {ny}, {nx}]",
                    c.shape()
                ),
            ));
        }
        if let Some(((b, y, x), v)) = c
            .indexed_iter()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(IoError::data(
                path,
                format!("COUNTS value {v} in bin {b} at (x={x}, y={y}) must be finite and >= 0"),
            ));
        }
    }

    let noise: Array3<f64> = match &f.data.noise {
        NoiseSigma::PerBin(sig) => Array3::from_shape_fn((nb, ny, nx), |(b, _, _)| sig[b]),
        NoiseSigma::PerPixel(a) => a.clone(),
    };
    let wcs = image_wcs(&f.header, Some(s.grid.pixel_arcmin))?;
    let image_cards =
        |quantity: &str, bunit: &str, comment: &str| -> Result<Vec<HeaderCard>, IoError> {
            let mut v = vec![
                HeaderCard::new("QUANTITY", quantity, comment)?,
                HeaderCard::new("BUNIT", bunit, "")?,
            ];
            v.extend(wcs.iter().cloned());
            Ok(v)
        };
    let g1_cards = image_cards("GAMMA1", "", "shear, g1=-gt*cos2phi")?;
    let g2_cards = image_cards("GAMMA2", "", "shear, g2=-gt*sin2phi")?;
    let noise_cards = image_cards("SIGMA_GAMMA", "", "noise sigma per component; inf = masked")?;
    let count_cards = image_cards("NGAL", "count", "galaxies per pixel")?;

    let mut primary = survey_cards(s)?;
    primary.extend(default_code_version(&f.header)?);
    primary.extend(f.header.iter().cloned());

    let shape = [nb, ny, nx];
    write_atomically(path, |tmp| {
        let mut ff = FitsFile::create(tmp, path)?;
        ff.write_image::<f64>(None, &[], &[], &primary)?;
        ff.write_image(
            Some("GAMMA1"),
            &shape,
            f.data.gamma1.as_standard_layout().as_slice().unwrap_or(&[]),
            &g1_cards,
        )?;
        ff.write_image(
            Some("GAMMA2"),
            &shape,
            f.data.gamma2.as_standard_layout().as_slice().unwrap_or(&[]),
            &g2_cards,
        )?;
        ff.write_image(
            Some("NOISE"),
            &shape,
            noise.as_slice().unwrap_or(&[]),
            &noise_cards,
        )?;
        write_bins_table(&mut ff, &s.bins)?;
        if let Some(counts) = &f.counts {
            ff.write_image(
                Some("COUNTS"),
                &shape,
                counts.as_standard_layout().as_slice().unwrap_or(&[]),
                &count_cards,
            )?;
        }
        ff.close()
    })
}

/// The primary-header cards written from the survey (see the layout).
fn survey_cards(s: &Survey) -> Result<Vec<HeaderCard>, IoError> {
    let c = &s.cosmology;
    Ok(vec![
        HeaderCard::new("QUANTITY", "SHEAR", "binned shear data")?,
        HeaderCard::new("BUNIT", "", "dimensionless")?,
        HeaderCard::new(
            "SHEARCNV",
            wlmap_core::SHEAR_CONVENTION,
            "shear sign convention",
        )?,
        HeaderCard::new("PIXARCM", s.grid.pixel_arcmin, "pixel size (arcmin)")?,
        HeaderCard::new("NBINS", s.n_bins() as i64, "number of source bins")?,
        HeaderCard::new("SIGMA_E", s.sigma_e, "shape noise per component")?,
        HeaderCard::new("OMEGA_M", c.omega_m, "matter density today")?,
        HeaderCard::new("OMEGA_L", c.omega_lambda, "dark-energy density today")?,
        HeaderCard::new("H", c.h, "H0 / (100 km/s/Mpc)")?,
        HeaderCard::new("W", c.w, "dark-energy equation of state")?,
    ])
}

/// The `BINS` table (columns in the module documentation).
fn write_bins_table(ff: &mut FitsFile, bins: &[RedshiftBin]) -> Result<(), IoError> {
    let nzmax = bins.iter().map(|b| b.z.len()).max().unwrap_or(0).max(1);
    let vec_form = format!("{nzmax}D");
    ff.create_table(
        "BINS",
        bins.len(),
        &[
            ("ZPHOT_LO", "1D".into(), ""),
            ("ZPHOT_HI", "1D".into(), ""),
            ("ZMEAN", "1D".into(), ""),
            ("NGAL", "1D".into(), "arcmin-2"),
            ("NZ", "1J".into(), ""),
            ("Z", vec_form.clone(), ""),
            ("PDF", vec_form, ""),
        ],
    )?;
    let col = |f: fn(&RedshiftBin) -> f64| bins.iter().map(f).collect::<Vec<f64>>();
    ff.write_column(1, 1, &col(|b| b.z_phot_lo))?;
    ff.write_column(2, 1, &col(|b| b.z_phot_hi))?;
    ff.write_column(3, 1, &col(RedshiftBin::mean_z))?;
    ff.write_column(4, 1, &col(|b| b.n_gal_per_arcmin2))?;
    let nz: Vec<i32> = bins.iter().map(|b| b.z.len() as i32).collect();
    ff.write_column(5, 1, &nz)?;
    let mut row = vec![f64::NAN; nzmax];
    for (i, b) in bins.iter().enumerate() {
        for (column, values) in [(6, &b.z), (7, &b.pdf)] {
            row.fill(f64::NAN);
            row[..values.len()].copy_from_slice(values);
            ff.write_column(column, i + 1, &row)?;
        }
    }
    Ok(())
}

/// Reads a named image extension as a `[plane][y][x]` cube; `None` if the file has no such
/// extension.
pub(crate) fn read_named_cube<T: crate::fits_file::FitsPixel>(
    ff: &mut FitsFile,
    name: &str,
) -> Result<Option<Array3<T>>, IoError> {
    match ff.move_to_name(name)? {
        None => Ok(None),
        Some(HduKind::Table) => Err(IoError::data(
            ff.path(),
            format!("extension {name} is a table; expected an image"),
        )),
        Some(HduKind::Image) => ff.read_cube::<T>().map(Some),
    }
}

fn shape_str(a: &Array3<f64>) -> String {
    format!("{:?}", a.shape())
}

/// Reads a shear-data file written by [`write_shear_fits`] (or any file with the same layout)
/// and validates it. The survey comes back bit-identically (grid from the image shape and
/// `PIXARCM`, bins from `BINS`, σ_e and cosmology from the primary header).
///
/// Errors name the file, the extension and the value: a missing extension or keyword,
/// `SHEARCNV` other than `'g1=-gt*cos2phi'`, shapes that disagree
/// (`GAMMA1 has shape [1, 64, 64] but GAMMA2 has [1, 64, 63]`), σ ≤ 0 or NaN
/// (`NOISE value -1 in bin 0 at (x=3, y=5) must be > 0`), non-finite shear where σ is finite,
/// a malformed `BINS` table, or a survey that fails validation.
pub fn read_shear_fits(path: &Path) -> Result<ShearFile, IoError> {
    let mut ff = FitsFile::open(path)?;
    let primary = ff.read_cards()?;
    check_shear_convention(path, &primary)?;
    let hdu = "primary HDU";
    let pixel_arcmin = require_f64(path, hdu, &primary, "PIXARCM")?;
    let sigma_e = require_f64(path, hdu, &primary, "SIGMA_E")?;
    let cosmology = Cosmology {
        omega_m: require_f64(path, hdu, &primary, "OMEGA_M")?,
        omega_lambda: require_f64(path, hdu, &primary, "OMEGA_L")?,
        h: require_f64(path, hdu, &primary, "H")?,
        w: require_f64(path, hdu, &primary, "W")?,
    };

    let read = |ff: &mut FitsFile, name: &str| -> Result<Array3<f64>, IoError> {
        read_named_cube::<f64>(ff, name)?.ok_or_else(|| IoError::missing_hdu(path, name))
    };
    let gamma1 = read(&mut ff, "GAMMA1")?;
    let gamma2 = read(&mut ff, "GAMMA2")?;
    let noise = read(&mut ff, "NOISE")?;
    for (name, a) in [("GAMMA2", &gamma2), ("NOISE", &noise)] {
        if a.shape() != gamma1.shape() {
            return Err(IoError::shape(
                path,
                format!(
                    "GAMMA1 has shape {} but {name} has {}",
                    shape_str(&gamma1),
                    shape_str(a)
                ),
            ));
        }
    }
    let counts = read_named_cube::<f64>(&mut ff, "COUNTS")?;
    if let Some(c) = &counts {
        if c.shape() != gamma1.shape() {
            return Err(IoError::shape(
                path,
                format!(
                    "GAMMA1 has shape {} but COUNTS has {}",
                    shape_str(&gamma1),
                    shape_str(c)
                ),
            ));
        }
        if let Some(((b, y, x), v)) = c
            .indexed_iter()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(IoError::data(
                path,
                format!("COUNTS value {v} in bin {b} at (x={x}, y={y}) must be finite and >= 0"),
            ));
        }
    }
    let (nb, ny, nx) = gamma1.dim();
    if let Some(v) = raw_value(&primary, "NBINS") {
        if v.as_i64() != Some(nb as i64) {
            return Err(IoError::keyword(
                path,
                hdu,
                "NBINS",
                format!("is {v:?} but GAMMA1 has {nb} bins"),
            ));
        }
    }

    if let Some(((b, y, x), v)) = noise.indexed_iter().find(|(_, v)| v.is_nan() || **v <= 0.0) {
        return Err(IoError::data(
            path,
            format!(
                "NOISE value {} in bin {b} at (x={x}, y={y}) must be > 0 (inf = masked)",
                short(*v)
            ),
        ));
    }
    for (name, g) in [("GAMMA1", &gamma1), ("GAMMA2", &gamma2)] {
        if let Some(((b, y, x), v)) = g
            .indexed_iter()
            .find(|((b, y, x), v)| !v.is_finite() && noise[[*b, *y, *x]].is_finite())
        {
            return Err(IoError::data(
                path,
                format!(
                    "{name} value {v} in bin {b} at (x={x}, y={y}) is not finite but NOISE there is finite ({})",
                    short(noise[[b, y, x]])
                ),
            ));
        }
    }
    let noise = uniform_per_bin(&noise)
        .map(NoiseSigma::PerBin)
        .unwrap_or(NoiseSigma::PerPixel(noise));

    let bins = read_bins_table(&mut ff, path, nb)?;
    let survey = Survey {
        grid: Grid {
            nx,
            ny,
            pixel_arcmin,
        },
        bins,
        sigma_e,
        cosmology,
    };
    survey
        .validate()
        .map_err(|e| IoError::validation(path, e))?;
    let data = ShearMaps {
        gamma1,
        gamma2,
        noise,
    };
    data.validate().map_err(|e| IoError::validation(path, e))?;
    ff.close()?;
    Ok(ShearFile {
        survey,
        data,
        counts,
        header: user_cards(primary, is_owned),
    })
}

/// The per-bin σ if every bin is one finite value at all its pixels.
fn uniform_per_bin(noise: &Array3<f64>) -> Option<Vec<f64>> {
    noise
        .outer_iter()
        .map(|plane| {
            let first = *plane.iter().next()?;
            (first.is_finite() && plane.iter().all(|v| *v == first)).then_some(first)
        })
        .collect()
}

fn read_bins_table(ff: &mut FitsFile, path: &Path, nb: usize) -> Result<Vec<RedshiftBin>, IoError> {
    match ff.move_to_name("BINS")? {
        None => return Err(IoError::missing_hdu(path, "BINS")),
        Some(HduKind::Image) => {
            return Err(IoError::data(
                path,
                "extension BINS is an image; expected a binary table",
            ))
        }
        Some(HduKind::Table) => {}
    }
    let nrows = ff.n_rows()?;
    if nrows != nb {
        return Err(IoError::shape(
            path,
            format!("BINS has {nrows} rows but GAMMA1 has {nb} bins"),
        ));
    }
    let column = |ff: &mut FitsFile, name: &str| -> Result<(usize, usize), IoError> {
        let c = ff
            .column_number(name)?
            .ok_or_else(|| IoError::column(path, "BINS", name, "missing"))?;
        Ok((c, ff.column_repeat(c)?))
    };
    let scalar = |ff: &mut FitsFile, name: &str| -> Result<Vec<f64>, IoError> {
        let (c, r) = column(ff, name)?;
        if r != 1 {
            return Err(IoError::column(
                path,
                "BINS",
                name,
                format!("has {r} elements per row; expected 1"),
            ));
        }
        ff.read_column::<f64>(c, 1, nb)
    };
    let lo = scalar(ff, "ZPHOT_LO")?;
    let hi = scalar(ff, "ZPHOT_HI")?;
    let ngal = scalar(ff, "NGAL")?;
    let (nz_col, nz_rep) = column(ff, "NZ")?;
    if nz_rep != 1 {
        return Err(IoError::column(
            path,
            "BINS",
            "NZ",
            "must be a scalar column",
        ));
    }
    let nz = ff.read_column::<i64>(nz_col, 1, nb)?;
    let (z_col, z_rep) = column(ff, "Z")?;
    let (p_col, p_rep) = column(ff, "PDF")?;
    if z_rep != p_rep {
        return Err(IoError::column(
            path,
            "BINS",
            "PDF",
            format!("has {p_rep} elements per row but Z has {z_rep}"),
        ));
    }
    let mut bins = Vec::with_capacity(nb);
    for b in 0..nb {
        let n = nz[b];
        if n < 2 || n as usize > z_rep {
            return Err(IoError::column(
                path,
                "BINS",
                "NZ",
                format!(
                    "is {n} in row {} (bin {b}); it must be in [2, {z_rep}]",
                    b + 1
                ),
            ));
        }
        let n = n as usize;
        let mut z = ff.read_column::<f64>(z_col, b + 1, z_rep)?;
        let mut pdf = ff.read_column::<f64>(p_col, b + 1, p_rep)?;
        z.truncate(n);
        pdf.truncate(n);
        bins.push(RedshiftBin {
            z_phot_lo: lo[b],
            z_phot_hi: hi[b],
            z,
            pdf,
            n_gal_per_arcmin2: ngal[b],
        });
    }
    Ok(bins)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::header::find_card;
    use crate::header::HeaderValue;

    /// A survey with `nb` bins whose n(z) tables have different lengths (so the vector columns
    /// need padding) and awkward values (non-terminating binary fractions).
    fn survey(nb: usize, nx: usize, ny: usize) -> Survey {
        let bins = (0..nb)
            .map(|b| {
                let n = 5 + b % 4;
                let z: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64) + 0.01 * b as f64).collect();
                let pdf: Vec<f64> = (0..n).map(|i| ((i * (n - 1 - i)) as f64) / 3.0).collect();
                RedshiftBin {
                    z_phot_lo: if b == 0 {
                        f64::NEG_INFINITY
                    } else {
                        0.1 * b as f64
                    },
                    z_phot_hi: if b + 1 == nb {
                        f64::INFINITY
                    } else {
                        0.1 * (b + 1) as f64
                    },
                    z,
                    pdf,
                    n_gal_per_arcmin2: 30.0 / nb as f64 + 1.0 / 7.0,
                }
            })
            .collect();
        Survey::new(
            Grid::new(nx, ny, 0.7 / 3.0).unwrap(),
            bins,
            0.3 / 1.1,
            Cosmology::paper(),
        )
        .unwrap()
    }

    fn shear(nb: usize, nx: usize, ny: usize, noise: NoiseSigma) -> ShearMaps {
        let g1 = Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| {
            ((b * 31 + y * 7 + x) as f64).sin() / 3.0
        });
        let g2 = Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| {
            ((b * 17 + y * 5 + x * 3) as f64).cos() / 7.0
        });
        ShearMaps::new(g1, g2, noise).unwrap()
    }

    fn header() -> Vec<HeaderCard> {
        vec![
            HeaderCard::new("METHOD", "sim", "").unwrap(),
            HeaderCard::new("SEED", 12345i64, "master seed").unwrap(),
            HeaderCard::new("MASS", 1e15 / 3.0, "h-1 Msun").unwrap(),
            HeaderCard::new("CODEVER", "test-1", "").unwrap(),
            HeaderCard::new("PARAM SOME_LONG_NAME", true, "some_long_name").unwrap(),
        ]
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn assert_survey_bit_identical(a: &Survey, b: &Survey) {
        assert_eq!((a.grid.nx, a.grid.ny), (b.grid.nx, b.grid.ny));
        assert_eq!(a.grid.pixel_arcmin.to_bits(), b.grid.pixel_arcmin.to_bits());
        assert_eq!(a.sigma_e.to_bits(), b.sigma_e.to_bits());
        let (ca, cb) = (a.cosmology, b.cosmology);
        assert_eq!(
            bits(&[ca.omega_m, ca.omega_lambda, ca.h, ca.w]),
            bits(&[cb.omega_m, cb.omega_lambda, cb.h, cb.w])
        );
        assert_eq!(a.bins.len(), b.bins.len());
        for (x, y) in a.bins.iter().zip(&b.bins) {
            assert_eq!(bits(&x.z), bits(&y.z));
            assert_eq!(bits(&x.pdf), bits(&y.pdf));
            assert_eq!(
                bits(&[x.z_phot_lo, x.z_phot_hi, x.n_gal_per_arcmin2]),
                bits(&[y.z_phot_lo, y.z_phot_hi, y.n_gal_per_arcmin2])
            );
        }
    }

    #[test]
    fn thirty_bin_file_round_trips_bit_identically() {
        let (nb, nx, ny) = (30, 12, 10);
        let s = survey(nb, nx, ny);
        let sig: Vec<f64> = (0..nb).map(|b| s.pixel_noise_sigma(b)).collect();
        let f = ShearFile {
            data: shear(nb, nx, ny, NoiseSigma::PerBin(sig)),
            survey: s,
            counts: Some(Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| {
                ((b + y + x) % 5) as f64
            })),
            header: header(),
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shear.fits");
        write_shear_fits(&path, &f).unwrap();
        let back = read_shear_fits(&path).unwrap();
        assert_survey_bit_identical(&f.survey, &back.survey);
        // PartialEq on f64 arrays: exact equality (float64 images are stored bit for bit).
        assert_eq!(back, f);
    }

    #[test]
    fn projected_per_pixel_file_round_trips_with_masked_pixels() {
        let (nx, ny) = (9, 8);
        let s = survey(1, nx, ny);
        let mut sigma = Array3::from_shape_fn((1, ny, nx), |(_, y, x)| 0.1 + 0.01 * (x + y) as f64);
        sigma[[0, 2, 3]] = f64::INFINITY;
        let mut data = shear(1, nx, ny, NoiseSigma::PerPixel(sigma));
        data.gamma1[[0, 2, 3]] = f64::NAN; // masked pixel: any value is allowed
        let f = ShearFile {
            survey: s,
            data,
            counts: None,
            header: vec![],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.fits");
        write_shear_fits(&path, &f).unwrap();
        let back = read_shear_fits(&path).unwrap();
        assert_survey_bit_identical(&f.survey, &back.survey);
        assert!(matches!(back.data.noise, NoiseSigma::PerPixel(_)));
        assert_eq!(back.data.noise, f.data.noise);
        assert!(back.data.gamma1[[0, 2, 3]].is_nan());
        assert_eq!(back.data.gamma2, f.data.gamma2);
        assert!(back.counts.is_none());
        // CODEVER was added by the writer.
        assert_eq!(back.header.len(), 1);
        assert_eq!(back.header[0].key, "CODEVER");
        assert_eq!(
            back.header[0].value,
            HeaderValue::Str(wlmap_core::CODE_VERSION.into())
        );
    }

    #[test]
    fn layout_and_keywords_follow_the_conventions() {
        let (nb, nx, ny) = (2, 6, 4);
        let s = survey(nb, nx, ny);
        let f = ShearFile {
            data: shear(nb, nx, ny, NoiseSigma::PerBin(vec![0.2, 0.3])),
            survey: s.clone(),
            counts: None,
            header: header(),
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("k.fits");
        write_shear_fits(&path, &f).unwrap();

        let mut ff = FitsFile::open(&path).unwrap();
        assert_eq!(ff.n_hdus().unwrap(), 5);
        let p = ff.read_cards().unwrap();
        let get = |cards: &[crate::fits_file::RawCard], k: &str| raw_value(cards, k).cloned();
        assert_eq!(get(&p, "NAXIS"), Some(HeaderValue::Int(0)));
        assert_eq!(
            get(&p, "SHEARCNV"),
            Some(HeaderValue::Str("g1=-gt*cos2phi".into()))
        );
        assert_eq!(
            get(&p, "PIXARCM"),
            Some(HeaderValue::Float(s.grid.pixel_arcmin))
        );
        assert_eq!(get(&p, "SIGMA_E"), Some(HeaderValue::Float(s.sigma_e)));
        assert_eq!(get(&p, "OMEGA_M"), Some(HeaderValue::Float(0.264)));
        assert_eq!(get(&p, "NBINS"), Some(HeaderValue::Int(2)));
        assert_eq!(get(&p, "SEED"), Some(HeaderValue::Int(12345)));
        assert_eq!(
            get(&p, "PARAM SOME_LONG_NAME"),
            Some(HeaderValue::Bool(true))
        );

        assert_eq!(ff.move_to_index(1).unwrap(), HduKind::Image);
        let g = ff.read_cards().unwrap();
        assert_eq!(get(&g, "EXTNAME"), Some(HeaderValue::Str("GAMMA1".into())));
        assert_eq!(get(&g, "BITPIX"), Some(HeaderValue::Int(-64)));
        assert_eq!(get(&g, "NAXIS"), Some(HeaderValue::Int(3)));
        assert_eq!(get(&g, "NAXIS1"), Some(HeaderValue::Int(nx as i64)));
        assert_eq!(get(&g, "NAXIS2"), Some(HeaderValue::Int(ny as i64)));
        assert_eq!(get(&g, "NAXIS3"), Some(HeaderValue::Int(nb as i64)));
        assert_eq!(get(&g, "CTYPE1"), Some(HeaderValue::Str("OFFSET".into())));
        assert_eq!(get(&g, "CUNIT2"), Some(HeaderValue::Str("arcmin".into())));
        assert_eq!(get(&g, "CRPIX1"), Some(HeaderValue::Float(1.0)));
        assert_eq!(get(&g, "CRVAL2"), Some(HeaderValue::Float(0.0)));
        assert_eq!(
            get(&g, "CDELT1"),
            Some(HeaderValue::Float(s.grid.pixel_arcmin))
        );
        // FITS order = [bin][y][x] row-major: the second pixel of the file is (x=1, y=0, bin 0).
        let px = ff.read_pixels::<f64>(2).unwrap();
        assert_eq!(px[1], f.data.gamma1[[0, 0, 1]]);

        assert_eq!(ff.move_to_name("BINS").unwrap(), Some(HduKind::Table));
        let t = ff.read_cards().unwrap();
        assert_eq!(get(&t, "TTYPE6"), Some(HeaderValue::Str("Z".into())));
        assert_eq!(get(&t, "TFORM6"), Some(HeaderValue::Str("6D".into())));
        assert_eq!(get(&t, "TUNIT4"), Some(HeaderValue::Str("arcmin-2".into())));
        let zmean = ff.read_column::<f64>(3, 1, 2).unwrap();
        assert_eq!(zmean[1], s.bins[1].mean_z());
        // Padding past NZ is NaN (bin 0 has 5 nodes, the column 6).
        let z0 = ff.read_column::<f64>(6, 1, 6).unwrap();
        assert!(z0[5].is_nan());
        assert_eq!(find_card(&f.header, "SEED").unwrap().comment, "master seed");
    }

    #[test]
    fn user_wcs_replaces_the_offset_wcs() {
        let s = survey(1, 4, 4);
        let mut hdr = vec![
            HeaderCard::new("CTYPE1", "RA---TAN", "").unwrap(),
            HeaderCard::new("CTYPE2", "DEC--TAN", "").unwrap(),
            HeaderCard::new("CDELT1", -s.grid.pixel_arcmin / 60.0, "").unwrap(),
        ];
        hdr.push(HeaderCard::new("CODEVER", "x", "").unwrap());
        let f = ShearFile {
            data: shear(1, 4, 4, NoiseSigma::PerBin(vec![0.1])),
            survey: s,
            counts: None,
            header: hdr,
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("w.fits");
        write_shear_fits(&path, &f).unwrap();
        let mut ff = FitsFile::open(&path).unwrap();
        ff.move_to_name("NOISE").unwrap();
        let c = ff.read_cards().unwrap();
        assert_eq!(
            raw_value(&c, "CTYPE1"),
            Some(&HeaderValue::Str("RA---TAN".into()))
        );
        assert!(raw_value(&c, "CUNIT1").is_none());
        assert_eq!(read_shear_fits(&path).unwrap(), f);
    }

    #[test]
    fn writer_rejects_keywords_it_owns_and_bad_shapes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.fits");
        let mut f = ShearFile {
            data: shear(2, 4, 4, NoiseSigma::PerBin(vec![0.1, 0.1])),
            survey: survey(2, 4, 4),
            counts: None,
            header: vec![HeaderCard::new("PIXARCM", 2.0, "").unwrap()],
        };
        let e = write_shear_fits(&path, &f).unwrap_err();
        assert!(e.to_string().contains("PIXARCM"), "{e}");
        f.header = vec![HeaderCard::new("NAXIS2", 2i64, "").unwrap()];
        assert!(write_shear_fits(&path, &f)
            .unwrap_err()
            .to_string()
            .contains("NAXIS2"));
        f.header = vec![];
        f.survey = survey(3, 4, 4);
        let e = write_shear_fits(&path, &f).unwrap_err();
        assert!(e.to_string().contains("3 bins"), "{e}");
        f.survey = survey(2, 4, 4);
        f.counts = Some(Array3::from_elem((2, 4, 4), -1.0));
        let e = write_shear_fits(&path, &f).unwrap_err();
        assert!(e.to_string().contains("COUNTS value -1"), "{e}");
        assert!(!path.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn writing_into_a_missing_directory_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing").join("s.fits");
        let f = ShearFile {
            data: shear(1, 4, 4, NoiseSigma::PerBin(vec![0.1])),
            survey: survey(1, 4, 4),
            counts: None,
            header: vec![],
        };
        let e = write_shear_fits(&path, &f).unwrap_err();
        assert!(matches!(e, IoError::NoDirectory { .. }));
        assert!(e.to_string().contains("missing"), "{e}");
    }

    #[test]
    fn overwriting_replaces_the_previous_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.fits");
        let mut f = ShearFile {
            data: shear(1, 4, 4, NoiseSigma::PerBin(vec![0.1])),
            survey: survey(1, 4, 4),
            counts: None,
            header: vec![HeaderCard::new("CODEVER", "a", "").unwrap()],
        };
        write_shear_fits(&path, &f).unwrap();
        f.data.gamma1.fill(0.5);
        write_shear_fits(&path, &f).unwrap();
        assert_eq!(read_shear_fits(&path).unwrap(), f);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    /// Writes a shear-like file HDU by HDU, so that tests can break one part at a time.
    fn craft(
        path: &Path,
        primary: &[HeaderCard],
        images: &[(&str, &Array3<f64>)],
        bins: Option<&[RedshiftBin]>,
    ) {
        write_atomically(path, |tmp| {
            let mut ff = FitsFile::create(tmp, path)?;
            ff.write_image::<f64>(None, &[], &[], primary)?;
            for (name, a) in images {
                let shape: Vec<usize> = a.shape().to_vec();
                ff.write_image(Some(name), &shape, a.as_slice().unwrap(), &[])?;
            }
            if let Some(b) = bins {
                write_bins_table(&mut ff, b)?;
            }
            ff.close()
        })
        .unwrap();
    }

    struct Parts {
        primary: Vec<HeaderCard>,
        g1: Array3<f64>,
        g2: Array3<f64>,
        noise: Array3<f64>,
        bins: Vec<RedshiftBin>,
    }

    fn parts() -> Parts {
        let s = survey(2, 5, 4);
        let d = shear(2, 5, 4, NoiseSigma::PerBin(vec![0.2, 0.3]));
        Parts {
            primary: survey_cards(&s).unwrap(),
            noise: Array3::from_shape_fn((2, 4, 5), |(b, _, _)| [0.2, 0.3][b]),
            g1: d.gamma1,
            g2: d.gamma2,
            bins: s.bins,
        }
    }

    fn read_err(p: &Parts, drop_image: Option<&str>, with_bins: bool) -> String {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shear.fits");
        let images: Vec<(&str, &Array3<f64>)> =
            [("GAMMA1", &p.g1), ("GAMMA2", &p.g2), ("NOISE", &p.noise)]
                .into_iter()
                .filter(|(n, _)| Some(*n) != drop_image)
                .collect();
        craft(&path, &p.primary, &images, with_bins.then_some(&p.bins[..]));
        let e = read_shear_fits(&path).unwrap_err().to_string();
        let prefix = format!("{}: ", path.display());
        assert!(
            e.starts_with(&prefix),
            "{e} does not start with the file name"
        );
        e[prefix.len()..].to_string()
    }

    #[test]
    fn crafted_valid_file_reads_back() {
        // The crafting helper itself produces a readable file (so the errors below are caused
        // by the one broken part only).
        let p = parts();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ok.fits");
        craft(
            &path,
            &p.primary,
            &[("GAMMA1", &p.g1), ("GAMMA2", &p.g2), ("NOISE", &p.noise)],
            Some(&p.bins),
        );
        let f = read_shear_fits(&path).unwrap();
        assert_eq!(f.data.noise, NoiseSigma::PerBin(vec![0.2, 0.3]));
    }

    #[test]
    fn missing_extension_is_named() {
        assert_eq!(
            read_err(&parts(), Some("GAMMA2"), true),
            "extension GAMMA2 missing"
        );
        assert_eq!(
            read_err(&parts(), Some("NOISE"), true),
            "extension NOISE missing"
        );
        assert_eq!(read_err(&parts(), None, false), "extension BINS missing");
    }

    #[test]
    fn shape_mismatch_names_both_shapes() {
        let mut p = parts();
        p.g2 = Array3::zeros((2, 4, 4));
        assert_eq!(
            read_err(&p, None, true),
            "GAMMA1 has shape [2, 4, 5] but GAMMA2 has [2, 4, 4]"
        );
        let mut p = parts();
        p.bins.pop();
        assert_eq!(
            read_err(&p, None, true),
            "BINS has 1 rows but GAMMA1 has 2 bins"
        );
    }

    #[test]
    fn non_positive_noise_is_named_with_its_position() {
        let mut p = parts();
        p.noise[[0, 2, 3]] = -1.0;
        assert_eq!(
            read_err(&p, None, true),
            "NOISE value -1 in bin 0 at (x=3, y=2) must be > 0 (inf = masked)"
        );
        let mut p = parts();
        p.noise[[1, 0, 0]] = f64::NAN;
        assert!(read_err(&p, None, true).starts_with("NOISE value NaN in bin 1 at (x=0, y=0)"));
        let mut p = parts();
        p.noise[[0, 0, 1]] = -9.0e150;
        assert_eq!(
            read_err(&p, None, true),
            "NOISE value -9e150 in bin 0 at (x=1, y=0) must be > 0 (inf = masked)"
        );
    }

    #[test]
    fn non_finite_shear_where_noise_is_finite_is_rejected() {
        let mut p = parts();
        p.g1[[1, 2, 1]] = f64::INFINITY;
        let e = read_err(&p, None, true);
        assert!(
            e.starts_with("GAMMA1 value inf in bin 1 at (x=1, y=2)"),
            "{e}"
        );
        // The same value on a masked pixel is fine.
        p.noise[[1, 2, 1]] = f64::INFINITY;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("masked.fits");
        craft(
            &path,
            &p.primary,
            &[("GAMMA1", &p.g1), ("GAMMA2", &p.g2), ("NOISE", &p.noise)],
            Some(&p.bins),
        );
        let f = read_shear_fits(&path).unwrap();
        assert!(matches!(f.data.noise, NoiseSigma::PerPixel(_)));
    }

    #[test]
    fn missing_or_wrong_keywords_are_named() {
        let mut p = parts();
        p.primary.retain(|c| c.key != "SIGMA_E");
        assert_eq!(
            read_err(&p, None, true),
            "primary HDU: keyword SIGMA_E missing"
        );
        let mut p = parts();
        for c in p.primary.iter_mut().filter(|c| c.key == "SHEARCNV") {
            c.value = HeaderValue::Str("g1=+gt*cos2phi".into());
        }
        let e = read_err(&p, None, true);
        assert!(
            e.starts_with("primary HDU: keyword SHEARCNV is 'g1=+gt*cos2phi'"),
            "{e}"
        );
        let mut p = parts();
        for c in p.primary.iter_mut().filter(|c| c.key == "OMEGA_M") {
            c.value = HeaderValue::Float(2.0);
        }
        let e = read_err(&p, None, true);
        assert!(e.contains("cosmology.omega_m"), "{e}");
    }

    #[test]
    fn malformed_bins_are_rejected() {
        let mut p = parts();
        p.bins[1].z.truncate(1);
        p.bins[1].pdf.truncate(1);
        let e = read_err(&p, None, true);
        assert!(
            e.starts_with("BINS: column NZ is 1 in row 2 (bin 1)"),
            "{e}"
        );
        let mut p = parts();
        p.bins[0].n_gal_per_arcmin2 = -3.0;
        let e = read_err(&p, None, true);
        assert!(e.contains("n_gal_per_arcmin2"), "{e}");
    }

    #[test]
    fn truncated_or_foreign_files_give_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.fits");
        let s = survey(2, 6, 5);
        let f = ShearFile {
            data: shear(2, 6, 5, NoiseSigma::PerBin(vec![0.1, 0.2])),
            survey: s,
            counts: None,
            header: vec![],
        };
        write_shear_fits(&path, &f).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        // Cut at every 2880-byte FITS block boundary and in between.
        for cut in (0..bytes.len()).step_by(1440) {
            std::fs::write(&path, &bytes[..cut]).unwrap();
            assert!(read_shear_fits(&path).is_err(), "cut at {cut} read fine");
        }
        std::fs::write(&path, b"SIMPLE  = garbage").unwrap();
        assert!(read_shear_fits(&path).is_err());
        let missing = dir.path().join("absent.fits");
        let e = read_shear_fits(&missing).unwrap_err();
        assert!(matches!(e, IoError::Io { .. }), "{e}");
        assert!(e.to_string().contains("absent.fits"), "{e}");
    }

    #[test]
    fn random_shear_files_round_trip_exactly() {
        // Seeded random loop: shapes, bin counts, table lengths and values vary; every value
        // (including the survey floats) must come back bit-identically.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.fits");
        for _ in 0..12 {
            let mut unit = || (next() >> 11) as f64 / (1u64 << 53) as f64;
            let nb = 1 + (unit() * 5.0) as usize;
            let nx = 2 + (unit() * 6.0) as usize;
            let ny = 2 + (unit() * 6.0) as usize;
            let bins = (0..nb)
                .map(|_| {
                    let n = 2 + (unit() * 9.0) as usize;
                    let mut z = Vec::with_capacity(n);
                    let mut acc = 0.0;
                    for _ in 0..n {
                        acc += 0.01 + unit();
                        z.push(acc);
                    }
                    RedshiftBin {
                        z_phot_lo: unit(),
                        z_phot_hi: 1.0 + unit(),
                        pdf: (0..n).map(|_| unit()).collect(),
                        z,
                        n_gal_per_arcmin2: 0.1 + 50.0 * unit(),
                    }
                })
                .collect();
            let omega_m = 0.1 + 0.8 * unit();
            let survey = Survey::new(
                Grid::new(nx, ny, 0.1 + unit()).unwrap(),
                bins,
                0.1 + unit(),
                Cosmology {
                    omega_m,
                    omega_lambda: 1.0 - omega_m,
                    h: 0.5 + unit(),
                    w: -0.5 - unit(),
                },
            )
            .unwrap();
            let noise = if unit() < 0.5 {
                NoiseSigma::PerBin((0..nb).map(|_| 0.01 + unit()).collect())
            } else {
                NoiseSigma::PerPixel(Array3::from_shape_fn((nb, ny, nx), |_| 0.01 + unit()))
            };
            let g1 = Array3::from_shape_fn((nb, ny, nx), |_| unit() - 0.5);
            let g2 = Array3::from_shape_fn((nb, ny, nx), |_| unit() - 0.5);
            let f = ShearFile {
                survey,
                data: ShearMaps::new(g1, g2, noise).unwrap(),
                counts: None,
                header: vec![HeaderCard::new("CODEVER", "t", "").unwrap()],
            };
            write_shear_fits(&path, &f).unwrap();
            let back = read_shear_fits(&path).unwrap();
            assert_survey_bit_identical(&f.survey, &back.survey);
            assert_eq!(back, f);
        }
    }
}
