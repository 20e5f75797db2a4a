//! End-to-end test of `wlmap cosmos` on the real COSMOS data (`data/cosmos` of the repository) with 2 rotated-noise realisations: every output is written and sane (tables with
//! their headers and rows, FITS maps with the TAN WCS, the sign test in the summary), and bad
//! input fails with a one-line message and no output.

mod common;
use common::*;
use std::path::PathBuf;

fn cosmos_data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/data/cosmos"))
}

#[test]
fn cosmos_writes_maps_tables_figures_and_the_sign_test() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("cosmos");
    let o = run(&[
        "cosmos",
        "--data",
        cosmos_data().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--realisations",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut expected = vec![
        "kappa_ks.fits",
        "kappa_mrlens.fits",
        "kappa_mrlens.png",
        "kappa_wiener.fits",
        "matches.csv",
        "peaks_ks.csv",
        "peaks_mrlens.csv",
        "peaks_wiener.csv",
        "shear.fits",
        "snr_ks.png",
        "snr_ks_b.png",
        "snr_wiener.png",
        "snr_wiener_b.png",
        "summary.md",
    ];
    expected.sort();
    assert_eq!(files_in(&out), expected);

    // matches.csv: the header, then one row per X-ray group inside the map, each with the
    // 5 group columns and 3 per method.
    let matches = std::fs::read_to_string(out.join("matches.csv")).unwrap();
    let mut lines = matches.lines();
    // First a provenance comment: code version, configuration and seed.
    let stamp = lines.next().unwrap();
    assert!(
        stamp.starts_with("# wlmap ")
            && stamp.contains("realisations = 2")
            && stamp.contains("master_seed = "),
        "{stamp}"
    );
    let header = lines.next().unwrap();
    assert!(
        header
            == "xray_id,ra_deg,dec_deg,z,m500_1e13msun,\
                ks_sep_arcmin,ks_peak_snr,ks_snr_at_xray,\
                wiener_sep_arcmin,wiener_peak_snr,wiener_snr_at_xray,\
                mrlens_sep_arcmin,mrlens_peak_kappa,mrlens_kappa_at_xray",
        "the value columns name their unit (S/N for KS and Wiener, κ for MRLens): {header}"
    );
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 10, "{} X-ray rows", rows.len());
    for r in &rows {
        let cells: Vec<&str> = r.split(',').collect();
        assert_eq!(cells.len(), 5 + 3 * 3, "{r}");
        // A match is a peak maximum within the 2′ radius.
        for sep in [cells[5], cells[8], cells[11]] {
            if !sep.is_empty() {
                assert!(sep.parse::<f64>().unwrap() <= 2.0, "{r}");
            }
        }
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains(&format!("X-ray groups matched (of {})", rows.len())),
        "{summary}"
    );

    // The peak tables have their header: centroid and peak pixel, in pixels and on the sky,
    // and the peak height in the map's unit.
    for (m, unit) in [("ks", "snr"), ("wiener", "snr"), ("mrlens", "kappa")] {
        let peaks = std::fs::read_to_string(out.join(format!("peaks_{m}.csv"))).unwrap();
        let (stamp, table) = peaks.split_once('\n').unwrap();
        assert!(stamp.starts_with("# wlmap ") && stamp.contains("master_seed"));
        let want = format!(
            "id,x,y,ra_deg,dec_deg,peak_x,peak_y,peak_ra_deg,peak_dec_deg,peak_{unit},npix\n"
        );
        assert!(table.starts_with(&want), "{peaks}");
    }

    // Every map carries the grid's TAN WCS about the COSMOS field (RA ≈ 150.1°, Dec ≈ 2.2°).
    for m in ["ks", "wiener", "mrlens"] {
        let (rec, h) =
            wlmap_io::read_reconstruction_fits(&out.join(format!("kappa_{m}.fits"))).unwrap();
        assert_eq!(rec.n_planes(), 1);
        let text = |k: &str| {
            wlmap_io::find_card(&h, k)
                .unwrap_or_else(|| panic!("kappa_{m}.fits: {k} missing"))
                .value
                .clone()
        };
        assert_eq!(
            text("CTYPE1"),
            wlmap_io::HeaderValue::Str("RA---TAN".into())
        );
        assert_eq!(
            text("CTYPE2"),
            wlmap_io::HeaderValue::Str("DEC--TAN".into())
        );
        let wcs = wlmap_io::TanWcs::from_cards(&h).unwrap();
        let (ra, dec) = wcs.projection.centre_deg();
        assert!(
            (ra - 150.1).abs() < 0.2 && (dec - 2.2).abs() < 0.2,
            "({ra}, {dec})"
        );
        // +x towards decreasing RA, 0.5′ pixels.
        assert!(
            (wcs.cdelt_deg[0] + 0.5 / 60.0).abs() < 1e-12,
            "{:?}",
            wcs.cdelt_deg
        );
        assert!(wlmap_io::find_card(&h, "CODEVER").is_some());
    }

    // The sign test: three rows, and flipping both signs negates the mean E S/N (KS is
    // linear and the rotation angles are the same, so to the printed digits).
    let sign_rows: Vec<Vec<&str>> = summary
        .lines()
        .filter(|l| l.starts_with("| e"))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    assert_eq!(sign_rows.len(), 3, "{summary}");
    assert!(sign_rows[0][1].contains("standard"), "{summary}");
    let e: Vec<f64> = sign_rows.iter().map(|r| r[3].parse().unwrap()).collect();
    assert!(e[0] > 0.0, "standard mean E S/N {}", e[0]);
    assert_eq!(e[1], -e[0]);
    assert!(
        summary.contains("2 rotated-noise realisations"),
        "{summary}"
    );
    // The printed summary is the file.
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim_end(),
        summary.trim_end()
    );
}

#[test]
fn cosmos_with_a_missing_data_dir_fails_cleanly_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let missing = d.path().join("no_cosmos_here");
    let o = run(&[
        "cosmos",
        "--data",
        missing.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_fails_with(&o, &["error:", "no_cosmos_here", "cosmos_shapes.fits"]);
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn cosmos_with_zero_realisations_names_the_option_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = run(&[
        "cosmos",
        "--data",
        cosmos_data().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--realisations",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_fails_with(&o, &["realisations", ">= 1"]);
    assert!(!out.exists());
}
