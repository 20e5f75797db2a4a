//! Every method returns or fails with an error, quickly, on corrupt shear files: a few hundred
//! byte-mutated copies of a valid file (random bytes overwritten, so f64 values become 1e±300,
//! NaN, subnormal …) are read and, when readable, reconstructed by all four methods. Values no
//! survey can produce (|γ| > 10, non-finite) are rejected by `ShearMaps::validate` with the
//! extension and pixel; everything else must reconstruct within the methods' iteration caps.

use rand::{Rng, SeedableRng};
use std::collections::HashMap;
use std::time::{Duration, Instant};
use wlmap_core::{Plan, Survey};
use wlmap_io::{read_shear_fits, write_shear_fits, ShearFile};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};
use wlmap_study::registry::build_reconstructor;

/// A 32 × 32, 6-bin survey (small, so that the debug-build test stays fast) with a strong
/// cluster, realisation 0.
fn base_file() -> ShearFile {
    let mut cfg = SimConfig::paper();
    cfg.grid = wlmap_core::Grid::new(32, 32, 1.0).unwrap();
    if let wlmap_sim::Sources::Tomographic { bins, .. } = &mut cfg.sources {
        bins.n_bins = 6;
    }
    let field = FieldSpec::new(1, 7e14, 0.35, (16.0, 16.0)).unwrap();
    let sim = FieldSimulator::new(&cfg, &field).unwrap();
    ShearFile {
        survey: sim.survey().clone(),
        data: sim.realisation(20150101, 0),
        counts: None,
        header: Vec::new(),
    }
}

const METHODS: [&str; 4] = [
    "name = \"ks\"\nsmoothing_arcmin = 2.0",
    "name = \"wiener\"\nspectrum = \"theory\"",
    "name = \"mrlens\"\nscales = 5",
    "name = \"glimpse\"\nscales = 5\nlens_planes = 6",
];

#[test]
fn byte_mutated_shear_files_are_rejected_or_reconstructed_quickly() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.fits");
    write_shear_fits(&good, &base_file()).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let methods: Vec<_> = METHODS
        .iter()
        .map(|t| build_reconstructor(&toml::from_str(t).unwrap()).unwrap())
        .collect();
    // Plans per distinct survey (a mutated header can change the survey); None: a method
    // refused to plan it (an error is an acceptable outcome).
    let mut plans: HashMap<String, Option<Vec<Box<dyn Plan>>>> = HashMap::new();
    let key = |s: &Survey| format!("{s:?}");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
    let (mut unreadable, mut rejected, mut reconstructed) = (0, 0, 0);
    let mut slowest = Duration::ZERO;
    let start = Instant::now();
    let path = dir.path().join("mutated.fits");
    for _ in 0..300 {
        let mut b = bytes.clone();
        // 1–4 bytes; most of the file is data, so most mutations hit shear or noise values.
        for _ in 0..rng.random_range(1..=4) {
            let i = rng.random_range(0..b.len());
            b[i] = rng.random();
        }
        std::fs::write(&path, &b).unwrap();
        let file = match read_shear_fits(&path) {
            Ok(f) => f,
            Err(e) => {
                // Data values no survey can produce are refused by the reader, naming where.
                let m = e.to_string();
                if m.contains("pixel (x=") {
                    assert!(
                        m.contains("GAMMA") || m.contains("NOISE") || m.contains("non-finite"),
                        "{m}"
                    );
                    rejected += 1;
                } else {
                    // Structure or survey tables damaged (header cards, the BINS n(z) table):
                    // the reader's error names the HDU or table.
                    unreadable += 1;
                }
                continue;
            }
        };
        let k = key(&file.survey);
        let entry = plans
            .entry(k)
            .or_insert_with(|| methods.iter().map(|m| m.plan(&file.survey).ok()).collect());
        let Some(plans) = entry.as_ref() else {
            unreadable += 1;
            continue;
        };
        for (plan, name) in plans.iter().zip(METHODS) {
            let t = Instant::now();
            match plan.reconstruct(&file.data) {
                Ok(rec) => {
                    reconstructed += 1;
                    let gmax = file
                        .data
                        .gamma1
                        .iter()
                        .chain(file.data.gamma2.iter())
                        .fold(0.0f64, |a, v| a.max(v.abs()));
                    assert!(
                        rec.map.iter().all(|v| v.is_finite()),
                        "non-finite map from {name:?}; max |γ| {gmax:e}"
                    );
                }
                Err(e) => {
                    rejected += 1;
                    let m = e.to_string();
                    assert!(!m.is_empty());
                }
            }
            slowest = slowest.max(t.elapsed());
        }
    }
    let total = start.elapsed();
    eprintln!(
        "300 mutated files: {unreadable} unreadable, {rejected} rejected (data out of range), \
         {reconstructed} reconstructions; slowest call {slowest:?}, total {total:?}"
    );
    // Most mutations hit the data and give values that are either rejected or harmless.
    assert!(rejected > 0 && reconstructed > 0);
    // Bounded: every call returns; the whole run (debug build, 2 cores) well under a minute.
    assert!(total < Duration::from_secs(60), "{total:?}");
}

#[test]
fn absurd_shear_is_rejected_naming_the_extension_and_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let mut f = base_file();
    f.data.gamma2[[3, 7, 5]] = 1e80;
    // The writer validates the data as the reader does (ShearMaps::validate): nothing is
    // written, and the message names the extension, bin and pixel.
    let path = dir.path().join("absurd.fits");
    let e = write_shear_fits(&path, &f).unwrap_err().to_string();
    assert!(
        e.contains("GAMMA2") && e.contains("bin 3") && e.contains("x=5, y=7"),
        "{e}"
    );
    assert!(!path.exists(), "no partial output");
}

#[test]
fn valid_but_absurd_shear_is_bounded_by_the_iteration_and_atom_caps() {
    // |γ| = 9 with random signs in every pixel and bin (allowed: ≤ 10) makes every
    // coefficient significant; GLIMPSE stops at max_atoms (most significant kept) and
    // reports it, the 2D methods are linear or have fixed iteration counts.
    let mut f = base_file();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    for g in [&mut f.data.gamma1, &mut f.data.gamma2] {
        g.mapv_inplace(|_| if rng.random::<bool>() { 9.0 } else { -9.0 });
    }
    let start = Instant::now();
    for t in METHODS {
        let mut table: toml::Table = toml::from_str(t).unwrap();
        if t.contains("glimpse") {
            table.insert("max_atoms".into(), toml::Value::Integer(2000));
        }
        let rec = build_reconstructor(&table)
            .unwrap()
            .plan(&f.survey)
            .unwrap()
            .reconstruct(&f.data)
            .unwrap();
        assert!(rec.map.iter().all(|v| v.is_finite()));
        if t.contains("glimpse") {
            let d = |k: &str| rec.diagnostic(k).unwrap();
            assert_eq!(d("atom_cap_reached"), 1.0);
            assert_eq!(d("atoms"), 2000.0);
            assert_eq!(d("max_atoms"), 2000.0);
            assert!(d("rounds") <= d("max_rounds"));
            assert!(d("fit_iterations") <= d("max_fit_iterations") * d("rounds"));
        }
    }
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "{:?}",
        start.elapsed()
    );
}
