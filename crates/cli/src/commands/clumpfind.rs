//! `wlmap clumpfind`: ClumpFind (CLFIND) on any 2D map or 3D cube, to a label image and an
//! optional CSV clump catalogue.
//!
//! Two modes:
//! - **project** (default): `ClumpFindParams::new` — nearest-peak (IDL) split, full
//!   connectivity, edge clumps kept, no thin test, raw-value centroids (`docs/methods/clumpfind.md`
//!   §11); `--min-pixels` defaults to Williams' IDL values, 20 in 2D and 6 in 3D.
//! - **`--cupid`**: `ClumpFindParams::cupid` — parity with Starlink CUPID: friends-of-friends
//!   (ApJ) split, edge clumps rejected, thin clumps rejected, MaxBad = 0.05, CUPID tie-breaks and
//!   configuration checks, background-subtracted centroids; `--min-pixels` defaults to CUPID's
//!   beam-based MinPix (FWHM 2 pixels on every axis, `docs/methods/clumpfind.md` §9.1).
//!
//! In both modes `--levels`, `--split`, `--connectivity`, `--min-pixels`,
//! `--allow-edge`/`--reject-edge` and `--reject-thin`/`--keep-thin` override the mode's
//! choice. MaxBad, the tie-break rule and the centroid weights always follow the mode (MaxBad
//! only matters for masked pixels, which the CLI never passes: NaN and ±∞ pixels are invalid).

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};
use ndarray::{Array3, Axis};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wlmap_detect::{
    clumpfind_2d, clumpfind_3d, CentroidWeight, ClumpFindOptions, ClumpFindParams, ClumpResult,
    Levels, Variant,
};

/// Find clumps (ClumpFind / CLFIND) in a 2D map or 3D cube.
///
/// Arrays are read as [plane][y][x]: in a .npy file x is the last (fastest) axis, in FITS
/// NAXIS1 = x. A 3D array with a single plane is treated as a 2D map. NaN and ±inf pixels are
/// invalid (they never join a clump and separate clumps).
#[derive(Debug, Args)]
pub struct ClumpfindArgs {
    /// Input map or cube (.npy or .fits).
    #[arg(long)]
    input: PathBuf,
    /// Lowest contour level T_low (data units).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "levels"
    )]
    tlow: Option<f64>,
    /// Level spacing ΔT > 0 (data units); levels T_low, T_low + ΔT, … up to the maximum.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "levels"
    )]
    delta: Option<f64>,
    /// Explicit contour levels, comma-separated, any order (replaces --tlow/--delta; the
    /// lowest is T_low). Write `--levels=-1,0,1` when the first level is negative.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        conflicts_with_all = ["tlow", "delta"],
        value_name = "L1,L2,…"
    )]
    levels: Option<Vec<f64>>,
    /// Neighbours: 4 or 8 for a 2D map, 6, 18 or 26 for a 3D cube [default: 8 / 26].
    #[arg(long)]
    connectivity: Option<u32>,
    /// Split rule for groups touching several clumps: fof = friends of friends (ApJ paper
    /// rule), nearest-peak = Williams' IDL rule [default: nearest-peak; fof with --cupid].
    #[arg(long, value_enum)]
    split: Option<Split>,
    /// Minimum clump size in pixels [default: 20 in 2D, 6 in 3D; with --cupid CUPID's
    /// beam-based MinPix].
    #[arg(long)]
    min_pixels: Option<usize>,
    /// Keep clumps that touch the array boundary [default without --cupid].
    #[arg(long, conflicts_with = "reject_edge")]
    allow_edge: bool,
    /// Reject clumps that touch the array boundary [default with --cupid].
    #[arg(long)]
    reject_edge: bool,
    /// Reject clumps whose bounding box is one pixel wide on some axis [default with --cupid].
    #[arg(long, conflicts_with = "keep_thin")]
    reject_thin: bool,
    /// Keep one-pixel-thin clumps [default without --cupid].
    #[arg(long)]
    keep_thin: bool,
    /// CUPID-compatibility preset (parity with Starlink CUPID's ClumpFind).
    ///
    /// Sets: fof split, edge clumps rejected, thin clumps rejected, MaxBad = 0.05, CUPID's
    /// configuration checks (T_low in [min, max) of the data, at least 2 levels), CUPID
    /// tie-breaks, background-subtracted centroids, and CUPID's beam-based default MinPix
    /// (FWHM 2 pixels). --levels, --split, --connectivity, --min-pixels, --allow-edge and
    /// --keep-thin still override; the rest is fixed by the preset.
    #[arg(long)]
    cupid: bool,
    /// Output label image (.npy or .fits, int32): 0 = no clump, 1 … N by decreasing peak.
    #[arg(long)]
    out: PathBuf,
    /// Output clump catalogue (CSV), one row per clump.
    #[arg(long)]
    catalog: Option<PathBuf>,
}

/// The `--split` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Split {
    /// Friends of friends: the touching clumps grow into the group layer by layer (ApJ).
    Fof,
    /// Each pixel goes to the nearest peak among the touching clumps (IDL).
    NearestPeak,
}

