//! The masked-strip study for the four methods (`cargo xtask masks`; docs/real-data.md §Masks).
//!
//! For KS + Gaussian, iterative Wiener (theory spectrum), MRLens (clean preset, and with the
//! non-periodic `cont` border) and GLIMPSE,
//! runs [`wlmap_study::mask_study`] (field 53, columns 6 … 13 masked) and writes a Markdown table
//! of E_masked/E_full, E_uniform/E_full and their paired difference per band of distance from
//! the strip, with standard errors, and the two one-sided 3σ verdicts on all unmasked pixels:
//! "not worse than unmasked" (R ≤ 1 + 3 SE) and "better than losing the same information evenly"
//! ((E_masked − E_uniform)/E_full + 3 SE < 0). Exits with status 1 if any verdict fails.
//!
//! GLIMPSE runs twice: with its default equal-risk test next to the mask (judged) and with the
//! same k everywhere (`mask_thresholds = "significance"`, shown for reference).
//!
//! Usage: `cargo run --release -p wlmap-study --example mask_study -- [--realisations N]
//! [--out FILE] [--only TEXT]` (defaults 256, `results/masks/masks.md`, every method; `--only`
//! keeps the methods whose label contains TEXT).

use std::fmt::Write as _;
use std::path::PathBuf;
use wlmap_study::{mask_study, mask_study_table, write_atomic, MaskStudyConfig};

