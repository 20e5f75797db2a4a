//! Writes one file of each wlmap format into a directory, to inspect the layouts with other
//! tools (astropy, ds9, fitsverify):
//!
//! ```text
//! cargo run -p wlmap-io --example write_sample_files -- /tmp/wlmap-samples
//! python -c "from astropy.io import fits; fits.info('/tmp/wlmap-samples/shear.fits')"
//! ```

use ndarray::{Array3, Array4};
use std::path::PathBuf;
use wlmap_core::{Cosmology, Grid, NoiseSigma, Plane, Quantity, Reconstruction, RedshiftBin};
use wlmap_core::{ShearMaps, Survey};
use wlmap_io::{parameter_cards, HeaderCard, Provenance, ShearFile};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: write_sample_files <directory>")?,
    );
    let (nb, ny, nx) = (3, 16, 20);
    let bins: Vec<RedshiftBin> = (0..nb)
        .map(|b| {
            let z: Vec<f64> = (0..=40).map(|i| 0.05 * i as f64).collect();
            let zc = 0.5 + 0.4 * b as f64;
            let pdf: Vec<f64> = z
                .iter()
                .map(|z| (-(z - zc) * (z - zc) / 0.02).exp() / (0.02 * std::f64::consts::PI).sqrt())
                .collect();
            RedshiftBin {
                z_phot_lo: if b == 0 {
                    f64::NEG_INFINITY
                } else {
                    0.3 + 0.4 * b as f64
                },
                z_phot_hi: if b + 1 == nb {
                    f64::INFINITY
                } else {
                    0.7 + 0.4 * b as f64
                },
                z,
                pdf,
                n_gal_per_arcmin2: 10.0,
            }
        })
        .collect();
    let survey = Survey::new(Grid::new(nx, ny, 1.0)?, bins, 0.25, Cosmology::paper())?;
    let mut sigma = Array3::from_shape_fn((nb, ny, nx), |(b, _, _)| survey.pixel_noise_sigma(b));
    sigma[[0, 0, 0]] = f64::INFINITY;
    let g1 = Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| 0.01 * (b + y + x) as f64);
    let g2 = g1.mapv(|v| -v);
    let provenance = Provenance {
        method: Some("simulate".into()),
        seed: Some(42),
        field: Some(3),
        realisation: Some(0),
        e1_sign: None,
        e2_sign: None,
        config_hash: Some("0123abcd".into()),
    };
    let mut header = provenance.cards()?;
    header.push(HeaderCard::new("MASS", 1e15, "halo mass (h-1 Msun)")?);
    header.push(HeaderCard::new("ZHALO", 0.3, "halo redshift")?);
    header.push(HeaderCard::new("CONC", 4.2, "concentration")?);
    let shear = ShearFile {
        survey,
        data: ShearMaps::new(g1, g2, NoiseSigma::PerPixel(sigma))?,
        counts: Some(Array3::from_elem((nb, ny, nx), 10.0)),
        header,
    };
    wlmap_io::write_shear_fits(&dir.join("shear.fits"), &shear)?;

    let ps = Array4::from_shape_fn((1, 4, ny, nx), |(_, s, y, x)| (s + y + x) % 5 == 0);
    let mut rec = Reconstruction::new(
        Quantity::Convergence,
        vec![Plane {
            z_lo: 0.0,
            z_hi: 2.0,
        }],
        Array3::from_shape_fn((1, ny, nx), |(_, y, x)| 0.001 * (y * nx + x) as f64),
    );
    rec.kappa_b = Some(Array3::zeros((1, ny, nx)));
    rec.support = Some(wlmap_support_union(&ps));
    rec.support_per_scale = Some(ps);
    rec.noise_sigma = Some(vec![0.02]);
    rec.diagnostics = vec![("iterations".into(), 30.0), ("residual".into(), f64::NAN)];
    let mut rh = vec![HeaderCard::new("PIXARCM", 1.0, "pixel size (arcmin)")?];
    rh.extend(
        Provenance {
            method: Some("mrlens".into()),
            ..Default::default()
        }
        .cards()?,
    );
    rh.extend(parameter_cards(
        "PARAM",
        &[
            ("n_scales".into(), "4".into()),
            ("threshold_sigma".into(), "3.0".into()),
        ],
    )?);
    wlmap_io::write_reconstruction_fits(&dir.join("rec2d.fits"), &rec, &rh)?;

    let np = 5;
    let mut cube = Reconstruction::new(
        Quantity::DensityContrast,
        (0..np)
            .map(|p| Plane {
                z_lo: 0.2 * p as f64,
                z_hi: 0.2 * (p + 1) as f64,
            })
            .collect(),
        Array3::from_shape_fn((np, ny, nx), |(p, y, x)| (p + y + x) as f64),
    );
    cube.noise_sigma = Some(vec![0.1; np]);
    wlmap_io::write_reconstruction_fits(&dir.join("rec3d.fits"), &cube, &rh)?;

    let labels =
        Array3::<u32>::from_shape_fn((1, ny, nx), |(_, y, x)| ((y / 4) * 5 + x / 4) as u32);
    wlmap_io::write_array(&dir.join("labels.fits"), &labels, &[])?;
    wlmap_io::write_array(&dir.join("map.npy"), &cube.map, &[])?;
    println!("wrote sample files to {}", dir.display());
    Ok(())
}

/// Union over scales, `[plane][scale][y][x]` → `[plane][y][x]`.
fn wlmap_support_union(ps: &Array4<bool>) -> Array3<bool> {
    let (np, _, ny, nx) = ps.dim();
    Array3::from_shape_fn((np, ny, nx), |(p, y, x)| {
        ps.index_axis(ndarray::Axis(0), p)
            .outer_iter()
            .any(|s| s[[y, x]])
    })
}
