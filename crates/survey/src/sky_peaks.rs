//! Peaks of a mass map on the sky: detections (pixel centroids) with their RA/Dec through the
//! map's TAN WCS, and the `peaks_<method>.csv` table.

use ndarray::{Array2, Axis};
use std::fmt::Write as _;
use wlmap_core::{Plane, Quantity, Reconstruction};
use wlmap_detect::Detection;
use wlmap_io::TanWcs;

/// One peak: centroid in 0-based pixel coordinates and on the sky, height and size.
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
            SkyPeak {
                x: d.x,
                y: d.y,
                ra_deg: ra,
                dec_deg: dec,
                peak: d.peak,
                npix: d.npix,
            }
        })
        .collect()
}

/// The `peaks_<method>.csv` table: header `id,x,y,ra_deg,dec_deg,peak,npix`, one row per
/// peak, ids from 1; pixels to 3 decimals, degrees to 6 (≈ 0.004″), peak to 4.
pub fn peaks_csv(peaks: &[SkyPeak]) -> String {
    let mut csv = String::from("id,x,y,ra_deg,dec_deg,peak,npix\n");
    for (i, p) in peaks.iter().enumerate() {
        let _ = writeln!(
            csv,
            "{},{:.3},{:.3},{:.6},{:.6},{:.4},{}",
            i + 1,
            p.x,
            p.y,
            p.ra_deg,
            p.dec_deg,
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
        let d = |x: f64, y: f64| Detection {
            x,
            y,
            plane: None,
            z: None,
            peak: 4.5,
            npix: 6,
            sum: 20.0,
        };
        // The tangent point sits at the grid centre ((nx − 1)/2, (ny − 1)/2) = (5, 4).
        let p = sky_peaks(&[d(5.0, 4.0), d(6.0, 4.0)], &wcs);
        assert!((p[0].ra_deg - 150.0).abs() < 1e-12 && (p[0].dec_deg - 2.0).abs() < 1e-12);
        // +x is towards decreasing RA.
        assert!(p[1].ra_deg < p[0].ra_deg);
        let csv = peaks_csv(&p);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "id,x,y,ra_deg,dec_deg,peak,npix");
        assert_eq!(lines[1], "1,5.000,4.000,150.000000,2.000000,4.5000,6");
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
