//! The equal-risk test next to masks (`mask_thresholds`): a no-op without masked pixels, a
//! raised k next to them, and the plan's cache of per-mask levels returns exactly what a
//! recomputation gives.

mod common;

use ndarray::Array3;
use wlmap_core::{NoiseSigma, Plan, Reconstruction, Reconstructor, ShearMaps};
use wlmap_glimpse::{Glimpse, GlimpseParams, MaskThresholds};

fn plan(mask_thresholds: MaskThresholds) -> Box<dyn Plan> {
    Glimpse::new(GlimpseParams {
        mask_thresholds,
        ..Default::default()
    })
    .unwrap()
    .plan(common::paper_survey())
    .unwrap()
}

/// Cluster (5e14 at z = 0.35) plus noise (seed 5) with per-pixel σ: 0.25 with a 10 % ramp in
/// x, and σ = ∞ (shear NaN) in columns `strip` of every bin.
fn data(strip: std::ops::Range<usize>) -> ShearMaps {
    let survey = common::paper_survey();
    let d = common::add(
        &common::cluster_shear(survey, 5e14, 0.35),
        &common::noise(survey, 5),
    );
    let mut sigma =
        Array3::from_shape_fn((30, 64, 64), |(_, _, x)| 0.25 * (1.0 + x as f64 / 640.0));
    let (mut g1, mut g2) = (d.gamma1.clone(), d.gamma2.clone());
    for a in [&mut g1, &mut g2] {
        a.slice_mut(ndarray::s![.., .., strip.clone()])
            .fill(f64::NAN);
    }
    sigma
        .slice_mut(ndarray::s![.., .., strip])
        .fill(f64::INFINITY);
    ShearMaps::new(g1, g2, NoiseSigma::PerPixel(sigma)).unwrap()
}

fn k_max(r: &Reconstruction) -> f64 {
    r.diagnostic("k_sigma_max_equal_risk").unwrap()
}

#[test]
fn without_masked_pixels_equal_risk_is_exactly_the_plain_test() {
    // Inhomogeneous but complete data: nothing to equalise, bit-identical reconstructions.
    let d = data(0..0);
    let a = plan(MaskThresholds::EqualRisk).reconstruct(&d).unwrap();
    let b = plan(MaskThresholds::Significance).reconstruct(&d).unwrap();
    assert_eq!(a.diagnostic("fast_path"), Some(0.0));
    assert_eq!(k_max(&a), 4.0);
    assert_eq!(a.map, b.map);
    assert_eq!(a.support_per_scale, b.support_per_scale);
}

#[test]
fn next_to_a_mask_the_test_is_raised_and_the_cache_is_exact() {
    let masked = data(6..14);
    let er = plan(MaskThresholds::EqualRisk);
    let a = er.reconstruct(&masked).unwrap();
    let plain = plan(MaskThresholds::Significance)
        .reconstruct(&masked)
        .unwrap();
    eprintln!(
        "k' max {:.3}; significant coefficients: equal risk {}, plain {}",
        k_max(&a),
        a.diagnostic("significant_coefficients").unwrap(),
        plain.diagnostic("significant_coefficients").unwrap()
    );
    // Inside the 8-column strip an atom keeps only what the KS kernel's 1/r² reach brings from
    // beyond it (r = H_masked/H_filled ≈ 0.04 at the centre: k' = 4.77); since h(t) falls like
    // e^(−t²/2), r < 0.13 already means k' > 4.5.
    assert!(
        k_max(&a) > 4.5 && k_max(&a) < wlmap_glimpse::K_MAX,
        "{}",
        k_max(&a)
    );
    assert_eq!(k_max(&plain), 4.0);
    assert!(a.map.iter().all(|&v| v >= 0.0));
    // The cluster, 19 px from the strip, is seen by both: δ > 0 in plane 3 ± 1 within 1 px of
    // (32, 32).
    for r in [&a, &plain] {
        let at_cluster = r
            .map
            .slice(ndarray::s![2..5, 31..34, 31..34])
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        assert!(at_cluster > 0.0, "{at_cluster}");
    }
    // Same data again (cache hit), then another mask (miss), then the first again: each equal
    // to a fresh plan's reconstruction.
    let again = er.reconstruct(&masked).unwrap();
    assert_eq!(again.map, a.map);
    let other = data(40..44);
    let b = er.reconstruct(&other).unwrap();
    let fresh = plan(MaskThresholds::EqualRisk).reconstruct(&other).unwrap();
    assert_eq!(b.map, fresh.map);
    assert_eq!(k_max(&b), k_max(&fresh));
    assert_eq!(er.reconstruct(&masked).unwrap().map, a.map);
}
