//! The figures of a study report (`docs/methods/study.md` §1.3 plus ROC curves), drawn with
//! wlmap-plot.

use crate::config::StudyConfig;
use crate::merge::{FieldResults, MergedResults};
use crate::report::{false_summaries, MethodKind};
use crate::StudyError;
use ndarray::{Array2, Axis};
use std::path::{Path, PathBuf};
use wlmap_plot::{
    heatmap_panels, histogram_panels, panel_line_plots, scatter_plot, GaussianOverlay,
    HeatmapOptions, HistSeries, HistogramOptions, LineOptions, PanelLayout, ScatterOptions, Series,
};
use wlmap_stats::{wilson_interval, Histogram, Z_95};

fn plot_err(e: wlmap_plot::PlotError) -> StudyError {
    StudyError::Io {
        path: "figures".into(),
        message: e.to_string(),
    }
}

fn hist_series(label: &str, h: &Histogram) -> HistSeries {
    let n = h.counts.len();
    HistSeries {
        label: label.to_string(),
        edges: (0..=n).map(|i| h.lo + i as f64 * h.width()).collect(),
        counts: h.counts.iter().map(|&c| c as f64).collect(),
        fit: None,
    }
}

/// The field whose single-field figures are drawn: the first mean-map field, else the first.
fn focus_field<'a>(results: &'a MergedResults, config: &StudyConfig) -> &'a FieldResults {
    let want = config
        .study
        .mean_map_fields
        .as_ref()
        .and_then(|v| v.first().copied());
    want.and_then(|id| results.fields.iter().find(|f| f.id == id))
        .unwrap_or(&results.fields[0])
}

