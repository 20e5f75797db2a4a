//! The repository stores the COSMOS shape catalogue gzip-compressed
//! (`data/cosmos/cosmos_shapes.fits.gz`, 14.6 MB instead of 16.7 MB). This test checks that the
//! stored copy bins to the same shear grid as the original uncompressed table.
//!
//! **Tolerance: none (bit-identical).** gzip is lossless and cfitsio decompresses the file
//! before reading it, so every f64 of the table is the original's, and the binning is
//! deterministic; any difference is a defect of the stored copy. The comparison is against
//! numbers computed once from the original (`tests/data/reference/cosmos_binning.json`): the
//! FNV-1a hashes of the bits of the catalogue columns and of every pixel of γ1, γ2, σ and the
//! counts of the grid `wlmap cosmos` bins (0.5′ pixels, e1 and e2 unchanged), plus readable
//! totals. With `WLMAP_COSMOS_ORIGINAL=/path/to/cosmos_shapes.fits` the original itself is also
//! binned and compared array by array, and its digest is printed (how the reference was made).

use ndarray::Array3;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use wlmap_core::NoiseSigma;
use wlmap_io::{bin_catalog, read_catalog, BinnedCatalog, Catalog};

fn stored_copy() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/cosmos/cosmos_shapes.fits.gz"
    ))
}

/// 64-bit FNV-1a over the little-endian bytes of the bits of `values`, in order.
fn fnv1a<'a>(values: impl IntoIterator<Item = &'a f64>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// The catalogue and its grid at `wlmap cosmos`'s default binning.
fn bin(path: &Path) -> (Catalog, BinnedCatalog) {
    let cfg = wlmap_survey::cosmos_catalog_config(
        wlmap_survey::CosmosConfig::default().pixel_arcmin,
        1,
        1,
    );
    let cat = read_catalog(path, &cfg).unwrap_or_else(|e| panic!("{e}"));
    let binned = bin_catalog(&cat, &cfg).unwrap_or_else(|e| panic!("{e}"));
    (cat, binned)
}

fn sigma_map(b: &BinnedCatalog) -> Array3<f64> {
    match &b.data().noise {
        NoiseSigma::PerPixel(s) => s.clone(),
        NoiseSigma::PerBin(s) => Array3::from_shape_fn(b.data().gamma1.dim(), |(i, _, _)| s[i]),
    }
}

/// What the reference file records: hashes of the bits and exact totals (`{:?}` strings, the
/// shortest representation that reads back to the same f64).
fn digest(cat: &Catalog, b: &BinnedCatalog) -> Value {
    let d = b.data();
    let (nb, ny, nx) = d.gamma1.dim();
    let counts = b.shear.counts.as_ref().expect("binning records counts");
    let observed = counts.iter().filter(|&&c| c > 0.0).count();
    let (ra0, dec0) = b.wcs.projection.centre_deg();
    json!({
        "rows": cat.n_rows,
        "galaxies_binned": b.report.n_used,
        "grid": [nb, ny, nx],
        "pixels_with_galaxies": observed,
        "columns_fnv1a": {
            "ra": fnv1a(&cat.ra_deg),
            "dec": fnv1a(&cat.dec_deg),
            "e1": fnv1a(&cat.e1),
            "e2": fnv1a(&cat.e2),
            "weight": fnv1a(&cat.weight),
        },
        "grid_fnv1a": {
            "gamma1": fnv1a(d.gamma1.iter()),
            "gamma2": fnv1a(d.gamma2.iter()),
            "sigma": fnv1a(sigma_map(b).iter()),
            "counts": fnv1a(counts.iter()),
        },
        "sums": {
            "gamma1": format!("{:?}", d.gamma1.sum()),
            "gamma2": format!("{:?}", d.gamma2.sum()),
            "counts": format!("{:?}", counts.sum()),
        },
        "tangent_point_deg": [format!("{ra0:?}"), format!("{dec0:?}")],
    })
}

#[test]
fn stored_cosmos_copy_bins_bit_identically_to_the_original() {
    let (cat, binned) = bin(&stored_copy());
    let ours = digest(&cat, &binned);
    if let Some(original) = std::env::var_os("WLMAP_COSMOS_ORIGINAL") {
        let (ocat, obinned) = bin(Path::new(&original));
        let theirs = digest(&ocat, &obinned);
        eprintln!(
            "digest of the original:\n{}",
            serde_json::to_string_pretty(&theirs).unwrap()
        );
        assert_eq!(obinned.data(), binned.data());
        assert_eq!(obinned.shear.counts, binned.shear.counts);
        assert_eq!(theirs, ours);
    }
    let reference = wlmap_testdata::reference_json("cosmos_binning.json");
    assert_eq!(
        ours,
        reference["digest"],
        "the stored COSMOS copy no longer bins like the original; digest now:\n{}",
        serde_json::to_string_pretty(&ours).unwrap()
    );
}
