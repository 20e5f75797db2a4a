//! Binning a galaxy shape catalogue onto a wlmap grid: per-pixel weighted mean shear, galaxy
//! counts and per-pixel noise σ, optionally in photo-z bins, with the TAN WCS of the grid.
//!
//! # Conventions
//! - **Projection and grid**: gnomonic projection about the tangent point (given, or the
//!   centre of the projected extent of the galaxies about their mean direction); the tangent
//!   point sits at the grid centre, 0-based pixel ((nx − 1)/2, (ny − 1)/2). A galaxy at
//!   continuous pixel coordinates (x, y) ([`crate::TanWcs::standard_to_pixel`]) belongs to pixel
//!   (⌊x + ½⌋, ⌊y + ½⌋), i.e. pixel (i, j) covers [i − ½, i + ½) × [j − ½, j + ½). Without
//!   `nx`/`ny` the grid is the smallest centred one that holds every galaxy.
//! - **Orientation and signs**: by default +x points towards decreasing RA, +y north
//!   (CDELT1 < 0): e1, e2 of a catalogue defined in the standard sky frame (north up, east
//!   left) enter unchanged; `e1_sign`, `e2_sign` multiply them (both are required, and
//!   recorded as `E1SIGN`, `E2SIGN`). A +RA-along-+x grid needs `e2_sign = -1` for such
//!   catalogues (`docs/conventions.md`).
//! - **Calibration**: with per-galaxy multiplicative m and additive c (e_obs = (1 + m) g + c),
//!   the calibrated sign-applied ellipticity is e_c = s ⊙ (e − c) and the pixel shear is the
//!   response-corrected weighted mean
//!   **γ̂ = Σ_i w_i e_c,i / Σ_i w_i (1 + m_i)** (m = c = 0, w = 1 when the columns are absent).
//! - **Noise** (per component): if the e_c,i are independent with per-component variances σ_i²,
//!   Var γ̂ = Σ w_i² σ_i² / (Σ w_i (1 + m_i))². The σ_i² are estimated globally, per
//!   tomographic bin, by the weighted dispersion
//!   **σ_e,eff² = Σ_i w_i² (e_c1,i² + e_c2,i²)/2 / Σ_i w_i²** (the shear's contribution,
//!   |g|² ≲ 10⁻³ against σ_e² ≈ 0.1, is neglected), which makes
//!   **σ_pix = σ_e,eff sqrt(Σ_pix w_i²) / Σ_pix w_i (1 + m_i)** unbiased for Var γ̂ whenever the
//!   (w, σ) of a pixel's galaxies are distributed as in the whole bin. With unit weights this
//!   is σ_e/√N; generally σ_e,eff/√N_eff with N_eff = (Σw)²/Σw². A pixel-by-pixel scatter
//!   estimate was not chosen: with ~20 galaxies per pixel it is itself 30 % noisy, and weights
//!   built from it correlate with the noise. `sigma_e` in the configuration fixes σ_e,eff
//!   instead (e.g. to bin noiseless shear with the noise of the noisy catalogue).
//! - **Masks**: a pixel without galaxies has σ = +∞ and γ = 0.
//! - **Counts** (`COUNTS`): the number of galaxies per pixel.
//! - **Surface density** of bin b: N_b / A with A = θ_pix² × (pixels holding at least one
//!   galaxy of any bin), the unmasked area.
//!
//! Noise realisations for significance maps come from [`BinnedCatalog::rotated_noise`]:
//! every galaxy's e_c rotated by an independent uniform angle and rebinned with the same
//! weights (docs/conventions.md seeds; `docs/methods/glimpse.md` §7.2).

use crate::catalog::{read_catalog_table, CatalogTable};
use crate::catalog_config::{CatalogConfig, NonFinitePolicy, OutsidePolicy};
use crate::header::{parameter_cards, HeaderCard, Provenance};
use crate::photo_z_bins::{equal_count_edges, estimate_nz, z_bin_index};
use crate::shear_file::ShearFile;
use crate::tan_wcs::{TanProjection, TanWcs};
use crate::IoError;
use ndarray::Array3;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use wlmap_core::{Error, Grid, NoiseSigma, RedshiftBin, ShearMaps, Survey};

/// The galaxies of a catalogue that pass the row checks, in catalogue order, with the values
/// of the configured columns (optional ones only where configured).
#[derive(Debug, Clone, PartialEq)]
pub struct Catalog {
    /// The file read.
    pub path: PathBuf,
    /// Rows in the file.
    pub n_rows: usize,
    /// Rows dropped for a non-finite value (`non_finite = "drop"`).
    pub n_non_finite: usize,
    /// Rows dropped for a zero weight.
    pub n_zero_weight: usize,
    /// Positions in degrees (converted from `position_unit`).
    pub ra_deg: Vec<f64>,
    /// Declinations in degrees.
    pub dec_deg: Vec<f64>,
    /// Raw e1 (before sign and calibration).
    pub e1: Vec<f64>,
    /// Raw e2.
    pub e2: Vec<f64>,
    /// Weights (1 without a weight column).
    pub weight: Vec<f64>,
    /// Photo-z, if configured.
    pub z_phot: Option<Vec<f64>>,
    /// Photo-z error, if configured.
    pub z_err: Option<Vec<f64>>,
    /// True z, if configured.
    pub z_true: Option<Vec<f64>>,
    /// Multiplicative calibration, if configured.
    pub m: Option<Vec<f64>>,
    /// Additive calibration c1, if configured.
    pub c1: Option<Vec<f64>>,
    /// Additive calibration c2, if configured.
    pub c2: Option<Vec<f64>>,
}

impl Catalog {
    /// Number of galaxies kept.
    pub fn len(&self) -> usize {
        self.ra_deg.len()
    }

    /// Whether no galaxy was kept.
    pub fn is_empty(&self) -> bool {
        self.ra_deg.is_empty()
    }
}

fn invalid(path: &Path, e: Error) -> IoError {
    IoError::validation(path, e)
}

