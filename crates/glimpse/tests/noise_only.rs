//! Noise-only data: exact zeros, exact positivity, support containment, determinism; the
//! statistical checks (non-zero fraction, analytic vs Monte-Carlo thresholds) are `#[ignore]`d.

mod common;

use wlmap_core::{Plan, Reconstruction, Reconstructor};
use wlmap_glimpse::{Glimpse, GlimpseParams, GlimpsePlan, Thresholds};

fn plan() -> &'static dyn Plan {
    static P: std::sync::OnceLock<Box<dyn Plan>> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        Glimpse::new(GlimpseParams::default())
            .unwrap()
            .plan(common::paper_survey())
            .unwrap()
    })
    .as_ref()
}

fn check_zeros_and_positivity(rec: &Reconstruction) {
    let support = rec.support.as_ref().unwrap();
    for (v, s) in rec.map.iter().zip(support.iter()) {
        // Exact: atoms are non-negative with non-negative amplitudes, and only stamped where
        // they are non-zero.
        assert!(*v >= 0.0, "negative voxel {v}");
        if *v != 0.0 {
            assert!(*s, "non-zero voxel outside the support");
        }
    }
    let n = rec.map.iter().filter(|&&v| v != 0.0).count();
    assert_eq!(rec.diagnostic("nonzero_voxels"), Some(n as f64));
}

#[test]
fn noise_only_maps_are_non_negative_and_zero_outside_the_support() {
    for seed in [1, 2, 3] {
        let rec = plan()
            .reconstruct(&common::noise(common::paper_survey(), seed))
            .unwrap();
        check_zeros_and_positivity(&rec);
        // The significance map never flags the coarse band.
        let sps = rec.support_per_scale.as_ref().unwrap();
        assert!(sps.index_axis(ndarray::Axis(1), 5).iter().all(|&s| !s));
        eprintln!(
            "seed {seed}: non-zero fraction {:.2e}, atoms {}, rounds {}",
            rec.diagnostic("nonzero_fraction").unwrap(),
            rec.diagnostic("atoms").unwrap(),
            rec.diagnostic("rounds").unwrap()
        );
    }
}

#[test]
fn identical_input_gives_identical_output() {
    let survey = common::paper_survey();
    let data = common::add(
        &common::cluster_shear(survey, 3e14, 0.45),
        &common::noise(survey, 9),
    );
    let a = plan().reconstruct(&data).unwrap();
    let b = plan().reconstruct(&data).unwrap();
    let other = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan(survey)
        .unwrap();
    let c = other.reconstruct(&data).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    // Also from another thread.
    let d = std::thread::scope(|s| {
        s.spawn(|| plan().reconstruct(&data).unwrap())
            .join()
            .unwrap()
    });
    assert_eq!(a, d);
}

#[test]
#[ignore = "statistical: 100 noise-only reconstructions (≈ 1 s in release)"]
fn noise_only_nonzero_fraction_over_100_realisations_is_below_one_percent() {
    let mut fr = Vec::new();
    for seed in 0..100 {
        let rec = plan()
            .reconstruct(&common::noise(common::paper_survey(), 1000 + seed))
            .unwrap();
        check_zeros_and_positivity(&rec);
        fr.push(rec.diagnostic("nonzero_fraction").unwrap());
    }
    let mean = fr.iter().sum::<f64>() / fr.len() as f64;
    let max = fr.iter().cloned().fold(0.0, f64::max);
    let empty = fr.iter().filter(|&&f| f == 0.0).count();
    eprintln!("non-zero voxel fraction: mean {mean:.3e}, max {max:.3e}, empty maps {empty}/100");
    assert!(mean < 1e-2);
}

#[test]
#[ignore = "statistical: 100 Monte-Carlo noise realisations through the plan (≈ 2 s in release)"]
fn analytic_thresholds_match_monte_carlo_over_100_realisations() {
    let params = GlimpseParams {
        thresholds: Thresholds::MonteCarlo,
        n_mc: 100,
        ..Default::default()
    };
    let plan: GlimpsePlan = Glimpse::new(params)
        .unwrap()
        .plan_glimpse(common::paper_survey())
        .unwrap();
    let (mc, se) = plan.thresholds();
    let se = se.unwrap();
    let an = plan.analytic_thresholds();
    let mut worst_rel = 0.0f64;
    let mut worst_se = 0.0f64;
    for ((l, j), &a) in an.indexed_iter() {
        let rel = (mc[[l, j]] - a).abs() / a;
        let nse = (mc[[l, j]] - a).abs() / se[[l, j]];
        worst_rel = worst_rel.max(rel);
        worst_se = worst_se.max(nse);
        assert!(
            rel < 0.05,
            "plane {l} band {j}: MC {} analytic {a} ({rel:.3})",
            mc[[l, j]]
        );
        assert!(nse < 5.0, "plane {l} band {j}: {nse:.2} standard errors");
    }
    eprintln!(
        "analytic vs MC (100 realisations): worst relative {worst_rel:.4}, worst {worst_se:.2} SE"
    );
}
