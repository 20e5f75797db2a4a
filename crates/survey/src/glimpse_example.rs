//! The tomographic catalogue example (`docs/real-data.md` §3): the GLIMPSE example catalogue
//! (`glimpse_example/cat_3_0.fits`, 7,998 galaxies in 10′ × 10′ with photo-z, true z, noisy
//! and noiseless ellipticities) binned by photo-z into equal-count bins (the n(z) of each bin
//! from the true redshifts of its galaxies), reconstructed with GLIMPSE, and compared with the
//! reconstruction of its noiseless shear columns binned identically (same galaxies, pixels
//! and noise σ).
//!
//! Orientation: the catalogue's `ra_gal`, `dec_gal` are flat coordinates (arcmin) whose e1, e2
//! are defined with +ra along +x; binned that way (`orientation = "ra_increasing"`, signs +1)
//! the noiseless shear is pure E mode (B/E power 1.8 %, against 23 % for the other choice).
//!
//! Outputs in the output directory (atomic writes): `shear_{noisy,noiseless}.fits`,
//! `delta_{noisy,noiseless}.fits` and `summary.md` (correlation of the two δ cubes, and per
//! plane the maximum of δ and where it is).

use crate::{build_method, Result, SurveyError};
use ndarray::{Array3, Axis};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;
use toml::Value;
use wlmap_io::{bin_catalog, read_catalog, BinnedCatalog, CatalogConfig, HeaderCard, Orientation};

/// What the GLIMPSE catalogue example reads, writes and chooses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GlimpseExampleConfig {
    /// The catalogue (FITS table with `ra_gal`, `dec_gal` in arcmin, `e1n_gal`, `e2n_gal`,
    /// `e1_gal`, `e2_gal`, `z_phot`, `z_sig`, `z`). Default `data/glimpse_example/cat_3_0.fits`
    /// (relative to the current directory; `wlmap glimpse-example` also finds it from
    /// elsewhere, [`crate::find_example_data`]).
    pub catalog: PathBuf,
    /// Output directory (created if missing). Default `results/glimpse_example`.
    pub out_dir: PathBuf,
    /// Equal-count photo-z bins, also the number of GLIMPSE lens planes (1 … 64). Default 5.
    pub bins: usize,
    /// Pixel side (arcmin, > 0). Default 0.5.
    pub pixel_arcmin: f64,
    /// Starlet scales of GLIMPSE (≥ 2). Default 4.
    pub scales: usize,
    /// Upper redshift of the GLIMPSE lens planes (> 0). Default 2.
    pub z_max: f64,
}

impl Default for GlimpseExampleConfig {
    fn default() -> Self {
        GlimpseExampleConfig {
            catalog: PathBuf::from(crate::GLIMPSE_EXAMPLE_CATALOGUE),
            out_dir: PathBuf::from("results/glimpse_example"),
            bins: 5,
            pixel_arcmin: 0.5,
            scales: 4,
            z_max: 2.0,
        }
    }
}

impl GlimpseExampleConfig {
    /// Checks the ranges documented on the fields; the error names the field and its value.
    /// (GLIMPSE checks its own parameters again when it is built.)
    pub fn validate(&self) -> Result<()> {
        if !(1..=64).contains(&self.bins) {
            return Err(SurveyError::config(
                "bins",
                self.bins,
                "must be in 1 ..= 64",
            ));
        }
        if !(self.pixel_arcmin.is_finite() && self.pixel_arcmin > 0.0) {
            return Err(SurveyError::config(
                "pixel_arcmin",
                self.pixel_arcmin,
                "must be a finite number > 0 (arcmin)",
            ));
        }
        if self.scales < 2 {
            return Err(SurveyError::config("scales", self.scales, "must be >= 2"));
        }
        if !(self.z_max.is_finite() && self.z_max > 0.0) {
            return Err(SurveyError::config(
                "z_max",
                self.z_max,
                "must be a finite number > 0",
            ));
        }
        Ok(())
    }
}

