//! End-to-end tests of `wlmap catalog bin`: a catalogue written from a simulated field bins
//! back to the same shear grid; the output's TAN WCS, read from the raw FITS header and
//! evaluated with the FITS-standard formulas (Calabretta & Greisen 2002), puts pixel (0, 0)
//! at the position of the galaxy binned there; bad input gives a one-line error and no file.

mod common;
use common::{assert_no_repeated_clause, run, stderr};
use std::path::{Path, PathBuf};
use std::process::Output;

/// Failure with one `error:` line that mentions every needle and says nothing twice.
fn assert_fails_with(o: &Output, needles: &[&str]) {
    assert!(!o.status.success(), "expected failure: {}", stderr(o));
    let e = stderr(o);
    let lines: Vec<&str> = e.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(
        lines.len() == 1 && lines[0].starts_with("error:"),
        "expected one error line, got: {e}"
    );
    for n in needles {
        assert!(e.contains(n), "message {e:?} does not mention {n:?}");
    }
    assert_no_repeated_clause(&e);
}

/// The cards of the header of the HDU whose `EXTNAME` is `extname` (`None`: primary), parsed
/// from the raw file: 2880-byte blocks of 80-character cards up to `END`, data sizes from
/// `BITPIX`, `NAXISn`, `PCOUNT` (FITS standard 4.0, sects. 3–4 and 7).
fn raw_header(path: &Path, extname: Option<&str>) -> Vec<(String, String)> {
    let bytes = std::fs::read(path).unwrap();
    let mut pos = 0;
    while pos < bytes.len() {
        let mut cards = Vec::new();
        loop {
            let card = std::str::from_utf8(&bytes[pos..pos + 80]).unwrap();
            pos += 80;
            let key = card[..8].trim().to_string();
            if key == "END" {
                break;
            }
            if &card[8..10] == "= " {
                let v = card[10..].split(" /").next().unwrap().trim();
                cards.push((key, v.trim_matches('\'').trim().to_string()));
            }
        }
        pos = pos.div_ceil(2880) * 2880;
        let get = |k: &str| cards.iter().find(|c| c.0 == k).map(|c| c.1.clone());
        let num = |k: &str| get(k).map(|v| v.parse::<i64>().unwrap()).unwrap_or(0);
        let naxis = num("NAXIS");
        let mut n = if naxis == 0 { 0 } else { 1 };
        for i in 1..=naxis {
            n *= num(&format!("NAXIS{i}"));
        }
        let size = (num("BITPIX").abs() / 8 * n + num("PCOUNT")) as usize;
        if get("EXTNAME").as_deref() == extname {
            return cards;
        }
        pos += size.div_ceil(2880) * 2880;
    }
    panic!("{} has no HDU {extname:?}", path.display());
}

/// (RA, Dec) of 0-based pixel (i, j) from the WCS cards by the FITS-standard TAN equations:
/// intermediate (x, y) = CDELT (p − CRPIX) with p = index + 1; R_θ = √(x² + y²),
/// φ = arg(−y, x), θ = atan(180°/(π R_θ)); then the spherical rotation with (α_p, δ_p) =
/// CRVAL and φ_p = LONPOLE = 180°.
fn fits_tan_world(cards: &[(String, String)], i: f64, j: f64) -> (f64, f64) {
    let f = |k: &str| {
        cards
            .iter()
            .find(|c| c.0 == k)
            .unwrap_or_else(|| panic!("{k} missing"))
            .1
            .parse::<f64>()
            .unwrap()
    };
    let x = f("CDELT1") * (i + 1.0 - f("CRPIX1"));
    let y = f("CDELT2") * (j + 1.0 - f("CRPIX2"));
    let r = x.hypot(y);
    let phi = x.atan2(-y);
    let theta = if r == 0.0 {
        std::f64::consts::FRAC_PI_2
    } else {
        (180.0 / (std::f64::consts::PI * r)).atan()
    };
    let (ap, dp, phip) = (
        f("CRVAL1").to_radians(),
        f("CRVAL2").to_radians(),
        f("LONPOLE").to_radians(),
    );
    let dphi = phi - phip;
    let ra = ap
        + (-theta.cos() * dphi.sin())
            .atan2(theta.sin() * dp.cos() - theta.cos() * dp.sin() * dphi.cos());
    let dec = (theta.sin() * dp.sin() + theta.cos() * dp.cos() * dphi.cos()).asin();
    (ra.to_degrees().rem_euclid(360.0), dec.to_degrees())
}

