//! Draws one example of each figure type from synthetic data into a directory (default
//! `/tmp/plot-demo`), to look at: `cargo run -p wlmap-plot --example demo [DIR]`.

use ndarray::Array2;
use std::path::PathBuf;
use wlmap_plot::*;

/// A small deterministic generator (xorshift64*) so the example needs no dependencies.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal by Box–Muller.
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// A toy selection function: a logistic in log mass, shifted with redshift and threshold.
fn rate(mass: f64, z: f64, k: f64) -> f64 {
    let m50 = 6e13 * (1.0 + 6.0 * z) * (k / 3.0).powi(2);
    1.0 / (1.0 + (-(mass / m50).ln() * 2.5).exp())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| "/tmp/plot-demo".into());
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let masses: Vec<f64> = (0..12)
        .map(|i| 3e13 * (1e15f64 / 3e13).powf(i as f64 / 11.0))
        .collect();
    let methods = [
        ("MRLens 3σ", 3.0),
        ("MRLens 3.5σ", 3.5),
        ("MRLens 4σ", 4.0),
        ("GLIMPSE 4σ", 3.2),
    ];
    let series_at = |z: f64| -> Vec<Series> {
        methods
            .iter()
            .map(|(name, k)| {
                let y: Vec<f64> = masses.iter().map(|m| rate(*m, z, *k)).collect();
                // A binomial-like ±2σ band for 100 realisations, cut to [0, 1].
                let err = y
                    .iter()
                    .map(|p| {
                        let s = 2.0 * (p * (1.0 - p) / 100.0).sqrt();
                        ((p - s).max(0.0), (p + s).min(1.0))
                    })
                    .collect();
                Series::new(*name, masses.clone(), y).with_errors(err)
            })
            .collect()
    };

    // Figure 7, one panel: a selection function on a log mass axis.
    let opts = LineOptions {
        log_x: true,
        y_range: Some((0.0, 1.0)),
        ..Default::default()
    };
    line_plot(
        &dir.join("selection.png"),
        "Selection function, z_cl = 0.25",
        "M_vir [h⁻¹ M☉]",
        "detection rate",
        &series_at(0.25),
        &opts,
    )?;

    // Figure 7: one panel per cluster redshift.
    let panels: Vec<(String, Vec<Series>)> = (0..8)
        .map(|i| 0.05 + 0.1 * i as f64)
        .map(|z| (format!("z_cl = {z:.2}"), series_at(z)))
        .collect();
    panel_line_plots(
        &dir.join("selection_panels.png"),
        "Selection functions",
        "M_vir [h⁻¹ M☉]",
        "detection rate",
        &panels,
        &PanelLayout::new(4, 1600, 900),
        &opts,
    )?;

    // ROC: detection rate against false detections per map.
    let roc: Vec<Series> = [("MRLens", 1.0), ("GLIMPSE", 1.6), ("KS + Gaussian", 0.7)]
        .iter()
        .map(|&(name, q): &(&str, f64)| {
            let f: Vec<f64> = (0..8).map(|i| 0.02 * 2f64.powi(i)).collect();
            let d = f
                .iter()
                .map(|x| 1.0 - (-q * (x * 4.0).sqrt()).exp())
                .collect();
            Series::new(name, f, d)
        })
        .collect();
    let roc_opts = LineOptions {
        log_x: true,
        y_range: Some((0.0, 1.0)),
        ..Default::default()
    };
    line_plot(
        &dir.join("roc.png"),
        "ROC, field 33",
        "false detections per map",
        "detection rate",
        &roc,
        &roc_opts,
    )?;

    // Figure 4: per-field false detection rates with a Gaussian fit.
    let (mu, sigma) = (0.78, 0.11);
    let rates: Vec<f64> = (0..96).map(|_| mu + sigma * noise.normal()).collect();
    let edges: Vec<f64> = (0..=16).map(|i| 0.4 + 0.05 * i as f64).collect();
    let mut counts = vec![0.0; 16];
    for r in &rates {
        let b = ((r - 0.4) / 0.05).floor();
        if (0.0..16.0).contains(&b) {
            counts[b as usize] += 1.0;
        }
    }
    let hist = HistSeries::new("GLIMPSE 4σ", edges, counts).with_fit(GaussianOverlay {
        label: String::new(),
        mu,
        sigma,
        scale: 96.0 * 0.05,
    });
    histogram_plot(
        &dir.join("false_rates.png"),
        "False detections per map over 96 fields",
        "false detections per map",
        "fields",
        &[hist],
        &HistogramOptions::default(),
    )?;

    // Figure 3: centroid histograms, a spike on a flat background, two methods overlaid.
    let cent_edges: Vec<f64> = (0..=64).map(|i| i as f64 - 0.5).collect();
    let spike = |amp: f64, bg: f64| -> Vec<f64> {
        (0..64)
            .map(|i| bg + amp * (-((i as f64 - 32.0) / 1.2).powi(2) / 2.0).exp())
            .collect()
    };
    histogram_plot(
        &dir.join("centroids.png"),
        "Centroid x of all detections, field 33",
        "x [pixel]",
        "detections",
        &[
            HistSeries::new("GLIMPSE 4σ", cent_edges.clone(), spike(600.0, 12.0)),
            HistSeries::new("MRLens 3σ", cent_edges, spike(350.0, 30.0)),
        ],
        &HistogramOptions {
            log_y: true,
            ..Default::default()
        },
    )?;

    // Figure 5: a mean map with a log colour scale; a bright corner pixel checks orientation.
    let (nx, ny) = (64, 48);
    let mut kappa = Array2::<f64>::zeros((ny, nx));
    for ((j, i), v) in kappa.indexed_iter_mut() {
        let r2 = ((i as f64 - 40.0).powi(2) + (j as f64 - 30.0).powi(2)) / 9.0;
        *v = 0.2 * (-r2 / 2.0).exp() + 0.002 * noise.normal();
    }
    kappa[[0, 0]] = 0.5; // pixel (x = 0, y = 0): must be the bottom-left corner
    kappa[[0, 1]] = 0.5;
    kappa[[1, 0]] = 0.5;
    let heat = HeatmapOptions {
        log: true,
        colorbar_label: "mean κ".into(),
        overlay_points: vec![(40.0, 30.0, "cluster".into())],
        ..Default::default()
    };
    heatmap(
        &dir.join("mean_map.png"),
        "Mean of 1000 reconstructions (log scale)",
        kappa.view(),
        &heat,
    )?;

    // Figure 2: the pipeline stages side by side.
    let support = kappa.mapv(|v| if v > 0.01 { 1.0 } else { 0.0 });
    let masked = ndarray::Zip::from(&kappa)
        .and(&support)
        .map_collect(|k, s| if *s > 0.0 { *k } else { f64::NAN });
    let labels = kappa.mapv(|v| {
        if v > 0.05 {
            1.0
        } else if v > 0.01 {
            2.0
        } else {
            0.0
        }
    });
    let signed = HeatmapOptions {
        symmetric: true,
        colormap: Colormap::CoolWarm,
        colorbar_label: "κ".into(),
        ..Default::default()
    };
    let panels = vec![
        ("κ".to_string(), kappa.clone(), signed),
        (
            "support".to_string(),
            support,
            HeatmapOptions {
                colorbar_label: "significant".into(),
                ..Default::default()
            },
        ),
        (
            "masked κ".to_string(),
            masked,
            HeatmapOptions {
                colorbar_label: "κ".into(),
                ..Default::default()
            },
        ),
        (
            "CLFIND labels".to_string(),
            labels,
            HeatmapOptions {
                colormap: Colormap::Labels,
                colorbar_label: "label".into(),
                ..Default::default()
            },
        ),
    ];
    heatmap_panels(
        &dir.join("pipeline.png"),
        "MRLens detection pipeline",
        &panels,
        &PanelLayout::new(2, 1200, 900),
    )?;

    // Figure 1: the (mass, redshift) grid of the cluster fields.
    let mut fields = Vec::new();
    for m in &masses {
        for j in 0..8 {
            fields.push((0.05 + 0.1 * j as f64, *m));
        }
    }
    scatter_plot(
        &dir.join("fields.png"),
        "Cluster fields",
        "z_cl",
        "M_vir [h⁻¹ M☉]",
        &fields,
        &ScatterOptions {
            log_y: true,
            ..Default::default()
        },
    )?;

    println!("wrote figures to {}", dir.display());
    Ok(())
}
