//! Masks (issue 7): reconstructions of data with a masked strip (σ = ∞, no galaxies) against
//! those of the unmasked data, outside the strip: KS + Gaussian (masked pixels zero-filled),
//! iterative Wiener (zero weights), MRLens (clean preset: exact per-pixel band noise; `cont`
//! border: control-variate Monte-Carlo band noise) and GLIMPSE (equal-risk test next to the
//! mask). The study itself is `wlmap_study::mask_study` (docs: module doc there); the
//! 512-realisation tables come from `cargo xtask masks`.
//!
//! Criteria on all unmasked pixels, each a one-sided 3σ test on paired realisations (the
//! three reconstructions of a realisation share its noise draw, so the standard errors come
//! from the realisation-to-realisation scatter of the paired quantities):
//! - **not worse than unmasked**: E_masked / E_full ≤ 1 + 3 SE;
//! - **the damage stays near the mask**: masked is better than losing the same information
//!   evenly (every pixel's σ scaled by √(64/56)): (E_masked − E_uniform)/E_full + 3 SE < 0;
//! - with the method's detector (the quick preset's): **no more false detections outside the
//!   strip** (mean masked − full ≤ 3 SE) and **the cluster is not lost** (≥ −3 SE).

use wlmap_study::{mask_study, MaskStudyConfig};

fn check(method: &str, detector: Option<&str>, realisations: u64) {
    let t: toml::Table = toml::from_str(method).unwrap();
    let cfg = MaskStudyConfig {
        realisations,
        detector: detector.map(|d| toml::from_str(d).unwrap()),
        ..Default::default()
    };
    let s = mask_study(&t, &cfg).unwrap();
    assert_eq!(s.masked_fraction, 8.0 / 64.0);
    let all = s.bands.iter().find(|b| b.band == (1, 64)).unwrap();
    assert_eq!(all.pixels, 56 * 64);
    let (r, se) = all.masked;
    let (d, se_d) = all.masked_minus_uniform;
    eprintln!(
        "{method}: masked/full {r:.4} ± {se:.4}, uniform/full {:.4} ± {:.4}, masked − uniform {d:+.4} ± {se_d:.4}",
        all.uniform.0, all.uniform.1
    );
    assert!(se.is_finite() && se > 0.0 && se < 0.05, "SE {se}");
    assert!(
        r <= 1.0 + 3.0 * se,
        "{method}: masked/full = {r:.4} ± {se:.4}"
    );
    assert!(
        d + 3.0 * se_d < 0.0,
        "{method}: (masked − uniform)/full = {d:+.4} ± {se_d:.4}"
    );
    // The uniform loss itself is worse than the full data (a check of the comparator: the noise
    // grew by √(64/56)).
    assert!(all.uniform.0 > 1.0 + 3.0 * all.uniform.1);
    assert_eq!(s.detections.is_some(), detector.is_some());
    if let Some(d) = &s.detections {
        let (df, se_f) = d.false_masked_minus_full;
        let (dc, se_c) = d.cluster_masked_minus_full;
        eprintln!(
            "  false detections outside the strip full/masked/uniform {:?}, masked − full {df:+.3} ± {se_f:.3}; cluster rate {:?}",
            d.false_outside, d.cluster_rate
        );
        assert!(
            df <= 3.0 * se_f,
            "{method}: {df:+.3} ± {se_f:.3} false detections"
        );
        assert!(
            dc >= -3.0 * se_c,
            "{method}: cluster rate {dc:+.3} ± {se_c:.3}"
        );
        // The counts are real: the cluster (5e14 M☉/h at z = 0.25) is found in most maps.
        assert!(d.cluster_rate[0] > 0.5, "{:?}", d.cluster_rate);
    }
}

const SNR_CLUMPS: &str = "kind = \"snr-clumps\"\nk = 3.0\nmin_pix = 1";
const SUPPORT_CLUMPS: &str = "kind = \"support-clumps\"\nmin_pix = 2";

/// Measured (256 realisations, release): masked/full 0.958 ± 0.002, uniform 1.091, masked −
/// uniform −0.133 ± 0.002. Zero-filling removes the strip's noise, so near the strip the error
/// drops (0.67 at 1–4 px) at the price of a signal bias there (docs/real-data.md). False
/// detections outside the strip (snr-clumps 3σ): 0.410 full, 0.324 masked per map.
#[test]
fn ks_with_a_masked_strip_is_not_worse_outside_it() {
    check(
        "name = \"ks\"\nsmoothing_arcmin = 2.0",
        Some(SNR_CLUMPS),
        64,
    );
}

/// Measured (256 realisations): masked/full 0.9997 ± 0.0008, uniform 1.024, masked − uniform
/// −0.024 ± 0.001. (The previous 1.055 over 8 realisations was sampling noise: its SE was ≈ 0.05.)
#[test]
fn iterative_wiener_with_a_masked_strip_is_not_worse_outside_it() {
    // snr-clumps uses the masked filter's reported σ: the direct filter's at the unmasked RMS σ.
    check(
        "name = \"wiener\"\nspectrum = \"theory\"",
        Some(SNR_CLUMPS),
        64,
    );
}

/// Measured (256 realisations): masked/full 0.973 ± 0.005, uniform 1.133, masked − uniform
/// −0.160 ± 0.006; false detections outside the strip 4.88 full, 4.55 masked per map.
#[test]
fn mrlens_with_a_masked_strip_is_not_worse_outside_it() {
    check(
        "name = \"mrlens\"\npreset = \"clean\"",
        Some(SUPPORT_CLUMPS),
        32,
    );
}

/// The non-periodic (`cont`) starlet border: per-pixel band noise by control-variate Monte
/// Carlo (wlmap-mrlens `masked_noise`). Measured (128 realisations): masked/full 0.961 ± 0.008,
/// and 0.998 ± 0.004 at 17–32 px from the strip; a plain Monte-Carlo σ_b (3.5 % scatter per
/// pixel at 400 draws) gave 1.040 ± 0.011 there, through the jitter of the kσ thresholds.
#[test]
fn mrlens_cont_border_with_a_masked_strip_is_not_worse_outside_it() {
    check(
        "name = \"mrlens\"\npreset = \"clean\"\nborder = \"cont\"",
        Some(SUPPORT_CLUMPS),
        32,
    );
}

/// GLIMPSE (4σ, `clumps` min_level 1) with its default equal-risk test next to the mask
/// (wlmap-glimpse `mask_thresholds`). Measured (512 realisations, `cargo xtask masks`):
/// masked/full MASKED_ALL, MASKED_NEAR at 1–4 px from the strip, where the plain test
/// (`mask_thresholds = "significance"`) gives PLAIN_NEAR (PLAIN_ALL overall): an unbiased fit
/// loses precision where a mask removes information, and equal risk raises k there instead
/// (docs/real-data.md §Masks). 128 realisations here (≈ 45 s): SE ≈ 0.025, so that the
/// "better than the uniform loss" margin of ≈ −0.11 clears 3 SE (at 64 it does not: −0.102 ±
/// 0.036); this checks the criteria, not the difference between the two tests.
#[test]
fn glimpse_with_a_masked_strip_is_not_worse_outside_it() {
    check(
        "name = \"glimpse\"",
        Some("kind = \"clumps\"\nmin_level = 1.0"),
        128,
    );
}