impl Split {
    fn variant(self) -> Variant {
        match self {
            Split::Fof => Variant::Apj,
            Split::NearestPeak => Variant::Idl,
        }
    }

    fn of(v: Variant) -> Split {
        match v {
            Variant::Apj => Split::Fof,
            Variant::Idl => Split::NearestPeak,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Split::Fof => "fof",
            Split::NearestPeak => "nearest-peak",
        }
    }
}

pub fn run(a: ClumpfindArgs) -> Result<()> {
    // Output checks first, so that no work is done for an output that cannot be written.
    wlmap_io::ArrayFormat::of_path(&a.out).context("--out")?;
    check_output_dir("--out", &a.out)?;
    if let Some(c) = &a.catalog {
        check_output_dir("--catalog", c)?;
    }
    let levels = match (&a.levels, a.tlow, a.delta) {
        (Some(list), _, _) => Levels::Explicit(list.clone()),
        (None, Some(tlow), Some(delta)) => Levels::Linear { tlow, delta },
        _ => bail!("give --tlow and --delta, or --levels"),
    };
    let explicit = a.levels.is_some();
    levels.validate().map_err(|e| option_error(e, explicit))?;

    let cube = wlmap_io::read_array(&a.input).context("--input")?;
    let ndim = if cube.dim().0 == 1 { 2 } else { 3 };
    let params = options(&a, levels)
        .params(cube.view())
        .map_err(|e| option_error(e, explicit))?;
    let result = if ndim == 2 {
        clumpfind_2d(cube.index_axis(Axis(0), 0), None, &params)
    } else {
        clumpfind_3d(cube.view(), None, &params)
    }
    .map_err(|e| option_error(e, explicit))
    .with_context(|| format!("clumpfind on {}", a.input.display()))?;

    let settings = settings(&a, &params, ndim);
    write_outputs(&a, &cube, &result, &settings)?;

    let (np, ny, nx) = cube.dim();
    let shape = if ndim == 2 {
        format!("{nx}x{ny} map")
    } else {
        format!("{nx}x{ny}x{np} cube")
    };
    let catalog = a
        .catalog
        .as_ref()
        .map(|c| format!(", {}", c.display()))
        .unwrap_or_default();
    eprintln!(
        "clumpfind: {} clump(s) in {shape}, {} level(s) ({}), split {}, {}-connected, \
         min {} px{}; wrote {}{catalog}",
        result.clumps.len(),
        result.n_levels,
        levels_text(&params.levels),
        Split::of(params.variant).name(),
        connectivity(params.connectivity, ndim),
        params.min_pix,
        if a.cupid { ", cupid preset" } else { "" },
        a.out.display(),
    );
    Ok(())
}

/// The mode (`--cupid` or project) with the overriding flags.
fn options(a: &ClumpfindArgs, levels: Levels) -> ClumpFindOptions {
    let flag = |on: bool, off: bool| match (on, off) {
        (true, _) => Some(true),
        (_, true) => Some(false),
        _ => None,
    };
    ClumpFindOptions {
        levels,
        min_pixels: a.min_pixels,
        connectivity: a.connectivity,
        split: a.split.map(Split::variant),
        allow_edge: flag(a.allow_edge, a.reject_edge),
        reject_thin: flag(a.reject_thin, a.keep_thin),
        cupid: a.cupid,
    }
}

/// A library error with the parameter name replaced by the command-line option.
fn option_error(e: wlmap_core::Error, explicit: bool) -> anyhow::Error {
    match e {
        wlmap_core::Error::InvalidParameter {
            name,
            value,
            reason,
        } => {
            let opt = match name.as_str() {
                "levels.tlow" | "levels.delta" | "levels.explicit" if explicit => "--levels",
                "levels.tlow" => "--tlow",
                "levels.delta" => "--delta",
                "min_pix" => "--min-pixels",
                "connectivity" => "--connectivity",
                other => other,
            };
            anyhow!("{opt} {value}: {reason}")
        }
        other => anyhow::Error::new(other),
    }
}

