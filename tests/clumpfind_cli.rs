//! End-to-end tests of `wlmap clumpfind`: CUPID parity of the `--cupid` preset on the golden
//! label maps of `tests/data/clumpfind/`, a project-mode run with a catalogue, and the
//! error behaviour on bad input (non-zero exit, one-line message naming the option or file, no
//! output file).

mod common;
use common::*;
use ndarray::{Array2, Array3, Axis};
use serde_json::Value;
use std::path::{Path, PathBuf};

const REFERENCE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/clumpfind");

/// A golden case in project orientation `[plane][y][x]`, with its `cases.json` entry.
struct ReferenceCase {
    input: Array3<f64>,
    labels: Array3<f64>,
    entry: Value,
}

/// Reads `NAME_input.npy` and `NAME_labels.npy`. Their numpy axis 0 is CUPID's axis 0 = x
/// (README), so v\[y\]\[x\] = npy\[x\]\[y\] in 2D and v\[p\]\[y\]\[x\] = npy\[x\]\[y\]\[p\] in 3D:
/// the axes are reversed.
fn reference_case(name: &str) -> ReferenceCase {
    let cases: Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{REFERENCE_DIR}/cases.json")).expect("cases.json"),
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
    let read = |suffix: &str| {
        let path = PathBuf::from(format!("{REFERENCE_DIR}/{name}_{suffix}.npy"));
        // read_array gives a 2D file as one plane [0][a0][a1].
        let a = wlmap_io::read_array(&path).expect("reference npy");
        let a = if ndim == 2 {
            a.index_axis(Axis(0), 0).t().to_owned().insert_axis(Axis(0))
        } else {
            a.permuted_axes([2, 1, 0])
        };
        a.as_standard_layout().to_owned()
    };
    ReferenceCase {
        input: read("input"),
        labels: read("labels"),
        entry,
    }
}

/// The CLI arguments reproducing the case's CUPID configuration with `--cupid`.
fn cupid_args(entry: &Value) -> Vec<String> {
    let cfg = &entry["config"];
    let get = |k: &str| cfg.get(k).and_then(Value::as_f64);
    let ndim = entry["shape"].as_array().expect("shape").len();
    let mut args = vec![
        "--cupid".to_string(),
        "--tlow".into(),
        get("TLOW").expect("TLOW").to_string(),
        "--delta".into(),
        get("DELTAT").expect("DELTAT").to_string(),
        "--min-pixels".into(),
        (get("MINPIX").expect("MINPIX") as usize).to_string(),
    ];
    if get("ALLOWEDGE") == Some(1.0) {
        args.push("--allow-edge".into());
    }
    if get("IDLALG") == Some(1.0) {
        args.extend(["--split".into(), "nearest-peak".into()]);
    }
    if let Some(naxis) = get("NAXIS") {
        // CUPID's NAXIS n (neighbours differ on at most n axes) as a neighbour count.
        let n = match (ndim, naxis as u32) {
            (2, 1) => 4,
            (2, 2) => 8,
            (3, 1) => 6,
            (3, 2) => 18,
            (3, 3) => 26,
            other => panic!("unexpected NAXIS {other:?}"),
        };
        args.extend(["--connectivity".into(), n.to_string()]);
    }
    args
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

/// Runs the CLI in CUPID mode on the transposed golden input and compares the label image with
/// the transposed golden labels pixel for pixel (labels are integers: exact comparison).
fn assert_cli_matches_cupid(name: &str) {
    let case = reference_case(name);
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("input.npy");
    wlmap_io::write_array(&input, &case.input, &[]).unwrap();
    let out = d.path().join("labels.npy");
    let mut args: Vec<String> = vec![
        "clumpfind".into(),
        "--input".into(),
        path_str(&input).into(),
        "--out".into(),
        path_str(&out).into(),
    ];
    args.extend(cupid_args(&case.entry));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&argv);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    let want_n = case.entry["nclumps"].as_u64().expect("nclumps");
    assert!(
        stderr(&o).contains(&format!("{want_n} clump(s)")),
        "{name}: summary {}",
        stderr(&o)
    );
    let got = wlmap_io::read_array(&out).unwrap();
    assert_eq!(got.dim(), case.labels.dim(), "{name}: label image shape");
    let differing = got
        .iter()
        .zip(case.labels.iter())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "{name}: pixels whose label differs from CUPID"
    );
    let max_label = got.iter().copied().fold(0.0, f64::max);
    assert_eq!(max_label, want_n as f64, "{name}: number of labels");
}

#[test]
fn cupid_mode_matches_cupid_on_blobs2d_apj_8_connected() {
    assert_cli_matches_cupid("blobs2d_apj_n2");
}

#[test]
fn cupid_mode_matches_cupid_on_blobs2d_idl_split() {
    assert_cli_matches_cupid("blobs2d_idl_n2");
}

#[test]
fn cupid_mode_matches_cupid_on_blobs2d_4_connected() {
    assert_cli_matches_cupid("blobs2d_apj_n1");
}

