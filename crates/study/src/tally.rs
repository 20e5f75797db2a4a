//! Per-task results: integer counts, histograms and fixed-order sums that merge exactly.

use serde::{Deserialize, Serialize};
use wlmap_stats::Histogram;

/// Number of redshift-histogram bins on [0, z_hist_max): one per default GLIMPSE lens plane
/// (Δz = 0.1). Finer bins than the planes leave every other bar nearly empty, because the
/// centroid redshift of a clump one or two planes thick sits at a plane centre or edge.
pub const Z_HIST_BINS: usize = 20;
/// Upper edge of the redshift histograms.
pub const Z_HIST_MAX: f64 = 2.0;

/// One detection as recorded (optional) in a task file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionRecord {
    /// Realisation index.
    pub realisation: u64,
    /// Centroid x (pixels).
    pub x: f64,
    /// Centroid y (pixels).
    pub y: f64,
    /// Centroid redshift (3D methods).
    pub z: Option<f64>,
    /// Peak pixel x: where the clump's largest value lies (absent in files written before
    /// peak positions were recorded).
    #[serde(default)]
    pub peak_x: Option<usize>,
    /// Peak pixel y.
    #[serde(default)]
    pub peak_y: Option<usize>,
    /// Redshift of the peak plane (3D methods).
    #[serde(default)]
    pub peak_z: Option<f64>,
    /// Peak value.
    pub peak: f64,
    /// Pixels (voxels) in the clump.
    pub npix: usize,
    /// Sum of the map over the clump.
    pub sum: f64,
    /// `true`, `false` or `discarded` (false detection near an edge).
    pub class: String,
}

/// Everything a study accumulates for one (field, method) over a set of realisations.
/// Counts are integers and float sums are accumulated in realisation order within a task and in
/// task order across tasks, so merged results are bit-identical whatever the thread count or
/// shard layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Realisations processed.
    pub realisations: u64,
    /// Realisations with at least one true detection.
    pub detected: u64,
    /// Total true detections.
    pub true_detections: u64,
    /// Total false detections (after the edge cut).
    pub false_detections: u64,
    /// False detections with z ≤ z_max (3D methods; equal to `false_detections` in 2D).
    pub false_detections_zcut: u64,
    /// Realisations with at least one true detection at z ≤ z_max.
    pub detected_zcut: u64,
    /// False detections discarded for lying near an edge.
    pub discarded_edge: u64,
    /// Histogram over realisations of the number of false detections per map (0 … 63, overflow).
    pub false_per_map: Histogram,
    /// Centroid x of every detection (pixels, one bin per pixel).
    pub hist_x: Histogram,
    /// Centroid y of every detection.
    pub hist_y: Histogram,
    /// Redshift of true detections (3D).
    pub hist_z_true: Histogram,
    /// Redshift of false detections (3D).
    pub hist_z_false: Histogram,
    /// Sums over true detections of (x, y, z, peak, sum) and of their squares.
    pub true_sums: [f64; 5],
    /// Sums of squares matching `true_sums`.
    pub true_sums_sq: [f64; 5],
    /// Σ over realisations of the reconstructed map, `[plane][y][x]` flattened (only for the
    /// mean-map fields).
    pub map_sum: Option<Vec<f64>>,
    /// Every detection, if the study records them.
    pub detections: Option<Vec<DetectionRecord>>,
}

impl Tally {
    /// An empty tally for an `nx × ny` grid.
    pub fn new(nx: usize, ny: usize) -> Self {
        Tally {
            realisations: 0,
            detected: 0,
            true_detections: 0,
            false_detections: 0,
            false_detections_zcut: 0,
            detected_zcut: 0,
            discarded_edge: 0,
            false_per_map: Histogram::new(0.0, 64.0, 64),
            hist_x: Histogram::new(-0.5, nx as f64 - 0.5, nx),
            hist_y: Histogram::new(-0.5, ny as f64 - 0.5, ny),
            hist_z_true: Histogram::new(0.0, Z_HIST_MAX, Z_HIST_BINS),
            hist_z_false: Histogram::new(0.0, Z_HIST_MAX, Z_HIST_BINS),
            true_sums: [0.0; 5],
            true_sums_sq: [0.0; 5],
            map_sum: None,
            detections: None,
        }
    }

    /// Adds `other` (a later task) to `self`. Returns an error message if the binning or the
    /// optional parts disagree.
    pub fn merge(&mut self, other: &Tally) -> Result<(), String> {
        let was_empty = self.realisations == 0;
        self.realisations += other.realisations;
        self.detected += other.detected;
        self.true_detections += other.true_detections;
        self.false_detections += other.false_detections;
        self.false_detections_zcut += other.false_detections_zcut;
        self.detected_zcut += other.detected_zcut;
        self.discarded_edge += other.discarded_edge;
        for (a, b) in [
            (&mut self.false_per_map, &other.false_per_map),
            (&mut self.hist_x, &other.hist_x),
            (&mut self.hist_y, &other.hist_y),
            (&mut self.hist_z_true, &other.hist_z_true),
            (&mut self.hist_z_false, &other.hist_z_false),
        ] {
            if !a.merge(b) {
                return Err("histograms with different binning".into());
            }
        }
        for i in 0..5 {
            self.true_sums[i] += other.true_sums[i];
            self.true_sums_sq[i] += other.true_sums_sq[i];
        }
        match (&mut self.map_sum, &other.map_sum) {
            (Some(a), Some(b)) if a.len() == b.len() => {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
            }
            (None, None) => {}
            (a @ None, Some(b)) if was_empty => *a = Some(b.clone()),
            _ => return Err("mean-map sums present in some tasks only".into()),
        }
        match (&mut self.detections, &other.detections) {
            (Some(a), Some(b)) => a.extend(b.iter().cloned()),
            (None, None) => {}
            (a @ None, Some(b)) if was_empty => *a = Some(b.clone()),
            _ => return Err("detection lists present in some tasks only".into()),
        }
        Ok(())
    }

    /// Fraction of realisations with the cluster detected.
    pub fn detection_rate(&self) -> f64 {
        self.detected as f64 / self.realisations.max(1) as f64
    }

    /// Mean false detections per reconstruction.
    pub fn false_rate(&self) -> f64 {
        self.false_detections as f64 / self.realisations.max(1) as f64
    }

    /// Mean false detections per reconstruction with the z ≤ z_max cut.
    pub fn false_rate_zcut(&self) -> f64 {
        self.false_detections_zcut as f64 / self.realisations.max(1) as f64
    }

    /// Mean true detections per reconstruction.
    pub fn mean_true(&self) -> f64 {
        self.true_detections as f64 / self.realisations.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_adds_counts_and_sums() {
        let mut a = Tally::new(64, 64);
        a.realisations = 10;
        a.detected = 4;
        a.true_sums[0] = 1.5;
        a.hist_x.add(32.0);
        let mut b = a.clone();
        b.detected = 1;
        let mut m = Tally::new(64, 64);
        m.merge(&a).unwrap();
        m.merge(&b).unwrap();
        assert_eq!((m.realisations, m.detected), (20, 5));
        assert_eq!(m.true_sums[0], 3.0);
        assert_eq!(m.hist_x.counts[32], 2);
        assert!((m.detection_rate() - 0.25).abs() < 1e-15);
    }
}
