//! The shear sign convention tested on real data (issue acceptance): the COSMOS HST catalogue
//! binned with the default orientation (+x towards decreasing RA) and e1, e2 unchanged gives
//! a clearly positive mean E-mode S/N at the X-ray clusters with M500 > 2×10¹³ M☉ and z < 1,
//! a B-mode mean consistent with zero, and flipping the signs makes the E mean negative.
//!
//! S/N maps: KS + Gaussian (σ = 1.5′) on 1′ pixels; the noise σ of each pixel is the RMS over
//! 24 realisations with every galaxy's ellipticity rotated by a random angle
//! (`BinnedCatalog::rotated_noise`), for E and B separately.

use ndarray::{Array2, Axis};
use std::path::PathBuf;
use wlmap_io::{bin_catalog, map_value_at, read_catalog, read_numeric_rows, CatalogConfig};

fn data(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/data/cosmos")).join(name)
}

/// (RA, Dec) of the X-ray clusters with M500 > 2×10¹³ M☉ and z < 1 (columns 1, 2, 6, 7 of
/// `xray_clusters.txt`: RA, Dec, z, M500 in 10¹³ M☉).
fn massive_clusters() -> Vec<(f64, f64)> {
    read_numeric_rows(&data("xray_clusters.txt"))
        .unwrap()
        .into_iter()
        .filter(|r| r[7] > 2.0 && r[6] < 1.0)
        .map(|r| (r[1], r[2]))
        .collect()
}

struct Snr {
    mean_e: f64,
    mean_b: f64,
    n: usize,
}

fn snr_at_clusters(e1_sign: i64, e2_sign: i64) -> Snr {
    let cfg = CatalogConfig {
        weight_column: Some("weight".into()),
        e1_sign: Some(e1_sign),
        e2_sign: Some(e2_sign),
        pixel_arcmin: 1.0,
        source_z: Some(1.0),
        ..CatalogConfig::default()
    };
    let cat = read_catalog(&data("cosmos_shapes.fits.gz"), &cfg).unwrap();
    let binned = bin_catalog(&cat, &cfg).unwrap();
    let table = wlmap_study::registry::table_from_assignments(&[
        "name=ks".to_string(),
        "smoothing_arcmin=1.5".to_string(),
    ])
    .unwrap();
    let ks = wlmap_study::registry::build_reconstructor(&table).unwrap();
    let plan = ks.plan(&binned.shear.survey).unwrap();
    let maps = |d: &wlmap_core::ShearMaps| {
        let r = plan.reconstruct(d).unwrap();
        (
            r.map.index_axis(Axis(0), 0).to_owned(),
            r.kappa_b.unwrap().index_axis(Axis(0), 0).to_owned(),
        )
    };
    let (ke, kb) = maps(binned.data());
    let n_real = 24;
    let mut ve = Array2::<f64>::zeros(ke.dim());
    let mut vb = Array2::<f64>::zeros(ke.dim());
    for r in 0..n_real {
        let (ne, nb) = maps(&binned.rotated_noise(1000 + r));
        ve += &(&ne * &ne);
        vb += &(&nb * &nb);
    }
    let se = ke.clone() / ve.mapv(|v| (v / n_real as f64).sqrt());
    let sb = kb.clone() / vb.mapv(|v| (v / n_real as f64).sqrt());
    let (mut e, mut b, mut n) = (0.0, 0.0, 0);
    for (ra, dec) in massive_clusters() {
        if let (Some(x), Some(y)) = (
            map_value_at(se.view(), &binned.wcs, ra, dec),
            map_value_at(sb.view(), &binned.wcs, ra, dec),
        ) {
            if x.is_finite() && y.is_finite() {
                e += x;
                b += y;
                n += 1;
            }
        }
    }
    Snr {
        mean_e: e / n as f64,
        mean_b: b / n as f64,
        n,
    }
}

#[test]
fn cosmos_x_ray_clusters_have_positive_e_mode_and_null_b_mode() {
    let ok = snr_at_clusters(1, 1);
    let flipped = snr_at_clusters(-1, -1);
    let e2_flipped = snr_at_clusters(1, -1);
    eprintln!(
        "COSMOS, {} clusters: standard mean S/N E = {:.3}, B = {:.3}; e1,e2 flipped E = {:.3}, B = {:.3}; e2 only flipped E = {:.3}, B = {:.3}",
        ok.n, ok.mean_e, ok.mean_b, flipped.mean_e, flipped.mean_b, e2_flipped.mean_e, e2_flipped.mean_b
    );
    // 29 clusters pass the cuts; those beyond the edge of the ACS footprint (e.g. Dec < 1.57°)
    // have no map value and are skipped.
    assert!(ok.n >= 20, "only {} clusters inside the map", ok.n);
    // Pure-noise S/N values have unit variance by construction, so the mean over n clusters
    // has a standard error of 1/√n (≈ 0.19; clusters closer than the smoothing scale make it
    // somewhat larger, which the 3σ/2.5σ margins absorb).
    let se = 1.0 / (ok.n as f64).sqrt();
    assert!(
        ok.mean_e > 3.0 * se,
        "E-mode mean S/N {} not clearly positive",
        ok.mean_e
    );
    assert!(
        ok.mean_b.abs() < 2.5 * se,
        "B-mode mean S/N {} not consistent with 0",
        ok.mean_b
    );
    // Flipping both signs negates γ and therefore κ_E and κ_B exactly.
    assert!(flipped.mean_e < -3.0 * se);
    assert!((flipped.mean_e + ok.mean_e).abs() < 1e-9 && (flipped.mean_b + ok.mean_b).abs() < 1e-9);
}