#[test]
fn cupid_mode_matches_cupid_on_blobs3d_apj_26_connected() {
    assert_cli_matches_cupid("blobs3d_apj_n3");
}

/// Two Gaussian blobs on a 40 × 32 map: (x, y) = (10, 12), amplitude 8, and (28, 20),
/// amplitude 5, both of width σ = 2 px (well separated: 20 px apart, the field between them is
/// ≈ 0 < T_low).
fn two_blobs() -> Array2<f64> {
    Array2::from_shape_fn((32, 40), |(y, x)| {
        let g = |x0: f64, y0: f64, a: f64| {
            let r2 = (x as f64 - x0).powi(2) + (y as f64 - y0).powi(2);
            a * (-r2 / 8.0).exp()
        };
        g(10.0, 12.0, 8.0) + g(28.0, 20.0, 5.0)
    })
}

#[test]
fn project_mode_2d_writes_a_label_image_and_a_catalogue_with_centroids() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("map.fits");
    wlmap_io::write_array(&input, &two_blobs().insert_axis(Axis(0)), &[]).unwrap();
    let out = d.path().join("labels.fits");
    let catalog = d.path().join("clumps.csv");
    let o = run(&[
        "clumpfind",
        "--input",
        path_str(&input),
        "--tlow",
        "0.5",
        "--delta",
        "0.5",
        "--out",
        path_str(&out),
        "--catalog",
        path_str(&catalog),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = stderr(&o);
    assert_eq!(summary.lines().count(), 1, "one summary line: {summary}");
    assert!(summary.contains("2 clump(s)"), "{summary}");
    assert!(summary.contains("level"), "{summary}");

    // A 2D input gives a 2D label image of the same size, labels 0, 1, 2.
    let labels = wlmap_io::read_array(&out).unwrap();
    assert_eq!(labels.dim(), (1, 32, 40));
    assert_eq!(labels[[0, 12, 10]], 1.0, "brighter blob is clump 1");
    assert_eq!(labels[[0, 20, 28]], 2.0);
    assert_eq!(labels[[0, 0, 39]], 0.0);

    let text = std::fs::read_to_string(&catalog).unwrap();
    assert!(
        text.lines()
            .any(|l| l.starts_with('#') && l.contains("0-based")),
        "no coordinate convention line: {text}"
    );
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let columns: Vec<&str> = lines.next().expect("column line").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2, "one row per clump: {text}");
    let col = |name: &str| {
        columns
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no column {name}: {columns:?}"))
    };
    for name in ["bbox_x_min", "bbox_y_max", "touches_edge", "peak", "npix"] {
        col(name);
    }
    assert!(
        !columns.contains(&"centroid_plane"),
        "2D has no plane column"
    );
    let value = |row: usize, name: &str| -> f64 { rows[row][col(name)].parse().unwrap() };
    // Each blob is symmetric about its centre pixel and the clump pixels above T_low are a
    // symmetric set (the other blob is ≈ 1e-9 at that distance, far below a level step), so the
    // value-weighted centroid equals the centre up to that asymmetry and the 6-decimal printing:
    // 1e-5 px covers both.
    for (row, (x0, y0)) in [(0, (10.0, 12.0)), (1, (28.0, 20.0))] {
        assert!((value(row, "centroid_x") - x0).abs() < 1e-5, "{text}");
        assert!((value(row, "centroid_y") - y0).abs() < 1e-5, "{text}");
        assert_eq!(value(row, "peak_x"), x0);
        assert_eq!(value(row, "peak_y"), y0);
        assert_eq!(rows[row][col("touches_edge")], "false");
    }
    assert!((value(0, "peak") - 8.0).abs() < 1e-12);
    // npix in the catalogue agrees with the label image.
    for (row, id) in [(0, 1.0), (1, 2.0)] {
        let n = labels.iter().filter(|&&l| l == id).count() as f64;
        assert_eq!(value(row, "npix"), n);
    }
}

#[test]
fn min_pixels_default_is_20_in_2d() {
    // A single 3 × 3 plateau bump has 9 pixels: dropped with the default 20, kept with 5.
    let d = tempfile::tempdir().unwrap();
    let mut map = Array2::<f64>::zeros((16, 16));
    map.slice_mut(ndarray::s![6..9, 6..9]).fill(3.0);
    let input = d.path().join("map.npy");
    wlmap_io::write_array(&input, &map.insert_axis(Axis(0)), &[]).unwrap();
    let out = d.path().join("labels.npy");
    let base = [
        "clumpfind",
        "--input",
        path_str(&input),
        "--tlow",
        "1",
        "--delta",
        "1",
        "--out",
        path_str(&out),
    ];
    let o = run(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("0 clump(s)"), "{}", stderr(&o));
    let mut with_min = base.to_vec();
    with_min.extend(["--min-pixels", "5"]);
    let o = run(&with_min);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1 clump(s)"), "{}", stderr(&o));
}

