//! Peaks of a mass map on the sky: detections (centroid and peak pixel) with their RA/Dec
//! through the map's TAN WCS, and the `peaks_<method>.csv` table.

use ndarray::{Array2, Axis};
use std::fmt::Write as _;
use wlmap_core::{Plane, Quantity, Reconstruction};
use wlmap_detect::Detection;
use wlmap_io::TanWcs;

/// One peak: centroid and peak pixel (the clump's maximum) in 0-based pixel coordinates and
/// on the sky, height and size. The X-ray cross-match uses the peak pixel
/// ([`crate::match_xray_groups`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyPeak {
    /// Centroid x (pixels).
    pub x: f64,
    /// Centroid y (pixels).
    pub y: f64,
    /// RA of the centroid (deg), [`TanWcs::pixel_to_world`].
    pub ra_deg: f64,
    /// Dec of the centroid (deg).
    pub dec_deg: f64,
    /// Peak pixel x.
    pub peak_x: usize,
    /// Peak pixel y.
    pub peak_y: usize,
    /// RA of the peak pixel's centre (deg).
    pub peak_ra_deg: f64,
    /// Dec of the peak pixel's centre (deg).
    pub peak_dec_deg: f64,
    /// Peak value of the clump (S/N for the linear maps, κ for MRLens).
    pub peak: f64,
    /// Pixels of the clump.
    pub npix: usize,
}

/// The detections `dets` (in the detector's order) placed on the sky by `wcs`.
pub fn sky_peaks(dets: &[Detection], wcs: &TanWcs) -> Vec<SkyPeak> {
    dets.iter()
        .map(|d| {
            let (ra, dec) = wcs.pixel_to_world(d.x, d.y);
            let (peak_ra, peak_dec) = wcs.pixel_to_world(d.peak_x as f64, d.peak_y as f64);
            SkyPeak {
                x: d.x,
                y: d.y,
                ra_deg: ra,
                dec_deg: dec,
                peak_x: d.peak_x,
                peak_y: d.peak_y,
                peak_ra_deg: peak_ra,
                peak_dec_deg: peak_dec,
                peak: d.peak,
                npix: d.npix,
            }
        })
        .collect()
}

/// The `peaks_<method>.csv` table: header
/// `id,x,y,ra_deg,dec_deg,peak_x,peak_y,peak_ra_deg,peak_dec_deg,peak_<unit>,npix` (centroid,
/// then peak pixel; `unit` names the map's value, `snr` or `kappa`), one row per peak, ids
/// from 1; centroid pixels to 3 decimals, degrees to 6 (≈ 0.004″), peak height to 4.
pub fn peaks_csv(peaks: &[SkyPeak], unit: &str) -> String {
    let mut csv =
        format!("id,x,y,ra_deg,dec_deg,peak_x,peak_y,peak_ra_deg,peak_dec_deg,peak_{unit},npix\n");
    for (i, p) in peaks.iter().enumerate() {
        let _ = writeln!(
            csv,
            "{},{:.3},{:.3},{:.6},{:.6},{},{},{:.6},{:.6},{:.4},{}",
            i + 1,
            p.x,
            p.y,
            p.ra_deg,
            p.dec_deg,
            p.peak_x,
            p.peak_y,
            p.peak_ra_deg,
            p.peak_dec_deg,
            p.peak,
            p.npix
        );
    }
    csv
}

/// An S/N map as a one-plane convergence "reconstruction" of unit noise σ, so that the
/// `snr-clumps` detector (threshold k σ) finds the clumps with S/N > k. Undefined S/N (NaN,
/// pixels no galaxy reaches) is set to 0, below any threshold.
pub fn snr_as_reconstruction(snr: &Array2<f64>) -> Reconstruction {
    let mut r = Reconstruction::new(
        Quantity::Convergence,
        vec![Plane {
            z_lo: 0.0,
            z_hi: 4.0,
        }],
        snr.mapv(|v| if v.is_finite() { v } else { 0.0 })
            .insert_axis(Axis(0)),
    );
    r.noise_sigma = Some(vec![1.0]);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::Grid;
    use wlmap_io::{Orientation, TanProjection};

    #[test]
    fn the_tangent_point_pixel_maps_to_the_centre_and_the_table_has_one_row_per_peak() {
        let grid = Grid::new(11, 9, 0.5).unwrap();
        let wcs = TanWcs::for_grid(
            TanProjection::new(150.0, 2.0).unwrap(),
            &grid,
            Orientation::RaDecreasing,
        );
        let d = |x: f64, y: f64, peak_x: usize| Detection {
            x,
            y,
            plane: None,
            z: None,
            peak_x,
            peak_y: 4,
            peak_plane: None,
            peak_z: None,
            peak: 4.5,
            npix: 6,
            sum: 20.0,
        };
        // The tangent point sits at the grid centre ((nx − 1)/2, (ny − 1)/2) = (5, 4).
        let p = sky_peaks(&[d(5.0, 4.0, 6), d(6.0, 4.0, 5)], &wcs);
        assert!((p[0].ra_deg - 150.0).abs() < 1e-12 && (p[0].dec_deg - 2.0).abs() < 1e-12);
        // +x is towards decreasing RA; the peak pixel is placed like the centroid.
        assert!(p[1].ra_deg < p[0].ra_deg);
        assert_eq!(
            (p[0].peak_ra_deg, p[0].peak_dec_deg),
            (p[1].ra_deg, p[1].dec_deg)
        );
        assert_eq!(
            (p[1].peak_ra_deg, p[1].peak_dec_deg),
            (p[0].ra_deg, p[0].dec_deg)
        );
        let csv = peaks_csv(&p, "snr");
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "id,x,y,ra_deg,dec_deg,peak_x,peak_y,peak_ra_deg,peak_dec_deg,peak_snr,npix"
        );
        assert_eq!(
            lines[1],
            format!(
                "1,5.000,4.000,150.000000,2.000000,6,4,{:.6},2.000000,4.5000,6",
                p[1].ra_deg
            )
        );
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn snr_reconstruction_has_unit_noise_and_zeroes_undefined_pixels() {
        let snr = Array2::from_shape_vec((1, 3), vec![1.0, f64::NAN, 5.0]).unwrap();
        let r = snr_as_reconstruction(&snr);
        assert_eq!(r.noise_sigma, Some(vec![1.0]));
        assert_eq!(
            r.map.iter().copied().collect::<Vec<_>>(),
            vec![1.0, 0.0, 5.0]
        );
    }
}
