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
        "# wlmap detect: centroid (x, y, plane) and peak pixel (peak_x, peak_y, peak_plane: where \
         the clump's largest value lies) in 0-based pixel coordinates (pixel centres at integers)\n",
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
    let columns = "id,x,y,plane,z,peak_x,peak_y,peak_plane,peak_z,peak,npix,sum";
    if wcs.is_some() {
        csv.push_str(
            "# ra, dec (centroid), peak_ra, peak_dec (peak pixel): degrees (J2000), from the \
             map's TAN WCS\n",
        );
        csv.push_str(&format!("{columns},ra,dec,peak_ra,peak_dec\n"));
    } else {
        csv.push_str(&format!("{columns}\n"));
    }
    for (i, d) in dets.iter().enumerate() {
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.6}")).unwrap_or_default();
        let _ = write!(
            csv,
            "{},{:.6},{:.6},{},{},{},{},{},{},{:.6e},{},{:.6e}",
            i + 1,
            d.x,
            d.y,
            opt(d.plane),
            opt(d.z),
            d.peak_x,
            d.peak_y,
            d.peak_plane.map(|p| p.to_string()).unwrap_or_default(),
            opt(d.peak_z),
            d.peak,
            d.npix,
            d.sum
        );
        if let Some(w) = &wcs {
            let (ra, dec) = w.pixel_to_world(d.x, d.y);
            let (pra, pdec) = w.pixel_to_world(d.peak_x as f64, d.peak_y as f64);
            let _ = write!(csv, ",{ra:.7},{dec:.7},{pra:.7},{pdec:.7}");
        }
        csv.push('\n');
    }
    wlmap_study::write_atomic(&a.out, csv.as_bytes())?;
    eprintln!("wrote {} ({} detection(s))", a.out.display(), dets.len());
    Ok(())
}