/// The binning of the example catalogue with ellipticity columns `e1`, `e2`, `bins`
/// equal-count photo-z bins and (when given) a fixed σ_e,eff (orientation in the module
/// documentation).
pub fn glimpse_catalog_config(
    e1: &str,
    e2: &str,
    bins: usize,
    pixel_arcmin: f64,
    sigma_e: Option<f64>,
) -> CatalogConfig {
    CatalogConfig {
        ra_column: "ra_gal".into(),
        dec_column: "dec_gal".into(),
        e1_column: e1.into(),
        e2_column: e2.into(),
        position_unit: wlmap_io::AngleUnit::Arcmin,
        orientation: Orientation::RaIncreasing,
        e1_sign: Some(1),
        e2_sign: Some(1),
        pixel_arcmin,
        z_phot_column: Some("z_phot".into()),
        z_err_column: Some("z_sig".into()),
        z_true_column: Some("z".into()),
        n_z_bins: Some(bins),
        sigma_e,
        ..CatalogConfig::default()
    }
}

/// What [`run_glimpse_example`] found and wrote.
#[derive(Debug, Clone)]
pub struct GlimpseExampleReport {
    /// The output directory.
    pub out_dir: PathBuf,
    /// σ_e,eff of the noisy ellipticities, used as the noise of both files.
    pub sigma_e: f64,
    /// Correlation coefficient Σ a b / (‖a‖ ‖b‖) of the noisy and noiseless δ cubes (NaN if
    /// either is zero).
    pub correlation: f64,
    /// The files written, in order.
    pub files: Vec<PathBuf>,
    /// The text of `summary.md`.
    pub summary_markdown: String,
}

/// Position (x, y) and value of the maximum of plane `p` of `m` (first maximum in row-major
/// order).
fn argmax(m: &Array3<f64>, p: usize) -> ((usize, usize), f64) {
    m.index_axis(Axis(0), p).indexed_iter().fold(
        ((0, 0), f64::NEG_INFINITY),
        |best, ((y, x), &v)| {
            if v > best.1 {
                ((x, y), v)
            } else {
                best
            }
        },
    )
}

