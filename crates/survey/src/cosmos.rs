//! The COSMOS mass maps and their cross-match with X-ray groups (`docs/real-data.md` §2).
//!
//! Data: the COSMOS HST/ACS shape catalogue (Schrabback et al. 2010, A&A 516, A63; 417,117
//! galaxies with weights, standard-frame e1, e2) and the X-ray groups of Finoguenov et al.
//! (2007, ApJS 172, 182). The analysis
//! 1. bins the catalogue on a TAN grid ([`cosmos_catalog_config`]: 0.5′ pixels, +x towards
//!    decreasing RA, signs +1, an assumed Smail n(z) — the table has no redshifts);
//! 2. runs the **sign test** ([`crate::sign_test`]): KS + Gaussian S/N at the massive groups for
//!    the signs as given, both flipped and e2 flipped;
//! 3. reconstructs with **KS + Gaussian** (σ = 1′), **Wiener** (iterative, per-pixel noise,
//!    fixed linear-theory prior — linear, so the same filter for data and noise maps) and
//!    **MRLens** (k = 4, masked path), with S/N maps of the linear ones from rotated-noise
//!    realisations ([`crate::significance`]);
//! 4. detects peaks: clumps with S/N > 3 (≥ 4 pixels) for KS and Wiener, support clumps for
//!    MRLens (whose noise is filtered to ~0: its significance is its support);
//! 5. matches them with the X-ray groups inside the map within 2′ ([`crate::xray_matches`]).
//!
//! Outputs (each written atomically, after every computation has succeeded): `shear.fits`,
//! `kappa_{ks,wiener,mrlens}.fits` (TAN WCS of the grid, `CODEVER`, the binning configuration
//! `CATCFG …`, signs and orientation), `snr_ks.png`, `snr_ks_b.png`, `snr_wiener.png`,
//! `snr_wiener_b.png`, `kappa_mrlens.png` (X-ray groups overlaid, the massive ones labelled by
//! ID), `peaks_<method>.csv`, `matches.csv`, `summary.md`.

use crate::significance::first_plane;
use crate::{
    build_detector, build_method, groups_inside, match_xray_groups, mean_snr_at, read_xray_groups,
    significance_maps, sky_peaks, snr_as_reconstruction, CosmosConfig, MethodPeaks, Result,
    SignTestRow, SkyPeak, SurveyError, XrayGroup, SIGN_CASES,
};
use ndarray::Array2;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toml::Value;
use wlmap_core::{Grid, Reconstruction};
use wlmap_io::{
    bin_catalog, read_catalog, BinnedCatalog, BinningReport, CatalogConfig, HeaderCard,
};

/// The binning of the COSMOS catalogue with ellipticity signs `e1_sign`, `e2_sign` (±1):
/// weights from the `weight` column, `pixel_arcmin` pixels, the default orientation (+x towards
/// decreasing RA, for which standard-frame e1, e2 enter unchanged) and, as the table has no
/// redshifts, an assumed Smail n(z) ∝ z² exp(−(z/0.85)^1.5) on [0, 4] (median z ≈ 1.2),
/// recorded in the BINS table and used only by the Wiener prior.
pub fn cosmos_catalog_config(pixel_arcmin: f64, e1_sign: i64, e2_sign: i64) -> CatalogConfig {
    CatalogConfig {
        weight_column: Some("weight".into()),
        e1_sign: Some(e1_sign),
        e2_sign: Some(e2_sign),
        pixel_arcmin,
        source_smail: Some(wlmap_cosmo::SmailNz {
            z0: 0.85,
            alpha: 2.0,
            beta: 1.5,
            z_max: 4.0,
        }),
        ..CatalogConfig::default()
    }
}

/// Peaks and matches of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodSummary {
    /// Method name (`ks`, `wiener`, `mrlens`).
    pub name: String,
    /// Peaks found.
    pub peaks: usize,
    /// X-ray groups inside the map matched by a peak.
    pub matched: usize,
    /// Massive groups matched.
    pub matched_massive: usize,
}

