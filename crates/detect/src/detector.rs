//! The detector trait and what a detector returns.

use crate::{clumpfind_2d, clumpfind_3d, ClumpFindParams, ClumpResult};
use ndarray::{Array3, Axis};
use wlmap_core::{Error, Plane, Quantity, Reconstruction, Result};

/// One detected peak (a clump of the reconstructed map), located twice, in 0-based pixel
/// coordinates: by the value-weighted centroid of its pixels (`x`, `y`, `plane`; what the
/// study's true/false rule uses, `docs/methods/study.md` §1.1) and by its maximum (`peak_x`,
/// `peak_y`, `peak_plane`; what the COSMOS cross-match uses, since the centroid of a large or
/// lopsided clump can lie far from its maximum).
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Centroid x (pixels).
    pub x: f64,
    /// Centroid y (pixels).
    pub y: f64,
    /// Centroid plane coordinate (0-based plane index, fractional) for 3D reconstructions.
    pub plane: Option<f64>,
    /// Redshift of the centroid plane coordinate ([`plane_redshift`]) for 3D reconstructions.
    pub z: Option<f64>,
    /// x of the clump's peak pixel, where its largest map value lies (on equal values the
    /// first in memory order).
    pub peak_x: usize,
    /// y of the peak pixel.
    pub peak_y: usize,
    /// Plane of the peak pixel for 3D reconstructions.
    pub peak_plane: Option<usize>,
    /// Redshift of the peak plane's centre ([`plane_redshift`]) for 3D reconstructions.
    pub peak_z: Option<f64>,
    /// Largest map value (κ or δ) in the clump: the value at the peak pixel.
    pub peak: f64,
    /// Number of pixels (voxels) of the clump.
    pub npix: usize,
    /// Σ κ or Σ δ over the clump's pixels (integrated signal, e.g. a GLIMPSE mass proxy).
    pub sum: f64,
}

/// A peak finder on reconstructed maps, with parameters validated at construction.
pub trait Detector: Send + Sync {
    /// Registry name (`"support-clumps"`, `"clumps"`, `"snr-clumps"`).
    fn name(&self) -> &str;

    /// The parameter values in force, as `(key, value)` pairs, for output headers and
    /// manifests.
    fn parameters(&self) -> Vec<(String, String)>;

    /// Detections in `rec`, ordered by decreasing clump peak.
    fn detect(&self, rec: &Reconstruction) -> Result<Vec<Detection>>;
}

/// Redshift of a fractional plane coordinate `p` (0-based): linear interpolation between the
/// plane mid-redshifts (z_lo + z_hi)/2, constant beyond the first and last mids. For regular
/// planes of width Δz this is z = z_lo(0) + (p + ½)Δz (`docs/methods/clumpfind.md` §10). `None`
/// without planes or for a non-finite `p`.
pub fn plane_redshift(planes: &[Plane], p: f64) -> Option<f64> {
    if planes.is_empty() || !p.is_finite() {
        return None;
    }
    let last = planes.len() - 1;
    if p <= 0.0 {
        return Some(planes[0].z_mid());
    }
    if p >= last as f64 {
        return Some(planes[last].z_mid());
    }
    let j = p.floor() as usize;
    let t = p - j as f64;
    Some((1.0 - t) * planes[j].z_mid() + t * planes[j + 1].z_mid())
}

/// Whether detections in `rec` carry a plane coordinate and redshift: density cubes and any
/// map with more than one plane.
pub(crate) fn is_volumetric(rec: &Reconstruction) -> bool {
    rec.n_planes() > 1 || rec.quantity == Quantity::DensityContrast
}

/// Lower-case name of a ClumpFind split rule, as written in parameters and headers.
pub(crate) fn variant_name(v: crate::Variant) -> &'static str {
    match v {
        crate::Variant::Apj => "apj",
        crate::Variant::Idl => "idl",
    }
}

