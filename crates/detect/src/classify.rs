//! True and false detections (`docs/methods/study.md` §1.2).

use crate::Detection;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// The box a detection's centroid must fall in to be the cluster (pixel units, inclusive);
/// default 30 ≤ x, y ≤ 34 around the cluster at pixel (32, 32).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TruthBox {
    /// Smallest x (inclusive).
    pub x_min: f64,
    /// Largest x (inclusive).
    pub x_max: f64,
    /// Smallest y (inclusive).
    pub y_min: f64,
    /// Largest y (inclusive).
    pub y_max: f64,
}

impl Default for TruthBox {
    fn default() -> Self {
        TruthBox {
            x_min: 30.0,
            x_max: 34.0,
            y_min: 30.0,
            y_max: 34.0,
        }
    }
}

impl TruthBox {
    /// Whether (x, y) lies in the box, edges included.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.x_min <= x && x <= self.x_max && self.y_min <= y && y <= self.y_max
    }
}

/// Parameters of a [`Classifier`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClassifierParams {
    /// Where a true detection lies.
    pub truth: TruthBox,
    /// False detections with x < m, x > n_x − 1 − m, y < m or y > n_y − 1 − m are discarded;
    /// default m = 4 px (on a 64-pixel grid: x < 4 or x > 59).
    pub edge_margin: f64,
    /// Ignore every detection whose centroid redshift exceeds this (the paper's optional
    /// z = 1.5 truncation of 3D reconstructions); default `None`. Detections without a
    /// redshift are never ignored.
    pub z_max: Option<f64>,
}

impl Default for ClassifierParams {
    fn default() -> Self {
        ClassifierParams {
            truth: TruthBox::default(),
            edge_margin: 4.0,
            z_max: None,
        }
    }
}

impl ClassifierParams {
    /// Checks: truth-box bounds finite with min ≤ max, `edge_margin` finite ≥ 0, `z_max`
    /// finite when set.
    pub fn validate(&self) -> Result<()> {
        let t = &self.truth;
        for (name, v) in [
            ("truth.x_min", t.x_min),
            ("truth.x_max", t.x_max),
            ("truth.y_min", t.y_min),
            ("truth.y_max", t.y_max),
        ] {
            if !v.is_finite() {
                return Err(Error::param(name, v, "must be finite (pixels)"));
            }
        }
        if t.x_min > t.x_max {
            return Err(Error::param(
                "truth.x_min",
                t.x_min,
                "must be ≤ truth.x_max",
            ));
        }
        if t.y_min > t.y_max {
            return Err(Error::param(
                "truth.y_min",
                t.y_min,
                "must be ≤ truth.y_max",
            ));
        }
        if !(self.edge_margin.is_finite() && self.edge_margin >= 0.0) {
            return Err(Error::param(
                "edge_margin",
                self.edge_margin,
                "must be finite and ≥ 0 (pixels)",
            ));
        }
        if let Some(z) = self.z_max {
            if !z.is_finite() {
                return Err(Error::param("z_max", z, "must be finite"));
            }
        }
        Ok(())
    }
}

/// What became of one detection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectionClass {
    /// The cluster: centroid in the truth box.
    True,
    /// A spurious peak away from the edges.
    False,
    /// A false detection within the edge margin: discarded before counting.
    DiscardedEdge,
    /// Centroid redshift above `z_max`: ignored.
    BeyondZMax,
}

/// The classification of one reconstruction's detections.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Classified {
    /// Number of detections in the truth box (more than one is possible: fragmentation).
    pub true_count: usize,
    /// Number of false detections counted.
    pub false_count: usize,
    /// Number of false detections discarded at the edges.
    pub discarded: usize,
    /// Number of detections ignored for z > z_max.
    pub beyond_z_max: usize,
    /// One entry per input detection, in input order.
    pub labels: Vec<DetectionClass>,
}

impl Classified {
    /// Whether the cluster was detected (at least one true detection).
    pub fn detected(&self) -> bool {
        self.true_count > 0
    }
}

/// The study's true/false rule (`docs/methods/study.md` §1.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classifier {
    truth: TruthBox,
    edge_margin: f64,
    z_max: Option<f64>,
}

impl Default for Classifier {
    fn default() -> Self {
        Classifier::paper()
    }
}

impl Classifier {
    /// A classifier with validated parameters.
    pub fn new(params: ClassifierParams) -> Result<Self> {
        params.validate()?;
        Ok(Classifier {
            truth: params.truth,
            edge_margin: params.edge_margin,
            z_max: params.z_max,
        })
    }

    /// The paper's rule: truth box 30 ≤ x, y ≤ 34, edge margin 4 px, no redshift cut.
    pub fn paper() -> Self {
        let p = ClassifierParams::default();
        Classifier {
            truth: p.truth,
            edge_margin: p.edge_margin,
            z_max: p.z_max,
        }
    }

