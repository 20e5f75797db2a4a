//! `wlmap cosmos`: the COSMOS real-data analysis (`wlmap_survey::run_cosmos`,
//! docs/real-data.md §2).

use anyhow::{bail, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use wlmap_survey::CosmosConfig;

/// Where the COSMOS data are looked for when `--data` is not given, relative to the current
/// directory: the shared data folder beside a checkout (run from the repository root), then
/// inside it.
const DATA_CANDIDATES: [&str; 2] = ["../shared/data/cosmos", "shared/data/cosmos"];

/// COSMOS mass maps (KS, Wiener, MRLens) with random-rotation S/N, the shear-sign test at the
/// massive X-ray groups, peaks cross-matched with the X-ray groups; figures and tables.
#[derive(Debug, Args)]
pub struct CosmosArgs {
    /// Directory holding cosmos_shapes.fits and xray_clusters.txt [default: the first of
    /// ../shared/data/cosmos, shared/data/cosmos that exists].
    #[arg(long)]
    data: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "results/cosmos")]
    out: PathBuf,
    /// Rotated-noise realisations behind each S/N map (>= 1).
    #[arg(long, default_value_t = 100)]
    realisations: u64,
}

/// The data directory: `--data`, else the first existing default candidate.
fn data_dir(given: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(d) = given {
        return Ok(d);
    }
    match DATA_CANDIDATES.iter().map(Path::new).find(|p| p.is_dir()) {
        Some(p) => Ok(p.to_path_buf()),
        None => bail!(
            "no COSMOS data directory found (looked for {} relative to {}); give one with --data DIR",
            DATA_CANDIDATES.join(" and "),
            std::env::current_dir()
                .map(|d| d.display().to_string())
                .unwrap_or_else(|_| ".".into())
        ),
    }
}

pub fn run(a: CosmosArgs) -> Result<()> {
    let cfg = CosmosConfig {
        data_dir: data_dir(a.data)?,
        out_dir: a.out,
        realisations: a.realisations,
        ..CosmosConfig::default()
    };
    let t0 = std::time::Instant::now();
    let report = wlmap_survey::run_cosmos(&cfg, &mut |line| eprintln!("{line}"))?;
    println!("{}", report.summary_markdown.trim_end());
    eprintln!(
        "wrote {} ({} files, {:.1} s)",
        report.out_dir.display(),
        report.files.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
