//! The COSMOS real-data example (`cargo xtask cosmos`; docs/real-data.md).
//!
//! Bins the COSMOS HST/ACS shape catalogue (Schrabback et al. 2010) onto a TAN grid, builds
//! KS + Gaussian, Wiener (iterative, per-pixel noise) and MRLens (masked path) maps, makes
//! significance maps from 100 random-rotation noise realisations of the galaxies, detects peaks,
//! cross-matches them with the X-ray groups of Finoguenov et al. (2007) and writes:
//! `shear.fits`, `kappa_<method>.fits` (with the grid's TAN WCS), `snr_<method>.png` with the
//! X-ray positions overlaid, `peaks_<method>.csv` (pixel and RA/Dec), `matches.csv`,
//! `summary.md`. The sign test (mean E/B S/N at the massive X-ray clusters, and with flipped
//! signs) is in `summary.md` and on standard output.
//!
//! Usage: `cargo run --release -p wlmap-io --example cosmos -- [--out DIR] [--data DIR]
//! [--realisations N]`.

use ndarray::{Array2, Axis};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wlmap_core::{Plane, Quantity, Reconstruction, ShearMaps};
use wlmap_io::{
    bin_catalog, cross_match, map_value_at, read_catalog, read_numeric_rows, BinnedCatalog,
    CatalogConfig, HeaderCard,
};
use wlmap_study::registry;

type Error = Box<dyn std::error::Error>;

/// Pixel side (arcmin): ~17 galaxies per pixel at COSMOS's ~70 arcmin⁻².
const PIXEL_ARCMIN: f64 = 0.5;
/// KS Gaussian σ (arcmin): about the r500 of the X-ray groups (0.6′–1.4′).
const KS_SIGMA_ARCMIN: f64 = 1.0;
/// Peak search radius for matches (arcmin).
const MATCH_ARCMIN: f64 = 2.0;

struct Args {
    out: PathBuf,
    data: PathBuf,
    realisations: u64,
}

fn args() -> Result<Args, Error> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut a = Args {
        out: root.join("results/cosmos"),
        data: root.join("../shared/data/cosmos"),
        realisations: 100,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let v = it.next().ok_or(format!("{k} needs a value"))?;
        match k.as_str() {
            "--out" => a.out = v.into(),
            "--data" => a.data = v.into(),
            "--realisations" => a.realisations = v.parse()?,
            _ => return Err(format!("unknown option {k}").into()),
        }
    }
    Ok(a)
}

fn config(e1_sign: i64, e2_sign: i64) -> CatalogConfig {
    CatalogConfig {
        weight_column: Some("weight".into()),
        e1_sign: Some(e1_sign),
        e2_sign: Some(e2_sign),
        pixel_arcmin: PIXEL_ARCMIN,
        // COSMOS has no redshifts in this table; an assumed Smail n(z) with median z ≈ 1.2
        // (recorded in the BINS table; the 2D methods here do not use it).
        source_smail: Some(wlmap_cosmo_smail()),
        ..CatalogConfig::default()
    }
}

fn wlmap_cosmo_smail() -> wlmap_cosmo::SmailNz {
    wlmap_cosmo::SmailNz {
        z0: 0.85,
        alpha: 2.0,
        beta: 1.5,
        z_max: 4.0,
    }
}

/// A peak: x, y (pixels), RA, Dec (deg), peak value.
type Peak = (f64, f64, f64, f64, f64);

/// An X-ray group: ID, RA, Dec (deg), z, M500 (10¹³ M☉).
struct Xray {
    id: i64,
    ra: f64,
    dec: f64,
    z: f64,
    m500: f64,
}

fn xray(path: &Path) -> Result<Vec<Xray>, Error> {
    Ok(read_numeric_rows(path)?
        .into_iter()
        .map(|r| Xray {
            id: r[0] as i64,
            ra: r[1],
            dec: r[2],
            z: r[6],
            m500: r[7],
        })
        .collect())
}

/// A method's maps: E, B (if any) and their significance from rotated-noise realisations.
struct Maps {
    name: &'static str,
    e: Array2<f64>,
    snr_e: Array2<f64>,
    snr_b: Option<Array2<f64>>,
    rec: Reconstruction,
}

fn method(name: &str, params: &[&str]) -> Result<Box<dyn wlmap_core::Reconstructor>, Error> {
    let mut set: Vec<String> = params.iter().map(|s| s.to_string()).collect();
    set.push(format!("name={name}"));
    Ok(registry::build_reconstructor(
        &registry::table_from_assignments(&set)?,
    )?)
}