#[test]
fn cupid_mode_defaults_to_cupids_beam_based_min_pixels() {
    // Levels 0.5, 1.0, … below the maximum 8: f = log2(1.0 / 0.5) = 1, so CUPID's 2D formula
    // gives ⌊π·2·2·1/4⌋ = 3, raised to its floor of 7 (docs/methods/clumpfind.md §9.1).
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("map.npy");
    wlmap_io::write_array(&input, &two_blobs().insert_axis(Axis(0)), &[]).unwrap();
    let out = d.path().join("labels.npy");
    let o = run(&[
        "clumpfind",
        "--input",
        path_str(&input),
        "--cupid",
        "--tlow",
        "0.5",
        "--delta",
        "0.5",
        "--out",
        path_str(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("min 7 px"), "{}", stderr(&o));
    assert!(stderr(&o).contains("split fof"), "{}", stderr(&o));
}

#[test]
fn bad_input_fails_with_a_one_line_message_and_no_output() {
    let d = tempfile::tempdir().unwrap();
    let good = d.path().join("good.npy");
    wlmap_io::write_array(&good, &two_blobs().insert_axis(Axis(0)), &[]).unwrap();
    let nan = d.path().join("nan.npy");
    wlmap_io::write_array(&nan, &Array3::from_elem((1, 8, 8), f64::NAN), &[]).unwrap();
    let missing = d.path().join("missing.npy");
    let out_dir = d.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("labels.npy");
    let catalog = out_dir.join("clumps.csv");
    let (g, n, m, o) = (
        path_str(&good),
        path_str(&nan),
        path_str(&missing),
        path_str(&out),
    );
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--input", n, "--tlow", "1", "--delta", "1"],
            vec!["nan.npy", "finite"],
        ),
        (
            vec!["--input", g, "--tlow", "1", "--delta", "0"],
            vec!["--delta"],
        ),
        (
            vec![
                "--input",
                g,
                "--tlow",
                "1",
                "--delta",
                "1",
                "--connectivity",
                "5",
            ],
            vec!["--connectivity", "5"],
        ),
        (
            vec![
                "--input",
                g,
                "--tlow",
                "1",
                "--delta",
                "1",
                "--connectivity",
                "26",
            ],
            vec!["--connectivity", "26"],
        ),
        (
            vec!["--input", m, "--tlow", "1", "--delta", "1"],
            vec!["--input", "missing.npy"],
        ),
        (
            vec![
                "--input",
                g,
                "--tlow",
                "1",
                "--delta",
                "1",
                "--min-pixels",
                "0",
            ],
            vec!["--min-pixels"],
        ),
        (vec!["--input", g, "--levels", "1,nan"], vec!["--levels"]),
        // CUPID's configuration check: T_low must lie below the data maximum (8).
        (
            vec!["--input", g, "--cupid", "--tlow", "30", "--delta", "1"],
            vec!["--tlow", "30", "maximum"],
        ),
        // Project mode weights centroids by value, so T_low must be > 0.
        (
            vec!["--input", g, "--tlow=-1", "--delta", "1"],
            vec!["--tlow", "-1"],
        ),
        (
            vec![
                "--input",
                g,
                "--tlow",
                "1",
                "--delta",
                "1",
                "--split",
                "watershed",
            ],
            vec!["watershed"],
        ),
        (
            vec![
                "--input", g, "--tlow", "1", "--delta", "1", "--levels", "1,2",
            ],
            vec!["--levels"],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["clumpfind", "--out", o, "--catalog", path_str(&catalog)];
        all.extend(args.iter());
        let r = run(&all);
        assert_fails_with(&r, &needles);
        assert_eq!(
            files_in(&out_dir),
            Vec::<String>::new(),
            "output left for {args:?}"
        );
    }

    // Unwritable outputs: a directory that does not exist, and a "directory" that is a file
    // (unwritable even for root). Neither label image nor catalogue may appear.
    let not_a_dir = d.path().join("plain-file");
    std::fs::write(&not_a_dir, "x").unwrap();
    let unwritable: Vec<(PathBuf, PathBuf)> = vec![
        (d.path().join("no-such-dir/labels.npy"), catalog.clone()),
        (not_a_dir.join("labels.npy"), catalog.clone()),
        (out.clone(), d.path().join("no-such-dir/clumps.csv")),
    ];
    for (out_path, cat_path) in unwritable {
        let r = run(&[
            "clumpfind",
            "--input",
            g,
            "--tlow",
            "0.5",
            "--delta",
            "0.5",
            "--out",
            path_str(&out_path),
            "--catalog",
            path_str(&cat_path),
        ]);
        let bad = if out_path.starts_with(&out_dir) {
            "--catalog"
        } else {
            "--out"
        };
        assert_fails_with(&r, &[bad]);
        assert!(
            stderr(&r).contains("no-such-dir") || stderr(&r).contains("plain-file"),
            "message does not name the directory: {}",
            stderr(&r)
        );
        assert!(!out_path.exists(), "label image left behind");
        assert_eq!(files_in(&out_dir), Vec::<String>::new(), "stray output");
    }
}
