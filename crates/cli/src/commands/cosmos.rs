//! `wlmap cosmos`: the COSMOS real-data analysis (`wlmap_survey::run_cosmos`,
//! docs/real-data.md §2).

use super::example_data::example_data;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use wlmap_survey::{CosmosConfig, COSMOS_DATA_DIR};

/// COSMOS mass maps (KS, Wiener, MRLens) with random-rotation S/N, the shear-sign test at the
/// massive X-ray groups, peaks cross-matched with the X-ray groups; figures and tables.
#[derive(Debug, Args)]
pub struct CosmosArgs {
    /// Directory holding cosmos_shapes.fits.gz (or cosmos_shapes.fits) and xray_clusters.txt
    /// [default: the repository's data/cosmos, relative to the current directory or else in
    /// the checkout wlmap was built from].
    #[arg(long)]
    data: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "results/cosmos")]
    out: PathBuf,
    /// Rotated-noise realisations behind each S/N map (>= 1).
    #[arg(long, default_value_t = 100)]
    realisations: u64,
}

pub fn run(a: CosmosArgs) -> Result<()> {
    let cfg = CosmosConfig {
        data_dir: example_data(a.data, COSMOS_DATA_DIR, "--data DIR")?,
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