/// Reconstructs the data and `n` rotated-noise realisations; S/N = map / RMS(noise maps).
fn maps(
    name: &'static str,
    plan: &dyn wlmap_core::Plan,
    binned: &BinnedCatalog,
    n: u64,
) -> Result<Maps, Error> {
    let rec = plan.reconstruct(binned.data())?;
    let e = rec.map.index_axis(Axis(0), 0).to_owned();
    let b = rec
        .kappa_b
        .as_ref()
        .map(|b| b.index_axis(Axis(0), 0).to_owned());
    let mut ve = Array2::<f64>::zeros(e.dim());
    let mut vb = Array2::<f64>::zeros(e.dim());
    for r in 0..n {
        let noise: ShearMaps = binned.rotated_noise(seed(r));
        let nr = plan.reconstruct(&noise)?;
        let ne = nr.map.index_axis(Axis(0), 0);
        ve.zip_mut_with(&ne, |a, v| *a += v * v);
        if let Some(nb) = &nr.kappa_b {
            vb.zip_mut_with(&nb.index_axis(Axis(0), 0), |a, v| *a += v * v);
        }
    }
    let snr = |m: &Array2<f64>, v: &Array2<f64>| {
        let mut s = m.clone();
        s.zip_mut_with(v, |a, var| {
            let sd = (var / n as f64).sqrt();
            *a = if sd > 0.0 { *a / sd } else { f64::NAN };
        });
        s
    };
    Ok(Maps {
        name,
        snr_e: snr(&e, &ve),
        snr_b: b.as_ref().map(|b| snr(b, &vb)),
        e,
        rec,
    })
}

/// SplitMix64 chain of conventions.md with master 2024, field 0, realisation r, purpose 0.
fn seed(r: u64) -> u64 {
    let sm = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    sm(sm(sm(sm(2024)) ^ r))
}

/// Mean E and B S/N (KS) at the massive clusters, and their number.
fn sign_test(
    binned: &BinnedCatalog,
    clusters: &[&Xray],
    n: u64,
) -> Result<(f64, f64, usize), Error> {
    let ks = method("ks", &[&format!("smoothing_arcmin={KS_SIGMA_ARCMIN}")])?;
    let plan = ks.plan(&binned.shear.survey)?;
    let m = maps("ks", plan.as_ref(), binned, n)?;
    let b = m.snr_b.as_ref().ok_or("KS has a B mode")?;
    let (mut se, mut sb, mut k) = (0.0, 0.0, 0);
    for c in clusters {
        if let (Some(e), Some(bb)) = (
            map_value_at(m.snr_e.view(), &binned.wcs, c.ra, c.dec),
            map_value_at(b.view(), &binned.wcs, c.ra, c.dec),
        ) {
            if e.is_finite() && bb.is_finite() {
                se += e;
                sb += bb;
                k += 1;
            }
        }
    }
    Ok((se / k as f64, sb / k as f64, k))
}

fn write_map(
    path: &Path,
    rec: &Reconstruction,
    binned: &BinnedCatalog,
    method: &str,
) -> Result<(), Error> {
    let mut header = wlmap_io::wcs_cards(&binned.shear.header);
    header.push(HeaderCard::new(
        "PIXARCM",
        PIXEL_ARCMIN,
        "pixel side (arcmin)",
    )?);
    header.push(HeaderCard::new("METHOD", method, "reconstruction method")?);
    for k in ["E1SIGN", "E2SIGN", "ORIENT", "CATALOG"] {
        if let Some(c) = wlmap_io::find_card(&binned.shear.header, k) {
            header.push(c.clone());
        }
    }
    wlmap_io::write_reconstruction_fits(path, rec, &header)?;
    Ok(())
}

fn snr_reconstruction(snr: &Array2<f64>) -> Reconstruction {
    let mut r = Reconstruction::new(
        Quantity::Convergence,
        vec![Plane {
            z_lo: 0.0,
            z_hi: 4.0,
        }],
        snr.mapv(|v| if v.is_finite() { v } else { 0.0 })
            .insert_axis(Axis(0)),
    );
    r.noise_sigma = Some(vec![1.0]);
    r
}

