//! `report`: tables, figures and `report.md` from merged results.

use crate::config::StudyConfig;
use crate::manifest::write_atomic;
use crate::merge::MergedResults;
use crate::paper_values::{paper_detection_rate, paper_false_detections};
use crate::StudyError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wlmap_stats::{gaussian_fit, mad, median, wilson_interval, Z_95};

/// What a method entry is, for grouping in tables and curves.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodKind {
    /// Label.
    pub label: String,
    /// Reconstructor name (`mrlens`, …).
    pub name: String,
    /// Threshold in σ (the reconstructor's `k_sigma`, else the detector's `k`), if any.
    pub threshold: Option<f64>,
    /// Whether detections carry a redshift (3D).
    pub three_d: bool,
}

/// The kinds of the methods of a study, from its configuration.
pub fn method_kinds(config: &StudyConfig) -> Vec<MethodKind> {
    config
        .methods
        .iter()
        .map(|m| {
            let name = m
                .reconstructor
                .get("name")
                .and_then(|v| v.as_str())
                .unwrap_or("")
                .to_string();
            // The threshold in force, defaults included: read back from the built method and
            // detector (`k_sigma` of the reconstructor, else `k` of the detector).
            let param = |pairs: Vec<(String, String)>, key: &str| {
                pairs
                    .into_iter()
                    .find(|(k, _)| k == key)
                    .and_then(|(_, v)| v.parse::<f64>().ok())
            };
            let threshold = crate::registry::build_reconstructor(&m.reconstructor)
                .ok()
                .and_then(|r| param(r.parameters(), "k_sigma"))
                .or_else(|| {
                    crate::registry::build_detector(&m.detector)
                        .ok()
                        .and_then(|d| param(d.parameters(), "k"))
                });
            MethodKind {
                label: m.label.clone(),
                three_d: crate::registry::methods()
                    .iter()
                    .find(|i| i.name == name)
                    .is_some_and(|i| i.dimensionality == wlmap_core::Dimensionality::ThreeD),
                name,
                threshold,
            }
        })
        .collect()
}

fn config_of(results: &MergedResults) -> Result<StudyConfig, StudyError> {
    serde_json::from_value(results.manifest.config.clone()).map_err(|e| StudyError::Results {
        path: "results.json".into(),
        message: format!("configuration unreadable: {e}"),
    })
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_default()
}

/// One row of `detection_rates.csv`: a method on a field.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionRate {
    /// Field id.
    pub field: u32,
    /// Halo virial mass (h⁻¹ M☉).
    pub mass_msun_h: f64,
    /// Cluster redshift.
    pub z_cl: f64,
    /// Method label.
    pub method: String,
    /// Realisations run.
    pub realisations: u64,
    /// Realisations in which the cluster was detected.
    pub detected: u64,
    /// detected / realisations.
    pub rate: f64,
    /// 95 % Wilson interval of the rate.
    pub ci_low: f64,
    /// Upper end of the interval.
    pub ci_high: f64,
    /// Mean number of true detections per realisation.
    pub mean_true: f64,
    /// False detections per reconstruction.
    pub false_rate: f64,
    /// False detections per reconstruction with z ≤ z_max (3D methods only).
    pub false_rate_zcut: Option<f64>,
    /// The paper's detection rate, where published.
    pub paper_rate: Option<f64>,
}

/// The two tables of a report: detection rates per field and method, and the per-method
/// summaries of the false-detection rates (what `detection_rates.csv` and
/// `false_detections.csv` hold).
#[derive(Debug, Clone)]
pub struct ReportTables {
    /// One row per field × method, fields in configuration order.
    pub detection_rates: Vec<DetectionRate>,
    /// One row per method (and per 3D method with the z cut).
    pub false_detections: Vec<FalseSummary>,
}

/// The report's tables of merged results.
pub fn report_tables(results: &MergedResults) -> Result<ReportTables, StudyError> {
    let kinds = method_kinds(&config_of(results)?);
    Ok(ReportTables {
        detection_rates: detection_rates(results, &kinds),
        false_detections: false_summaries(results, &kinds),
    })
}

fn detection_rates(results: &MergedResults, kinds: &[MethodKind]) -> Vec<DetectionRate> {
    let mut rows = Vec::new();
    for f in &results.fields {
        for (k, t) in kinds.iter().zip(&f.tallies) {
            let (ci_low, ci_high) = wilson_interval(t.detected, t.realisations, Z_95);
            rows.push(DetectionRate {
                field: f.id,
                mass_msun_h: f.mass_msun_h,
                z_cl: f.z,
                method: k.label.clone(),
                realisations: t.realisations,
                detected: t.detected,
                rate: t.detection_rate(),
                ci_low,
                ci_high,
                mean_true: t.mean_true(),
                false_rate: t.false_rate(),
                false_rate_zcut: k.three_d.then(|| t.false_rate_zcut()),
                paper_rate: k
                    .threshold
                    .and_then(|th| paper_detection_rate(f.id, &k.name, th)),
            });
        }
    }
    rows
}