/// Reads the configured columns of the catalogue `path` (FITS table or CSV,
/// [`read_catalog_table`]) and checks every row: a non-finite value in a used column drops the
/// row (counted) or fails (`non_finite = "reject"`); a zero weight drops it (counted); a
/// negative weight, m ≤ −1 or a negative photo-z error fails, naming the row. Positions are
/// converted to degrees.
pub fn read_catalog(path: &Path, cfg: &CatalogConfig) -> Result<Catalog, IoError> {
    cfg.validate().map_err(|e| invalid(path, e))?;
    let cols = cfg.used_columns();
    let names: Vec<&str> = cols.iter().map(|(_, n)| *n).collect();
    let table = read_catalog_table(path, cfg.hdu.as_deref(), &names)?;
    catalog_from_table(&table, cfg)
}

/// [`read_catalog`] on a table already read (it must hold the configured columns).
pub fn catalog_from_table(table: &CatalogTable, cfg: &CatalogConfig) -> Result<Catalog, IoError> {
    let path = table.path.as_path();
    cfg.validate().map_err(|e| invalid(path, e))?;
    let cols = cfg.used_columns();
    let data: Vec<&[f64]> = cols
        .iter()
        .map(|(_, name)| {
            table.column(name).ok_or_else(|| {
                IoError::column(path, "catalogue", name, "was not read from the table")
            })
        })
        .collect::<Result<_, _>>()?;
    let role = |r: &str| cols.iter().position(|(k, _)| *k == r);
    let (i_w, i_zp, i_ze, i_zt, i_m, i_c1, i_c2) = (
        role("weight"),
        role("z_phot"),
        role("z_err"),
        role("z_true"),
        role("m"),
        role("c1"),
        role("c2"),
    );
    let unit = cfg.position_unit.to_deg();
    let n = table.n_rows;
    let mut out = Catalog {
        path: path.to_path_buf(),
        n_rows: n,
        n_non_finite: 0,
        n_zero_weight: 0,
        ra_deg: Vec::with_capacity(n),
        dec_deg: Vec::with_capacity(n),
        e1: Vec::with_capacity(n),
        e2: Vec::with_capacity(n),
        weight: Vec::with_capacity(n),
        z_phot: i_zp.map(|_| Vec::with_capacity(n)),
        z_err: i_ze.map(|_| Vec::with_capacity(n)),
        z_true: i_zt.map(|_| Vec::with_capacity(n)),
        m: i_m.map(|_| Vec::with_capacity(n)),
        c1: i_c1.map(|_| Vec::with_capacity(n)),
        c2: i_c2.map(|_| Vec::with_capacity(n)),
    };
    let row_error = |r: usize, msg: String| IoError::data(path, format!("row {}: {msg}", r + 1));
    'rows: for r in 0..n {
        for (c, col) in data.iter().enumerate() {
            let v = col[r];
            if !v.is_finite() {
                match cfg.non_finite {
                    NonFinitePolicy::Drop => {
                        out.n_non_finite += 1;
                        continue 'rows;
                    }
                    NonFinitePolicy::Reject => {
                        return Err(row_error(
                            r,
                            format!(
                                "column {} = {v} is not finite (non_finite = \"reject\"; \"drop\" skips such rows)",
                                cols[c].1
                            ),
                        ))
                    }
                }
            }
        }
        let w = i_w.map_or(1.0, |i| data[i][r]);
        if w < 0.0 {
            return Err(row_error(
                r,
                format!("weight {w} is negative; weights must be >= 0"),
            ));
        }
        if w == 0.0 {
            out.n_zero_weight += 1;
            continue;
        }
        if let Some(i) = i_m {
            if data[i][r] <= -1.0 {
                return Err(row_error(
                    r,
                    format!("m = {} must be > -1 (response 1 + m > 0)", data[i][r]),
                ));
            }
        }
        if let Some(i) = i_ze {
            if data[i][r] < 0.0 {
                return Err(row_error(
                    r,
                    format!("photo-z error {} is negative", data[i][r]),
                ));
            }
        }
        out.ra_deg.push(data[0][r] * unit);
        out.dec_deg.push(data[1][r] * unit);
        out.e1.push(data[2][r]);
        out.e2.push(data[3][r]);
        out.weight.push(w);
        for (dst, idx) in [
            (&mut out.z_phot, i_zp),
            (&mut out.z_err, i_ze),
            (&mut out.z_true, i_zt),
            (&mut out.m, i_m),
            (&mut out.c1, i_c1),
            (&mut out.c2, i_c2),
        ] {
            if let (Some(v), Some(i)) = (dst.as_mut(), idx) {
                v.push(data[i][r]);
            }
        }
    }
    Ok(out)
}

/// Counts and estimates of one binning, for the user (the CLI prints them) and the header.
#[derive(Debug, Clone, PartialEq)]
pub struct BinningReport {
    /// Rows in the file.
    pub n_rows: usize,
    /// Galaxies binned (all bins).
    pub n_used: usize,
    /// Rows dropped for non-finite values.
    pub n_non_finite: usize,
    /// Rows dropped for zero weight.
    pub n_zero_weight: usize,
    /// Galaxies outside the field (dropped).
    pub n_outside_field: usize,
    /// Galaxies outside the photo-z edges (dropped).
    pub n_outside_z: usize,
    /// Galaxies per bin.
    pub per_bin: Vec<usize>,
    /// σ_e,eff per bin (per component).
    pub sigma_e_per_bin: Vec<f64>,
    /// Photo-z edges of the bins (tomographic binning only).
    pub z_edges: Option<Vec<f64>>,
    /// Masked pixels (no galaxy of that bin) per bin.
    pub masked_pixels: Vec<usize>,
    /// Pixels of the grid.
    pub n_pixels: usize,
    /// Messages worth showing (e.g. an orientation/sign combination that is unusual).
    pub warnings: Vec<String>,
}

