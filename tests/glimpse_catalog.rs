//! The tomographic catalogue path on the GLIMPSE example catalogue
//! (`data/glimpse_example/cat_3_0.fits`): equal-count photo-z bins with their own n(z),
//! and the orientation of the catalogue's shear tested on its noiseless columns (pure E mode
//! only in the right frame).

use ndarray::Axis;
use std::path::PathBuf;
use wlmap_io::{bin_catalog, read_catalog, CatalogConfig, Orientation};

fn catalogue() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/glimpse_example/cat_3_0.fits"
    ))
}

/// The example's own binning (`wlmap_survey::glimpse_catalog_config`: 5 bins, 0.5′ pixels) with
/// the orientation under test.
fn config(orientation: Orientation, e1: &str, e2: &str) -> CatalogConfig {
    CatalogConfig {
        orientation,
        ..wlmap_survey::glimpse_catalog_config(e1, e2, 5, 0.5, None)
    }
}

#[test]
fn photo_z_bins_hold_equal_counts_with_increasing_mean_redshift() {
    let c = config(Orientation::RaIncreasing, "e1n_gal", "e2n_gal");
    let b = bin_catalog(&read_catalog(&catalogue(), &c).unwrap(), &c).unwrap();
    let n = b.report.n_used;
    assert_eq!(n, b.report.n_rows, "every galaxy is binned");
    // The rank rule of equal-count edges: counts differ by at most one (no tied photo-z).
    for &k in &b.report.per_bin {
        assert!(k.abs_diff(n / 5) <= 1, "{:?}", b.report.per_bin);
    }
    let z: Vec<f64> = b.shear.survey.bins.iter().map(|b| b.mean_z()).collect();
    assert!(z.windows(2).all(|w| w[1] > w[0]), "{z:?}");
    // 10' x 10' at 0.5': 20 x 20 pixels.
    let g = b.shear.survey.grid;
    assert_eq!((g.nx, g.ny), (20, 20));
}

/// B/E power ratio of the KS map of the (projected) noiseless shear.
fn b_over_e(orientation: Orientation) -> f64 {
    let c = CatalogConfig {
        sigma_e: Some(0.3),
        ..config(orientation, "e1_gal", "e2_gal")
    };
    let b = bin_catalog(&read_catalog(&catalogue(), &c).unwrap(), &c).unwrap();
    let t = wlmap_study::registry::table_from_assignments(&[
        "name=ks".into(),
        "smoothing_arcmin=0.5".into(),
    ])
    .unwrap();
    let ks = wlmap_study::registry::build_reconstructor(&t).unwrap();
    let rec = ks
        .plan(&b.shear.survey)
        .unwrap()
        .reconstruct(b.data())
        .unwrap();
    let e = rec.map.index_axis(Axis(0), 0).mapv(|v| v * v).sum();
    let bb = rec.kappa_b.unwrap().mapv(|v| v * v).sum();
    bb / e
}

#[test]
fn noiseless_shear_is_e_mode_with_ra_along_plus_x() {
    // The catalogue's flat (ra, dec) frame has its e1, e2 defined with +ra along +x. In that
    // frame the noiseless shear gives (almost) no B mode — what remains comes from binning
    // and the masked pixels; in the mirrored frame e2 has the wrong sign, which mixes E into
    // B (a spin-4 modulation cos 4φ of the E signal, ~ half of it for a cluster).
    let right = b_over_e(Orientation::RaIncreasing);
    let wrong = b_over_e(Orientation::RaDecreasing);
    eprintln!("B/E power: ra_increasing {right:.4}, ra_decreasing {wrong:.4}");
    assert!(right < 0.05, "B/E = {right}");
    assert!(wrong > 4.0 * right, "B/E = {wrong} vs {right}");
}
