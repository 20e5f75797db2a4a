//! The SLURM job-array template of `docs/campaigns.md`, run for three shards with the SLURM
//! variables set, then the merge template; the result equals an unsharded run.

mod common;
use common::*;
use std::process::Command;

#[test]
fn slurm_template_runs_shards_that_merge_to_the_unsharded_result() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let d = tempfile::tempdir().unwrap();
    let cfg = write(d.path(), "tiny.toml", &tiny_study_toml(4, 1));
    let out = d.path().join("campaign");
    for id in 0..3 {
        let o = Command::new("bash")
            .arg(root.join("docs/slurm/wlmap-array.sh"))
            .arg(&cfg)
            .arg(&out)
            .env("WLMAP", env!("CARGO_BIN_EXE_wlmap"))
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_CPUS_PER_TASK", "1")
            .output()
            .unwrap();
        assert!(o.status.success(), "array task {id}: {}", stderr(&o));
    }
    let o = Command::new("bash")
        .arg(root.join("docs/slurm/wlmap-merge.sh"))
        .arg(&out)
        .env("WLMAP", env!("CARGO_BIN_EXE_wlmap"))
        .output()
        .unwrap();
    assert!(o.status.success(), "merge: {}", stderr(&o));
    let whole = d.path().join("whole");
    for args in [
        vec![
            "study",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
            "--quiet",
        ],
        vec!["merge", whole.to_str().unwrap()],
        vec!["report", whole.to_str().unwrap()],
    ] {
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(
        std::fs::read(out.join("detection_rates.csv")).unwrap(),
        std::fs::read(whole.join("detection_rates.csv")).unwrap()
    );
}