/// Refuses an output whose directory does not exist (or is not a directory).
fn check_output_dir(opt: &str, path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!(
            "{opt} {}: directory {} does not exist or is not a directory",
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

fn connectivity(c: Option<u32>, ndim: usize) -> u32 {
    c.unwrap_or(if ndim == 2 { 8 } else { 26 })
}

fn levels_text(l: &Levels) -> String {
    match l {
        Levels::Linear { tlow, delta } => format!("T_low = {tlow}, delta = {delta}"),
        Levels::Explicit(list) => format!(
            "explicit, T_low = {}",
            list.iter().copied().fold(f64::INFINITY, f64::min)
        ),
    }
}

/// The run's settings as `(name, value)` pairs (FITS cards and catalogue header).
fn settings(a: &ClumpfindArgs, p: &ClumpFindParams, ndim: usize) -> Vec<(String, String)> {
    let mut s: Vec<(String, String)> = Vec::new();
    let mut put = |k: &str, v: String| s.push((k.to_string(), v));
    put("mode", if a.cupid { "cupid" } else { "project" }.into());
    match &p.levels {
        Levels::Linear { tlow, delta } => {
            put("tlow", tlow.to_string());
            put("delta", delta.to_string());
        }
        Levels::Explicit(list) => {
            let text: Vec<String> = list.iter().map(f64::to_string).collect();
            put("levels", text.join(" "));
        }
    }
    put("split", Split::of(p.variant).name().into());
    put(
        "connectivity",
        connectivity(p.connectivity, ndim).to_string(),
    );
    put("min_pixels", p.min_pix.to_string());
    put("allow_edge", p.allow_edge.to_string());
    put("reject_thin", p.reject_thin.to_string());
    put(
        "max_bad",
        p.max_bad.map_or("none".into(), |m| m.to_string()),
    );
    put(
        "centroid",
        match p.centroid_weight {
            CentroidWeight::Raw => "value-weighted",
            CentroidWeight::BackgroundSubtracted => "background-subtracted",
        }
        .into(),
    );
    s
}

/// Writes the label image and the catalogue; if the catalogue fails, the new label image is
/// removed again so that a failed command leaves no output.
fn write_outputs(
    a: &ClumpfindArgs,
    cube: &Array3<f64>,
    result: &ClumpResult,
    settings: &[(String, String)],
) -> Result<()> {
    if i32::try_from(result.clumps.len()).is_err() {
        bail!("{} clumps do not fit int32 labels", result.clumps.len());
    }
    // Every label is ≤ the clump count, checked above to fit i32.
    let labels: Array3<i32> = result.labels.mapv(|l| l as i32);
    let mut header = wlmap_io::parameter_cards("CLUMPFIND", settings)?;
    header.push(wlmap_io::HeaderCard::new(
        "NCLUMPS",
        result.clumps.len() as i64,
        "number of clumps",
    )?);
    let catalog = a
        .catalog
        .as_ref()
        .map(|_| catalog_csv(a, cube, result, settings));
    wlmap_io::write_array(&a.out, &labels, &header).context("--out")?;
    if let (Some(path), Some(text)) = (&a.catalog, catalog) {
        let written = wlmap_io::write_atomically(path, |tmp| {
            std::fs::write(tmp, text.as_bytes()).map_err(|e| wlmap_io::IoError::Io {
                path: tmp.to_path_buf(),
                source: e,
            })
        });
        if let Err(e) = written {
            let _ = std::fs::remove_file(&a.out);
            return Err(anyhow::Error::new(e).context("--catalog"));
        }
    }
    Ok(())
}

/// The clump catalogue: `#` header lines, a column line, one row per clump.
fn catalog_csv(
    a: &ClumpfindArgs,
    cube: &Array3<f64>,
    result: &ClumpResult,
    settings: &[(String, String)],
) -> String {
    let three = result.ndim == 3;
    let (np, ny, nx) = cube.dim();
    let mut csv = String::from(
        "# wlmap clumpfind: peak, centroid and bbox in 0-based pixel coordinates (pixel centres \
         at integers; x = last array axis = FITS NAXIS1, y, plane); bbox bounds inclusive\n",
    );
    let shape = if three {
        format!("{nx} x {ny} x {np}")
    } else {
        format!("{nx} x {ny}")
    };
    let _ = writeln!(csv, "# input = {} ({shape})", a.input.display());
    let list: Vec<String> = settings.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let _ = writeln!(csv, "# {}", list.join(", "));
    let _ = writeln!(csv, "# levels used = {}", result.n_levels);
    let cols: &[&str] = if three {
        &[
            "id",
            "npix",
            "peak",
            "peak_x",
            "peak_y",
            "peak_plane",
            "centroid_x",
            "centroid_y",
            "centroid_plane",
            "sum",
            "bbox_x_min",
            "bbox_x_max",
            "bbox_y_min",
            "bbox_y_max",
            "bbox_plane_min",
            "bbox_plane_max",
            "touches_edge",
        ]
    } else {
        &[
            "id",
            "npix",
            "peak",
            "peak_x",
            "peak_y",
            "centroid_x",
            "centroid_y",
            "sum",
            "bbox_x_min",
            "bbox_x_max",
            "bbox_y_min",
            "bbox_y_max",
            "touches_edge",
        ]
    };
    csv.push_str(&cols.join(","));
    csv.push('\n');
    let axes = if three { 3 } else { 2 };
    for c in &result.clumps {
        let mut row = vec![
            c.id.to_string(),
            c.npix.to_string(),
            c.peak_value.to_string(),
        ];
        row.extend(c.peak_pos[..axes].iter().map(usize::to_string));
        row.extend(c.centroid[..axes].iter().map(|v| format!("{v:.6}")));
        row.push(c.sum.to_string());
        for k in 0..axes {
            row.push(c.bbox_min[k].to_string());
            row.push(c.bbox_max[k].to_string());
        }
        row.push(c.touches_edge.to_string());
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    csv
}