impl BinningReport {
    /// A multi-line human summary.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} rows read, {} galaxies binned ({} dropped: {} non-finite, {} zero weight, {} outside the field, {} outside the photo-z edges)\n",
            self.n_rows,
            self.n_used,
            self.n_rows - self.n_used,
            self.n_non_finite,
            self.n_zero_weight,
            self.n_outside_field,
            self.n_outside_z
        );
        for (b, n) in self.per_bin.iter().enumerate() {
            let edges = self
                .z_edges
                .as_ref()
                .map(|e| format!(" z_phot [{:.4}, {:.4}]", e[b], e[b + 1]))
                .unwrap_or_default();
            s.push_str(&format!(
                "bin {b}:{edges} {n} galaxies, sigma_e,eff = {:.4}, {} of {} pixels masked\n",
                self.sigma_e_per_bin[b], self.masked_pixels[b], self.n_pixels
            ));
        }
        s
    }
}

/// Per used galaxy: its flat `[bin][y][x]` index, weight and calibrated ellipticity; kept for
/// rebinning noise realisations.
#[derive(Debug, Clone, PartialEq)]
struct GalaxyPixels {
    index: Vec<u32>,
    w: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
    /// Σ w (1 + m) per `[bin][y][x]` value.
    response: Vec<f64>,
}

/// A binned catalogue: the shear file to write (survey, data, counts, header with the TAN WCS
/// and conventions), the WCS, and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct BinnedCatalog {
    /// What [`crate::write_shear_fits`] writes.
    pub shear: ShearFile,
    /// The grid's TAN WCS.
    pub wcs: TanWcs,
    /// Counts and estimates.
    pub report: BinningReport,
    galaxies: GalaxyPixels,
}

/// The tangent point: the centre of the projected extent about the galaxies' mean direction.
fn computed_centre(cat: &Catalog) -> Result<(f64, f64), Error> {
    let (mut sx, mut sy, mut sz) = (0.0, 0.0, 0.0);
    for (&ra, &dec) in cat.ra_deg.iter().zip(&cat.dec_deg) {
        let (sa, ca) = ra.to_radians().sin_cos();
        let (sd, cd) = dec.to_radians().sin_cos();
        sx += cd * ca;
        sy += cd * sa;
        sz += sd;
    }
    let ra0 = sy.atan2(sx).to_degrees();
    let dec0 = sz.atan2(sx.hypot(sy)).to_degrees();
    let p = TanProjection::new(ra0, dec0)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (&ra, &dec) in cat.ra_deg.iter().zip(&cat.dec_deg) {
        let (xi, eta) = p.project(ra, dec).ok_or_else(|| {
            Error::InvalidData(format!(
                "galaxy at (RA, Dec) = ({ra}, {dec}) is 90 degrees or more from the mean direction: the catalogue is too wide for one gnomonic grid"
            ))
        })?;
        for (k, v) in [xi, eta].into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    Ok(p.deproject(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])))
}