/// What [`run_cosmos`] found and wrote.
#[derive(Debug, Clone)]
pub struct CosmosReport {
    /// The output directory.
    pub out_dir: PathBuf,
    /// The binning of the catalogue (standard signs).
    pub binning: BinningReport,
    /// The grid.
    pub grid: Grid,
    /// Tangent point (RA, Dec) in degrees.
    pub centre_deg: (f64, f64),
    /// The sign test, in the order of [`SIGN_CASES`].
    pub sign_test: Vec<SignTestRow>,
    /// Per method (KS, Wiener, MRLens): peaks and matches.
    pub methods: Vec<MethodSummary>,
    /// X-ray groups inside the map.
    pub groups_inside: usize,
    /// Massive X-ray groups inside the map.
    pub massive_inside: usize,
    /// The files written, in order.
    pub files: Vec<PathBuf>,
    /// The text of `summary.md`.
    pub summary_markdown: String,
}

/// One method's maps: the reconstruction, κ_E and (linear methods) the S/N maps.
struct MethodMaps {
    name: &'static str,
    rec: Reconstruction,
    kappa_e: Array2<f64>,
    snr_e: Option<Array2<f64>>,
    snr_b: Option<Array2<f64>>,
}

impl MethodMaps {
    /// The map peaks are detected in and read at the X-ray positions: S/N, or κ (MRLens).
    fn value_map(&self) -> &Array2<f64> {
        self.snr_e.as_ref().unwrap_or(&self.kappa_e)
    }

    /// What [`MethodMaps::value_map`] holds, as output columns name it: `snr` or `kappa`.
    fn value_unit(&self) -> &'static str {
        if self.snr_e.is_some() {
            "snr"
        } else {
            "kappa"
        }
    }
}

/// Writes `text` to `path` atomically (temporary file + rename, [`wlmap_io::write_atomically`]).
fn write_text(path: &Path, text: &str) -> Result<()> {
    wlmap_io::write_atomically(path, |tmp| {
        std::fs::write(tmp, text.as_bytes()).map_err(|source| wlmap_io::IoError::Io {
            path: path.to_path_buf(),
            source,
        })
    })?;
    Ok(())
}

/// The header of `kappa_<method>.fits`: the TAN WCS of the shear file, the pixel size, the
/// method, and the signs, orientation and catalogue path of the binning.
fn map_header(binned: &BinnedCatalog, pixel_arcmin: f64, method: &str) -> Result<Vec<HeaderCard>> {
    let mut header = wlmap_io::wcs_cards(&binned.shear.header);
    header.push(HeaderCard::new(
        "PIXARCM",
        pixel_arcmin,
        "pixel side (arcmin)",
    )?);
    header.push(HeaderCard::new("METHOD", method, "reconstruction method")?);
    for k in ["E1SIGN", "E2SIGN", "ORIENT", "CATALOG"] {
        if let Some(c) = wlmap_io::find_card(&binned.shear.header, k) {
            header.push(c.clone());
        }
    }
    Ok(header)
}

