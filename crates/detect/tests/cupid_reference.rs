//! Pixel-for-pixel parity with Starlink CUPID's ClumpFind on the golden label maps of
//! `tests/data/clumpfind/` (`docs/methods/clumpfind.md`, "Tests this spec implies").

use ndarray::{Array, Array3, Axis, Dimension};
use serde_json::Value;
use std::path::{Path, PathBuf};
use wlmap_detect::{clumpfind_2d, clumpfind_3d, ClumpFindParams, ClumpResult, Variant};

fn reference_dir() -> PathBuf {
    wlmap_testdata::clumpfind_dir()
}

/// A golden `.npy` file with `D` axes (labels are int32, exact in f64).
fn read_npy<D: Dimension>(path: &Path) -> Array<f64, D> {
    wlmap_io::read_npy(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_dimensionality::<D>()
        .expect("dimensions of the golden file")
}

/// One golden case in project orientation: `values[p][y][x]` (one plane for 2D), CUPID's
/// labels in the same orientation, the dimensionality and the case's `cases.json` entry.
struct ReferenceCase {
    values: Array3<f64>,
    labels: Array3<i32>,
    ndim: usize,
    entry: Value,
}

/// Reads `NAME_input.npy` and `NAME_labels.npy`. The files' numpy axis 0 is CUPID's axis 0 = x,
/// so a 2D file maps as v\[y\]\[x\] = npy\[x\]\[y\] and a 3D file as v\[p\]\[y\]\[x\] =
/// npy\[x\]\[y\]\[p\].
fn read_reference_case(name: &str) -> ReferenceCase {
    let cases: Value = serde_json::from_str(
        &std::fs::read_to_string(reference_dir().join("cases.json")).expect("cases.json"),
    )
    .expect("cases.json is JSON");
    let entry = cases["cases"]
        .as_array()
        .expect("cases array")
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name}"))
        .clone();
    let ndim = entry["shape"].as_array().expect("shape").len();
    let input = reference_dir().join(format!("{name}_input.npy"));
    let labels = reference_dir().join(format!("{name}_labels.npy"));
    let (values, labels) = if ndim == 2 {
        let v = read_npy::<ndarray::Ix2>(&input);
        let l = read_npy::<ndarray::Ix2>(&labels).mapv(|v| v as i32);
        (
            v.t().as_standard_layout().to_owned().insert_axis(Axis(0)),
            l.t().as_standard_layout().to_owned().insert_axis(Axis(0)),
        )
    } else {
        let v = read_npy::<ndarray::Ix3>(&input);
        let l = read_npy::<ndarray::Ix3>(&labels).mapv(|v| v as i32);
        (
            v.permuted_axes([2, 1, 0]).as_standard_layout().to_owned(),
            l.permuted_axes([2, 1, 0]).as_standard_layout().to_owned(),
        )
    };
    ReferenceCase {
        values,
        labels,
        ndim,
        entry,
    }
}

/// The parity preset configured like the case's CUPID run.
fn cupid_params(entry: &Value) -> ClumpFindParams {
    let cfg = &entry["config"];
    let get = |k: &str| cfg.get(k).and_then(Value::as_f64);
    let mut p = ClumpFindParams::cupid(
        get("TLOW").expect("TLOW"),
        get("DELTAT").expect("DELTAT"),
        get("MINPIX").expect("MINPIX") as usize,
        entry["rms"].as_f64(),
    );
    p.allow_edge = get("ALLOWEDGE").unwrap_or(0.0) == 1.0;
    if get("IDLALG").unwrap_or(0.0) == 1.0 {
        p.variant = Variant::Idl;
    }
    let ndim = entry["shape"].as_array().expect("shape").len();
    if let Some(naxis) = get("NAXIS") {
        p.connectivity = Some(match (ndim, naxis as u32) {
            (2, 1) => 4,
            (2, 2) => 8,
            (3, 1) => 6,
            (3, 2) => 18,
            (3, 3) => 26,
            other => panic!("unexpected NAXIS {other:?}"),
        });
    }
    p
}

fn run_case(case: &ReferenceCase) -> ClumpResult {
    let p = cupid_params(&case.entry);
    if case.ndim == 2 {
        clumpfind_2d(case.values.index_axis(Axis(0), 0), None, &p).expect("clumpfind")
    } else {
        clumpfind_3d(case.values.view(), None, &p).expect("clumpfind")
    }
}

fn assert_matches_cupid(name: &str) {
    let case = read_reference_case(name);
    let result = run_case(&case);
    let want_n = case.entry["nclumps"].as_u64().expect("nclumps") as usize;
    let want_npix: Vec<usize> = case.entry["npix_per_clump"]
        .as_array()
        .expect("npix")
        .iter()
        .map(|v| v.as_u64().expect("npix") as usize)
        .collect();
    assert_eq!(result.clumps.len(), want_n, "{name}: clump count");
    let got_npix: Vec<usize> = result.clumps.iter().map(|c| c.npix).collect();
    assert_eq!(got_npix, want_npix, "{name}: pixels per clump");
    let differing = result
        .labels
        .iter()
        .zip(case.labels.iter())
        .filter(|(&a, &b)| a as i64 != b as i64)
        .count();
    assert_eq!(
        differing, 0,
        "{name}: pixels whose label differs from CUPID"
    );
}

#[test]
fn cupid_parity_blobs2d_apj_8_connected() {
    assert_matches_cupid("blobs2d_apj_n2");
}

#[test]
fn cupid_parity_blobs2d_idl_8_connected() {
    assert_matches_cupid("blobs2d_idl_n2");
}

#[test]
fn cupid_parity_blobs2d_apj_4_connected() {
    assert_matches_cupid("blobs2d_apj_n1");
}

#[test]
fn cupid_parity_blobs2d_apj_delta_3() {
    assert_matches_cupid("blobs2d_apj_dt3");
}

#[test]
fn cupid_parity_noise2d_apj() {
    assert_matches_cupid("noise2d_apj");
}

#[test]
fn cupid_parity_noise2d_idl() {
    assert_matches_cupid("noise2d_idl");
}

#[test]
fn cupid_parity_blobs3d_apj_26_connected() {
    assert_matches_cupid("blobs3d_apj_n3");
}

#[test]
fn natural_tie_break_differs_from_cupid_on_noise() {
    // docs/methods/clumpfind.md §6: measuring from the pixel instead of the neighbour changes
    // assignments on noise fields; the CUPID-exact rule is what the golden maps need.
    let case = read_reference_case("noise2d_apj");
    let mut p = cupid_params(&case.entry);
    p.tie_break = wlmap_detect::TieBreak::Natural;
    let r = clumpfind_2d(case.values.index_axis(Axis(0), 0), None, &p).unwrap();
    let differing = r
        .labels
        .iter()
        .zip(case.labels.iter())
        .filter(|(&a, &b)| a as i64 != b as i64)
        .count();
    assert!(
        differing > 0,
        "the natural tie-break reproduced CUPID exactly"
    );
}