/// Draws every figure into `dir`; returns (path, caption) pairs.
pub fn draw_all(
    results: &MergedResults,
    config: &StudyConfig,
    kinds: &[MethodKind],
    dir: &Path,
) -> Result<Vec<(PathBuf, String)>, StudyError> {
    let mut out = Vec::new();
    let (nx, ny) = (config.survey.grid.nx, config.survey.grid.ny);

    // Figure 1: the (M_vir, z_cl) of the fields.
    let p = dir.join("fields.png");
    let pts: Vec<(f64, f64)> = results
        .fields
        .iter()
        .map(|f| (f.mass_msun_h, f.z))
        .collect();
    scatter_plot(
        &p,
        "Cluster fields",
        "M_vir [h^-1 Msun]",
        "z_cl",
        &pts,
        &ScatterOptions {
            log_x: true,
            ..ScatterOptions::default()
        },
    )
    .map_err(plot_err)?;
    out.push((
        p,
        "Figure 1 — mass and redshift of the cluster fields".to_string(),
    ));

    let focus = focus_field(results, config);

    // Figure 2: the MRLens 2D detection pipeline on one realisation of the focus field.
    if let Some(f) = pipeline_figure(config, kinds, focus.id, dir)? {
        out.push(f);
    }

    // Figure 3: centroid histograms of all detections in one field.
    let p = dir.join("centroids.png");
    let panels: Vec<(String, Vec<HistSeries>)> = kinds
        .iter()
        .zip(&focus.tallies)
        .map(|(k, t)| {
            (
                k.label.clone(),
                vec![hist_series("x", &t.hist_x), hist_series("y", &t.hist_y)],
            )
        })
        .collect();
    histogram_panels(
        &p,
        &format!(
            "Detection centroids, field {} ({} realisations)",
            focus.id, focus.tallies[0].realisations
        ),
        "centroid [pixel]",
        "detections",
        &panels,
        &PanelLayout::new(
            3.min(panels.len()).max(1),
            1200,
            300 * panels.len().div_ceil(3).max(1) as u32 + 80,
        ),
        &HistogramOptions::default(),
    )
    .map_err(plot_err)?;
    out.push((
        p,
        format!(
            "Figure 3 — x and y centroids of every detection in field {}",
            focus.id
        ),
    ));

    // Figure 4: per-field false-detection rates with their Gaussian fit.
    let summaries = false_summaries(results, kinds);
    let p = dir.join("false_detections.png");
    let panels: Vec<(String, Vec<HistSeries>)> = summaries
        .iter()
        .map(|s| {
            let max = s.rates.iter().cloned().fold(0.0f64, f64::max).max(1e-3);
            let nb = 12usize;
            let w = max * 1.05 / nb as f64;
            let mut counts = vec![0.0; nb];
            for r in &s.rates {
                counts[((r / w) as usize).min(nb - 1)] += 1.0;
            }
            let fit = (s.sigma_fit > 0.0).then(|| GaussianOverlay {
                label: String::new(),
                mu: s.mu_fit,
                sigma: s.sigma_fit,
                scale: s.rates.len() as f64 * w,
            });
            (
                s.label.clone(),
                vec![HistSeries {
                    label: "fields".into(),
                    edges: (0..=nb).map(|i| i as f64 * w).collect(),
                    counts,
                    fit,
                }],
            )
        })
        .collect();
    histogram_panels(
        &p,
        "False detections per reconstruction, distribution over fields",
        "false detections per map",
        "fields",
        &panels,
        &PanelLayout::new(
            3.min(panels.len()).max(1),
            1200,
            300 * panels.len().div_ceil(3).max(1) as u32 + 80,
        ),
        &HistogramOptions::default(),
    )
    .map_err(plot_err)?;
    out.push((
        p,
        "Figure 4 — per-field false-detection rates with Gaussian fits".to_string(),
    ));

    // Figure 5: mean reconstruction of the mean-map field (log colour scale).
    let mut panels: Vec<(String, Array2<f64>, HeatmapOptions)> = Vec::new();
    for (k, t) in kinds.iter().zip(&focus.tallies) {
        if let Some(sum) = &t.map_sum {
            let planes = sum.len() / (nx * ny);
            if planes == 0 {
                continue;
            }
            let cube =
                ndarray::Array3::from_shape_vec((planes, ny, nx), sum.clone()).map_err(|e| {
                    StudyError::Results {
                        path: "results.json".into(),
                        message: e.to_string(),
                    }
                })? / t.realisations.max(1) as f64;
            let (map, what) = if planes == 1 {
                (cube.index_axis(Axis(0), 0).to_owned(), "mean κ")
            } else {
                (cube.sum_axis(Axis(0)), "mean δ summed over planes")
            };
            panels.push((
                format!("{} ({what})", k.label),
                map,
                HeatmapOptions {
                    log: true,
                    colorbar_label: what.to_string(),
                    ..HeatmapOptions::default()
                },
            ));
        }
    }
    if !panels.is_empty() {
        let p = dir.join("mean_maps.png");
        let n = panels.len();
        heatmap_panels(
            &p,
            &format!(
                "Mean reconstruction of field {} over {} realisations",
                focus.id, focus.tallies[0].realisations
            ),
            &panels,
            &PanelLayout::new(3.min(n), 1350, 420 * n.div_ceil(3) as u32 + 80),
        )
        .map_err(plot_err)?;
        out.push((
            p,
            format!(
                "Figure 5 — mean reconstructions of field {} (log scale)",
                focus.id
            ),
        ));
    }

    // Figure 6: redshifts of true and false 3D detections.
    let panels: Vec<(String, Vec<HistSeries>)> = kinds
        .iter()
        .zip(&focus.tallies)
        .filter(|(k, _)| k.three_d)
        .map(|(k, t)| {
            (
                k.label.clone(),
                vec![
                    hist_series("true", &t.hist_z_true),
                    hist_series("false", &t.hist_z_false),
                ],
            )
        })
        .collect();
    if !panels.is_empty() {
        let p = dir.join("redshifts.png");
        let n = panels.len();
        histogram_panels(
            &p,
            &format!(
                "Redshift of 3D detections, field {} (z_cl = {})",
                focus.id, focus.z
            ),
            "centroid redshift",
            "detections",
            &panels,
            &PanelLayout::new(n.min(2), 1000, 420 * n.div_ceil(2) as u32 + 80),
            &HistogramOptions::default(),
        )
        .map_err(plot_err)?;
        out.push((
            p,
            format!(
                "Figure 6 — redshifts of true and false 3D detections, field {}",
                focus.id
            ),
        ));
    }

    // Figure 7: selection functions, one panel per cluster redshift.
    let mut zs: Vec<f64> = results.fields.iter().map(|f| f.z).collect();
    zs.sort_by(|a, b| a.total_cmp(b));
    zs.dedup();
    let panels: Vec<(String, Vec<Series>)> = zs
        .iter()
        .map(|&z| {
            let fields: Vec<&FieldResults> = results.fields.iter().filter(|f| f.z == z).collect();
            let series = kinds
                .iter()
                .enumerate()
                .map(|(i, k)| {
                    let mut pts: Vec<(f64, f64, (f64, f64))> = fields
                        .iter()
                        .map(|f| {
                            let t = &f.tallies[i];
                            (
                                f.mass_msun_h,
                                t.detection_rate(),
                                wilson_interval(t.detected, t.realisations, Z_95),
                            )
                        })
                        .collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Series::new(
                        k.label.clone(),
                        pts.iter().map(|p| p.0).collect(),
                        pts.iter().map(|p| p.1).collect(),
                    )
                    .with_errors(pts.iter().map(|p| p.2).collect())
                })
                .collect();
            (format!("z_cl = {z}"), series)
        })
        .collect();
    let p = dir.join("selection_functions.png");
    let n = panels.len().max(1);
    panel_line_plots(
        &p,
        "Selection functions (95 % Wilson intervals)",
        "M_vir [h^-1 Msun]",
        "detection rate",
        &panels,
        &PanelLayout::new(n.min(3), 1350, 380 * n.div_ceil(3) as u32 + 120),
        &LineOptions {
            log_x: true,
            y_range: Some((0.0, 1.05)),
            ..LineOptions::default()
        },
    )
    .map_err(plot_err)?;
    out.push((
        p,
        "Figure 7 — detection rate against mass, one panel per cluster redshift".to_string(),
    ));

    // ROC: detection rate against false detections per map, per field, one curve per method
    // family run at several thresholds.
    let mut families: Vec<String> = Vec::new();
    for k in kinds {
        if !families.contains(&k.name) {
            families.push(k.name.clone());
        }
    }
    let panels: Vec<(String, Vec<Series>)> = results
        .fields
        .iter()
        .map(|f| {
            let series = families
                .iter()
                .map(|fam| {
                    let mut pts: Vec<(f64, f64)> = kinds
                        .iter()
                        .zip(&f.tallies)
                        .filter(|(k, _)| &k.name == fam)
                        .map(|(_, t)| (t.false_rate(), t.detection_rate()))
                        .collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Series::new(
                        fam.clone(),
                        pts.iter().map(|p| p.0).collect(),
                        pts.iter().map(|p| p.1).collect(),
                    )
                })
                .collect();
            (
                format!("field {} ({:.0e}, z {})", f.id, f.mass_msun_h, f.z),
                series,
            )
        })
        .collect();
    let p = dir.join("roc.png");
    let n = panels.len().max(1);
    panel_line_plots(
        &p,
        "Detection rate against false-detection rate (one point per threshold)",
        "false detections per map",
        "detection rate",
        &panels,
        &PanelLayout::new(n.min(4), 1400, 330 * n.div_ceil(4) as u32 + 120),
        &LineOptions {
            y_range: Some((0.0, 1.05)),
            ..LineOptions::default()
        },
    )
    .map_err(plot_err)?;
    out.push((
        p,
        "ROC — detection rate against false detections per map, per field".to_string(),
    ));
    Ok(out)
}

