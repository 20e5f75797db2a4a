//! Benchmark: reading and binning the 417,117-galaxy COSMOS catalogue (one core).
//!
//! `cargo run --release -p wlmap-io --example bench_catalog [-- PATH]`. Prints the median of 7
//! runs of each step: reading the FITS table and checking the rows ([`wlmap_io::read_catalog`]),
//! binning ([`wlmap_io::bin_catalog`]: projection, pixel assignment, weighted sums, noise,
//! header) at 1′ and 0.5′, and one rotated-noise realisation. Target (issue): < 1 s for the
//! whole binning of COSMOS on one core.

use std::time::Instant;
use wlmap_io::{bin_catalog, read_catalog, CatalogConfig};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../data/cosmos/cosmos_shapes.fits.gz")
        });
    for pixel in [1.0, 0.5] {
        let cfg = CatalogConfig {
            weight_column: Some("weight".into()),
            e1_sign: Some(1),
            e2_sign: Some(1),
            pixel_arcmin: pixel,
            source_z: Some(1.0),
            ..CatalogConfig::default()
        };
        let (mut t_read, mut t_bin, mut t_rot, mut t_all) = (vec![], vec![], vec![], vec![]);
        let mut n = 0;
        let mut shape = (0, 0);
        for _ in 0..7 {
            let t0 = Instant::now();
            let cat = read_catalog(&path, &cfg)?;
            let t1 = Instant::now();
            let b = bin_catalog(&cat, &cfg)?;
            let t2 = Instant::now();
            let r = b.rotated_noise(1);
            let t3 = Instant::now();
            n = b.report.n_used;
            shape = (b.shear.survey.grid.nx, b.shear.survey.grid.ny);
            assert_eq!(r.gamma1.dim(), b.data().gamma1.dim());
            t_read.push((t1 - t0).as_secs_f64());
            t_bin.push((t2 - t1).as_secs_f64());
            t_rot.push((t3 - t2).as_secs_f64());
            t_all.push((t2 - t0).as_secs_f64());
        }
        println!(
            "bench_catalog: {n} galaxies -> {} x {} pixels of {pixel}': read+check {:.1} ms, bin {:.1} ms, read+bin {:.1} ms, one rotated-noise map {:.1} ms (median of 7)",
            shape.0,
            shape.1,
            1e3 * median(t_read),
            1e3 * median(t_bin),
            1e3 * median(t_all),
            1e3 * median(t_rot)
        );
    }
    Ok(())
}