/// (label, reconstructor, detector, judged): the methods and detectors of the `quick` preset
/// ("": no detection); rows with `judged = false` are shown for reference and do not set the
/// exit status.
const METHODS: [(&str, &str, &str, bool); 6] = [
    (
        "KS + Gaussian (zero-filled)",
        "name = \"ks\"\nsmoothing_arcmin = 2.0",
        "kind = \"snr-clumps\"\nk = 3.0\nmin_pix = 1",
        true,
    ),
    (
        "Wiener (iterative, theory spectrum)",
        "name = \"wiener\"\nspectrum = \"theory\"",
        "kind = \"snr-clumps\"\nk = 3.0\nmin_pix = 1",
        true,
    ),
    (
        "MRLens 3σ (clean preset)",
        "name = \"mrlens\"\npreset = \"clean\"",
        "kind = \"support-clumps\"\nmin_pix = 2",
        true,
    ),
    (
        "MRLens 3σ (cont border, Monte-Carlo band noise)",
        "name = \"mrlens\"\npreset = \"clean\"\nborder = \"cont\"",
        "kind = \"support-clumps\"\nmin_pix = 2",
        true,
    ),
    (
        "GLIMPSE 4σ (κ per source bin)",
        "name = \"glimpse\"",
        "kind = \"clumps\"\nmin_level = 1.0",
        true,
    ),
    (
        "GLIMPSE 4σ, same k next to the mask (reference)",
        "name = \"glimpse\"\nmask_thresholds = \"significance\"",
        "kind = \"clumps\"\nmin_level = 1.0",
        false,
    ),
];

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = MaskStudyConfig {
        realisations: 256,
        ..Default::default()
    };
    let mut out = PathBuf::from("results/masks/masks.md");
    let mut only = String::new();
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let v = it.next().ok_or(format!("{k} needs a value"))?;
        match k.as_str() {
            "--realisations" => {
                cfg.realisations = v.parse().map_err(|e| format!("--realisations {v}: {e}"))?
            }
            "--out" => out = v.into(),
            "--only" => only = v,
            _ => {
                return Err(format!(
                    "unknown option {k} (--realisations N, --out FILE, --only TEXT)"
                )
                .into())
            }
        }
    }
    let mut md = String::new();
    writeln!(md, "# Masked-strip study\n")?;
    writeln!(
        md,
        "wlmap {} · field {} · columns {}…{} masked ({:.1} % of the pixels) · {} realisations · \
         master seed {}\n",
        wlmap_core::CODE_VERSION,
        cfg.field,
        cfg.strip.0,
        cfg.strip.1 - 1,
        100.0 * (cfg.strip.1 - cfg.strip.0) as f64 / 64.0,
        cfg.realisations,
        cfg.master_seed
    )?;
    writeln!(
        md,
        "Squared error against the true convergence, outside the strip, by periodic distance \
         from it (pixels); ratios to the unmasked reconstruction's error, ± standard error over \
         paired realisations. *uniform*: no mask, every σ scaled by √(64/56) (the same \
         information lost evenly).\n"
    )?;
    writeln!(
        md,
        "| method | distance | masked / full | uniform / full | (masked − uniform) / full |"
    )?;
    writeln!(md, "|---|---|---|---|---|")?;
    let mut verdicts = String::new();
    let mut detections = String::new();
    let mut failed = false;
    let methods: Vec<_> = METHODS.iter().filter(|m| m.0.contains(&only)).collect();
    if methods.is_empty() {
        return Err(format!("--only {only}: no method label contains it").into());
    }
    for &&(label, table, detector, judged) in &methods {
        let t0 = std::time::Instant::now();
        let t: toml::Table = toml::from_str(table)?;
        let cfg = MaskStudyConfig {
            detector: if detector.is_empty() {
                None
            } else {
                Some(toml::from_str(detector)?)
            },
            ..cfg.clone()
        };
        let s = mask_study(&t, &cfg)?;
        eprintln!("[mask study] {label}: {:.1} s", t0.elapsed().as_secs_f64());
        md.push_str(&mask_study_table(label, &s));
        if let Some(all) = s.bands.iter().find(|b| b.band == (1, 64)) {
            let (r, se) = all.masked;
            let (d, se_d) = all.masked_minus_uniform;
            let not_worse = r <= 1.0 + 3.0 * se;
            let local = d + 3.0 * se_d < 0.0;
            failed |= judged && !(not_worse && local);
            let word = |ok: bool| match (ok, judged) {
                (true, _) => "pass",
                (false, true) => "FAIL",
                (false, false) => "fails (not judged)",
            };
            writeln!(
                verdicts,
                "| {label} | {r:.4} ± {se:.4} | {} | {d:+.4} ± {se_d:.4} | {} |",
                word(not_worse),
                word(local)
            )?;
        }
        if let Some(d) = &s.detections {
            let (df, se_f) = d.false_masked_minus_full;
            let (dc, se_c) = d.cluster_masked_minus_full;
            let no_more_false = df <= 3.0 * se_f;
            let cluster_kept = dc >= -3.0 * se_c;
            failed |= judged && !(no_more_false && cluster_kept);
            let word = |ok: bool| match (ok, judged) {
                (true, _) => "pass",
                (false, true) => "FAIL",
                (false, false) => "fails (not judged)",
            };
            writeln!(
                detections,
                "| {label} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {df:+.3} ± {se_f:.3} | {} | {} |",
                d.cluster_rate[0],
                d.cluster_rate[1],
                d.cluster_rate[2],
                d.false_outside[0],
                d.false_outside[1],
                d.false_outside[2],
                word(no_more_false),
                word(cluster_kept)
            )?;
        } else {
            writeln!(detections, "| {label} | — | — | — | not run | — |")?;
        }
    }
    writeln!(
        md,
        "\n## Verdicts (all unmasked pixels, one-sided 3σ)\n\n\
         | method | masked / full | not worse than unmasked | (masked − uniform) / full | \
         better than the uniform loss |\n|---|---|---|---|---|"
    )?;
    md.push_str(&verdicts);
    writeln!(
        md,
        "\n## Detections (the quick preset's detectors; paper truth box and edge margin)\n\n\
         Cluster detection rate and mean false detections per map with the centroid outside \
         the strip, full / masked / uniform; verdicts one-sided 3σ on the paired differences.\n\n\
         | method | cluster rate | false outside the strip | masked − full false | \
         not more false detections | cluster not lost |\n|---|---|---|---|---|---|"
    )?;
    md.push_str(&detections);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_atomic(&out, md.as_bytes())?;
    print!("{md}");
    eprintln!("written: {}", out.display());
    if failed {
        std::process::exit(1);
    }
    Ok(())
}