/// Runs the COSMOS analysis of `cfg` (module documentation) and writes its outputs into
/// `cfg.out_dir` (created if missing). Progress lines (binning summary, sign test, timings)
/// go to `log`. The same configuration gives the same files, bit for bit (seeded noise,
/// deterministic methods).
///
/// Errors (nothing is written unless every computation succeeded): an invalid configuration,
/// a missing data directory or input file, an unreadable or invalid catalogue or X-ray table,
/// a failed reconstruction or detection; then an output directory that cannot be created or a
/// file that cannot be written (each file is atomic: no partial file is left).
pub fn run_cosmos(cfg: &CosmosConfig, log: &mut dyn FnMut(&str)) -> Result<CosmosReport> {
    cfg.validate()?;
    cfg.check_inputs()?;
    let t0 = Instant::now();
    let cat_path = cfg.catalogue_path();
    let standard = cosmos_catalog_config(cfg.pixel_arcmin, 1, 1);
    // The raw columns do not depend on the signs (applied when binning): read once.
    let cat = read_catalog(&cat_path, &standard)?;
    let groups = read_xray_groups(&cfg.xray_path())?;
    let binned = bin_catalog(&cat, &standard)?;
    let g = binned.shear.survey.grid;
    let centre = binned.wcs.projection.centre_deg();
    log(binned.report.summary().trim_end());
    log(&format!(
        "grid {} x {} of {}' about {centre:?} ({:.2} s)",
        g.nx,
        g.ny,
        cfg.pixel_arcmin,
        t0.elapsed().as_secs_f64()
    ));
    let massive = |c: &XrayGroup| c.is_massive(cfg.massive_m500_1e13msun, cfg.massive_z_max);
    let massive_pos: Vec<(f64, f64)> = groups
        .iter()
        .filter(|c| massive(c))
        .map(|c| (c.ra_deg, c.dec_deg))
        .collect();

    // Sign test (KS): standard, both signs flipped, e2 only flipped. The standard case's maps
    // are the KS maps of the analysis.
    let ks = build_method(
        "ks",
        &[("smoothing_arcmin", Value::Float(cfg.ks_sigma_arcmin))],
    )?;
    let mut sign_test = Vec::new();
    let mut ks_maps = None;
    for (s1, s2, label) in SIGN_CASES {
        let t = Instant::now();
        let flipped;
        let b = if (s1, s2) == (1, 1) {
            &binned
        } else {
            let c = cosmos_catalog_config(cfg.pixel_arcmin, s1, s2);
            flipped = bin_catalog(&cat, &c)?;
            &flipped
        };
        let plan = ks
            .plan(&b.shear.survey)
            .map_err(SurveyError::core("ks: planning"))?;
        let m = significance_maps("ks", plan.as_ref(), b, cfg.realisations, cfg.master_seed)?;
        let (e, bm, k) = mean_snr_at(&m, &b.wcs, &massive_pos)?;
        log(&format!(
            "sign test, {label}: mean S/N at {k} clusters E = {e:.3}, B = {bm:.3} ({} noise maps, {:.1} s)",
            cfg.realisations,
            t.elapsed().as_secs_f64()
        ));
        sign_test.push(SignTestRow {
            label: label.to_string(),
            e1_sign: s1,
            e2_sign: s2,
            clusters: k,
            mean_snr_e: e,
            mean_snr_b: bm,
        });
        if (s1, s2) == (1, 1) {
            ks_maps = Some(m);
        }
    }
    let ks_maps = ks_maps.ok_or_else(|| {
        SurveyError::core("sign test")(wlmap_core::Error::InvalidData(
            "no standard-sign case".into(),
        ))
    })?;

    // The three methods.
    let iterations = i64::try_from(cfg.wiener_iterations).map_err(|_| {
        SurveyError::config("wiener_iterations", cfg.wiener_iterations, "too large")
    })?;
    let wiener = build_method(
        "wiener",
        &[
            ("mode", Value::String("iterative".into())),
            ("iterations", Value::Integer(iterations)),
            // A fixed (theory) prior keeps the filter linear, the same for data and noise.
            ("spectrum", Value::String("theory".into())),
        ],
    )?;
    let mrlens = build_method("mrlens", &[("k_sigma", Value::Float(cfg.mrlens_k_sigma))])?;
    let survey = &binned.shear.survey;
    let mut all = vec![MethodMaps {
        name: "ks",
        rec: ks_maps.reconstruction,
        kappa_e: ks_maps.kappa_e,
        snr_e: Some(ks_maps.snr_e),
        snr_b: ks_maps.snr_b,
    }];
    let t = Instant::now();
    let plan = wiener
        .plan(survey)
        .map_err(SurveyError::core("wiener: planning"))?;
    let w = significance_maps(
        "wiener",
        plan.as_ref(),
        &binned,
        cfg.realisations,
        cfg.master_seed,
    )?;
    log(&format!(
        "wiener: map and {} noise maps in {:.1} s",
        cfg.realisations,
        t.elapsed().as_secs_f64()
    ));
    all.push(MethodMaps {
        name: "wiener",
        rec: w.reconstruction,
        kappa_e: w.kappa_e,
        snr_e: Some(w.snr_e),
        snr_b: w.snr_b,
    });
    let t = Instant::now();
    let plan = mrlens
        .plan(survey)
        .map_err(SurveyError::core("mrlens: planning"))?;
    let rec = plan
        .reconstruct(binned.data())
        .map_err(SurveyError::core("mrlens: reconstructing the data"))?;
    log(&format!(
        "mrlens: map in {:.1} s",
        t.elapsed().as_secs_f64()
    ));
    all.push(MethodMaps {
        name: "mrlens",
        kappa_e: first_plane(&rec, "mrlens")?,
        rec,
        snr_e: None,
        snr_b: None,
    });

    // Peaks: S/N clumps for the linear maps; support clumps for MRLens.
    let min_pix = i64::try_from(cfg.peak_min_pixels)
        .map_err(|_| SurveyError::config("peak_min_pixels", cfg.peak_min_pixels, "too large"))?;
    let snr_det = build_detector(
        "snr-clumps",
        &[
            ("k", Value::Float(cfg.peak_snr)),
            ("min_pix", Value::Integer(min_pix)),
        ],
    )?;
    let sup_det = build_detector("support-clumps", &[])?;
    let mut peaks: Vec<Vec<SkyPeak>> = Vec::new();
    for m in &all {
        let dets = match &m.snr_e {
            Some(snr) => snr_det.detect(&snr_as_reconstruction(snr)),
            None => sup_det.detect(&m.rec),
        }
        .map_err(SurveyError::core(format!("{}: detecting peaks", m.name)))?;
        let p = sky_peaks(&dets, &binned.wcs);
        log(&format!("{}: {} peaks", m.name, p.len()));
        peaks.push(p);
    }

    // Cross-match with every X-ray group inside the map.
    let inside = groups_inside(&groups, all[0].kappa_e.view(), &binned.wcs);
    let method_peaks: Vec<MethodPeaks> = all
        .iter()
        .zip(&peaks)
        .map(|(m, p)| MethodPeaks {
            name: m.name,
            unit: m.value_unit(),
            peaks: p,
            value_map: m.value_map().view(),
        })
        .collect();
    let matches = match_xray_groups(
        &inside,
        &method_peaks,
        &binned.wcs,
        cfg.match_radius_arcmin,
        massive,
    );
    let methods: Vec<MethodSummary> = all
        .iter()
        .enumerate()
        .map(|(k, m)| MethodSummary {
            name: m.name.to_string(),
            peaks: peaks[k].len(),
            matched: matches.matched[k],
            matched_massive: matches.matched_massive[k],
        })
        .collect();
    let summary = summary_markdown(cfg, &binned, &sign_test, &methods, &matches);

    // Outputs, only now that everything is computed.
    let out = &cfg.out_dir;
    std::fs::create_dir_all(out).map_err(|source| SurveyError::OutputDir {
        path: out.clone(),
        source,
    })?;
    let mut files = Vec::new();
    let p = out.join("shear.fits");
    wlmap_io::write_shear_fits(&p, &binned.shear)?;
    files.push(p);
    for m in &all {
        let p = out.join(format!("kappa_{}.fits", m.name));
        let header = map_header(&binned, cfg.pixel_arcmin, m.name)?;
        wlmap_io::write_reconstruction_fits(&p, &m.rec, &header)?;
        files.push(p);
    }
    // Text tables: one `#` comment line of provenance (code version, configuration, seed), then
    // the CSV header and rows (pandas `comment="#"`, astropy `ascii.read` skip it).
    let stamp = format!("# {}\n", provenance(cfg));
    for (m, p) in all.iter().zip(&peaks) {
        let path = out.join(format!("peaks_{}.csv", m.name));
        write_text(
            &path,
            &format!("{stamp}{}", crate::peaks_csv(p, m.value_unit())),
        )?;
        files.push(path);
    }
    let p = out.join("matches.csv");
    write_text(&p, &format!("{stamp}{}", matches.csv))?;
    files.push(p);
    files.extend(write_figures(cfg, &binned, &all, &inside, massive)?);
    let p = out.join("summary.md");
    write_text(&p, &summary)?;
    files.push(p);

    Ok(CosmosReport {
        out_dir: out.clone(),
        binning: binned.report.clone(),
        grid: g,
        centre_deg: centre,
        sign_test,
        methods,
        groups_inside: matches.groups_inside,
        massive_inside: matches.massive_inside,
        files,
        summary_markdown: summary,
    })
}

