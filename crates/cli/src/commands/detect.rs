//! `wlmap detect`: a detector on a reconstruction file, to a CSV peak catalogue.

use anyhow::{Context, Result};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use wlmap_study::registry;

/// Detect peaks (clusters) in a map written by `wlmap reconstruct`.
#[derive(Debug, Args)]
pub struct DetectArgs {
    /// Input map (FITS, from `wlmap reconstruct`).
    #[arg(long)]
    input: PathBuf,
    /// Detector kind: support-clumps, clumps or snr-clumps (see `wlmap methods`).
    #[arg(long)]
    detector: String,
    /// Detector parameter, `key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output catalogue (CSV): one row per detection.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: DetectArgs) -> Result<()> {
    let mut table = registry::table_from_assignments(&a.set).map_err(anyhow::Error::msg)?;
    table.insert("kind".into(), toml::Value::String(a.detector.clone()));
    let detector = registry::build_detector(&table).map_err(anyhow::Error::msg)?;
    let (rec, header) = wlmap_io::read_reconstruction_fits(&a.input)
        .with_context(|| format!("reading {}", a.input.display()))?;
    let dets = detector
        .detect(&rec)
        .with_context(|| format!("detector {}", a.detector))?;
    let mut csv = String::from(
        "# wlmap detect: centroids in 0-based pixel coordinates (pixel centres at integers)\n",
    );
    let _ = writeln!(
        csv,
        "# input = {}, detector = {}",
        a.input.display(),
        a.detector
    );
    for (k, v) in detector.parameters() {
        let _ = writeln!(csv, "# {k} = {v}");
    }
    // Maps of real data carry a TAN WCS: give sky positions too.
    let wcs = wlmap_io::TanWcs::from_cards(&header).ok();
    if wcs.is_some() {
        csv.push_str("# ra, dec: degrees (J2000), from the map's TAN WCS\n");
        csv.push_str("id,x,y,plane,z,peak,npix,sum,ra,dec\n");
    } else {
        csv.push_str("id,x,y,plane,z,peak,npix,sum\n");
    }
    for (i, d) in dets.iter().enumerate() {
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.6}")).unwrap_or_default();
        let _ = write!(
            csv,
            "{},{:.6},{:.6},{},{},{:.6e},{},{:.6e}",
            i + 1,
            d.x,
            d.y,
            opt(d.plane),
            opt(d.z),
            d.peak,
            d.npix,
            d.sum
        );
        if let Some(w) = &wcs {
            let (ra, dec) = w.pixel_to_world(d.x, d.y);
            let _ = write!(csv, ",{ra:.7},{dec:.7}");
        }
        csv.push('\n');
    }
    wlmap_study::write_atomic(&a.out, csv.as_bytes())?;
    eprintln!("wrote {} ({} detection(s))", a.out.display(), dets.len());
    Ok(())
}