    /// The parameters in force.
    pub fn params(&self) -> ClassifierParams {
        ClassifierParams {
            truth: self.truth,
            edge_margin: self.edge_margin,
            z_max: self.z_max,
        }
    }

    /// Classifies the detections of one reconstruction on an `nx × ny` grid, in this order:
    /// 1. z > z_max (when both are set): [`DetectionClass::BeyondZMax`];
    /// 2. centroid in the truth box: [`DetectionClass::True`];
    /// 3. x < m, x > nx − 1 − m, y < m or y > ny − 1 − m: [`DetectionClass::DiscardedEdge`];
    /// 4. otherwise [`DetectionClass::False`].
    pub fn classify(&self, detections: &[Detection], nx: usize, ny: usize) -> Classified {
        let m = self.edge_margin;
        let (x_hi, y_hi) = (nx as f64 - 1.0 - m, ny as f64 - 1.0 - m);
        let mut out = Classified {
            true_count: 0,
            false_count: 0,
            discarded: 0,
            beyond_z_max: 0,
            labels: Vec::with_capacity(detections.len()),
        };
        for d in detections {
            let class = match (self.z_max, d.z) {
                (Some(zm), Some(z)) if z > zm => DetectionClass::BeyondZMax,
                _ if self.truth.contains(d.x, d.y) => DetectionClass::True,
                _ if d.x < m || d.x > x_hi || d.y < m || d.y > y_hi => {
                    DetectionClass::DiscardedEdge
                }
                _ => DetectionClass::False,
            };
            match class {
                DetectionClass::True => out.true_count += 1,
                DetectionClass::False => out.false_count += 1,
                DetectionClass::DiscardedEdge => out.discarded += 1,
                DetectionClass::BeyondZMax => out.beyond_z_max += 1,
            }
            out.labels.push(class);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn det(x: f64, y: f64, z: Option<f64>) -> Detection {
        Detection {
            x,
            y,
            plane: z.map(|_| 0.0),
            z,
            peak_x: x.round() as usize,
            peak_y: y.round() as usize,
            peak_plane: z.map(|_| 0),
            peak_z: z,
            peak: 1.0,
            npix: 10,
            sum: 5.0,
        }
    }

    #[test]
    fn the_paper_rule_on_a_64_grid() {
        let c = Classifier::paper();
        let ds = [
            det(32.0, 32.0, None),  // true
            det(30.0, 34.0, None),  // true: box edges inclusive
            det(29.99, 32.0, None), // false
            det(3.99, 20.0, None),  // x < 4: discarded
            det(4.0, 20.0, None),   // x = 4: counted
            det(59.0, 20.0, None),  // x = 59: counted
            det(59.01, 20.0, None), // x > 59: discarded
            det(20.0, 60.0, None),  // y > 59: discarded
        ];
        let r = c.classify(&ds, 64, 64);
        use DetectionClass::*;
        assert_eq!(
            r.labels,
            vec![
                True,
                True,
                False,
                DiscardedEdge,
                False,
                False,
                DiscardedEdge,
                DiscardedEdge
            ]
        );
        assert_eq!((r.true_count, r.false_count, r.discarded), (2, 3, 3));
        assert!(r.detected());
    }

    #[test]
    fn the_redshift_cut_ignores_high_detections_only_when_set() {
        let ds = [
            det(32.0, 32.0, Some(1.6)),
            det(20.0, 20.0, Some(1.4)),
            det(20.0, 20.0, None),
        ];
        let plain = Classifier::paper().classify(&ds, 64, 64);
        assert_eq!((plain.true_count, plain.false_count), (1, 2));
        let cut = Classifier::new(ClassifierParams {
            z_max: Some(1.5),
            ..Default::default()
        })
        .unwrap()
        .classify(&ds, 64, 64);
        assert_eq!(cut.labels[0], DetectionClass::BeyondZMax);
        assert_eq!(
            (cut.true_count, cut.false_count, cut.beyond_z_max),
            (0, 2, 1)
        );
    }

    #[test]
    fn invalid_classifier_parameters_are_rejected_by_name() {
        let e = Classifier::new(ClassifierParams {
            edge_margin: -1.0,
            ..Default::default()
        });
        assert!(matches!(e, Err(Error::InvalidParameter { name, .. }) if name == "edge_margin"));
        let e = Classifier::new(ClassifierParams {
            truth: TruthBox {
                x_min: 35.0,
                ..Default::default()
            },
            ..Default::default()
        });
        assert!(matches!(e, Err(Error::InvalidParameter { name, .. }) if name == "truth.x_min"));
    }
}