/// Writes `detection_rates.csv`, `false_detections.csv`, `figures/*.png` and `report.md` into
/// `out`; returns the paths written.
pub fn write_report(results: &MergedResults, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
    let config = config_of(results)?;
    let kinds = method_kinds(&config);
    std::fs::create_dir_all(out.join("figures")).map_err(|e| StudyError::io(out, e))?;
    let mut written = Vec::new();

    // detection_rates.csv
    let mut csv = String::from(
        "field,mass_msun_h,z_cl,method,realisations,detected,rate,ci_low,ci_high,mean_true,false_rate,false_rate_zcut,paper_rate\n",
    );
    for r in detection_rates(results, &kinds) {
        let _ = writeln!(
            csv,
            "{},{:e},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{},{}",
            r.field,
            r.mass_msun_h,
            r.z_cl,
            csv_escape(&r.method),
            r.realisations,
            r.detected,
            r.rate,
            r.ci_low,
            r.ci_high,
            r.mean_true,
            r.false_rate,
            fmt_opt(r.false_rate_zcut, 4),
            fmt_opt(r.paper_rate, 3)
        );
    }
    let p = out.join("detection_rates.csv");
    write_atomic(&p, csv.as_bytes())?;
    written.push(p);

    // false_detections.csv
    let summaries = false_summaries(results, &kinds);
    let mut csv = String::from("method,zcut,fields,mean,mu_fit,sigma_fit,median,mad,paper_mu_fit,paper_sigma_fit,paper_median,paper_mad\n");
    for s in &summaries {
        let paper = if s.zcut { None } else { s.paper };
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{},{}",
            csv_escape(&s.label),
            s.zcut,
            s.fields,
            s.mean,
            s.mu_fit,
            s.sigma_fit,
            s.median,
            s.mad,
            fmt_opt(paper.map(|p| p.0), 3),
            fmt_opt(paper.map(|p| p.1), 3),
            fmt_opt(paper.map(|p| p.2), 3),
            fmt_opt(paper.map(|p| p.3), 3)
        );
    }
    let p = out.join("false_detections.csv");
    write_atomic(&p, csv.as_bytes())?;
    written.push(p);

    let figures = crate::figures::draw_all(results, &config, &kinds, &out.join("figures"))?;
    written.extend(figures.iter().map(|(p, _)| p.clone()));

    let md = report_markdown(results, &config, &kinds, &summaries, &figures, out);
    let p = out.join("report.md");
    write_atomic(&p, md.as_bytes())?;
    written.push(p);
    Ok(written)
}