/// Bins a catalogue (module documentation for every convention).
///
/// Errors (nothing is produced): invalid configuration (naming the key), a catalogue that is
/// empty after the cuts (with the counts of each cut), a galaxy outside the field with
/// `outside = "reject"`, tied photo-z that prevent equal-count bins, no redshift information
/// (neither a z column nor `source_z`/`source_smail`), σ_e,eff = 0 (noiseless ellipticities:
/// give `sigma_e`).
pub fn bin_catalog(cat: &Catalog, cfg: &CatalogConfig) -> Result<BinnedCatalog, IoError> {
    let path = cat.path.as_path();
    let err = |e: Error| invalid(path, e);
    cfg.validate().map_err(err)?;
    let (s1, s2) = cfg.signs().map_err(err)?;
    let mut warnings = Vec::new();
    if cfg.orientation == crate::Orientation::RaIncreasing && s2 > 0.0 {
        warnings.push(
            "orientation = ra_increasing with e2_sign = +1: correct only if the catalogue's e2 is defined with RA increasing to the right (standard-frame catalogues need e2_sign = -1)".to_string(),
        );
    }
    if cat.is_empty() {
        return Err(IoError::data(
            path,
            format!(
                "no galaxy left after the row checks ({} rows: {} non-finite, {} zero weight)",
                cat.n_rows, cat.n_non_finite, cat.n_zero_weight
            ),
        ));
    }
    let (ra0, dec0) = match (cfg.centre_ra_deg, cfg.centre_dec_deg) {
        (Some(a), Some(d)) => (a, d),
        _ => computed_centre(cat).map_err(err)?,
    };
    let projection = TanProjection::new(ra0, dec0).map_err(err)?;
    let theta_deg = cfg.pixel_arcmin / 60.0;

    // Standard coordinates in pixel units along the grid axes (x flipped for RaDecreasing).
    let xs = cfg.orientation.x_sign();
    let n = cat.len();
    let mut u = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    let mut projectable = Vec::with_capacity(n);
    let (mut max_u, mut max_v) = (0.0f64, 0.0f64);
    for (&ra, &dec) in cat.ra_deg.iter().zip(&cat.dec_deg) {
        match projection.project(ra, dec) {
            Some((xi, eta)) => {
                let (a, b) = (
                    xi.to_degrees() / (xs * theta_deg),
                    eta.to_degrees() / theta_deg,
                );
                max_u = max_u.max(a.abs());
                max_v = max_v.max(b.abs());
                u.push(a);
                v.push(b);
                projectable.push(true);
            }
            None => {
                u.push(0.0);
                v.push(0.0);
                projectable.push(false);
            }
        }
    }
    // Smallest centred grid holding |u| ≤ max_u: (nx − 1)/2 + max_u < nx − ½ ⇔ nx > 2 max_u.
    let nx = cfg
        .nx
        .unwrap_or_else(|| ((2.0 * max_u).floor() as usize + 1).max(2));
    let ny = cfg
        .ny
        .unwrap_or_else(|| ((2.0 * max_v).floor() as usize + 1).max(2));
    let grid = Grid::new(nx, ny, cfg.pixel_arcmin).map_err(err)?;
    let wcs = TanWcs::for_grid(projection, &grid, cfg.orientation);
    let (cx, cy) = (wcs.crpix[0] - 1.0, wcs.crpix[1] - 1.0);

    // Pixel of each galaxy (None: outside the field).
    let mut pixel: Vec<Option<usize>> = Vec::with_capacity(n);
    let mut n_outside_field = 0;
    for g in 0..n {
        let i = (cx + u[g] + 0.5).floor();
        let j = (cy + v[g] + 0.5).floor();
        let inside = projectable[g] && i >= 0.0 && j >= 0.0 && i < nx as f64 && j < ny as f64;
        if inside {
            pixel.push(Some(j as usize * nx + i as usize));
        } else {
            if cfg.outside == OutsidePolicy::Reject {
                return Err(IoError::data(
                    path,
                    format!(
                        "galaxy {} at (RA, Dec) = ({}, {}) deg is outside the {nx} x {ny} field of {} arcmin pixels about ({ra0}, {dec0}) (outside = \"reject\"; \"drop\" skips such galaxies)",
                        g + 1,
                        cat.ra_deg[g],
                        cat.dec_deg[g],
                        cfg.pixel_arcmin
                    ),
                ));
            }
            n_outside_field += 1;
            pixel.push(None);
        }
    }
    let in_field: Vec<usize> = (0..n).filter(|&g| pixel[g].is_some()).collect();
    if in_field.is_empty() {
        return Err(IoError::data(
            path,
            format!(
                "no galaxy inside the {nx} x {ny} field ({} galaxies, all outside)",
                n
            ),
        ));
    }

    // Tomographic bin of each in-field galaxy.
    let (edges, bin_of): (Option<Vec<f64>>, Vec<Option<usize>>) = if cfg.is_tomographic() {
        let zp = cat.z_phot.as_ref().ok_or_else(|| {
            err(Error::param(
                "z_phot_column",
                "none",
                "tomographic binning needs a photo-z column",
            ))
        })?;
        let edges = match (&cfg.z_edges, cfg.n_z_bins) {
            (Some(e), _) => e.clone(),
            (None, Some(k)) => {
                let z: Vec<f64> = in_field.iter().map(|&g| zp[g]).collect();
                equal_count_edges(&z, k).map_err(err)?
            }
            (None, None) => unreachable!("is_tomographic"),
        };
        let bins = (0..n)
            .map(|g| pixel[g].and_then(|_| z_bin_index(&edges, zp[g])))
            .collect();
        (Some(edges), bins)
    } else {
        (None, (0..n).map(|g| pixel[g].map(|_| 0)).collect())
    };
    let n_bins = edges.as_ref().map_or(1, |e| e.len() - 1);
    let n_outside_z = in_field.iter().filter(|&&g| bin_of[g].is_none()).count();
    let used: Vec<usize> = in_field
        .iter()
        .copied()
        .filter(|&g| bin_of[g].is_some())
        .collect();
    if used.is_empty() {
        return Err(IoError::data(
            path,
            format!(
                "no galaxy left after the cuts ({} rows: {} non-finite, {} zero weight, {} outside the field, {} outside the photo-z edges)",
                cat.n_rows, cat.n_non_finite, cat.n_zero_weight, n_outside_field, n_outside_z
            ),
        ));
    }

    // Accumulate.
    let npix = nx * ny;
    let len = n_bins * npix;
    let mut count = vec![0.0f64; len];
    let mut sw2 = vec![0.0f64; len];
    let mut swr = vec![0.0f64; len];
    let mut swe1 = vec![0.0f64; len];
    let mut swe2 = vec![0.0f64; len];
    let mut disp_num = vec![0.0f64; n_bins];
    let mut disp_den = vec![0.0f64; n_bins];
    let mut per_bin = vec![0usize; n_bins];
    let mut gal = GalaxyPixels {
        index: Vec::with_capacity(used.len()),
        w: Vec::with_capacity(used.len()),
        e1: Vec::with_capacity(used.len()),
        e2: Vec::with_capacity(used.len()),
        response: Vec::new(),
    };
    for &g in &used {
        let b = bin_of[g].expect("used galaxies have a bin");
        let k = b * npix + pixel[g].expect("used galaxies are in the field");
        let w = cat.weight[g];
        let r = 1.0 + cat.m.as_ref().map_or(0.0, |m| m[g]);
        let e1 = s1 * (cat.e1[g] - cat.c1.as_ref().map_or(0.0, |c| c[g]));
        let e2 = s2 * (cat.e2[g] - cat.c2.as_ref().map_or(0.0, |c| c[g]));
        count[k] += 1.0;
        sw2[k] += w * w;
        swr[k] += w * r;
        swe1[k] += w * e1;
        swe2[k] += w * e2;
        disp_num[b] += w * w * 0.5 * (e1 * e1 + e2 * e2);
        disp_den[b] += w * w;
        per_bin[b] += 1;
        gal.index.push(k as u32);
        gal.w.push(w);
        gal.e1.push(e1);
        gal.e2.push(e2);
    }
    let sigma_e_per_bin: Vec<f64> = match cfg.sigma_e {
        Some(s) => vec![s; n_bins],
        None => (0..n_bins)
            .map(|b| {
                if disp_den[b] > 0.0 {
                    (disp_num[b] / disp_den[b]).sqrt()
                } else {
                    f64::NAN
                }
            })
            .collect(),
    };
    if let Some((b, s)) = sigma_e_per_bin
        .iter()
        .enumerate()
        .find(|(b, s)| per_bin[*b] > 0 && (s.is_nan() || **s <= 0.0))
    {
        return Err(IoError::data(
            path,
            format!(
                "bin {b}: sigma_e,eff estimate is {s} (noiseless ellipticities?); give sigma_e in the configuration"
            ),
        ));
    }
    if let Some(b) = per_bin.iter().position(|&c| c == 0) {
        return Err(IoError::data(
            path,
            format!("photo-z bin {b} holds no galaxy inside the field; change z_edges or n_z_bins"),
        ));
    }
    let total_disp = disp_num.iter().sum::<f64>() / disp_den.iter().sum::<f64>();
    let sigma_e = cfg.sigma_e.unwrap_or_else(|| total_disp.sqrt());

    let mut gamma1 = Array3::<f64>::zeros((n_bins, ny, nx));
    let mut gamma2 = Array3::<f64>::zeros((n_bins, ny, nx));
    let mut noise = Array3::<f64>::from_elem((n_bins, ny, nx), f64::INFINITY);
    let counts = Array3::from_shape_vec((n_bins, ny, nx), count.clone())
        .map_err(|e| IoError::shape(path, e.to_string()))?;
    {
        let g1 = gamma1.as_slice_mut().expect("standard layout");
        let g2 = gamma2.as_slice_mut().expect("standard layout");
        let sg = noise.as_slice_mut().expect("standard layout");
        for k in 0..len {
            if count[k] > 0.0 {
                g1[k] = swe1[k] / swr[k];
                g2[k] = swe2[k] / swr[k];
                sg[k] = sigma_e_per_bin[k / npix] * sw2[k].sqrt() / swr[k];
            }
        }
    }
    gal.response = swr;
    let masked_pixels: Vec<usize> = (0..n_bins)
        .map(|b| {
            count[b * npix..(b + 1) * npix]
                .iter()
                .filter(|&&c| c == 0.0)
                .count()
        })
        .collect();
    let footprint = (0..npix)
        .filter(|&p| (0..n_bins).any(|b| count[b * npix + p] > 0.0))
        .count();
    let area = footprint as f64 * grid.pixel_area_arcmin2();

    // n(z) per bin.
    let mut bins = Vec::with_capacity(n_bins);
    for b in 0..n_bins {
        let members: Vec<usize> = used
            .iter()
            .copied()
            .filter(|&g| bin_of[g] == Some(b))
            .collect();
        let density = members.len() as f64 / area;
        let resp = |g: usize| cat.weight[g] * (1.0 + cat.m.as_ref().map_or(0.0, |m| m[g]));
        let w: Vec<f64> = members.iter().map(|&g| resp(g)).collect();
        let pick = |col: &Vec<f64>| members.iter().map(|&g| col[g]).collect::<Vec<f64>>();
        let table = if let Some(zt) = &cat.z_true {
            Some(estimate_nz(&pick(zt), None, &w, cfg.nz_dz).map_err(err)?)
        } else if let Some(zp) = &cat.z_phot {
            let sig = cat.z_err.as_ref().map(pick);
            Some(estimate_nz(&pick(zp), sig.as_deref(), &w, cfg.nz_dz).map_err(err)?)
        } else {
            None
        };
        let (lo, hi) = edges
            .as_ref()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |e| (e[b], e[b + 1]));
        let bin = match (table, cfg.source_z, &cfg.source_smail) {
            (Some((z, pdf)), _, _) => RedshiftBin {
                z_phot_lo: lo,
                z_phot_hi: hi,
                z,
                pdf,
                n_gal_per_arcmin2: density,
            },
            (None, Some(zs), _) => RedshiftBin::single_plane(zs, density),
            (None, None, Some(smail)) => {
                let k = (smail.z_max / cfg.nz_dz).ceil() as usize;
                let z: Vec<f64> = (0..=k)
                    .map(|j| (j as f64 * cfg.nz_dz).min(smail.z_max))
                    .collect();
                let mut z = z;
                z.dedup();
                let pdf = z.iter().map(|&v| smail.pdf(v)).collect();
                RedshiftBin {
                    z_phot_lo: lo,
                    z_phot_hi: hi,
                    z,
                    pdf,
                    n_gal_per_arcmin2: density,
                }
            }
            (None, None, None) => {
                return Err(err(Error::param(
                    "source_z",
                    "none",
                    "the catalogue has no redshift column (z_phot_column, z_true_column): give source_z or source_smail",
                )))
            }
        };
        bins.push(bin);
    }
    let survey = Survey::new(grid, bins, sigma_e, cfg.cosmology).map_err(err)?;
    let data = ShearMaps::new(gamma1, gamma2, NoiseSigma::PerPixel(noise)).map_err(err)?;

    let report = BinningReport {
        n_rows: cat.n_rows,
        n_used: used.len(),
        n_non_finite: cat.n_non_finite,
        n_zero_weight: cat.n_zero_weight,
        n_outside_field,
        n_outside_z,
        per_bin,
        sigma_e_per_bin,
        z_edges: edges,
        masked_pixels,
        n_pixels: npix,
        warnings,
    };
    let header = header_cards(cat, cfg, &wcs, &report)?;
    Ok(BinnedCatalog {
        shear: ShearFile {
            survey,
            data,
            counts: Some(counts),
            header,
        },
        wcs,
        report,
        galaxies: gal,
    })
}