/// The figures: E-mode S/N maps (and B) of the linear methods, κ of MRLens, with the X-ray
/// groups inside the map overlaid (massive ones labelled by ID). Returns the files written.
fn write_figures(
    cfg: &CosmosConfig,
    binned: &BinnedCatalog,
    all: &[MethodMaps],
    inside: &[&XrayGroup],
    massive: impl Fn(&XrayGroup) -> bool,
) -> Result<Vec<PathBuf>> {
    let overlay: Vec<(f64, f64, String)> = inside
        .iter()
        .filter_map(|c| {
            let (x, y) = binned.wcs.world_to_pixel(c.ra_deg, c.dec_deg)?;
            let label = if massive(c) {
                c.id.to_string()
            } else {
                String::new()
            };
            Some((x, y, label))
        })
        .collect();
    let mut files = Vec::new();
    let mut fig = |file: &str, title: &str, map: &Array2<f64>, label: &str| -> Result<()> {
        let opts = wlmap_plot::HeatmapOptions {
            size: wlmap_plot::FigureSize {
                width: 1000,
                height: 900,
            },
            symmetric: true,
            colormap: wlmap_plot::Colormap::CoolWarm,
            colorbar_label: label.into(),
            x_label: format!("x [{}' pixel], RA decreasing", cfg.pixel_arcmin),
            y_label: format!("y [{}' pixel], Dec increasing", cfg.pixel_arcmin),
            overlay_points: overlay.clone(),
            ..Default::default()
        };
        let path = cfg.out_dir.join(file);
        wlmap_plot::heatmap(&path, title, map.view(), &opts)?;
        files.push(path);
        Ok(())
    };
    for m in all {
        match &m.snr_e {
            None => fig(
                &format!("kappa_{}.png", m.name),
                &format!(
                    "COSMOS MRLens (k = {}) kappa, X-ray groups",
                    cfg.mrlens_k_sigma
                ),
                &m.kappa_e,
                "kappa",
            )?,
            Some(snr) => {
                fig(
                    &format!("snr_{}.png", m.name),
                    &format!("COSMOS {} E-mode S/N, X-ray groups", m.name),
                    snr,
                    "S/N",
                )?;
                if let Some(b) = &m.snr_b {
                    fig(
                        &format!("snr_{}_b.png", m.name),
                        &format!("COSMOS {} B-mode S/N", m.name),
                        b,
                        "S/N",
                    )?;
                }
            }
        }
    }
    Ok(files)
}