fn csv_escape(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Summary of the per-field false-detection rates of one method.
#[derive(Debug, Clone)]
pub struct FalseSummary {
    /// Method label.
    pub label: String,
    /// With the z ≤ z_max cut (3D methods).
    pub zcut: bool,
    /// Number of fields.
    pub fields: usize,
    /// Mean over fields.
    pub mean: f64,
    /// Gaussian (ML) fit.
    pub mu_fit: f64,
    /// Gaussian (ML) width.
    pub sigma_fit: f64,
    /// Median.
    pub median: f64,
    /// Median absolute deviation (unscaled).
    pub mad: f64,
    /// The paper's (μ_fit, σ_fit, median, MAD), if published.
    pub paper: Option<(f64, f64, f64, f64)>,
    /// The per-field rates.
    pub rates: Vec<f64>,
}

/// Per-method summaries of the per-field false-detection rates (and z-cut versions for 3D).
pub fn false_summaries(results: &MergedResults, kinds: &[MethodKind]) -> Vec<FalseSummary> {
    let mut out = Vec::new();
    for (i, k) in kinds.iter().enumerate() {
        for zcut in [false, true] {
            if zcut && !k.three_d {
                continue;
            }
            let rates: Vec<f64> = results
                .fields
                .iter()
                .map(|f| {
                    if zcut {
                        f.tallies[i].false_rate_zcut()
                    } else {
                        f.tallies[i].false_rate()
                    }
                })
                .collect();
            let g = gaussian_fit(&rates).expect("a study has fields");
            out.push(FalseSummary {
                label: if zcut {
                    format!("{} (z ≤ 1.5)", k.label)
                } else {
                    k.label.clone()
                },
                zcut,
                fields: rates.len(),
                mean: g.mu,
                mu_fit: g.mu,
                sigma_fit: g.sigma,
                median: median(&rates).unwrap_or(f64::NAN),
                mad: mad(&rates).unwrap_or(f64::NAN),
                paper: k.threshold.and_then(|t| paper_false_detections(&k.name, t)),
                rates,
            });
        }
    }
    out
}

fn report_markdown(
    results: &MergedResults,
    config: &StudyConfig,
    kinds: &[MethodKind],
    summaries: &[FalseSummary],
    figures: &[(PathBuf, String)],
    out: &Path,
) -> String {
    let m = &results.manifest;
    let mut s = String::new();
    let _ = writeln!(s, "# wlmap detection study: {}\n", m.name);
    let _ = writeln!(
        s,
        "{} field(s) × {} realisation(s) × {} method(s); master seed {}; wlmap {}; configuration hash `{}`; configuration from {}.\n",
        results.fields.len(),
        config.study.realisations,
        kinds.len(),
        m.seed,
        m.code_version,
        &m.config_hash[..16],
        m.origin
    );
    let _ = writeln!(
        s,
        "Every method saw the same noise realisations of the same galaxies (2D methods: their galaxy-weighted projection). \
         A detection is true when its centroid lies in {:?} (x_min, x_max, y_min, y_max, pixels, 0-based); false detections \
         within {} pixels of an edge are discarded. Rates carry 95 % Wilson intervals. Paper values (Leonard, Lanusse & Starck 2015) \
         are shown where published.\n",
        config.classification.truth_box, config.classification.edge_margin
    );
    let _ = writeln!(s, "## Detection rates\n");
    let mut header = String::from("| field | M [h⁻¹M☉] | z |");
    let mut rule = String::from("|---|---|---|");
    for k in kinds {
        let _ = write!(header, " {} |", k.label);
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    for f in &results.fields {
        let _ = write!(s, "| {} | {:.1e} | {:.2} |", f.id, f.mass_msun_h, f.z);
        for (k, t) in kinds.iter().zip(&f.tallies) {
            let (lo, hi) = wilson_interval(t.detected, t.realisations, Z_95);
            let paper = k
                .threshold
                .and_then(|th| paper_detection_rate(f.id, &k.name, th))
                .map(|p| format!(" (paper {p:.3})"))
                .unwrap_or_default();
            let _ = write!(
                s,
                " {:.3} [{:.2}, {:.2}]{paper} |",
                t.detection_rate(),
                lo,
                hi
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "\n## False detections per reconstruction\n");
    let _ = writeln!(s, "Summaries over fields of the per-field false-detection rate (Gaussian ML fit, median, unscaled MAD).\n");
    let _ = writeln!(s, "| method | μ_fit | σ_fit | median | MAD | paper μ_fit | paper median |\n|---|---|---|---|---|---|---|");
    for fs in summaries {
        let paper = if fs.zcut { None } else { fs.paper };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |",
            fs.label,
            fs.mu_fit,
            fs.sigma_fit,
            fs.median,
            fs.mad,
            fmt_opt(paper.map(|p| p.0), 3),
            fmt_opt(paper.map(|p| p.2), 3)
        );
    }
    let _ = writeln!(s, "\n## Recovered cluster properties (true detections)\n");
    let _ = writeln!(
        s,
        "Mean ± standard deviation over all true detections of each field.\n"
    );
    let _ = writeln!(
        s,
        "| field | method | n | x | y | z | peak |\n|---|---|---|---|---|---|---|"
    );
    for f in &results.fields {
        for (k, t) in kinds.iter().zip(&f.tallies) {
            let n = t.true_detections;
            if n == 0 {
                continue;
            }
            let ms = |i: usize| {
                let mean = t.true_sums[i] / n as f64;
                let var = (t.true_sums_sq[i] / n as f64 - mean * mean).max(0.0);
                format!("{mean:.3} ± {:.3}", var.sqrt())
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                f.id,
                k.label,
                n,
                ms(0),
                ms(1),
                if k.three_d { ms(2) } else { String::new() },
                ms(3)
            );
        }
    }
    let _ = writeln!(s, "\n## Figures\n");
    for (p, caption) in figures {
        let rel = p.strip_prefix(out).unwrap_or(p);
        let _ = writeln!(s, "**{caption}**\n\n![{caption}]({})\n", rel.display());
    }
    let _ = writeln!(s, "## Files\n\n- `detection_rates.csv`, `false_detections.csv`: the tables above, machine-readable.\n- `results.json`: merged tallies (counts, histograms, sums), `manifest.json`: configuration, seed, versions.\n");
    s
}