/// The primary-header cards of a binned catalogue: TAN WCS, signs, orientation, counts,
/// noise estimator and the configuration (`HIERARCH CATCFG <KEY>`).
fn header_cards(
    cat: &Catalog,
    cfg: &CatalogConfig,
    wcs: &TanWcs,
    r: &BinningReport,
) -> Result<Vec<HeaderCard>, IoError> {
    let mut h = wcs.cards()?;
    h.extend(
        Provenance {
            e1_sign: cfg.e1_sign,
            e2_sign: cfg.e2_sign,
            ..Provenance::default()
        }
        .cards()?,
    );
    let name: String = cat
        .path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
        .chars()
        .filter(|c| c.is_ascii_graphic() || *c == ' ')
        .take(60)
        .collect();
    h.push(HeaderCard::new(
        "ORIENT",
        cfg.orientation.keyword(),
        "grid +x direction on the sky",
    )?);
    h.push(HeaderCard::new(
        "CATALOG",
        name.as_str(),
        "input catalogue",
    )?);
    h.push(HeaderCard::new(
        "NGALROW",
        r.n_rows as i64,
        "rows in the catalogue",
    )?);
    h.push(HeaderCard::new(
        "NGALUSED",
        r.n_used as i64,
        "galaxies binned",
    )?);
    h.push(HeaderCard::new(
        "NDROPNF",
        r.n_non_finite as i64,
        "rows dropped: non-finite",
    )?);
    h.push(HeaderCard::new(
        "NDROPW0",
        r.n_zero_weight as i64,
        "rows dropped: zero weight",
    )?);
    h.push(HeaderCard::new(
        "NDROPOUT",
        r.n_outside_field as i64,
        "dropped: outside the field",
    )?);
    h.push(HeaderCard::new(
        "NDROPZ",
        r.n_outside_z as i64,
        "dropped: outside z edges",
    )?);
    h.push(HeaderCard::new(
        "GAMMAEST",
        "sum w s(e-c) / sum w(1+m)",
        "pixel shear estimator",
    )?);
    h.push(HeaderCard::new(
        "NOISEEST",
        "sigma_e_eff sqrt(sum w2)/sum w(1+m)",
        "pixel noise sigma per component",
    )?);
    for (b, s) in r.sigma_e_per_bin.iter().enumerate() {
        h.push(HeaderCard::new(
            &format!("SIGEFF{b}"),
            *s,
            "sigma_e,eff of this bin (per component)",
        )?);
    }
    h.extend(parameter_cards("CATCFG", &cfg.to_pairs())?);
    Ok(h)
}