/// One galaxy at each pixel centre of an `nx × ny` grid of `pix` arcmin about (ra0, dec0),
/// positions from the library's WCS, shear (e1, e2)(x, y); written as a FITS catalogue.
fn simulated_catalogue(dir: &Path, nx: usize, ny: usize, pix: f64) -> (PathBuf, Vec<[f64; 4]>) {
    let grid = wlmap_core::Grid::new(nx, ny, pix).unwrap();
    let wcs = wlmap_io::TanWcs::for_grid(
        wlmap_io::TanProjection::new(150.11, 2.21).unwrap(),
        &grid,
        wlmap_io::Orientation::RaDecreasing,
    );
    let mut rows = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            let (ra, dec) = wcs.pixel_to_world(x as f64, y as f64);
            let e1 = 0.05 * ((x as f64) * 0.4).cos() * ((y as f64) * 0.3).sin();
            let e2 = 0.03 * ((x + 2 * y) as f64 * 0.2).sin();
            rows.push([ra, dec, e1, e2]);
        }
    }
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<f64>>();
    let p = dir.join("sim_cat.fits");
    wlmap_io::write_catalog_fits(
        &p,
        &[
            ("RA", &col(0)),
            ("DEC", &col(1)),
            ("E1", &col(2)),
            ("E2", &col(3)),
        ],
    )
    .unwrap();
    (p, rows)
}

const SIGNS: [&str; 4] = ["--set", "e1_sign=1", "--set", "e2_sign=1"];

