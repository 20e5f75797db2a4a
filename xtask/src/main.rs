//! `cargo xtask …`: developer and study tasks. Holds no science: it builds the release binary
//! and runs it (`compare`), or runs the benchmark programs of the crates (`bench`).
//!
//! - `cargo xtask compare [--preset quick|paper | --config FILE] [--out DIR] [--threads N]`:
//!   builds `wlmap` in release mode, runs the study, merges it and writes the report; prints
//!   where the report is.
//! - `cargo xtask bench`: runs every crate's benchmark example in release mode, one thread.
//! - `cargo xtask cosmos [--data DIR] [--out DIR] [--realisations N]`: the COSMOS real-data
//!   analysis (docs/real-data.md) through the release binary, `wlmap cosmos` (crate
//!   `wlmap-survey`): bins the catalogue, KS + Gaussian, Wiener and MRLens maps with
//!   random-rotation significance, peaks cross-matched with the X-ray groups, figures and
//!   tables in `results/cosmos/`; then the catalogue-binning benchmark (one core).
//! - `cargo xtask masks [--realisations N] [--out FILE] [--only TEXT]`: the masked-strip study
//!   of the methods (docs/real-data.md §Masks; the `mask_study` example of wlmap-study,
//!   release; `--only` keeps the methods whose label contains TEXT), a Markdown table in
//!   `results/masks/masks.md`; exits non-zero if a judged method fails a verdict.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("compare") => compare(&args[1..]),
        Some("bench") => bench(&args[1..]),
        Some("cosmos") => cosmos(&args[1..]),
        Some("masks") => masks(&args[1..]),
        Some("-h") | Some("--help") | None => {
            println!("usage: cargo xtask compare [--preset quick|paper | --config FILE] [--out DIR] [--threads N]");
            println!("       cargo xtask bench");
            println!("       cargo xtask cosmos [--data DIR] [--out DIR] [--realisations N]");
            println!("       cargo xtask masks [--realisations N] [--out FILE] [--only TEXT]");
            Ok(())
        }
        Some(other) => bail!("unknown xtask `{other}` (available: compare, bench, cosmos, masks)"),
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Cargo's build directory: `CARGO_TARGET_DIR` if set (relative to the workspace root when
/// relative), else `target/` in the workspace.
fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => root().join(d),
        _ => root().join("target"),
    }
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

fn run(mut c: Command, what: &str) -> Result<()> {
    let status = c
        .status()
        .with_context(|| format!("could not start {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

fn compare(args: &[String]) -> Result<()> {
    let mut source = vec!["--preset".to_string(), "quick".to_string()];
    let mut out: Option<PathBuf> = None;
    let mut threads: Option<String> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .with_context(|| format!("{a} needs a value"))
        };
        match a.as_str() {
            "--preset" => source = vec!["--preset".into(), value()?],
            "--config" => source = vec!["--config".into(), value()?],
            "--out" => out = Some(PathBuf::from(value()?)),
            "--threads" => threads = Some(value()?),
            other => bail!("unknown option `{other}` for compare"),
        }
    }
    let name = if source[0] == "--preset" {
        source[1].clone()
    } else {
        Path::new(&source[1])
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "study".into())
    };
    let out = out.unwrap_or_else(|| root().join("results").join(&name));
    eprintln!("[xtask] building wlmap (release)…");
    let mut b = cargo();
    b.args(["build", "--release", "--quiet", "-p", "wlmap"]);
    run(b, "cargo build --release")?;
    let exe = target_dir().join("release").join("wlmap");
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let mut s = Command::new(&exe);
    s.arg("study").args(&source).arg("--out").arg(&out);
    if let Some(t) = &threads {
        s.args(["--threads", t]);
    }
    run(s, "wlmap study")?;
    let mut m = Command::new(&exe);
    m.arg("merge").arg(&out);
    run(m, "wlmap merge")?;
    let mut r = Command::new(&exe);
    r.arg("report").arg(&out);
    run(r, "wlmap report")?;
    println!("report: {}", out.join("report.md").display());
    Ok(())
}

fn bench(args: &[String]) -> Result<()> {
    if !args.is_empty() {
        bail!("bench takes no options");
    }
    let benches = [
        ("wlmap-ks", "bench_ks"),
        ("wlmap-wiener", "bench_wiener"),
        ("wlmap-mrlens", "bench_mrlens"),
        ("wlmap-glimpse", "bench_glimpse"),
        ("wlmap-detect", "clumpfind_speed"),
    ];
    for (pkg, ex) in benches {
        eprintln!("[xtask] {pkg} / {ex}");
        let mut c = cargo();
        c.args(["run", "--release", "--quiet", "-p", pkg, "--example", ex]);
        c.env("RAYON_NUM_THREADS", "1");
        run(c, &format!("{pkg} example {ex}"))?;
    }
    Ok(())
}

fn cosmos(args: &[String]) -> Result<()> {
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--data" | "--out" | "--realisations" => {
                it.next().with_context(|| format!("{a} needs a value"))?;
            }
            other => bail!("unknown option `{other}` for cosmos"),
        }
    }
    eprintln!("[xtask] wlmap cosmos (release)");
    let mut c = cargo();
    c.args(["run", "--release", "--quiet", "-p", "wlmap", "--", "cosmos"]);
    c.args(args);
    run(c, "wlmap cosmos")?;
    eprintln!("[xtask] catalogue-binning benchmark (one core)");
    let mut b = cargo();
    b.args([
        "run",
        "--release",
        "--quiet",
        "-p",
        "wlmap-io",
        "--example",
        "bench_catalog",
    ]);
    b.env("RAYON_NUM_THREADS", "1");
    run(b, "wlmap-io example bench_catalog")
}

fn masks(args: &[String]) -> Result<()> {
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--realisations" | "--out" | "--only" => {
                it.next().with_context(|| format!("{a} needs a value"))?;
            }
            other => bail!(
                "unknown option `{other}` for masks (--realisations N, --out FILE, --only TEXT)"
            ),
        }
    }
    eprintln!("[xtask] masked-strip study (release)");
    let mut c = cargo();
    c.args([
        "run",
        "--release",
        "--quiet",
        "-p",
        "wlmap-study",
        "--example",
        "mask_study",
        "--",
    ]);
    c.args(args);
    let status = c
        .status()
        .context("could not start the mask_study example")?;
    match status.code() {
        Some(0) => Ok(()),
        // The example's own convention: 1 = it ran and a method failed a verdict.
        Some(1) => bail!("masked-strip study: at least one verdict FAILED (see the table above)"),
        _ => bail!("wlmap-study example mask_study failed ({status})"),
    }
}