impl BinnedCatalog {
    /// The binned shear (`self.shear.data`).
    pub fn data(&self) -> &ShearMaps {
        &self.shear.data
    }

    /// A noise realisation of the same galaxies: every calibrated ellipticity e_c rotated by
    /// an independent angle ψ uniform in [0, 2π) (e → e·e^{iψ}, which keeps |e| and destroys
    /// the shear), binned with the same weights and responses. The noise σ is that of the
    /// data. Draws: `Pcg64::seed_from_u64(seed)`, one uniform per galaxy in catalogue order
    /// (derive `seed` from (master, field, realisation, purpose) as in `docs/conventions.md`).
    pub fn rotated_noise(&self, seed: u64) -> ShearMaps {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let g = &self.galaxies;
        let mut s1 = vec![0.0; g.response.len()];
        let mut s2 = vec![0.0; g.response.len()];
        for (((&k, &w), &e1), &e2) in g.index.iter().zip(&g.w).zip(&g.e1).zip(&g.e2) {
            let psi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let (s, c) = psi.sin_cos();
            s1[k as usize] += w * (e1 * c - e2 * s);
            s2[k as usize] += w * (e1 * s + e2 * c);
        }
        let shape = self.shear.data.gamma1.dim();
        let mut g1 = Array3::<f64>::zeros(shape);
        let mut g2 = Array3::<f64>::zeros(shape);
        for (k, ((a, b), &r)) in g1
            .iter_mut()
            .zip(g2.iter_mut())
            .zip(&g.response)
            .enumerate()
        {
            if r > 0.0 {
                *a = s1[k] / r;
                *b = s2[k] / r;
            }
        }
        ShearMaps {
            gamma1: g1,
            gamma2: g2,
            noise: self.shear.data.noise.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::write_catalog_fits;
    use crate::Orientation;

    fn cfg() -> CatalogConfig {
        CatalogConfig {
            e1_sign: Some(1),
            e2_sign: Some(1),
            source_z: Some(1.0),
            ..CatalogConfig::default()
        }
    }

    /// One galaxy at every pixel centre of a `nx × ny` grid of 0.5′ pixels about
    /// (150.1°, 2.2°), with shear (g1, g2)(x, y).
    fn centred_catalogue(nx: usize, ny: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let grid = Grid::new(nx, ny, 0.5).unwrap();
        let wcs = TanWcs::for_grid(
            TanProjection::new(150.1, 2.2).unwrap(),
            &grid,
            Orientation::RaDecreasing,
        );
        let (mut ra, mut dec, mut e1, mut e2) = (vec![], vec![], vec![], vec![]);
        for y in 0..ny {
            for x in 0..nx {
                let (a, d) = wcs.pixel_to_world(x as f64, y as f64);
                ra.push(a);
                dec.push(d);
                e1.push(0.01 * (x as f64 - 3.3) * (y as f64 + 0.5));
                e2.push(-0.02 * (x as f64 * 0.7 - y as f64).sin());
            }
        }
        (ra, dec, e1, e2)
    }

    fn fixed_grid(nx: usize, ny: usize) -> CatalogConfig {
        CatalogConfig {
            pixel_arcmin: 0.5,
            centre_ra_deg: Some(150.1),
            centre_dec_deg: Some(2.2),
            nx: Some(nx),
            ny: Some(ny),
            ..cfg()
        }
    }

    #[test]
    fn one_galaxy_per_pixel_centre_bins_back_to_the_same_shear_grid() {
        let (nx, ny) = (12, 9);
        let (ra, dec, e1, e2) = centred_catalogue(nx, ny);
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sim.fits");
        write_catalog_fits(&p, &[("RA", &ra), ("DEC", &dec), ("E1", &e1), ("E2", &e2)]).unwrap();
        let c = fixed_grid(nx, ny);
        let b = bin_catalog(&read_catalog(&p, &c).unwrap(), &c).unwrap();
        // One unit-weight galaxy per pixel: γ = (1·e)/1 exactly, count 1, σ = σ_e,eff.
        for y in 0..ny {
            for x in 0..nx {
                let k = y * nx + x;
                assert_eq!(b.data().gamma1[[0, y, x]], e1[k]);
                assert_eq!(b.data().gamma2[[0, y, x]], e2[k]);
                assert_eq!(b.shear.counts.as_ref().unwrap()[[0, y, x]], 1.0);
                assert_eq!(b.data().sigma(0, y, x), b.report.sigma_e_per_bin[0]);
            }
        }
        assert_eq!(b.report.n_used, nx * ny);
        assert_eq!(b.report.masked_pixels, vec![0]);
        // +RA along +x with e2 → −e2 is the mirror image with γ2 negated (docs/conventions.md).
        let mirror = CatalogConfig {
            orientation: Orientation::RaIncreasing,
            e2_sign: Some(-1),
            ..fixed_grid(nx, ny)
        };
        let m = bin_catalog(&read_catalog(&p, &mirror).unwrap(), &mirror).unwrap();
        for y in 0..ny {
            for x in 0..nx {
                assert_eq!(m.data().gamma1[[0, y, nx - 1 - x]], e1[y * nx + x]);
                assert_eq!(m.data().gamma2[[0, y, nx - 1 - x]], -e2[y * nx + x]);
            }
        }
        assert!(m.wcs.cdelt_deg[0] > 0.0 && b.wcs.cdelt_deg[0] < 0.0);
    }

    #[test]
    fn computed_field_holds_every_galaxy_and_centres_it() {
        let (ra, dec, e1, e2) = centred_catalogue(12, 9);
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sim.csv");
        let mut text = String::from("ra,dec,e1,e2\n");
        for i in 0..ra.len() {
            text.push_str(&format!(
                "{:?},{:?},{:?},{:?}\n",
                ra[i], dec[i], e1[i], e2[i]
            ));
        }
        std::fs::write(&p, text).unwrap();
        let c = CatalogConfig {
            pixel_arcmin: 0.5,
            ..cfg()
        };
        let b = bin_catalog(&read_catalog(&p, &c).unwrap(), &c).unwrap();
        // The galaxies span 11 × 8 pixel spacings: the smallest centred grid is 12 × 9, and
        // the computed tangent point is the grid centre, so the pixels are the same.
        assert_eq!((b.shear.survey.grid.nx, b.shear.survey.grid.ny), (12, 9));
        assert_eq!(b.report.n_outside_field, 0);
        assert_eq!(b.report.masked_pixels, vec![0]);
        let (ra0, dec0) = b.wcs.projection.centre_deg();
        // CSV text round-trips the positions exactly ({:?}); the centre is their extent's
        // midpoint, equal to 150.1, 2.2 up to trigonometric rounding (1e-12 deg).
        assert!((ra0 - 150.1).abs() < 1e-10 && (dec0 - 2.2).abs() < 1e-10);
    }

    #[test]
    fn weights_calibration_and_counts_match_a_hand_computation() {
        // Three galaxies in pixel (0, 0), one in pixel (2, 1), nothing elsewhere, on a 3 × 2
        // grid of 1′ pixels about (10°, 0°) with +RA along +x (flat enough at the equator
        // that pixel centres are at RA = 10 + (x − 1)/60, Dec = (y − 0.5)/60).
        let at = |x: f64, y: f64| (10.0 + (x - 1.0) / 60.0, (y - 0.5) / 60.0);
        let pos = [at(0.1, -0.2), at(-0.3, 0.3), at(0.2, 0.1), at(2.0, 1.0)];
        let e1 = [0.2, -0.1, 0.3, 0.05];
        let e2 = [0.1, 0.25, -0.2, -0.4];
        let w = [1.0, 2.0, 0.5, 3.0];
        let m = [0.1, -0.05, 0.0, 0.2];
        let c1 = [0.01, 0.0, -0.01, 0.0];
        let c2 = [0.0, 0.02, 0.0, 0.01];
        let ra: Vec<f64> = pos.iter().map(|p| p.0).collect();
        let dec: Vec<f64> = pos.iter().map(|p| p.1).collect();
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("hand.fits");
        write_catalog_fits(
            &p,
            &[
                ("ra", &ra),
                ("dec", &dec),
                ("e1", &e1),
                ("e2", &e2),
                ("w", &w),
                ("m", &m),
                ("c1", &c1),
                ("c2", &c2),
            ],
        )
        .unwrap();
        let c = CatalogConfig {
            weight_column: Some("w".into()),
            m_column: Some("m".into()),
            c1_column: Some("c1".into()),
            c2_column: Some("c2".into()),
            e2_sign: Some(-1),
            orientation: Orientation::RaIncreasing,
            centre_ra_deg: Some(10.0),
            centre_dec_deg: Some(0.0),
            nx: Some(3),
            ny: Some(2),
            ..cfg()
        };
        let b = bin_catalog(&read_catalog(&p, &c).unwrap(), &c).unwrap();
        let ec1: Vec<f64> = (0..4).map(|i| e1[i] - c1[i]).collect();
        let ec2: Vec<f64> = (0..4).map(|i| -(e2[i] - c2[i])).collect();
        let num: f64 = (0..4)
            .map(|i| w[i] * w[i] * 0.5 * (ec1[i].powi(2) + ec2[i].powi(2)))
            .sum();
        let den: f64 = w.iter().map(|v| v * v).sum();
        let sig_e = (num / den).sqrt();
        let resp0: f64 = (0..3).map(|i| w[i] * (1.0 + m[i])).sum();
        let g1: f64 = (0..3).map(|i| w[i] * ec1[i]).sum::<f64>() / resp0;
        let g2: f64 = (0..3).map(|i| w[i] * ec2[i]).sum::<f64>() / resp0;
        let s0 = sig_e * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt() / resp0;
        let s1 = sig_e * w[3] / (w[3] * (1.0 + m[3]));
        // Same sums in a possibly different order: a few ulps (1e-15 relative).
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-300);
        let data = b.data();
        assert!(close(data.gamma1[[0, 0, 0]], g1) && close(data.gamma2[[0, 0, 0]], g2));
        assert!(close(data.sigma(0, 0, 0), s0) && close(data.sigma(0, 1, 2), s1));
        assert!(close(
            data.gamma1[[0, 1, 2]],
            w[3] * ec1[3] / (w[3] * (1.0 + m[3]))
        ));
        assert!(close(b.report.sigma_e_per_bin[0], sig_e));
        let counts = b.shear.counts.as_ref().unwrap();
        assert_eq!(counts[[0, 0, 0]], 3.0);
        assert_eq!(counts[[0, 1, 2]], 1.0);
        assert_eq!(counts.sum(), 4.0);
        for (y, x) in [(0, 1), (0, 2), (1, 0), (1, 1)] {
            assert_eq!(data.sigma(0, y, x), f64::INFINITY);
        }
        assert_eq!(b.report.masked_pixels, vec![4]);
        // Density: 4 galaxies over the 2 unmasked 1′ pixels.
        assert_eq!(b.shear.survey.bins[0].n_gal_per_arcmin2, 2.0);
        let e1s = crate::find_card(&b.shear.header, "E1SIGN").unwrap();
        let e2s = crate::find_card(&b.shear.header, "E2SIGN").unwrap();
        assert_eq!(
            (e1s.value.as_i64(), e2s.value.as_i64()),
            (Some(1), Some(-1))
        );
    }

    #[test]
    fn bad_rows_are_dropped_with_counts_or_rejected() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("bad.fits");
        let ra = [10.0, 10.01, f64::NAN, 10.02, 10.0];
        let dec = [0.0, 0.01, 0.0, 0.02, 0.0];
        let e1 = [0.1, f64::INFINITY, 0.0, 0.1, 0.2];
        let e2 = [0.0; 5];
        let w = [1.0, 1.0, 1.0, 1.0, 0.0];
        write_catalog_fits(
            &p,
            &[
                ("ra", &ra),
                ("dec", &dec),
                ("e1", &e1),
                ("e2", &e2),
                ("w", &w),
            ],
        )
        .unwrap();
        let c = CatalogConfig {
            weight_column: Some("w".into()),
            ..cfg()
        };
        let cat = read_catalog(&p, &c).unwrap();
        assert_eq!((cat.n_non_finite, cat.n_zero_weight, cat.len()), (2, 1, 2));
        let rej = CatalogConfig {
            non_finite: NonFinitePolicy::Reject,
            ..c.clone()
        };
        let m = read_catalog(&p, &rej).unwrap_err().to_string();
        assert!(m.contains("row 2") && m.contains("e1"), "{m}");
        // Outside a fixed field: dropped and counted, or rejected.
        let small = CatalogConfig {
            centre_ra_deg: Some(10.0),
            centre_dec_deg: Some(0.0),
            nx: Some(2),
            ny: Some(2),
            ..c.clone()
        };
        let b = bin_catalog(&cat, &small).unwrap();
        assert_eq!((b.report.n_outside_field, b.report.n_used), (1, 1));
        let strict = CatalogConfig {
            outside: OutsidePolicy::Reject,
            ..small.clone()
        };
        let m = bin_catalog(&cat, &strict).unwrap_err().to_string();
        assert!(m.contains("outside") && m.contains("galaxy 2"), "{m}");
        // Nothing in the field: an error with the counts.
        let far = CatalogConfig {
            centre_ra_deg: Some(50.0),
            ..small
        };
        let m = bin_catalog(&cat, &far).unwrap_err().to_string();
        assert!(m.contains("no galaxy inside"), "{m}");
        // No redshift information at all.
        let noz = CatalogConfig {
            source_z: None,
            ..c.clone()
        };
        let m = bin_catalog(&cat, &noz).unwrap_err().to_string();
        assert!(m.contains("source_z"), "{m}");
        // Negative weights and m ≤ −1 are errors naming the row.
        let p2 = d.path().join("neg.csv");
        std::fs::write(&p2, "ra,dec,e1,e2,w\n10,0,0.1,0,1\n10,0,0.1,0,-2\n").unwrap();
        let m = read_catalog(&p2, &c).unwrap_err().to_string();
        assert!(m.contains("row 2") && m.contains("negative"), "{m}");
    }