#[test]
fn simulated_catalogue_bins_back_to_its_shear_grid_with_a_standard_tan_wcs() {
    let d = tempfile::tempdir().unwrap();
    let (nx, ny, pix) = (16, 12, 0.5);
    let (cat, rows) = simulated_catalogue(d.path(), nx, ny, pix);
    let out = d.path().join("shear.fits");
    let o = run(&[
        &["catalog", "bin", "--catalog", cat.to_str().unwrap()][..],
        &SIGNS,
        &[
            "--set",
            "pixel_arcmin=0.5",
            "--set",
            "centre_ra_deg=150.11",
            "--set",
            "centre_dec_deg=2.21",
            "--set",
            "nx=16",
            "--set",
            "ny=12",
            "--set",
            "source_z=1.0",
            "--out",
            out.to_str().unwrap(),
        ],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let f = wlmap_io::read_shear_fits(&out).unwrap();
    // One unit-weight galaxy per pixel: the binned shear is the galaxy's, bit for bit.
    for y in 0..ny {
        for x in 0..nx {
            let r = rows[y * nx + x];
            assert_eq!(f.data.gamma1[[0, y, x]], r[2]);
            assert_eq!(f.data.gamma2[[0, y, x]], r[3]);
            assert_eq!(f.counts.as_ref().unwrap()[[0, y, x]], 1.0);
        }
    }
    // Every image HDU carries the standard TAN WCS with RA increasing to the left.
    for ext in ["GAMMA1", "GAMMA2", "NOISE", "COUNTS"] {
        let h = raw_header(&out, Some(ext));
        let get = |k: &str| h.iter().find(|c| c.0 == k).map(|c| c.1.clone()).unwrap();
        assert_eq!(get("CTYPE1"), "RA---TAN");
        assert_eq!(get("CTYPE2"), "DEC--TAN");
        assert_eq!(get("CUNIT1"), "deg");
        assert_eq!(get("CUNIT2"), "deg");
        let cdelt1: f64 = get("CDELT1").parse().unwrap();
        let cdelt2: f64 = get("CDELT2").parse().unwrap();
        assert_eq!(cdelt1, -pix / 60.0);
        assert_eq!(cdelt2, pix / 60.0);
        // Pixel (0, 0) and the far corner are where the galaxies binned there sit: the two
        // implementations of the projection agree to rounding (1e-12 deg ≈ 4e-9 arcsec).
        for (i, j) in [(0usize, 0usize), (nx - 1, ny - 1), (3, 7)] {
            let (ra, dec) = fits_tan_world(&h, i as f64, j as f64);
            let r = rows[j * nx + i];
            assert!(
                (ra - r[0]).abs() < 1e-12 && (dec - r[1]).abs() < 1e-12,
                "{ext} ({i}, {j})"
            );
        }
    }
    let p = raw_header(&out, None);
    let get = |k: &str| p.iter().find(|c| c.0 == k).map(|c| c.1.clone());
    assert_eq!(get("E1SIGN").as_deref(), Some("1"));
    assert_eq!(get("E2SIGN").as_deref(), Some("1"));
    assert_eq!(get("SHEARCNV").as_deref(), Some("g1=-gt*cos2phi"));
    assert_eq!(get("ORIENT").as_deref(), Some("RA_DECREASING"));
}

#[test]
fn a_map_written_with_the_wcs_of_its_grid_reads_back_on_the_sky() {
    // A reconstruction written with the shear file's WCS cards (`wlmap_io::wcs_cards`): the
    // primary HDU (the map) has pixel (0, 0) at the position of the galaxy binned there.
    let d = tempfile::tempdir().unwrap();
    let (cat, rows) = simulated_catalogue(d.path(), 10, 8, 1.0);
    let cfg = wlmap_io::CatalogConfig {
        e1_sign: Some(1),
        e2_sign: Some(1),
        centre_ra_deg: Some(150.11),
        centre_dec_deg: Some(2.21),
        nx: Some(10),
        ny: Some(8),
        source_z: Some(1.0),
        ..Default::default()
    };
    let b = wlmap_io::bin_catalog(&wlmap_io::read_catalog(&cat, &cfg).unwrap(), &cfg).unwrap();
    let rec = wlmap_core::Reconstruction::new(
        wlmap_core::Quantity::Convergence,
        vec![wlmap_core::Plane {
            z_lo: 0.0,
            z_hi: 1.0,
        }],
        ndarray::Array3::zeros((1, 8, 10)),
    );
    let mut header = wlmap_io::wcs_cards(&b.shear.header);
    header.push(wlmap_io::HeaderCard::new("PIXARCM", 1.0, "").unwrap());
    let map = d.path().join("kappa.fits");
    wlmap_io::write_reconstruction_fits(&map, &rec, &header).unwrap();
    let h = raw_header(&map, None);
    let (ra, dec) = fits_tan_world(&h, 0.0, 0.0);
    assert!((ra - rows[0][0]).abs() < 1e-12 && (dec - rows[0][1]).abs() < 1e-12);
    let (_, back) = wlmap_io::read_reconstruction_fits(&map).unwrap();
    assert_eq!(wlmap_io::TanWcs::from_cards(&back).unwrap(), b.wcs);
}

#[test]
fn bad_input_gives_one_clear_error_and_no_output() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out.fits");
    let o_str = out.to_str().unwrap();
    let good = d.path().join("good.csv");
    std::fs::write(
        &good,
        "ra,dec,e1,e2\n150.0,2.0,0.1,0.0\n150.05,2.05,0.2,-0.1\n150.01,2.01,nan,0.1\n",
    )
    .unwrap();
    let g = good.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        // No signs: nothing is implied.
        (
            vec![
                "catalog",
                "bin",
                "--catalog",
                g,
                "--set",
                "source_z=1",
                "--out",
                o_str,
            ],
            vec!["e1_sign", "explicitly"],
        ),
        // Missing column: the error lists what the file has.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &[
                    "--set",
                    "weight_column=w",
                    "--set",
                    "source_z=1",
                    "--out",
                    o_str,
                ],
            ]
            .concat(),
            vec!["column w", "available: ra, dec, e1, e2"],
        ),
        // Non-finite values rejected on request.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &[
                    "--set",
                    "non_finite=reject",
                    "--set",
                    "source_z=1",
                    "--out",
                    o_str,
                ],
            ]
            .concat(),
            vec!["row 3", "e1", "not finite"],
        ),
        // Galaxies outside a given field rejected on request.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &[
                    "--set",
                    "outside=reject",
                    "--set",
                    "nx=2",
                    "--set",
                    "ny=2",
                    "--set",
                    "centre_ra_deg=150",
                    "--set",
                    "centre_dec_deg=2",
                    "--set",
                    "source_z=1",
                    "--set",
                    "non_finite=drop",
                    "--out",
                    o_str,
                ],
            ]
            .concat(),
            vec!["outside"],
        ),
        // Nothing left in the field.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &[
                    "--set",
                    "nx=4",
                    "--set",
                    "ny=4",
                    "--set",
                    "centre_ra_deg=10",
                    "--set",
                    "centre_dec_deg=2",
                    "--set",
                    "source_z=1",
                    "--out",
                    o_str,
                ],
            ]
            .concat(),
            vec!["no galaxy inside"],
        ),
        // An unreadable file.
        (
            [
                &["catalog", "bin", "--catalog", "/nonexistent/cat.fits"][..],
                &SIGNS,
                &["--set", "source_z=1", "--out", o_str],
            ]
            .concat(),
            vec!["/nonexistent/cat.fits"],
        ),
        // No redshift column and no source_z / source_smail: said once.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &["--out", o_str],
            ]
            .concat(),
            vec![
                "source_z",
                "no redshift column",
                "give source_z or source_smail",
            ],
        ),
        // An unknown key is named.
        (
            [
                &["catalog", "bin", "--catalog", g][..],
                &SIGNS,
                &["--set", "pixel_arcmn=1", "--out", o_str],
            ]
            .concat(),
            vec!["pixel_arcmn"],
        ),
    ];
    for (args, needles) in cases {
        let o = run(&args);
        assert_fails_with(&o, &needles);
        assert!(!out.exists(), "partial output after {args:?}");
        let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "stray files after {args:?}");
    }
    // Dropping is the default: the NaN row is dropped and counted.
    let o = run(&[
        &["catalog", "bin", "--catalog", g][..],
        &SIGNS,
        &["--set", "source_z=1", "--out", o_str],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1 non-finite"), "{}", stderr(&o));
}

#[test]
fn catalogue_to_map_to_peaks_keeps_the_sky_through_the_cli() {
    // A noiseless catalogue (one galaxy per pixel centre, 32 × 32 pixels of 1′) lensed by a
    // Gaussian κ blob at pixel (20, 12); `catalog bin` → `reconstruct` (KS + Gaussian) →
    // `detect` (snr-clumps): the map carries the TAN WCS of the grid and the peak catalogue
    // gives RA/Dec, equal to the WCS at the detection's pixel position.
    let d = tempfile::tempdir().unwrap();
    let n = 32;
    let grid = wlmap_core::Grid::new(n, n, 1.0).unwrap();
    let wcs = wlmap_io::TanWcs::for_grid(
        wlmap_io::TanProjection::new(150.11, 2.21).unwrap(),
        &grid,
        wlmap_io::Orientation::RaDecreasing,
    );
    let kappa = ndarray::Array2::from_shape_fn((n, n), |(y, x)| {
        let r2 = (x as f64 - 20.0).powi(2) + (y as f64 - 12.0).powi(2);
        0.2 * (-0.5 * r2 / 4.0).exp()
    });
    let ks =
        wlmap_fourier::KaiserSquires::new(n, n, wlmap_fourier::NyquistPolicy::Complex).unwrap();
    let (g1, g2) = ks
        .kappa_to_shear(kappa.view(), ndarray::Array2::zeros((n, n)).view())
        .unwrap();
    let (mut ra, mut dec, mut e1, mut e2) = (vec![], vec![], vec![], vec![]);
    for y in 0..n {
        for x in 0..n {
            let (a, b) = wcs.pixel_to_world(x as f64, y as f64);
            ra.push(a);
            dec.push(b);
            e1.push(g1[[y, x]]);
            e2.push(g2[[y, x]]);
        }
    }
    let cat = d.path().join("blob.fits");
    wlmap_io::write_catalog_fits(
        &cat,
        &[("RA", &ra), ("DEC", &dec), ("E1", &e1), ("E2", &e2)],
    )
    .unwrap();
    let shear = d.path().join("shear.fits");
    let map = d.path().join("kappa.fits");
    let peaks = d.path().join("peaks.csv");
    let p = |q: &Path| q.to_str().unwrap().to_string();
    let o = run(&[
        &["catalog", "bin", "--catalog", &p(&cat)][..],
        &SIGNS,
        &[
            "--set",
            "pixel_arcmin=1",
            "--set",
            "centre_ra_deg=150.11",
            "--set",
            "centre_dec_deg=2.21",
            "--set",
            "nx=32",
            "--set",
            "ny=32",
            "--set",
            "source_z=1.0",
            "--out",
            &p(&shear),
        ],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "reconstruct",
        "--method",
        "ks",
        "--input",
        &p(&shear),
        "--out",
        &p(&map),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let h = raw_header(&map, None);
    let get = |k: &str| h.iter().find(|c| c.0 == k).map(|c| c.1.clone()).unwrap();
    assert_eq!(get("CTYPE1"), "RA---TAN");
    assert_eq!(get("CTYPE2"), "DEC--TAN");
    // The map's pixel (0, 0) is the grid's (FITS formulas against the library, 1e-12°).
    let (ra0, dec0) = fits_tan_world(&h, 0.0, 0.0);
    assert!((ra0 - ra[0]).abs() < 1e-12 && (dec0 - dec[0]).abs() < 1e-12);
    let o = run(&[
        "detect",
        "--input",
        &p(&map),
        "--detector",
        "snr-clumps",
        "--out",
        &p(&peaks),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&peaks).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some(
            "id,x,y,plane,z,peak_x,peak_y,peak_plane,peak_z,peak,npix,sum,ra,dec,peak_ra,peak_dec"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    // The blob is found where it is (the Gaussian smoothing keeps its centre), and its sky
    // positions are the WCS of its centroid and of its peak pixel, to the 1e-7° printed
    // precision.
    let blob = rows
        .iter()
        .find(|r| (r[1] - 20.0).abs() < 1.0 && (r[2] - 12.0).abs() < 1.0)
        .unwrap_or_else(|| panic!("no detection at the blob: {text}"));
    let (ra_b, dec_b) = wcs.pixel_to_world(blob[1], blob[2]);
    assert!(
        (blob[12] - ra_b).abs() < 1e-7 && (blob[13] - dec_b).abs() < 1e-7,
        "{blob:?}"
    );
    assert!(
        (blob[5] - 20.0).abs() <= 1.0 && (blob[6] - 12.0).abs() <= 1.0,
        "{blob:?}"
    );
    let (ra_p, dec_p) = wcs.pixel_to_world(blob[5], blob[6]);
    assert!(
        (blob[14] - ra_p).abs() < 1e-7 && (blob[15] - dec_p).abs() < 1e-7,
        "{blob:?}"
    );
}
