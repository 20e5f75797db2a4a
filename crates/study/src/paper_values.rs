//! Published numbers of Leonard, Lanusse & Starck (2015) shown beside ours in reports
//! (copied from `tests/data/reference/paper_*.csv`; a test checks the copy).

/// Which paper column a method corresponds to: (reconstructor name, threshold in σ).
pub const PAPER_COLUMNS: [(&str, f64); 4] = [
    ("mrlens", 3.0),
    ("mrlens", 3.5),
    ("mrlens", 4.0),
    ("glimpse", 4.0),
];

/// Detection rates of the calibration fields: (field id, rates in the order of [`PAPER_COLUMNS`]).
pub const PAPER_DETECTION_RATES: [(u32, [f64; 4]); 10] = [
    (1, [0.338, 0.161, 0.051, 0.134]),
    (5, [0.738, 0.56, 0.35, 0.52]),
    (20, [0.759, 0.555, 0.346, 0.545]),
    (33, [0.707, 0.502, 0.29, 0.523]),
    (46, [0.448, 0.254, 0.099, 0.267]),
    (53, [1.0, 1.0, 1.0, 1.0]),
    (59, [0.772, 0.574, 0.361, 0.71]),
    (68, [0.556, 0.322, 0.135, 0.491]),
    (79, [0.589, 0.375, 0.186, 0.634]),
    (88, [0.16, 0.065, 0.016, 0.178]),
];

/// Per-field false-detection-rate summaries: (method, threshold σ, μ_fit, σ_fit, median, MAD).
pub const PAPER_FALSE_DETECTIONS: [(&str, f64, f64, f64, f64, f64); 4] = [
    ("mrlens", 3.0, 2.087, 0.357, 1.923, 0.231),
    ("mrlens", 3.5, 0.373, 0.069, 0.377, 0.062),
    ("mrlens", 4.0, 0.056, 0.018, 0.056, 0.018),
    ("glimpse", 4.0, 0.781, 0.047, 0.786, 0.044),
];

/// The paper's detection rate of `field` for (method name, threshold), if published.
pub fn paper_detection_rate(field: u32, method: &str, threshold: f64) -> Option<f64> {
    let col = PAPER_COLUMNS
        .iter()
        .position(|(m, t)| *m == method && *t == threshold)?;
    PAPER_DETECTION_RATES
        .iter()
        .find(|(f, _)| *f == field)
        .map(|(_, r)| r[col])
}

/// The paper's false-detection summary (μ_fit, σ_fit, median, MAD) for (method, threshold).
pub fn paper_false_detections(method: &str, threshold: f64) -> Option<(f64, f64, f64, f64)> {
    PAPER_FALSE_DETECTIONS
        .iter()
        .find(|r| r.0 == method && r.1 == threshold)
        .map(|r| (r.2, r.3, r.4, r.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(name: &str) -> Vec<Vec<String>> {
        wlmap_testdata::reference_text(name)
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    }

    #[test]
    fn paper_tables_match_the_reference_files() {
        let rows = csv("paper_calibration.csv");
        assert_eq!(rows.len(), PAPER_DETECTION_RATES.len());
        for (r, (f, v)) in rows.iter().zip(PAPER_DETECTION_RATES.iter()) {
            assert_eq!(r[0].parse::<u32>().unwrap(), *f);
            for k in 0..4 {
                assert_eq!(r[3 + k].parse::<f64>().unwrap(), v[k]);
            }
        }
        let fd = csv("paper_false_detections.csv");
        assert_eq!(fd.len(), PAPER_FALSE_DETECTIONS.len());
        for (r, p) in fd.iter().zip(PAPER_FALSE_DETECTIONS.iter()) {
            assert_eq!(r[0], p.0);
            assert_eq!(r[2].parse::<f64>().unwrap(), p.2);
        }
        assert_eq!(paper_detection_rate(88, "glimpse", 4.0), Some(0.178));
        assert_eq!(
            paper_false_detections("mrlens", 3.5).map(|v| v.0),
            Some(0.373)
        );
    }
}
