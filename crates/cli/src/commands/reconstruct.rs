//! `wlmap reconstruct` and `wlmap methods`.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use wlmap_io::{HeaderCard, Provenance};
use wlmap_study::registry;

/// Reconstruct a mass map from a shear file.
#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// Method name (see `wlmap methods`).
    #[arg(long)]
    method: String,
    /// Input shear file (the format `wlmap simulate` writes).
    #[arg(long)]
    input: PathBuf,
    /// Method parameter, `key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output map (FITS).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: ReconstructArgs) -> Result<()> {
    let mut table = registry::table_from_assignments(&a.set).map_err(anyhow::Error::msg)?;
    table.insert("name".into(), toml::Value::String(a.method.clone()));
    let method = registry::build_reconstructor(&table).map_err(anyhow::Error::msg)?;
    let input = wlmap_io::read_shear_fits(&a.input)
        .with_context(|| format!("reading {}", a.input.display()))?;
    let plan = method
        .plan(&input.survey)
        .with_context(|| format!("planning {}", a.method))?;
    let rec = plan
        .reconstruct(&input.data)
        .with_context(|| format!("reconstructing with {}", a.method))?;
    let mut header = Vec::new();
    // Carry the provenance of the data (field, seed, realisation) into the map.
    for key in [
        "FIELD", "SEED", "REALIS", "E1SIGN", "E2SIGN", "MASS", "ZHALO", "CONC",
    ] {
        if let Some(c) = wlmap_io::find_card(&input.header, key) {
            header.push(c.clone());
        }
    }
    header.extend(
        Provenance {
            method: Some(method.name().to_string()),
            ..Provenance::default()
        }
        .cards()?,
    );
    header.extend(wlmap_io::parameter_cards("PARAM", &method.parameters())?);
    // Maps from catalogue data carry the sky WCS of their grid (TAN, RA increasing to the left).
    header.extend(wlmap_io::wcs_cards(&input.header));
    header.push(HeaderCard::new(
        "PIXARCM",
        input.survey.grid.pixel_arcmin,
        "pixel side [arcmin]",
    )?);
    header.push(HeaderCard::new(
        "INPUT",
        file_name(&a.input).as_str(),
        "input shear file",
    )?);
    wlmap_io::write_reconstruction_fits(&a.out, &rec, &header)
        .with_context(|| format!("writing {}", a.out.display()))?;
    let sigma = rec
        .noise_sigma
        .as_ref()
        .map(|s| format!(", map noise sigma {:.4e}", s[0]))
        .unwrap_or_default();
    eprintln!(
        "wrote {} ({}, {} plane(s){sigma})",
        a.out.display(),
        method.name(),
        rec.n_planes()
    );
    Ok(())
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// List the registered methods and detectors with their parameters.
#[derive(Debug, Args)]
pub struct MethodsArgs {}

pub fn run_methods(_a: MethodsArgs) -> Result<()> {
    println!("Reconstruction methods (wlmap reconstruct --method NAME --set key=value):\n");
    for m in registry::methods() {
        let dim = match m.dimensionality {
            wlmap_core::Dimensionality::TwoD => "2D",
            wlmap_core::Dimensionality::ThreeD => "3D",
        };
        println!("  {} ({dim}) — {}", m.name, m.summary);
        print_params(&(m.params)());
    }
    println!("Detectors (wlmap detect --detector KIND --set key=value; `detector = {{ kind = … }}` in studies):\n");
    for d in registry::detectors() {
        println!("  {} — {}", d.kind, d.summary);
        print_params(&(d.params)());
    }
    Ok(())
}

fn print_params(params: &[wlmap_core::ParamDoc]) {
    for p in params {
        let unit = if p.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", p.unit)
        };
        println!("      {:<22} = {:<12}{unit}  {}", p.name, p.default, p.help);
    }
    println!();
}