/// Runs the example (module documentation) and writes its outputs into `cfg.out_dir`
/// (created if missing). Progress lines go to `log`.
///
/// Errors (nothing is written unless every computation succeeded): an invalid configuration,
/// a missing or unreadable catalogue (naming it), a failed binning or reconstruction; then an
/// output directory that cannot be created or a file that cannot be written.
pub fn run_glimpse_example(
    cfg: &GlimpseExampleConfig,
    log: &mut dyn FnMut(&str),
) -> Result<GlimpseExampleReport> {
    cfg.validate()?;
    if !cfg.catalog.is_file() {
        return Err(SurveyError::MissingFile {
            path: cfg.catalog.clone(),
            what: "GLIMPSE example catalogue",
        });
    }
    let bins = cfg.bins;
    // Noisy ellipticities first; their global σ_e,eff then fixes the noise of both files.
    let noisy0 = glimpse_catalog_config("e1n_gal", "e2n_gal", bins, cfg.pixel_arcmin, None);
    let b0 = bin_catalog(&read_catalog(&cfg.catalog, &noisy0)?, &noisy0)?;
    let sigma_e = b0.shear.survey.sigma_e;
    let mut binned: Vec<(&str, BinnedCatalog)> = Vec::new();
    for (label, e1, e2) in [
        ("noisy", "e1n_gal", "e2n_gal"),
        ("noiseless", "e1_gal", "e2_gal"),
    ] {
        let c = glimpse_catalog_config(e1, e2, bins, cfg.pixel_arcmin, Some(sigma_e));
        let b = bin_catalog(&read_catalog(&cfg.catalog, &c)?, &c)?;
        log(&format!("{label}:\n{}", b.report.summary().trim_end()));
        binned.push((label, b));
    }

    let glimpse = build_method(
        "glimpse",
        &[
            ("scales", Value::Integer(cfg.scales as i64)),
            ("lens_planes", Value::Integer(bins as i64)),
            ("z_max", Value::Float(cfg.z_max)),
        ],
    )?;
    let mut cubes = Vec::new();
    for (label, b) in &binned {
        let t = Instant::now();
        let plan = glimpse
            .plan(&b.shear.survey)
            .map_err(SurveyError::core(format!("glimpse ({label}): planning")))?;
        let rec = plan
            .reconstruct(b.data())
            .map_err(SurveyError::core(format!(
                "glimpse ({label}): reconstructing"
            )))?;
        log(&format!(
            "{label}: GLIMPSE in {:.2} s",
            t.elapsed().as_secs_f64()
        ));
        cubes.push(rec);
    }
    let (a, b) = (&cubes[0].map, &cubes[1].map);
    let dot = (a * b).sum();
    let na = (a * a).sum().sqrt();
    let nb = (b * b).sum().sqrt();
    let correlation = if na > 0.0 && nb > 0.0 {
        dot / (na * nb)
    } else {
        f64::NAN
    };
    let mut s = String::from("# GLIMPSE example catalogue: noisy vs noiseless shear\n\n");
    let _ = writeln!(
        s,
        "{bins} equal-count photo-z bins, {}' pixels, sigma_e,eff = {sigma_e:.4} for both. Correlation of the delta cubes: {correlation:.3}.\n\n| plane | z range | noisy max delta | noiseless max delta | noisy argmax (x, y) | noiseless argmax (x, y) |\n|---|---|---|---|---|---|",
        cfg.pixel_arcmin
    );
    for p in 0..a.shape()[0].min(b.shape()[0]) {
        let (pa, va) = argmax(a, p);
        let (pb, vb) = argmax(b, p);
        let pl = cubes[0].planes[p];
        let _ = writeln!(
            s,
            "| {p} | [{:.2}, {:.2}) | {va:.4} | {vb:.4} | {pa:?} | {pb:?} |",
            pl.z_lo, pl.z_hi
        );
    }

    // Outputs, only now that everything is computed.
    let out = &cfg.out_dir;
    std::fs::create_dir_all(out).map_err(|source| SurveyError::OutputDir {
        path: out.clone(),
        source,
    })?;
    let mut files = Vec::new();
    for (label, b) in &binned {
        let p = out.join(format!("shear_{label}.fits"));
        wlmap_io::write_shear_fits(&p, &b.shear)?;
        files.push(p);
    }
    for ((label, b), rec) in binned.iter().zip(&cubes) {
        let mut header = wlmap_io::wcs_cards(&b.shear.header);
        header.push(HeaderCard::new(
            "PIXARCM",
            cfg.pixel_arcmin,
            "pixel side (arcmin)",
        )?);
        header.push(HeaderCard::new("METHOD", "glimpse", "")?);
        let p = out.join(format!("delta_{label}.fits"));
        wlmap_io::write_reconstruction_fits(&p, rec, &header)?;
        files.push(p);
    }
    let p = out.join("summary.md");
    wlmap_io::write_atomically(&p, |tmp| {
        std::fs::write(tmp, s.as_bytes()).map_err(|source| wlmap_io::IoError::Io {
            path: p.clone(),
            source,
        })
    })?;
    files.push(p);
    Ok(GlimpseExampleReport {
        out_dir: out.clone(),
        sigma_e,
        correlation,
        files,
        summary_markdown: s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::path::Path;

    /// A 6′ × 6′ tomographic catalogue in the example's layout: positions in arcmin, photo-z
    /// uniform in [0.2, 1.4] with σ_z = 0.05 and true z = photo-z, noiseless ellipticities of
    /// a tangential pattern about the centre, noisy = noiseless + N(0, 0.25²)-ish uniform noise.
    fn write_catalogue(path: &Path) {
        let n = 1_500;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let mut cols: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(n)).collect();
        for _ in 0..n {
            let x: f64 = rng.random_range(-3.0..3.0);
            let y: f64 = rng.random_range(-3.0..3.0);
            let zp: f64 = rng.random_range(0.2..1.4);
            let phi = y.atan2(x);
            let gt = (0.05 / x.hypot(y).max(0.5)).min(0.1) * zp;
            let (g1, g2) = (-gt * (2.0 * phi).cos(), -gt * (2.0 * phi).sin());
            // Uniform noise of half-width 0.43 has σ = 0.43/√3 ≈ 0.25 per component.
            let n1: f64 = rng.random_range(-0.43..0.43);
            let n2: f64 = rng.random_range(-0.43..0.43);
            for (c, v) in cols
                .iter_mut()
                .zip([x, y, g1 + n1, g2 + n2, g1, g2, zp, 0.05, zp])
            {
                c.push(v);
            }
        }
        let names = [
            "ra_gal", "dec_gal", "e1n_gal", "e2n_gal", "e1_gal", "e2_gal", "z_phot", "z_sig", "z",
        ];
        let columns: Vec<(&str, &[f64])> = names
            .iter()
            .zip(&cols)
            .map(|(n, c)| (*n, c.as_slice()))
            .collect();
        wlmap_io::write_catalog_fits(path, &columns).unwrap();
    }

    #[test]
    fn writes_both_cubes_and_a_summary_with_one_row_per_plane() {
        let dir = tempfile::tempdir().unwrap();
        let cat = dir.path().join("cat.fits");
        write_catalogue(&cat);
        let cfg = GlimpseExampleConfig {
            catalog: cat,
            out_dir: dir.path().join("out"),
            bins: 2,
            pixel_arcmin: 1.0,
            scales: 3,
            ..GlimpseExampleConfig::default()
        };
        let r = run_glimpse_example(&cfg, &mut |_| {}).unwrap();
        assert_eq!(r.files.len(), 5);
        for f in &r.files {
            assert!(f.is_file(), "{} missing", f.display());
        }
        // Cauchy–Schwarz: |correlation| ≤ 1 (up to rounding), or NaN for an all-zero cube.
        assert!(r.correlation.is_nan() || r.correlation.abs() <= 1.0 + 1e-12);
        let summary = std::fs::read_to_string(cfg.out_dir.join("summary.md")).unwrap();
        assert_eq!(summary, r.summary_markdown);
        let rows = summary
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| plane"))
            .count();
        let (rec, _) =
            wlmap_io::read_reconstruction_fits(&cfg.out_dir.join("delta_noisy.fits")).unwrap();
        assert_eq!(rows, rec.n_planes());
        assert!(summary.starts_with("# GLIMPSE example catalogue"));
        assert!(
            summary.contains("2 equal-count photo-z bins, 1' pixels"),
            "{summary}"
        );
    }

    #[test]
    fn missing_catalogue_is_an_error_naming_it_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = GlimpseExampleConfig {
            catalog: dir.path().join("absent.fits"),
            out_dir: dir.path().join("out"),
            ..GlimpseExampleConfig::default()
        };
        let e = run_glimpse_example(&cfg, &mut |_| {}).unwrap_err();
        assert!(e.to_string().contains("absent.fits"), "{e}");
        assert!(!cfg.out_dir.exists());
    }

    #[test]
    fn out_of_range_fields_are_named() {
        for (c, field) in [
            (
                GlimpseExampleConfig {
                    bins: 0,
                    ..Default::default()
                },
                "bins",
            ),
            (
                GlimpseExampleConfig {
                    pixel_arcmin: 0.0,
                    ..Default::default()
                },
                "pixel_arcmin",
            ),
            (
                GlimpseExampleConfig {
                    scales: 1,
                    ..Default::default()
                },
                "scales",
            ),
            (
                GlimpseExampleConfig {
                    z_max: -1.0,
                    ..Default::default()
                },
                "z_max",
            ),
        ] {
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{field}`")), "{e}");
        }
    }
}
