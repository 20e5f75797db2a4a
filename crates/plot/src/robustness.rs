//! Seeded random checks that no data, however odd, makes a drawing function panic or fail:
//! non-finite values, huge and tiny magnitudes, constant data, negative counts.

use crate::*;
use ndarray::Array2;

/// A small deterministic generator (SplitMix64), enough to vary the inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A value from a mix of ordinary numbers, extremes and non-finite values.
    fn value(&mut self) -> f64 {
        let u = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        match self.next() % 12 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => f64::MAX * (u - 0.5),
            5 => f64::MIN_POSITIVE * u,
            6 => 1e300 * u,
            7 => -u,
            8 => 42.0,
            _ => u,
        }
    }
    fn values(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.value()).collect()
    }
}

#[test]
fn random_odd_data_never_fail_a_drawing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("odd.png");
    let mut rng = Rng(2015);
    let size = FigureSize::new(300, 220);
    for round in 0..30 {
        let n = (rng.next() % 6) as usize;
        let (log_x, log_y) = (round % 2 == 1, round % 3 == 2);
        let series: Vec<Series> = (0..2)
            .map(|k| {
                let errs = (0..n).map(|_| (rng.value(), rng.value())).collect();
                Series::new(format!("s{k}"), rng.values(n), rng.values(n)).with_errors(errs)
            })
            .collect();
        let opts = LineOptions {
            size,
            log_x,
            log_y,
            ..Default::default()
        };
        line_plot(&path, "odd", "x", "y", &series, &opts)
            .unwrap_or_else(|e| panic!("round {round}: {e}"));

        let mut edges = rng.values(n + 1);
        // Finite edges must increase (anything else is a caller error): sort them.
        edges.sort_by(|a, b| a.total_cmp(b));
        edges.dedup();
        let counts = rng.values(edges.len().saturating_sub(1));
        let fit = GaussianOverlay {
            label: String::new(),
            mu: rng.value(),
            sigma: rng.value(),
            scale: rng.value(),
        };
        let h = [HistSeries::new("h", edges, counts).with_fit(fit)];
        let hopts = HistogramOptions {
            size,
            log_y,
            ..Default::default()
        };
        histogram_plot(&path, "odd", "x", "n", &h, &hopts)
            .unwrap_or_else(|e| panic!("round {round}: {e}"));

        let (ny, nx) = (1 + (rng.next() % 5) as usize, 1 + (rng.next() % 5) as usize);
        let map = Array2::from_shape_vec((ny, nx), rng.values(ny * nx)).unwrap();
        for colormap in [Colormap::Viridis, Colormap::Labels] {
            let log = log_y && colormap != Colormap::Labels;
            let o = HeatmapOptions {
                size,
                log,
                colormap,
                ..Default::default()
            };
            heatmap(&path, "odd", map.view(), &o).unwrap_or_else(|e| panic!("round {round}: {e}"));
        }
        png_check::assert_figure(&path, 300, 220);
    }
}
