//! The tomographic catalogue example (docs/real-data.md): the GLIMPSE example catalogue
//! (`glimpse_example/cat_3_0.fits`, 7,998 galaxies in 10′ × 10′) binned by photo-z into
//! equal-count bins (n(z) of each bin from the true redshifts of its galaxies), reconstructed
//! with GLIMPSE, and compared with the reconstruction of its noiseless shear columns binned
//! identically (same galaxies, pixels and noise σ).
//!
//! Orientation: the catalogue's `ra_gal`, `dec_gal` are flat coordinates (arcmin) whose e1, e2
//! are defined with +ra along +x; binned that way (`orientation = "ra_increasing"`, signs +1)
//! the noiseless shear is pure E mode (B/E power 1.8%, against 23% for the other choice).
//!
//! `cargo run --release -p wlmap-io --example glimpse_catalog -- [--out DIR] [--bins N]`.

use ndarray::Axis;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wlmap_io::{bin_catalog, read_catalog, CatalogConfig, Orientation};
use wlmap_study::registry;

type Error = Box<dyn std::error::Error>;

fn config(e1: &str, e2: &str, bins: usize, sigma_e: Option<f64>) -> CatalogConfig {
    CatalogConfig {
        ra_column: "ra_gal".into(),
        dec_column: "dec_gal".into(),
        e1_column: e1.into(),
        e2_column: e2.into(),
        position_unit: wlmap_io::AngleUnit::Arcmin,
        orientation: Orientation::RaIncreasing,
        e1_sign: Some(1),
        e2_sign: Some(1),
        pixel_arcmin: 0.5,
        z_phot_column: Some("z_phot".into()),
        z_err_column: Some("z_sig".into()),
        z_true_column: Some("z".into()),
        n_z_bins: Some(bins),
        sigma_e,
        ..CatalogConfig::default()
    }
}

fn main() -> Result<(), Error> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut out = root.join("results/glimpse_example");
    let mut bins = 5usize;
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let v = it.next().ok_or(format!("{k} needs a value"))?;
        match k.as_str() {
            "--out" => out = PathBuf::from(v),
            "--bins" => bins = v.parse()?,
            _ => return Err(format!("unknown option {k}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let cat = root.join("../shared/data/glimpse_example/cat_3_0.fits");

    // Noisy ellipticities first; its global σ_e,eff then fixes the noise of both files.
    let noisy0 = config("e1n_gal", "e2n_gal", bins, None);
    let b0 = bin_catalog(&read_catalog(&cat, &noisy0)?, &noisy0)?;
    let sigma_e = b0.shear.survey.sigma_e;
    let mut files = Vec::new();
    for (label, e1, e2) in [
        ("noisy", "e1n_gal", "e2n_gal"),
        ("noiseless", "e1_gal", "e2_gal"),
    ] {
        let c = config(e1, e2, bins, Some(sigma_e));
        let b = bin_catalog(&read_catalog(&cat, &c)?, &c)?;
        println!("{label}:\n{}", b.report.summary().trim_end());
        let p = out.join(format!("shear_{label}.fits"));
        wlmap_io::write_shear_fits(&p, &b.shear)?;
        files.push((label, b));
    }

    let glimpse = registry::build_reconstructor(&registry::table_from_assignments(&[
        "name=glimpse".into(),
        "scales=4".into(),
        format!("lens_planes={bins}"),
        "z_max=2.0".into(),
    ])?)?;
    let mut cubes = Vec::new();
    for (label, b) in &files {
        let t = std::time::Instant::now();
        let plan = glimpse.plan(&b.shear.survey)?;
        let rec = plan.reconstruct(b.data())?;
        let mut header = wlmap_io::wcs_cards(&b.shear.header);
        header.push(wlmap_io::HeaderCard::new(
            "PIXARCM",
            0.5,
            "pixel side (arcmin)",
        )?);
        header.push(wlmap_io::HeaderCard::new("METHOD", "glimpse", "")?);
        wlmap_io::write_reconstruction_fits(
            &out.join(format!("delta_{label}.fits")),
            &rec,
            &header,
        )?;
        println!("{label}: GLIMPSE in {:.2} s", t.elapsed().as_secs_f64());
        cubes.push(rec);
    }
    let (a, b) = (&cubes[0].map, &cubes[1].map);
    let dot = (a * b).sum();
    let na = (a * a).sum().sqrt();
    let nb = (b * b).sum().sqrt();
    let mut s = String::from("# GLIMPSE example catalogue: noisy vs noiseless shear\n\n");
    let _ = writeln!(
        s,
        "{bins} equal-count photo-z bins, 0.5' pixels, sigma_e,eff = {sigma_e:.4} for both. Correlation of the delta cubes: {:.3}.\n\n| plane | z range | noisy max delta | noiseless max delta | noisy argmax (x, y) | noiseless argmax (x, y) |\n|---|---|---|---|---|---|",
        if na > 0.0 && nb > 0.0 { dot / (na * nb) } else { f64::NAN }
    );
    for p in 0..a.shape()[0] {
        let arg = |m: &ndarray::Array3<f64>| {
            let plane = m.index_axis(Axis(0), p);
            plane
                .indexed_iter()
                .fold(((0, 0), f64::NEG_INFINITY), |best, ((y, x), &v)| {
                    if v > best.1 {
                        ((x, y), v)
                    } else {
                        best
                    }
                })
        };
        let (pa, va) = arg(a);
        let (pb, vb) = arg(b);
        let pl = cubes[0].planes[p];
        let _ = writeln!(
            s,
            "| {p} | [{:.2}, {:.2}) | {va:.4} | {vb:.4} | {pa:?} | {pb:?} |",
            pl.z_lo, pl.z_hi
        );
    }
    wlmap_study::write_atomic(&out.join("summary.md"), s.as_bytes())?;
    println!("{s}\nwrote {}", out.display());
    Ok(())
}