/// The ClumpFind settings every detector shares (`min_pix`, `variant`, `connectivity`), as
/// `(key, value)` pairs for headers; unset values are the dimension-dependent defaults (`auto`).
pub(crate) fn clumpfind_parameters(
    min_pix: Option<usize>,
    variant: crate::Variant,
    connectivity: Option<u32>,
) -> [(String, String); 3] {
    [
        (
            "min_pix".into(),
            min_pix.map_or("auto".into(), |m| m.to_string()),
        ),
        ("variant".into(), variant_name(variant).into()),
        (
            "connectivity".into(),
            connectivity.map_or("auto".into(), |c| c.to_string()),
        ),
    ]
}

/// Checks that `rec.planes` describes every plane of `rec.map`.
pub(crate) fn check_planes(rec: &Reconstruction) -> Result<()> {
    if rec.planes.len() != rec.n_planes() {
        return Err(Error::Shape(format!(
            "the reconstruction has {} planes in its map but {} plane redshift ranges",
            rec.n_planes(),
            rec.planes.len()
        )));
    }
    Ok(())
}

/// Runs ClumpFind on `values` `[plane][y][x]`: as a 2D map when it has one plane, as a cube
/// otherwise.
pub(crate) fn clumpfind_planes(
    values: &Array3<f64>,
    valid: Option<&Array3<bool>>,
    params: &ClumpFindParams,
) -> Result<ClumpResult> {
    if values.shape()[0] == 1 {
        clumpfind_2d(
            values.index_axis(Axis(0), 0),
            valid.map(|v| v.index_axis(Axis(0), 0)),
            params,
        )
    } else {
        clumpfind_3d(values.view(), valid.map(|v| v.view()), params)
    }
}

/// Detections from a ClumpFind result on the map of `rec` itself.
pub(crate) fn detections_from_clumps(result: &ClumpResult, rec: &Reconstruction) -> Vec<Detection> {
    let volumetric = is_volumetric(rec);
    result
        .clumps
        .iter()
        .map(|c| {
            let plane = volumetric.then_some(c.centroid[2]);
            let peak_plane = volumetric.then_some(c.peak_pos[2]);
            Detection {
                x: c.centroid[0],
                y: c.centroid[1],
                plane,
                z: plane.and_then(|p| plane_redshift(&rec.planes, p)),
                peak_x: c.peak_pos[0],
                peak_y: c.peak_pos[1],
                peak_plane,
                peak_z: peak_plane.and_then(|p| plane_redshift(&rec.planes, p as f64)),
                peak: c.peak_value,
                npix: c.npix,
                sum: c.sum,
            }
        })
        .collect()
}

/// Default minimum clump size when a detector's `min_pix` is not set (`docs/methods/clumpfind.md`
/// §11, following Williams' IDL programs): 20 pixels in 2D, 6 voxels in 3D.
pub(crate) fn default_min_pix(n_planes: usize) -> usize {
    if n_planes > 1 {
        6
    } else {
        20
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_planes_give_z_lo_plus_half_a_plane() {
        let dz = 0.1;
        let planes: Vec<Plane> = (0..20)
            .map(|i| Plane {
                z_lo: 0.05 + i as f64 * dz,
                z_hi: 0.05 + (i + 1) as f64 * dz,
            })
            .collect();
        for p in [0.0, 0.3, 4.5, 12.25, 19.0] {
            let want = 0.05 + (p + 0.5) * dz;
            // Interpolation between mids reproduces the linear formula up to rounding of the
            // plane edges (a few ulp of z ≈ 2).
            assert!((plane_redshift(&planes, p).unwrap() - want).abs() < 1e-12);
        }
    }

    #[test]
    fn irregular_planes_interpolate_mid_redshifts() {
        let planes = [
            Plane {
                z_lo: 0.0,
                z_hi: 0.2,
            },
            Plane {
                z_lo: 0.2,
                z_hi: 0.6,
            },
        ];
        assert_eq!(plane_redshift(&planes, 0.0), Some(0.1));
        assert_eq!(plane_redshift(&planes, 1.0), Some(0.4));
        assert!((plane_redshift(&planes, 0.5).unwrap() - 0.25).abs() < 1e-15);
        assert_eq!(plane_redshift(&[], 0.5), None);
    }
}
