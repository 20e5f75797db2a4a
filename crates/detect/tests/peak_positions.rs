//! Every detector reports the clump's peak pixel (its maximum) beside the value-weighted
//! centroid: on a lopsided clump (a sharp peak with a broad wing on one side) the two differ
//! by several pixels, and the peak pixel is the map's maximum.

use ndarray::Array3;
use wlmap_core::{Plane, Quantity, Reconstruction};
use wlmap_detect::{
    Clumps, ClumpsParams, Detection, Detector, SnrClumps, SnrClumpsParams, SupportClumps,
    SupportClumpsParams,
};

const PEAK: (usize, usize) = (12, 20);

/// A sharp Gaussian at PEAK (amplitude 1, σ = 1.5 px) on a broad elongated wing centred 10 px
/// to its right (amplitude 0.4, σ = 6 × 2 px): one connected clump above 0.05 whose centroid
/// lies several pixels right of the maximum.
fn lopsided(x: usize, y: usize) -> f64 {
    let (x, y) = (x as f64, y as f64);
    let (px, py) = (PEAK.0 as f64, PEAK.1 as f64);
    let sharp = (-((x - px).powi(2) + (y - py).powi(2)) / (2.0 * 1.5 * 1.5)).exp();
    let wing = 0.4 * (-((x - px - 10.0).powi(2) / 72.0) - (y - py).powi(2) / 8.0).exp();
    sharp + wing
}

fn map_2d() -> Reconstruction {
    let map = Array3::from_shape_fn((1, 40, 48), |(_, y, x)| lopsided(x, y));
    let mut rec = Reconstruction::new(
        Quantity::Convergence,
        vec![Plane {
            z_lo: 0.0,
            z_hi: 2.0,
        }],
        map,
    );
    rec.noise_sigma = Some(vec![0.01]);
    rec.support = Some(rec.map.mapv(|v| v > 0.2));
    rec
}

fn check_one_lopsided_clump(name: &str, dets: &[Detection]) {
    assert_eq!(dets.len(), 1, "{name}: {dets:?}");
    let d = &dets[0];
    assert_eq!((d.peak_x, d.peak_y), PEAK, "{name}");
    assert_eq!(d.peak, lopsided(PEAK.0, PEAK.1), "{name}");
    assert!(
        d.x - PEAK.0 as f64 > 2.0 && (d.y - PEAK.1 as f64).abs() < 1e-9,
        "{name}: centroid ({}, {}) should lie right of the peak",
        d.x,
        d.y
    );
}

#[test]
fn every_detector_reports_the_peak_pixel_beside_the_centroid() {
    let rec = map_2d();
    let clumps = Clumps::new(ClumpsParams {
        min_level: 0.05,
        delta: 10.0,
        min_pix: Some(1),
        ..ClumpsParams::default()
    })
    .unwrap();
    check_one_lopsided_clump("clumps", &clumps.detect(&rec).unwrap());
    let snr = SnrClumps::new(SnrClumpsParams {
        k: 5.0,
        delta_sigma: 1000.0,
        min_pix: Some(1),
        ..SnrClumpsParams::default()
    })
    .unwrap();
    check_one_lopsided_clump("snr-clumps", &snr.detect(&rec).unwrap());
    let support = SupportClumps::new(SupportClumpsParams {
        kappa_floor: 0.05,
        delta: Some(10.0),
        min_pix: Some(1),
        ..SupportClumpsParams::default()
    })
    .unwrap();
    check_one_lopsided_clump("support-clumps", &support.detect(&rec).unwrap());
}

#[test]
fn cube_detections_give_the_peak_plane_and_its_redshift() {
    // The lopsided clump in plane 2 of 4 planes of Δz = 0.25; a weaker copy in plane 3.
    let map = Array3::from_shape_fn((4, 40, 48), |(p, y, x)| match p {
        2 => 2.0 * lopsided(x, y),
        3 => 0.6 * lopsided(x, y),
        _ => 0.0,
    });
    let planes = (0..4)
        .map(|p| Plane {
            z_lo: 0.25 * p as f64,
            z_hi: 0.25 * (p + 1) as f64,
        })
        .collect();
    let rec = Reconstruction::new(Quantity::DensityContrast, planes, map);
    let clumps = Clumps::new(ClumpsParams {
        min_level: 0.1,
        delta: 100.0,
        min_pix: Some(1),
        ..ClumpsParams::default()
    })
    .unwrap();
    let dets = clumps.detect(&rec).unwrap();
    assert_eq!(dets.len(), 1, "{dets:?}");
    let d = &dets[0];
    assert_eq!(
        (d.peak_x, d.peak_y, d.peak_plane),
        (PEAK.0, PEAK.1, Some(2))
    );
    assert_eq!(d.peak_z, Some(0.625));
    // The centroid's plane lies between the two planes, nearer the stronger.
    let plane = d.plane.unwrap();
    assert!(plane > 2.0 && plane < 2.5, "{plane}");
}
