//! End-to-end tests of studies: determinism across threads, shards and interruptions,
//! configuration errors, and a statistical test of the classification logic.

mod common;
use common::*;
use std::path::Path;

fn run_ok(args: &[&str]) {
    let o = run(args);
    assert!(o.status.success(), "wlmap {args:?} failed: {}", stderr(&o));
}

fn rates(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("detection_rates.csv")).expect("detection_rates.csv")
}

/// `wlmap study --config CFG --out OUT --quiet EXTRA…`, which must succeed.
fn study_quiet(cfg: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(extra);
    run_ok(&args);
}

fn study_merge_report(cfg: &Path, out: &Path, extra: &[&str]) {
    study_quiet(cfg, out, extra);
    run_ok(&["merge", out.to_str().unwrap()]);
    run_ok(&["report", out.to_str().unwrap()]);
}

#[test]
fn results_do_not_depend_on_threads_shards_or_interruptions() {
    let d = tempfile::tempdir().unwrap();
    let cfg = write(d.path(), "tiny.toml", &tiny_study_toml(6, 2));
    let whole = d.path().join("whole");
    study_merge_report(&cfg, &whole, &["--threads", "1"]);
    let two = d.path().join("two");
    study_merge_report(&cfg, &two, &["--threads", "2"]);
    assert_eq!(rates(&whole), rates(&two), "1 vs 2 threads");
    // Three shards into one directory, then merge.
    let sharded = d.path().join("sharded");
    for i in 0..3 {
        let s = format!("{i}/3");
        run_ok(&[
            "study",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            &s,
            "--quiet",
        ]);
    }
    run_ok(&["merge", sharded.to_str().unwrap()]);
    run_ok(&["report", sharded.to_str().unwrap()]);
    assert_eq!(rates(&whole), rates(&sharded), "whole vs 3 shards");
    // Merged tallies are bit-identical too (counts, histograms, float sums).
    let a: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("results.json")).unwrap()).unwrap();
    let b: serde_json::Value =
        serde_json::from_slice(&std::fs::read(sharded.join("results.json")).unwrap()).unwrap();
    assert_eq!(a["fields"], b["fields"]);
    // An interrupted run: delete some task files (as if killed before writing them), rerun.
    let interrupted = d.path().join("interrupted");
    study_quiet(&cfg, &interrupted, &[]);
    let tasks = files_in(&interrupted.join("tasks"));
    assert_eq!(tasks.len(), 6);
    for t in &tasks[2..5] {
        std::fs::remove_file(interrupted.join("tasks").join(t)).unwrap();
    }
    // A stale temporary file of a killed writer must not confuse the rerun.
    std::fs::write(
        interrupted
            .join("tasks")
            .join(".field088_block0001.json.tmp.1"),
        b"{garbage",
    )
    .unwrap();
    let o = run(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        interrupted.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("3 task(s) computed, 3 already done"),
        "{}",
        stderr(&o)
    );
    run_ok(&["merge", interrupted.to_str().unwrap()]);
    run_ok(&["report", interrupted.to_str().unwrap()]);
    assert_eq!(rates(&whole), rates(&interrupted), "whole vs resumed");
    // The report has its tables and figures.
    for f in [
        "report.md",
        "false_detections.csv",
        "figures/selection_functions.png",
        "figures/roc.png",
    ] {
        assert!(whole.join(f).exists(), "{f} missing");
        assert!(
            std::fs::metadata(whole.join(f)).unwrap().len() > 0,
            "{f} empty"
        );
    }
}

#[test]
fn quiet_prints_no_progress_and_batch_log_lines_give_the_time_left() {
    let d = tempfile::tempdir().unwrap();
    let cfg = write(d.path(), "tiny.toml", &tiny_study_toml(2, 1));
    let quiet = d.path().join("quiet");
    let o = run(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        quiet.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Only the closing summary, no progress line.
    let err = stderr(&o);
    assert!(!err.contains("[wlmap study]"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("4 task(s) computed"), "{err}");
    // Not quiet, stderr not a terminal (a batch log): plain lines with the time left.
    let log = d.path().join("log");
    let o = run(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("[wlmap study]"))
        .collect();
    assert!(!lines.is_empty(), "{err}");
    assert!(lines.iter().all(|l| l.contains(" remaining")), "{err}");
    let last = lines.last().unwrap();
    assert!(
        last.contains("4/4 tasks (100%)") && last.contains("about 0 s remaining"),
        "{err}"
    );
}

/// Every `"detections"` list anywhere in `v`.
fn detection_records(v: &serde_json::Value, out: &mut Vec<serde_json::Value>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                match (k.as_str(), x) {
                    ("detections", serde_json::Value::Array(list)) => out.extend(list.clone()),
                    _ => detection_records(x, out),
                }
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| detection_records(x, out)),
        _ => {}
    }
}

#[test]
fn recorded_detections_carry_the_peak_pixel_beside_the_centroid() {
    let d = tempfile::tempdir().unwrap();
    let toml = tiny_study_toml(2, 2).replace(
        "mean_map_fields = [53]",
        "mean_map_fields = [53]\nrecord_detections = true",
    );
    let cfg = write(d.path(), "rec.toml", &toml);
    let out = d.path().join("rec");
    study_quiet(&cfg, &out, &[]);
    let mut records = Vec::new();
    for t in files_in(&out.join("tasks")) {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("tasks").join(t)).unwrap()).unwrap();
        detection_records(&v, &mut records);
    }
    assert!(!records.is_empty(), "no detections recorded");
    for r in &records {
        let (px, py) = (r["peak_x"].as_u64().unwrap(), r["peak_y"].as_u64().unwrap());
        assert!(px < 64 && py < 64, "{r}");
        assert!(r["x"].as_f64().unwrap().is_finite(), "{r}");
    }
    // Field 53 (7e14 at z = 0.35) is detected: its true detections peak near the centre.
    let near = records
        .iter()
        .filter(|r| r["class"] == "true")
        .all(|r| r["peak_x"].as_u64().unwrap().abs_diff(32) <= 4);
    assert!(near, "{records:?}");
}

