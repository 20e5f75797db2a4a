//! The formula-defined blob tables of `docs/methods/clumpfind.md` ("Tests this spec implies"):
//! clump counts and pixel counts exactly (they come from CUPID), raw-value centroids to the 3
//! printed decimals, peaks to the printed digits.

use ndarray::{Array2, Array3, Axis};
use wlmap_detect::{
    clumpfind_2d, clumpfind_3d, CentroidWeight, ClumpFindParams, ClumpResult, Levels, Variant,
};

/// A golden input of `tests/data/clumpfind/` with `D` axes.
fn golden_input<D: ndarray::Dimension>(file: &str) -> ndarray::Array<f64, D> {
    let path = wlmap_testdata::clumpfind_dir().join(file);
    wlmap_io::read_npy(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_dimensionality::<D>()
        .expect("dimensions of the golden file")
}

/// v[y][x] = Σ A exp(−[(x − x0)² + (y − y0)²]/(2s²)), 64 × 64.
fn blobs2d() -> Array2<f64> {
    let blobs = [
        (46.0, 16.0, 10.0, 2.5),
        (22.0, 38.0, 9.0, 3.0),
        (26.0, 46.0, 6.0, 3.0),
    ];
    Array2::from_shape_fn((64, 64), |(y, x)| {
        blobs
            .iter()
            .map(|&(x0, y0, a, s): &(f64, f64, f64, f64)| {
                let r2 = (x as f64 - x0).powi(2) + (y as f64 - y0).powi(2);
                a * (-r2 / (2.0 * s * s)).exp()
            })
            .sum()
    })
}

/// v[p][y][x] with N_x = 24, N_y = 28, N_p = 32.
fn blobs3d() -> Array3<f64> {
    let blobs = [
        (16.0, 22.0, 8.0, 20.0, 2.0),
        (14.0, 10.0, 18.0, 15.0, 2.5),
        (16.0, 12.0, 24.0, 10.0, 2.5),
    ];
    Array3::from_shape_fn((32, 28, 24), |(p, y, x)| {
        blobs
            .iter()
            .map(|&(x0, y0, p0, a, s): &(f64, f64, f64, f64, f64)| {
                let r2 =
                    (x as f64 - x0).powi(2) + (y as f64 - y0).powi(2) + (p as f64 - p0).powi(2);
                a * (-r2 / (2.0 * s * s)).exp()
            })
            .sum()
    })
}

/// CUPID parity settings of the tables (allow_edge, min_pix 5, thin rejection, CUPID
/// tie-break), with raw-value centroids as the tables print.
fn table_params(delta: f64, variant: Variant, connectivity: Option<u32>) -> ClumpFindParams {
    let mut p = ClumpFindParams::cupid(1.0, delta, 5, None);
    p.allow_edge = true;
    p.variant = variant;
    p.connectivity = connectivity;
    p.centroid_weight = CentroidWeight::Raw;
    p
}

/// The tables print centroids to 3 decimals, so a correct value lies within half a unit of the
/// last digit (5e-4) of the printed one; 1e-12 allows for the f64 rounding of our sums.
const CENTROID_TOL: f64 = 5e-4 + 1e-12;

fn check(result: &ClumpResult, npix: &[usize], centroids: &[[f64; 3]], case: &str) {
    let got: Vec<usize> = result.clumps.iter().map(|c| c.npix).collect();
    assert_eq!(got, npix, "{case}: pixel counts");
    for (c, want) in result.clumps.iter().zip(centroids) {
        for (a, (got, want)) in c.centroid.iter().zip(want).take(result.ndim).enumerate() {
            assert!(
                (got - want).abs() <= CENTROID_TOL,
                "{case}: clump {} centroid axis {a}: {got} vs {want}",
                c.id,
            );
        }
    }
}

#[test]
fn formula_blobs_equal_the_reference_inputs() {
    // The golden inputs are these formulas in CUPID orientation (npy[x][y], npy[x][y][p]);
    // both are evaluated in f64 by the same expression, so we expect agreement to rounding of
    // exp (a few ulp of values ≤ 20).
    let v2: Array2<f64> = golden_input("blobs2d_apj_n2_input.npy");
    let ours = blobs2d();
    let max2 = v2
        .t()
        .iter()
        .zip(ours.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(max2 < 1e-13, "2D blobs differ by {max2}");
    let v3: Array3<f64> = golden_input("blobs3d_apj_n3_input.npy");
    let ours = blobs3d();
    let max3 = v3
        .permuted_axes([2, 1, 0])
        .iter()
        .zip(ours.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(max3 < 1e-13, "3D blobs differ by {max3}");
}

#[test]
fn blobs2d_apj_8_connected_table() {
    let r = clumpfind_2d(
        blobs2d().view(),
        None,
        &table_params(1.0, Variant::Apj, None),
    )
    .unwrap();
    check(
        &r,
        &[89, 116, 97],
        &[
            [46.000, 16.000, 0.0],
            [22.040, 38.053, 0.0],
            [25.893, 45.912, 0.0],
        ],
        "2D ApJ 8-conn",
    );
    // Peaks as printed (4 decimals → 5e-5).
    let peaks: Vec<(f64, [usize; 3])> = r
        .clumps
        .iter()
        .map(|c| (c.peak_value, c.peak_pos))
        .collect();
    assert_eq!(peaks[0].1, [46, 16, 0]);
    assert!((peaks[0].0 - 10.0).abs() < 5e-5);
    assert_eq!(peaks[1].1, [22, 38, 0]);
    assert!((peaks[1].0 - 9.0705).abs() < 5e-5);
    assert_eq!(peaks[2].1, [26, 46, 0]);
    assert!((peaks[2].0 - 6.1057).abs() < 5e-5);
}

#[test]
fn blobs2d_idl_8_connected_table() {
    let r = clumpfind_2d(
        blobs2d().view(),
        None,
        &table_params(1.0, Variant::Idl, None),
    )
    .unwrap();
    check(
        &r,
        &[89, 116, 97],
        &[
            [46.000, 16.000, 0.0],
            [22.010, 38.054, 0.0],
            [25.928, 45.888, 0.0],
        ],
        "2D IDL 8-conn",
    );
}

#[test]
fn blobs2d_apj_4_connected_table() {
    let r = clumpfind_2d(
        blobs2d().view(),
        None,
        &table_params(1.0, Variant::Apj, Some(4)),
    )
    .unwrap();
    check(
        &r,
        &[89, 118, 95],
        &[
            [46.000, 16.000, 0.0],
            [22.015, 38.130, 0.0],
            [26.010, 45.946, 0.0],
        ],
        "2D ApJ 4-conn",
    );
}

#[test]
fn blobs2d_apj_delta_3_merges_the_close_pair() {
    let r = clumpfind_2d(
        blobs2d().view(),
        None,
        &table_params(3.0, Variant::Apj, None),
    )
    .unwrap();
    check(
        &r,
        &[89, 213],
        &[[46.000, 16.000, 0.0], [23.557, 41.147, 0.0]],
        "2D ApJ ΔT = 3",
    );
}

#[test]
fn blobs2d_apj_delta_4_separates_the_pair_again() {
    // Levels 9, 5, 1: not monotonic in ΔT (docs/methods/clumpfind.md §12.1).
    let p = table_params(4.0, Variant::Apj, None);
    assert_eq!(p.levels.descending(10.0).unwrap(), vec![9.0, 5.0, 1.0]);
    let r = clumpfind_2d(blobs2d().view(), None, &p).unwrap();
    check(
        &r,
        &[89, 117, 96],
        &[
            [46.000, 16.000, 0.0],
            [22.069, 38.071, 0.0],
            [25.883, 45.957, 0.0],
        ],
        "2D ApJ ΔT = 4",
    );
}

#[test]
fn blobs3d_apj_26_connected_table() {
    let r = clumpfind_3d(
        blobs3d().view(),
        None,
        &table_params(1.0, Variant::Apj, None),
    )
    .unwrap();
    check(
        &r,
        &[461, 729, 623],
        &[
            [16.0, 22.0, 8.0],
            [13.983, 9.983, 17.937],
            [15.947, 11.947, 23.871],
        ],
        "3D ApJ 26-conn",
    );
    let peaks: Vec<(f64, [usize; 3])> = r
        .clumps
        .iter()
        .map(|c| (c.peak_value, c.peak_pos))
        .collect();
    assert_eq!(peaks[0].1, [16, 22, 8]);
    assert!((peaks[0].0 - 20.0).abs() < 5e-4);
    assert_eq!(peaks[1].1, [14, 10, 18]);
    assert!((peaks[1].0 - 15.296).abs() < 5e-4);
    assert_eq!(peaks[2].1, [16, 12, 24]);
    assert!((peaks[2].0 - 10.444).abs() < 5e-4);
}

#[test]
fn blobs3d_apj_6_connected_table() {
    let r = clumpfind_3d(
        blobs3d().view(),
        None,
        &table_params(1.0, Variant::Apj, Some(6)),
    )
    .unwrap();
    check(
        &r,
        &[461, 759, 593],
        &[
            [16.0, 22.0, 8.0],
            [13.971, 9.987, 18.065],
            [16.068, 12.042, 23.970],
        ],
        "3D ApJ 6-conn",
    );
}

#[test]
fn blobs3d_idl_26_connected_table() {
    let r = clumpfind_3d(
        blobs3d().view(),
        None,
        &table_params(1.0, Variant::Idl, None),
    )
    .unwrap();
    check(
        &r,
        &[461, 748, 604],
        &[
            [16.0, 22.0, 8.0],
            [13.985, 9.985, 17.966],
            [15.978, 11.978, 23.926],
        ],
        "3D IDL 26-conn",
    );
}

#[test]
fn a_map_and_its_one_plane_cube_agree() {
    // 2D is the 3D code with one plane and no plane axis: with edges allowed and no thin test
    // (a one-plane cube is thin and all-boundary on the plane axis) the labels coincide.
    let map = blobs2d();
    let mut p = table_params(1.0, Variant::Idl, None);
    p.reject_thin = false;
    let r2 = clumpfind_2d(map.view(), None, &p).unwrap();
    let mut p3 = p.clone();
    p3.connectivity = Some(26);
    let r3 = clumpfind_3d(map.view().insert_axis(Axis(0)), None, &p3).unwrap();
    assert_eq!(r2.labels, r3.labels);
    assert_eq!(r2.clumps.len(), r3.clumps.len());
    for (a, b) in r2.clumps.iter().zip(&r3.clumps) {
        assert_eq!(a.npix, b.npix);
        assert_eq!(a.centroid, b.centroid);
        assert_eq!(a.peak_pos, b.peak_pos);
    }
}

#[test]
fn explicit_levels_reproduce_linear_levels() {
    let p = table_params(1.0, Variant::Apj, None);
    let levels = p.levels.descending(10.0).unwrap();
    let mut pe = p.clone();
    pe.levels = Levels::Explicit(levels);
    let a = clumpfind_2d(blobs2d().view(), None, &p).unwrap();
    let b = clumpfind_2d(blobs2d().view(), None, &pe).unwrap();
    assert_eq!(a.labels, b.labels);
}