/// Code version and every configuration value, seed included, on one line.
pub fn provenance(cfg: &CosmosConfig) -> String {
    format!(
        "wlmap {} cosmos: data_dir = {}, realisations = {}, master_seed = {}, pixel_arcmin = {}, \
         ks_sigma_arcmin = {}, wiener_iterations = {}, mrlens_k_sigma = {}, peak_snr = {}, \
         peak_min_pixels = {}, match_radius_arcmin = {}, massive_m500_1e13msun = {}, \
         massive_z_max = {}",
        wlmap_core::CODE_VERSION,
        cfg.data_dir.display(),
        cfg.realisations,
        cfg.master_seed,
        cfg.pixel_arcmin,
        cfg.ks_sigma_arcmin,
        cfg.wiener_iterations,
        cfg.mrlens_k_sigma,
        cfg.peak_snr,
        cfg.peak_min_pixels,
        cfg.match_radius_arcmin,
        cfg.massive_m500_1e13msun,
        cfg.massive_z_max
    )
}

/// The text of `summary.md`: the binning, the sign-test table and the peak/match table.
fn summary_markdown(
    cfg: &CosmosConfig,
    binned: &BinnedCatalog,
    sign_test: &[SignTestRow],
    methods: &[MethodSummary],
    matches: &crate::XrayMatches,
) -> String {
    let g = binned.shear.survey.grid;
    let (ra0, dec0) = binned.wcs.projection.centre_deg();
    let mut s = String::from("# COSMOS mass maps (wlmap)\n\n");
    let _ = writeln!(s, "Produced by {}.\n", provenance(cfg));
    let _ = writeln!(
        s,
        "Catalogue: {} galaxies binned on {} x {} pixels of {}' (TAN about RA {ra0:.5}, Dec {dec0:.5}; +x towards decreasing RA); sigma_e,eff = {:.4}; {} masked pixels.\n",
        binned.report.n_used,
        g.nx,
        g.ny,
        cfg.pixel_arcmin,
        binned.report.sigma_e_per_bin[0],
        binned.report.masked_pixels[0]
    );
    let _ = writeln!(
        s,
        "## Sign test (KS + Gaussian sigma = {}', {} rotated-noise realisations)\n",
        cfg.ks_sigma_arcmin, cfg.realisations
    );
    let _ = write!(
        s,
        "Mean S/N at the X-ray clusters with M500 > {}e13 Msun and z < {} inside the map:\n\n| signs | clusters | mean E S/N | mean B S/N |\n|---|---|---|---|\n",
        cfg.massive_m500_1e13msun, cfg.massive_z_max
    );
    for r in sign_test {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.3} |",
            r.label, r.clusters, r.mean_snr_e, r.mean_snr_b
        );
    }
    let _ = writeln!(
        s,
        "\n## Peaks and matches (peak pixel within {}' of a group)\n\n| method | peaks | X-ray groups matched (of {}) | massive matched (of {}) |\n|---|---|---|---|",
        cfg.match_radius_arcmin, matches.groups_inside, matches.massive_inside
    );
    for m in methods {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            m.name, m.peaks, m.matched, m.matched_massive
        );
    }
    s.push_str("\nFiles: shear.fits, kappa_<method>.fits (TAN WCS), snr_<method>.png, peaks_<method>.csv, matches.csv.\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::SyntheticField;

    fn synthetic_config(dir: &Path) -> CosmosConfig {
        let f = SyntheticField::small(dir);
        f.write_cosmos_data_dir(&dir.join("data"));
        CosmosConfig {
            data_dir: dir.join("data"),
            out_dir: dir.join("out"),
            realisations: 3,
            pixel_arcmin: 1.0,
            wiener_iterations: 5,
            ..CosmosConfig::default()
        }
    }

    #[test]
    fn synthetic_halo_is_found_matched_and_every_output_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = synthetic_config(dir.path());
        let mut lines = Vec::new();
        let r = run_cosmos(&cfg, &mut |l| lines.push(l.to_string())).unwrap();
        assert!(lines
            .iter()
            .any(|l| l.starts_with("sign test, e1, e2 as given")));
        // The massive group sits on the halo (E S/N ≈ 26): positive E, exactly negated when
        // both signs flip (linear KS, same rotation angles).
        assert_eq!(r.sign_test.len(), 3);
        assert_eq!(r.sign_test[0].clusters, 1);
        assert!(r.sign_test[0].mean_snr_e > 5.0, "{:?}", r.sign_test);
        assert_eq!(r.sign_test[1].mean_snr_e, -r.sign_test[0].mean_snr_e);
        // Two groups inside (the third is 1° away), one massive; KS finds the halo.
        assert_eq!((r.groups_inside, r.massive_inside), (2, 1));
        assert_eq!(r.methods[0].name, "ks");
        assert!(
            r.methods[0].peaks >= 1 && r.methods[0].matched_massive == 1,
            "{:?}",
            r.methods
        );
        for f in [
            "shear.fits",
            "kappa_ks.fits",
            "kappa_wiener.fits",
            "kappa_mrlens.fits",
            "peaks_ks.csv",
            "matches.csv",
            "snr_ks.png",
            "snr_ks_b.png",
            "snr_wiener.png",
            "kappa_mrlens.png",
            "summary.md",
        ] {
            assert!(cfg.out_dir.join(f).is_file(), "{f} missing");
        }
        assert_eq!(r.files.len(), 14);
        let summary = std::fs::read_to_string(cfg.out_dir.join("summary.md")).unwrap();
        assert_eq!(summary, r.summary_markdown);
        assert!(
            summary.contains("| e1, e2 as given (standard) | 1 |"),
            "{summary}"
        );
        assert!(summary.contains("M500 > 2e13 Msun and z < 1"), "{summary}");
        let (_, header) =
            wlmap_io::read_reconstruction_fits(&cfg.out_dir.join("kappa_ks.fits")).unwrap();
        for k in ["CTYPE1", "CRVAL1", "CDELT1", "E1SIGN", "CODEVER", "METHOD"] {
            assert!(wlmap_io::find_card(&header, k).is_some(), "{k} missing");
        }
    }

    #[test]
    fn missing_data_dir_is_an_error_and_creates_no_output() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = CosmosConfig {
            data_dir: dir.path().join("nowhere"),
            out_dir: dir.path().join("out"),
            ..CosmosConfig::default()
        };
        let e = run_cosmos(&cfg, &mut |_| {}).unwrap_err();
        assert!(matches!(e, SurveyError::MissingDataDir { .. }), "{e}");
        assert!(e.to_string().contains("nowhere"), "{e}");
        assert!(!cfg.out_dir.exists());
    }

    #[test]
    fn unreadable_catalogue_is_an_error_naming_it_and_creates_no_output() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data");
        std::fs::create_dir(&data).unwrap();
        std::fs::write(data.join(crate::COSMOS_CATALOGUE), b"not a FITS file").unwrap();
        std::fs::write(data.join(crate::XRAY_TABLE), b"1 150 2 1 1 1 0.2 3\n").unwrap();
        let cfg = CosmosConfig {
            data_dir: data,
            out_dir: dir.path().join("out"),
            ..CosmosConfig::default()
        };
        let e = run_cosmos(&cfg, &mut |_| {}).unwrap_err();
        assert!(e.to_string().contains("cosmos_shapes.fits"), "{e}");
        assert!(!cfg.out_dir.exists());
    }

    #[test]
    fn same_configuration_gives_identical_files() {
        let dir = tempfile::tempdir().unwrap();
        let mut cfg = synthetic_config(dir.path());
        cfg.realisations = 2;
        run_cosmos(&cfg, &mut |_| {}).unwrap();
        let first: Vec<Vec<u8>> = ["matches.csv", "peaks_ks.csv", "summary.md", "kappa_ks.fits"]
            .iter()
            .map(|f| std::fs::read(cfg.out_dir.join(f)).unwrap())
            .collect();
        run_cosmos(&cfg, &mut |_| {}).unwrap();
        for (f, a) in ["matches.csv", "peaks_ks.csv", "summary.md", "kappa_ks.fits"]
            .iter()
            .zip(first)
        {
            assert_eq!(
                std::fs::read(cfg.out_dir.join(f)).unwrap(),
                a,
                "{f} differs"
            );
        }
    }
}
