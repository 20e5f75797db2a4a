//! End-to-end tests of the `wlmap` binary on small inputs: simulate → reconstruct → detect,
//! and the error behaviour on bad input (non-zero exit, one-line message naming the argument,
//! no partial output).

mod common;
use common::*;

#[test]
fn simulate_reconstruct_detect_pipeline_finds_the_cluster() {
    let d = tempfile::tempdir().unwrap();
    let shear = d.path().join("shear.fits");
    let o = run(&[
        "simulate",
        "--field",
        "53",
        "--noiseless",
        "--out",
        shear.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = wlmap_io::read_shear_fits(&shear).unwrap();
    assert_eq!(file.data.n_bins(), 30);
    let kappa = d.path().join("kappa.fits");
    let o = run(&[
        "reconstruct",
        "--method",
        "ks",
        "--input",
        shear.to_str().unwrap(),
        "--set",
        "smoothing_arcmin=1.5",
        "--out",
        kappa.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (rec, header) = wlmap_io::read_reconstruction_fits(&kappa).unwrap();
    assert_eq!(rec.n_planes(), 1);
    assert!(wlmap_io::find_card(&header, "METHOD").is_some());
    // The map of a noiseless 7e14 cluster peaks at the cluster pixel.
    let m = rec.map.index_axis(ndarray::Axis(0), 0);
    let (mut best, mut at) = (f64::MIN, (0, 0));
    for ((y, x), v) in m.indexed_iter() {
        if *v > best {
            best = *v;
            at = (x, y);
        }
    }
    assert!(
        (at.0 as i64 - 32).abs() <= 1 && (at.1 as i64 - 32).abs() <= 1,
        "peak at {at:?}"
    );
    let peaks = d.path().join("peaks.csv");
    let o = run(&[
        "detect",
        "--input",
        kappa.to_str().unwrap(),
        "--detector",
        "snr-clumps",
        "--set",
        "k=3",
        "--out",
        peaks.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&peaks).unwrap();
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("id,"))
        .collect();
    // Centroid (columns 1, 2) and peak pixel (columns 5, 6) both at the cluster.
    assert!(
        rows.iter().any(|r| {
            let c: Vec<f64> = r
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            [c[1], c[2], c[5], c[6]]
                .iter()
                .all(|v| (30.0..=34.0).contains(v))
        }),
        "no detection at the cluster: {text}"
    );
}

#[test]
fn simulate_realisation_is_reproducible_and_projected_has_one_bin() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a.fits");
    let b = d.path().join("b.fits");
    for p in [&a, &b] {
        let o = run(&[
            "simulate",
            "--mass",
            "2e14",
            "--redshift",
            "0.45",
            "--realisation",
            "3",
            "--seed",
            "11",
            "--projected",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let fa = wlmap_io::read_shear_fits(&a).unwrap();
    let fb = wlmap_io::read_shear_fits(&b).unwrap();
    assert_eq!(fa.data, fb.data);
    assert_eq!(fa.data.n_bins(), 1);
    assert!((fa.data.homogeneous_sigma().unwrap()[0] - 0.25 / 30f64.sqrt()).abs() < 1e-15);
}

#[test]
fn simulate_rejects_bad_input_without_leaving_files() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("x.fits");
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--mass", "-1e14", "--redshift", "0.3", "--noiseless"],
            "mass",
        ),
        (
            vec!["--mass", "NaN", "--redshift", "0.3", "--noiseless"],
            "mass",
        ),
        (
            vec!["--mass", "1e14", "--redshift", "2.5", "--noiseless"],
            "redshift",
        ),
        (
            vec!["--mass", "1e14", "--redshift", "0", "--noiseless"],
            "redshift",
        ),
        (vec!["--field", "97", "--noiseless"], "field"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["simulate"];
        all.extend(args.iter());
        all.extend(["--out", o]);
        let r = run(&all);
        assert_fails_with(&r, &[needle]);
        assert!(!out.exists(), "partial output left for {args:?}");
        assert_eq!(
            files_in(d.path()),
            Vec::<String>::new(),
            "stray files for {args:?}"
        );
    }
    let r = run(&[
        "simulate",
        "--field",
        "5",
        "--noiseless",
        "--out",
        "/nonexistent-dir/x.fits",
    ]);
    assert_fails_with(&r, &["/nonexistent-dir"]);
}

#[test]
fn reconstruct_rejects_bad_methods_and_parameters_before_writing() {
    let d = tempfile::tempdir().unwrap();
    let shear = d.path().join("s.fits");
    assert!(run(&[
        "simulate",
        "--field",
        "5",
        "--noiseless",
        "--projected",
        "--out",
        shear.to_str().unwrap()
    ])
    .status
    .success());
    let out = d.path().join("k.fits");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--method", "nosuch"], "nosuch"),
        (
            vec!["--method", "ks", "--set", "smoothing_arcmin=-1"],
            "smoothing",
        ),
        (
            vec!["--method", "ks", "--set", "no_such_key=1"],
            "no_such_key",
        ),
        (vec!["--method", "ks", "--set", "novalue"], "novalue"),
    ];
    for (args, needle) in cases {
        let mut all = vec![
            "reconstruct",
            "--input",
            shear.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend(args.iter());
        let r = run(&all);
        assert_fails_with(&r, &[needle]);
        assert!(!out.exists());
    }
    let r = run(&[
        "reconstruct",
        "--method",
        "ks",
        "--input",
        "/nonexistent.fits",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_fails_with(&r, &["nonexistent.fits"]);
    assert!(!out.exists());
}

#[test]
fn methods_lists_every_registered_method_and_detector() {
    let o = run(&["methods"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for name in wlmap_study::registry::methods().iter().map(|m| m.name) {
        assert!(s.contains(name), "{name} missing from `wlmap methods`");
    }
    for kind in ["support-clumps", "clumps", "snr-clumps"] {
        assert!(s.contains(kind));
    }
}
