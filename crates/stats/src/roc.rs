//! Detection rate against false-detection rate (ROC-style curves).

use serde::{Deserialize, Serialize};

/// One operating point of a method: its threshold, false detections per map and detection rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RocPoint {
    /// Label of the configuration (e.g. "MRLens 3.5σ").
    pub label: String,
    /// Threshold in σ, where the method has one.
    pub threshold: Option<f64>,
    /// False detections per reconstruction.
    pub false_rate: f64,
    /// Fraction of realisations with the cluster detected.
    pub detection_rate: f64,
}

/// Sorts operating points by increasing false rate (ties: increasing detection rate), the
/// order in which a curve is drawn.
pub fn roc_curve(mut points: Vec<RocPoint>) -> Vec<RocPoint> {
    points.sort_by(|a, b| {
        a.false_rate
            .total_cmp(&b.false_rate)
            .then(a.detection_rate.total_cmp(&b.detection_rate))
    });
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roc_points_are_ordered_by_false_rate() {
        let p = |f: f64, d: f64| RocPoint {
            label: String::new(),
            threshold: None,
            false_rate: f,
            detection_rate: d,
        };
        let c = roc_curve(vec![p(2.0, 0.7), p(0.05, 0.3), p(0.4, 0.5)]);
        let f: Vec<f64> = c.iter().map(|q| q.false_rate).collect();
        assert_eq!(f, vec![0.05, 0.4, 2.0]);
    }
}
