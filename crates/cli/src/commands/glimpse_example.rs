//! `wlmap glimpse-example`: the tomographic catalogue example
//! (`wlmap_survey::run_glimpse_example`, docs/real-data.md §3).

use super::example_data::example_data;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use wlmap_survey::{GlimpseExampleConfig, GLIMPSE_EXAMPLE_CATALOGUE};

/// GLIMPSE on the example tomographic catalogue: equal-count photo-z bins, noisy vs noiseless
/// ellipticities (shear files, δ cubes, summary).
#[derive(Debug, Args)]
pub struct GlimpseExampleArgs {
    /// The example catalogue (FITS table with ra_gal, dec_gal in arcmin, e1n_gal, e2n_gal,
    /// e1_gal, e2_gal, z_phot, z_sig, z) [default: the repository's
    /// data/glimpse_example/cat_3_0.fits, relative to the current directory or else in the
    /// checkout wlmap was built from].
    #[arg(long)]
    catalog: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "results/glimpse_example")]
    out: PathBuf,
    /// Equal-count photo-z bins, also the GLIMPSE lens planes (1 to 64).
    #[arg(long, default_value_t = 5)]
    bins: usize,
}

pub fn run(a: GlimpseExampleArgs) -> Result<()> {
    let cfg = GlimpseExampleConfig {
        catalog: example_data(a.catalog, GLIMPSE_EXAMPLE_CATALOGUE, "--catalog FILE")?,
        out_dir: a.out,
        bins: a.bins,
        ..GlimpseExampleConfig::default()
    };
    let report = wlmap_survey::run_glimpse_example(&cfg, &mut |line| eprintln!("{line}"))?;
    println!("{}", report.summary_markdown.trim_end());
    eprintln!(
        "wrote {} ({} files)",
        report.out_dir.display(),
        report.files.len()
    );
    Ok(())
}
