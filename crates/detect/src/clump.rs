//! The clump table and label map returned by ClumpFind (`docs/methods/clumpfind.md` §10).

use ndarray::Array3;

/// One clump. Coordinates are 0-based pixel indices ordered (x, y, plane); in 2D the plane
/// entry is 0 for positions and boxes and 0.0 for centroids and sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct Clump {
    /// Label in [`ClumpResult::labels`], 1 … N by decreasing peak value.
    pub id: u32,
    /// Number of pixels.
    pub npix: usize,
    /// Peak value.
    pub peak_value: f64,
    /// Peak pixel (x, y, p); on a plateau the first plateau pixel CUPID's scan met.
    pub peak_pos: [usize; 3],
    /// Σ w r / Σ w with the configured weights ([`crate::CentroidWeight`]).
    pub centroid: [f64; 3],
    /// Σ (v − v_min) r / Σ (v − v_min), v_min the clump's smallest value (CUPID's centroid);
    /// the plain mean position if every pixel has the same value.
    pub centroid_background_subtracted: [f64; 3],
    /// Σ v over the clump's pixels.
    pub sum: f64,
    /// Smallest (x, y, p) of the bounding box (inclusive).
    pub bbox_min: [usize; 3],
    /// Largest (x, y, p) of the bounding box (inclusive).
    pub bbox_max: [usize; 3],
    /// Whether a pixel lies at index 0 or N−1 of an axis (the plane axis only in 3D).
    pub touches_edge: bool,
    /// Weighted RMS extent per axis, √(Σ w (r − c)² / Σ w), with the configured weights and
    /// `c` = [`Clump::centroid`].
    pub size: [f64; 3],
}

/// The output of ClumpFind.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpResult {
    /// 2 for maps, 3 for cubes.
    pub ndim: usize,
    /// Labels `[plane][y][x]` (one plane for 2D maps): 0 = in no clump, else [`Clump::id`].
    pub labels: Array3<u32>,
    /// Surviving clumps, `clumps[k].id == k + 1`, non-increasing `peak_value`.
    pub clumps: Vec<Clump>,
    /// Number of contour levels K that were in force (0 when nothing reached T_low).
    pub n_levels: usize,
}