/// Figure 2: κ, support, masked κ and the detections of the first `support-clumps` method on
/// realisation 0 of `field_id` (recomputed: the study keeps no individual maps).
fn pipeline_figure(
    config: &StudyConfig,
    kinds: &[MethodKind],
    field_id: u32,
    dir: &Path,
) -> Result<Option<(PathBuf, String)>, StudyError> {
    let Some((i, entry)) =
        config.methods.iter().enumerate().find(|(_, m)| {
            m.detector.get("kind").and_then(|v| v.as_str()) == Some("support-clumps")
        })
    else {
        return Ok(None);
    };
    let label = &kinds[i].label;
    let method = crate::registry::build_reconstructor(&entry.reconstructor).map_err(|m| {
        StudyError::Config {
            origin: "report".into(),
            message: m,
        }
    })?;
    let detector =
        crate::registry::build_detector(&entry.detector).map_err(|m| StudyError::Config {
            origin: "report".into(),
            message: m,
        })?;
    let sim_config = config.survey.to_config()?;
    let field = config
        .fields()?
        .into_iter()
        .find(|f| f.id == field_id)
        .expect("focus field belongs to the study");
    let sim = wlmap_sim::FieldSimulator::new(&sim_config, &field)?;
    let survey = sim.survey().projected();
    let plan = method.plan(&survey).map_err(|e| StudyError::Method {
        label: label.clone(),
        source: e,
    })?;
    let data = sim.realisation(config.study.seed, 0).projected();
    let rec = plan.reconstruct(&data).map_err(|e| StudyError::Method {
        label: label.clone(),
        source: e,
    })?;
    let Some(support) = rec.support.as_ref() else {
        return Ok(None);
    };
    let dets = detector.detect(&rec).map_err(|e| StudyError::Method {
        label: label.clone(),
        source: e,
    })?;
    let kappa = rec.map.index_axis(Axis(0), 0).to_owned();
    let sup = support
        .index_axis(Axis(0), 0)
        .mapv(|b| if b { 1.0 } else { 0.0 });
    let floor = entry
        .detector
        .get("kappa_floor")
        .and_then(|v| v.as_float())
        .unwrap_or(3e-3);
    // The κ_lim rule of the configured detector (default "floor").
    let rule = entry
        .detector
        .get("kappa_lim")
        .and_then(|v| v.clone().try_into::<wlmap_detect::KappaLim>().ok())
        .unwrap_or_default();
    let mask = wlmap_detect::support_mask_with(rec.map.view(), support.view(), floor, rule, None)?;
    let masked = match &mask {
        Some(m) => m.masked.index_axis(Axis(0), 0).to_owned(),
        None => kappa.mapv(|_| f64::NAN),
    };
    let marks: Vec<(f64, f64, String)> = dets.iter().map(|d| (d.x, d.y, String::new())).collect();
    let lim = mask.as_ref().map(|m| m.kappa_lim).unwrap_or(f64::NAN);
    let panels = vec![
        (
            "κ".to_string(),
            kappa,
            HeatmapOptions {
                colorbar_label: "κ".into(),
                ..HeatmapOptions::default()
            },
        ),
        (
            "support (any scale)".to_string(),
            sup,
            HeatmapOptions {
                colorbar_label: "in support".into(),
                ..HeatmapOptions::default()
            },
        ),
        (
            format!("masked κ (κ ≥ {lim:.2e}), detections"),
            masked,
            HeatmapOptions {
                colorbar_label: "κ".into(),
                overlay_points: marks,
                ..HeatmapOptions::default()
            },
        ),
    ];
    let p = dir.join("pipeline.png");
    heatmap_panels(
        &p,
        &format!("{label}: detection pipeline, field {field_id}, realisation 0"),
        &panels,
        &PanelLayout::new(3, 1500, 520),
    )
    .map_err(plot_err)?;
    Ok(Some((
        p,
        format!("Figure 2 — the {label} pipeline on one map: κ, support, masked κ and detections"),
    )))
}