fn main() -> Result<(), Error> {
    let a = args()?;
    std::fs::create_dir_all(&a.out)?;
    let t0 = std::time::Instant::now();
    let cat_path = a.data.join("cosmos_shapes.fits");
    let cfg = config(1, 1);
    let cat = read_catalog(&cat_path, &cfg)?;
    let binned = bin_catalog(&cat, &cfg)?;
    wlmap_io::write_shear_fits(&a.out.join("shear.fits"), &binned.shear)?;
    let g = binned.shear.survey.grid;
    println!("{}", binned.report.summary().trim_end());
    println!(
        "grid {} x {} of {PIXEL_ARCMIN}' about {:?} ({:.2} s)",
        g.nx,
        g.ny,
        binned.wcs.projection.centre_deg(),
        t0.elapsed().as_secs_f64()
    );
    let xr = xray(&a.data.join("xray_clusters.txt"))?;
    let massive: Vec<&Xray> = xr.iter().filter(|c| c.m500 > 2.0 && c.z < 1.0).collect();

    // Sign test (KS): standard, both signs flipped, e2 only flipped.
    let mut sign_rows = Vec::new();
    for (s1, s2, label) in [
        (1, 1, "e1, e2 as given (standard)"),
        (-1, -1, "e1 -> -e1, e2 -> -e2"),
        (1, -1, "e2 -> -e2 only"),
    ] {
        let c = config(s1, s2);
        let b = bin_catalog(&read_catalog(&cat_path, &c)?, &c)?;
        let (e, bm, k) = sign_test(&b, &massive, a.realisations)?;
        println!("sign test, {label}: mean S/N at {k} clusters E = {e:.3}, B = {bm:.3}");
        sign_rows.push((label, e, bm, k));
    }

    // The three methods.
    let ks = method("ks", &[&format!("smoothing_arcmin={KS_SIGMA_ARCMIN}")])?;
    // A fixed (theory) prior keeps the filter linear, the same for data and noise maps.
    let wiener = method(
        "wiener",
        &["mode=iterative", "iterations=50", "spectrum=theory"],
    )?;
    let mrlens = method("mrlens", &["k_sigma=4"])?;
    let survey = &binned.shear.survey;
    let mut all = Vec::new();
    for (name, m) in [("ks", &ks), ("wiener", &wiener), ("mrlens", &mrlens)] {
        let t = std::time::Instant::now();
        let plan = m.plan(survey)?;
        // MRLens is non-linear and filters noise to ~0: its significance comes from its
        // support, so only a few noise maps are made (for the B-free E map scale).
        let n = if name == "mrlens" { 0 } else { a.realisations };
        let mm = maps(name, plan.as_ref(), &binned, n)?;
        write_map(
            &a.out.join(format!("kappa_{name}.fits")),
            &mm.rec,
            &binned,
            name,
        )?;
        println!(
            "{name}: map and {n} noise maps in {:.1} s",
            t.elapsed().as_secs_f64()
        );
        all.push(mm);
    }

    // Peaks: S/N > 3 clumps for the linear maps; support clumps for MRLens.
    let snr_det = registry::build_detector(&registry::table_from_assignments(&[
        "kind=snr-clumps".into(),
        "k=3".into(),
        "min_pix=4".into(),
    ])?)?;
    let sup_det = registry::build_detector(&registry::table_from_assignments(&[
        "kind=support-clumps".into(),
    ])?)?;
    let mut peaks: Vec<Vec<Peak>> = Vec::new();
    for m in &all {
        let dets = if m.name == "mrlens" {
            sup_det.detect(&m.rec)?
        } else {
            snr_det.detect(&snr_reconstruction(&m.snr_e))?
        };
        let mut csv = String::from("id,x,y,ra_deg,dec_deg,peak,npix\n");
        let mut list = Vec::new();
        for (i, d) in dets.iter().enumerate() {
            let (ra, dec) = binned.wcs.pixel_to_world(d.x, d.y);
            let _ = writeln!(
                csv,
                "{},{:.3},{:.3},{ra:.6},{dec:.6},{:.4},{}",
                i + 1,
                d.x,
                d.y,
                d.peak,
                d.npix
            );
            list.push((d.x, d.y, ra, dec, d.peak));
        }
        wlmap_study::write_atomic(&a.out.join(format!("peaks_{}.csv", m.name)), csv.as_bytes())?;
        println!("{}: {} peaks", m.name, list.len());
        peaks.push(list);
    }

    // Cross-match with every X-ray group inside the map.
    let inside: Vec<&Xray> = xr
        .iter()
        .filter(|c| map_value_at(all[0].e.view(), &binned.wcs, c.ra, c.dec).is_some())
        .collect();
    let pos: Vec<(f64, f64)> = inside.iter().map(|c| (c.ra, c.dec)).collect();
    let mut csv = String::from("xray_id,ra_deg,dec_deg,z,m500_1e13msun");
    for m in &all {
        let _ = write!(csv, ",{0}_sep_arcmin,{0}_peak,{0}_value_at_xray", m.name);
    }
    csv.push('\n');
    let matches: Vec<Vec<wlmap_io::SkyMatch>> = peaks
        .iter()
        .map(|p| {
            let pp: Vec<(f64, f64)> = p.iter().map(|q| (q.2, q.3)).collect();
            cross_match(&pos, &pp, MATCH_ARCMIN)
        })
        .collect();
    let mut n_matched = vec![0usize; all.len()];
    let mut n_matched_massive = vec![0usize; all.len()];
    for (i, c) in inside.iter().enumerate() {
        let _ = write!(
            csv,
            "{},{:.5},{:.5},{:.2},{:.2}",
            c.id, c.ra, c.dec, c.z, c.m500
        );
        for (k, m) in all.iter().enumerate() {
            let at = if m.name == "mrlens" { &m.e } else { &m.snr_e };
            let v = map_value_at(at.view(), &binned.wcs, c.ra, c.dec).unwrap_or(f64::NAN);
            match matches[k].iter().find(|s| s.a == i) {
                Some(s) => {
                    n_matched[k] += 1;
                    if c.m500 > 2.0 && c.z < 1.0 {
                        n_matched_massive[k] += 1;
                    }
                    let _ = write!(
                        csv,
                        ",{:.3},{:.4},{v:.4}",
                        s.separation_arcmin, peaks[k][s.b].4
                    );
                }
                None => {
                    let _ = write!(csv, ",,,{v:.4}");
                }
            }
        }
        csv.push('\n');
    }
    wlmap_study::write_atomic(&a.out.join("matches.csv"), csv.as_bytes())?;

    // Figures: S/N maps (MRLens: κ) with the X-ray positions (massive ones labelled).
    let overlay: Vec<(f64, f64, String)> = inside
        .iter()
        .filter_map(|c| {
            let (x, y) = binned.wcs.world_to_pixel(c.ra, c.dec)?;
            let label = if c.m500 > 2.0 && c.z < 1.0 {
                c.id.to_string()
            } else {
                String::new()
            };
            Some((x, y, label))
        })
        .collect();
    let fig = |file: &str, title: &str, map: &Array2<f64>, label: &str| -> Result<(), Error> {
        let opts = wlmap_plot::HeatmapOptions {
            size: wlmap_plot::FigureSize {
                width: 1000,
                height: 900,
            },
            symmetric: true,
            colormap: wlmap_plot::Colormap::CoolWarm,
            colorbar_label: label.into(),
            x_label: format!("x [{PIXEL_ARCMIN}' pixel], RA decreasing"),
            y_label: format!("y [{PIXEL_ARCMIN}' pixel], Dec increasing"),
            overlay_points: overlay.clone(),
            ..Default::default()
        };
        wlmap_plot::heatmap(&a.out.join(file), title, map.view(), &opts)?;
        Ok(())
    };
    for m in &all {
        if m.name == "mrlens" {
            fig(
                "kappa_mrlens.png",
                "COSMOS MRLens (k = 4) kappa, X-ray groups",
                &m.e,
                "kappa",
            )?;
        } else {
            fig(
                &format!("snr_{}.png", m.name),
                &format!("COSMOS {} E-mode S/N, X-ray groups", m.name),
                &m.snr_e,
                "S/N",
            )?;
            if let Some(b) = &m.snr_b {
                fig(
                    &format!("snr_{}_b.png", m.name),
                    &format!("COSMOS {} B-mode S/N", m.name),
                    b,
                    "S/N",
                )?;
            }
        }
    }

    // Summary.
    let mut s = String::from("# COSMOS mass maps (wlmap)\n\n");
    let _ = writeln!(
        s,
        "Catalogue: {} galaxies binned on {} x {} pixels of {PIXEL_ARCMIN}' (TAN about RA {:.5}, Dec {:.5}; +x towards decreasing RA); sigma_e,eff = {:.4}; {} masked pixels.\n",
        binned.report.n_used,
        g.nx,
        g.ny,
        binned.wcs.projection.centre_deg().0,
        binned.wcs.projection.centre_deg().1,
        binned.report.sigma_e_per_bin[0],
        binned.report.masked_pixels[0]
    );
    let _ = writeln!(
        s,
        "## Sign test (KS + Gaussian sigma = {KS_SIGMA_ARCMIN}', {} rotated-noise realisations)\n",
        a.realisations
    );
    s.push_str("Mean S/N at the X-ray clusters with M500 > 2e13 Msun and z < 1 inside the map:\n\n| signs | clusters | mean E S/N | mean B S/N |\n|---|---|---|---|\n");
    for (label, e, b, k) in &sign_rows {
        let _ = writeln!(s, "| {label} | {k} | {e:.3} | {b:.3} |");
    }
    let _ = writeln!(s, "\n## Peaks and matches (within {MATCH_ARCMIN}')\n\n| method | peaks | X-ray groups matched (of {}) | massive matched (of {}) |\n|---|---|---|---|", inside.len(), massive.iter().filter(|c| pos.contains(&(c.ra, c.dec))).count());
    for (k, m) in all.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            m.name,
            peaks[k].len(),
            n_matched[k],
            n_matched_massive[k]
        );
    }
    s.push_str("\nFiles: shear.fits, kappa_<method>.fits (TAN WCS), snr_<method>.png, peaks_<method>.csv, matches.csv.\n");
    wlmap_study::write_atomic(&a.out.join("summary.md"), s.as_bytes())?;
    println!("{s}");
    println!(
        "wrote {} ({:.1} s)",
        a.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
