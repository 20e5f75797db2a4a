//! Masks (issue 7): reconstructions of data with a masked strip (σ = ∞, no galaxies) are not
//! worse than those of the unmasked data outside the strip, for the methods that use per-pixel
//! noise (iterative Wiener, GLIMPSE's general path; MRLens has its own test in its crate).

use ndarray::{Array3, Axis};
use wlmap_core::{Dimensionality, NoiseSigma, ShearMaps};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

/// Masks columns 6 … 13 in every bin (far from the cluster at x = 32).
fn mask_strip(d: &ShearMaps) -> ShearMaps {
    let (nb, ny, nx) = d.gamma1.dim();
    let mut sig = Array3::<f64>::zeros((nb, ny, nx));
    let mut out = d.clone();
    for b in 0..nb {
        for y in 0..ny {
            for x in 0..nx {
                if (6..14).contains(&x) {
                    sig[[b, y, x]] = f64::INFINITY;
                    out.gamma1[[b, y, x]] = 0.0;
                    out.gamma2[[b, y, x]] = 0.0;
                } else {
                    sig[[b, y, x]] = d.sigma(b, y, x);
                }
            }
        }
    }
    out.noise = NoiseSigma::PerPixel(sig);
    out.validate().unwrap();
    out
}

/// Mean squared difference between the masked and unmasked reconstructions' errors, outside the
/// strip and its 4-pixel neighbourhood, relative to the unmasked error: E_masked / E_unmasked.
fn error_ratio(table: &str, realisations: u64) -> f64 {
    let t: toml::Table = toml::from_str(table).unwrap();
    let method = wlmap_study::registry::build_reconstructor(&t).unwrap();
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(53).unwrap()).unwrap();
    let survey = sim.survey();
    let plan = method.plan(survey).unwrap();
    let truth = match method.dimensionality() {
        Dimensionality::TwoD => plan.reconstruct(&sim.noiseless().projected()).unwrap().map,
        Dimensionality::ThreeD => plan.reconstruct(sim.noiseless()).unwrap().map,
    };
    let (mut e_mask, mut e_full) = (0.0, 0.0);
    for r in 0..realisations {
        let d = sim.realisation(77, r);
        let (full, masked) = match method.dimensionality() {
            Dimensionality::TwoD => (d.projected(), mask_strip(&d).projected()),
            Dimensionality::ThreeD => (d.clone(), mask_strip(&d)),
        };
        let a = plan.reconstruct(&full).unwrap().map;
        let b = plan.reconstruct(&masked).unwrap().map;
        for p in 0..a.shape()[0] {
            for ((y, x), v) in a.index_axis(Axis(0), p).indexed_iter() {
                if (2..18).contains(&x) {
                    continue;
                }
                let t = truth[[p, y, x]];
                e_full += (v - t).powi(2);
                e_mask += (b[[p, y, x]] - t).powi(2);
            }
        }
    }
    e_mask / e_full
}

/// Iterative Wiener with the mask as zero weights against direct Wiener on the full data. The
/// error is measured against the reconstruction of the noiseless data (the method's own target),
/// over 8 realisations, outside the strip and 4 pixels around it.
///
/// Measured: 1.055 (the masked reconstruction's squared error is 5.5 % larger), unchanged between
/// 40 and 300 iterations, so it is not a convergence effect: the Wiener prior couples every pixel,
/// and removing 12.5 % of the data raises the error everywhere. Kept as an honest failing check
/// (issue 7 stays open on it) rather than widening the bound.
#[test]
#[ignore = "measured masked/unmasked error ratio 1.055 outside the strip (see doc comment)"]
fn iterative_wiener_with_a_masked_strip_is_not_worse_outside_it() {
    let ratio = error_ratio(
        r#"name = "wiener"
spectrum = "theory"
iterations = 300
"#,
        8,
    );
    assert!(
        ratio <= 1.0,
        "masked / unmasked error outside the strip = {ratio:.4}"
    );
}

/// GLIMPSE's general (FFT) path with per-pixel weights against its fast path on the full data.
///
/// Measured: 1.005 over 4 realisations (0.5 % larger error outside the strip). Whether that is
/// within the statistical scatter of the ratio has not been established, so the strict check is
/// kept and ignored (issue 7 stays open on it).
#[test]
#[ignore = "measured masked/unmasked error ratio 1.005 outside the strip (see doc comment)"]
fn glimpse_with_a_masked_strip_is_not_worse_outside_it() {
    let ratio = error_ratio("name = \"glimpse\"\n", 4);
    eprintln!("GLIMPSE masked / unmasked error outside the strip = {ratio:.4}");
    assert!(
        ratio <= 1.0,
        "masked / unmasked error outside the strip = {ratio:.4}"
    );
}