#[test]
fn merge_refuses_incomplete_or_foreign_results() {
    let d = tempfile::tempdir().unwrap();
    let cfg = write(d.path(), "tiny.toml", &tiny_study_toml(4, 2));
    let out = d.path().join("r");
    run_ok(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--shard",
        "0/2",
        "--quiet",
    ]);
    let o = run(&["merge", out.to_str().unwrap()]);
    assert_fails_with(&o, &["incomplete", "missing"]);
    assert!(!out.join("results.json").exists());
    // A different configuration in the same directory is refused, nothing overwritten.
    let other = write(d.path(), "other.toml", &tiny_study_toml(4, 1));
    let before = files_in(&out.join("tasks"));
    let o = run(&[
        "study",
        "--config",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_fails_with(&o, &["different configuration"]);
    assert_eq!(before, files_in(&out.join("tasks")));
    // Merging two directories of different studies is refused.
    let out2 = d.path().join("r2");
    run_ok(&[
        "study",
        "--config",
        other.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--quiet",
    ]);
    let o = run(&["merge", out.to_str().unwrap(), out2.to_str().unwrap()]);
    assert_fails_with(&o, &["different studies"]);
}

#[test]
fn bad_configurations_are_reported_before_any_work() {
    let d = tempfile::tempdir().unwrap();
    let good = tiny_study_toml(4, 2);
    let cases = [
        (
            good.replace("realisations = 4", "realisatons = 4"),
            "realisatons",
        ),
        (
            good.replace(
                "name = \"ks\", smoothing_arcmin",
                "name = \"kss\", smoothing_arcmin",
            ),
            "unknown method `kss`",
        ),
        (
            good.replace("realisations = 4", "realisations = -5"),
            "realisations",
        ),
        (
            good.replace(
                "kind = \"snr-clumps\", k = 3.0",
                "kind = \"snr-clumps\", k = -3.0",
            ),
            "k",
        ),
        (
            good.replace(
                "kind = \"snr-clumps\", k = 4.0",
                "kind = \"peaks\", k = 4.0",
            ),
            "unknown detector `peaks`",
        ),
        (
            good.replace("fields = [53, 88]", "fields = [53, 200]"),
            "field",
        ),
        (
            good.replace(
                "smoothing_arcmin = 2.0 }\ndetector = { kind = \"snr-clumps\", k = 4.0",
                "smoothing_arcmin = 2.0, foo = 1 }\ndetector = { kind = \"snr-clumps\", k = 4.0",
            ),
            "foo",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let cfg = write(d.path(), &format!("bad{i}.toml"), text);
        let out = d.path().join(format!("out{i}"));
        let o = run(&[
            "study",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_fails_with(&o, &[needle, &format!("bad{i}.toml")]);
        assert!(
            !out.exists(),
            "case {i}: output directory created for a bad configuration"
        );
    }
    let cfg = write(d.path(), "good.toml", &good);
    let o = run(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        "/nonexistent-parent/out",
    ]);
    assert_fails_with(&o, &["/nonexistent-parent"]);
}

/// The classification logic against its own prediction: with an undetectable cluster
/// (10¹³ h⁻¹M☉ at z = 0.75), "true" detections are false peaks that happen to fall in the
/// 4 × 4 px truth box. False-peak centroids are uniform away from the edges, so with a density
/// ρ per px² per map the number in the box is Poisson with mean λ = 16ρ and the detection rate
/// should be 1 − e^{−λ}. We compare within 3.5 binomial standard errors (plus the error of ρ).
#[test]
fn undetectable_cluster_is_detected_at_the_false_detection_rate() {
    use wlmap_study::{NoProgress, RunOptions, Study, StudyConfig};
    let text = r#"
[study]
name = "undetectable"
seed = 99
realisations = 300
block = 100
fields = []
field = [{ id = 1000, mass_msun_h = 1e13, z = 0.75 }]

[[method]]
label = "KS 2σ"
reconstructor = { name = "ks", smoothing_arcmin = 1.0 }
detector = { kind = "snr-clumps", k = 2.0, min_pix = 3 }
"#;
    let cfg = StudyConfig::from_toml(text, "test").unwrap();
    let study = Study::new(cfg, "test").unwrap();
    let d = tempfile::tempdir().unwrap();
    study
        .run(d.path(), &RunOptions::default(), &NoProgress)
        .unwrap();
    let merged = wlmap_study::merge(&[d.path()], d.path()).unwrap();
    let t = &merged.fields[0].tallies[0];
    let n = t.realisations as f64;
    // Area where false detections are counted: the 64-px grid minus the 4-px edge bands
    // (x, y ∈ [4, 59]: 55 × 55 px²) minus the 4 × 4 px² truth box.
    let area = 55.0 * 55.0 - 16.0;
    let rho = t.false_detections as f64 / (n * area);
    let lambda = 16.0 * rho;
    let predicted = 1.0 - (-lambda).exp();
    let measured = t.detection_rate();
    let se = (predicted * (1.0 - predicted) / n).sqrt()
        + 16.0 * (t.false_detections as f64).sqrt() / (n * area);
    assert!(
        t.false_detections > 100,
        "too few false detections ({}) for a meaningful test",
        t.false_detections
    );
    assert!(
        (measured - predicted).abs() < 3.5 * se,
        "detection rate {measured:.4} vs predicted {predicted:.4} ± {se:.4} (false density {rho:.3e}/px²)"
    );
}
