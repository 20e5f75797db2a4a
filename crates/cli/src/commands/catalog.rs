//! `wlmap catalog`: galaxy catalogues → shear files (`bin`), and a look at their columns
//! (`columns`).

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use wlmap_io::CatalogConfig;
use wlmap_study::registry;

/// Work with galaxy shape catalogues (FITS tables or CSV).
#[derive(Debug, Args)]
pub struct CatalogArgs {
    #[command(subcommand)]
    command: CatalogCommand,
}

#[derive(Debug, Subcommand)]
enum CatalogCommand {
    /// Bin a catalogue to a shear file (per-pixel shear, counts, noise; TAN WCS).
    Bin(BinArgs),
    /// List the columns of a catalogue.
    Columns(ColumnsArgs),
}

/// `wlmap catalog bin`.
#[derive(Debug, Args)]
struct BinArgs {
    /// Input catalogue: FITS binary table (.fits) or CSV (.csv, .txt).
    #[arg(long)]
    catalog: PathBuf,
    /// Binning configuration (TOML; keys as in docs/real-data.md). `--set` overrides it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Configuration key, `key=value` (repeatable), e.g. `--set e1_sign=1 --set e2_sign=1
    /// --set pixel_arcmin=0.5 --set weight_column=weight`.
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Output shear file (FITS, the format `wlmap reconstruct` reads).
    #[arg(long)]
    out: PathBuf,
}

/// `wlmap catalog columns`.
#[derive(Debug, Args)]
struct ColumnsArgs {
    /// Input catalogue.
    #[arg(long)]
    catalog: PathBuf,
    /// FITS extension name of the table (default: the first table).
    #[arg(long)]
    hdu: Option<String>,
}

pub fn run(a: CatalogArgs) -> Result<()> {
    match a.command {
        CatalogCommand::Bin(b) => run_bin(b),
        CatalogCommand::Columns(c) => run_columns(c),
    }
}

/// The configuration from the TOML file (if any) with the `--set` assignments on top.
fn config(file: Option<&PathBuf>, set: &[String]) -> Result<CatalogConfig> {
    let mut table = match file {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str::<toml::Table>(&text)
                .with_context(|| format!("parsing {}", p.display()))?
        }
        None => toml::Table::new(),
    };
    for (k, v) in registry::table_from_assignments(set).map_err(anyhow::Error::msg)? {
        table.insert(k, v);
    }
    let cfg: CatalogConfig =
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| {
                anyhow::anyhow!(
                    "binning configuration: {}",
                    e.to_string().trim().replace('\n', " ")
                )
            })?;
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("binning configuration: {e}"))?;
    Ok(cfg)
}

fn run_bin(a: BinArgs) -> Result<()> {
    let cfg = config(a.config.as_ref(), &a.set)?;
    let cat = wlmap_io::read_catalog(&a.catalog, &cfg)
        .with_context(|| format!("reading {}", a.catalog.display()))?;
    let binned = wlmap_io::bin_catalog(&cat, &cfg)
        .with_context(|| format!("binning {}", a.catalog.display()))?;
    wlmap_io::write_shear_fits(&a.out, &binned.shear)
        .with_context(|| format!("writing {}", a.out.display()))?;
    for w in &binned.report.warnings {
        eprintln!("warning: {w}");
    }
    eprint!("{}", binned.report.summary());
    let g = binned.shear.survey.grid;
    let (ra0, dec0) = binned.wcs.projection.centre_deg();
    eprintln!(
        "wrote {} ({} x {} pixels of {} arcmin about RA {ra0:.5}, Dec {dec0:.5}; {}; e1_sign {}, e2_sign {})",
        a.out.display(),
        g.nx,
        g.ny,
        g.pixel_arcmin,
        binned.wcs.orientation().keyword(),
        cfg.e1_sign.unwrap_or(0),
        cfg.e2_sign.unwrap_or(0)
    );
    Ok(())
}

fn run_columns(a: ColumnsArgs) -> Result<()> {
    let names = wlmap_io::catalog_column_names(&a.catalog, a.hdu.as_deref())
        .with_context(|| format!("reading {}", a.catalog.display()))?;
    for n in names {
        println!("{n}");
    }
    Ok(())
}