    #[test]
    fn tomographic_bins_have_equal_counts_and_their_own_nz() {
        let n = 400;
        let ra: Vec<f64> = (0..n).map(|i| 10.0 + (i % 20) as f64 / 60.0).collect();
        let dec: Vec<f64> = (0..n).map(|i| (i / 20) as f64 / 60.0).collect();
        let zt: Vec<f64> = (0..n)
            .map(|i| 0.2 + 1.6 * ((i * 37) % n) as f64 / n as f64)
            .collect();
        let zp: Vec<f64> = zt.iter().map(|z| z + 0.01).collect();
        let e: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 1.3).sin()).collect();
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("tomo.fits");
        write_catalog_fits(
            &p,
            &[
                ("ra", &ra),
                ("dec", &dec),
                ("e1", &e),
                ("e2", &e),
                ("zp", &zp),
                ("zt", &zt),
            ],
        )
        .unwrap();
        let c = CatalogConfig {
            z_phot_column: Some("zp".into()),
            z_true_column: Some("zt".into()),
            n_z_bins: Some(4),
            source_z: None,
            ..cfg()
        };
        let b = bin_catalog(&read_catalog(&p, &c).unwrap(), &c).unwrap();
        assert_eq!(b.report.per_bin, vec![100; 4]);
        let means: Vec<f64> = b.shear.survey.bins.iter().map(|b| b.mean_z()).collect();
        assert!(means.windows(2).all(|w| w[1] > w[0]), "{means:?}");
        assert_eq!(b.data().n_bins(), 4);
        let edges = b.report.z_edges.clone().unwrap();
        for (k, bin) in b.shear.survey.bins.iter().enumerate() {
            assert_eq!((bin.z_phot_lo, bin.z_phot_hi), (edges[k], edges[k + 1]));
        }
    }

    #[test]
    fn rotated_noise_keeps_single_galaxy_moduli() {
        // A rotation keeps |e|: a pixel with one unit-weight galaxy keeps |γ| (rounding).
        let (nx, ny) = (6, 5);
        let (ra, dec, e1, e2) = centred_catalogue(nx, ny);
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sim.fits");
        write_catalog_fits(&p, &[("ra", &ra), ("dec", &dec), ("e1", &e1), ("e2", &e2)]).unwrap();
        let c = fixed_grid(nx, ny);
        let b = bin_catalog(&read_catalog(&p, &c).unwrap(), &c).unwrap();
        let r = b.rotated_noise(42);
        assert_eq!(r.noise, b.data().noise);
        let mut changed = false;
        for y in 0..ny {
            for x in 0..nx {
                let a = b.data().gamma1[[0, y, x]].hypot(b.data().gamma2[[0, y, x]]);
                let z = r.gamma1[[0, y, x]].hypot(r.gamma2[[0, y, x]]);
                assert!((a - z).abs() <= 1e-15, "{a} {z}");
                changed |= r.gamma1[[0, y, x]] != b.data().gamma1[[0, y, x]];
            }
        }
        assert!(changed);
        assert_eq!(r, b.rotated_noise(42));
        assert_ne!(r, b.rotated_noise(43));
    }
}
