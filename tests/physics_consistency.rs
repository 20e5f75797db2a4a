//! Cross-crate physics: the simulator's shear and the Kaiser–Squires inversion agree on the
//! sign and normalisation of κ (`simulation.md` §6.2, `reconstruction-2d.md` §2).

use ndarray::Axis;
use wlmap_fourier::{KaiserSquires, NyquistPolicy};
use wlmap_halo::Concentration;
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig, Sources};

/// KS of the noiseless single-plane shear of a 5×10¹⁴ h⁻¹M☉ halo at z = 0.35 recovers its κ.
///
/// The periodic inversion cannot know the shear outside the 64′ field, and κ is recovered only
/// up to a constant (mass-sheet degeneracy): we compare κ_KS − mean with κ_true − mean. Outside
/// r_vir the truncated halo's shear is that of a point mass, γ_t = 4κ_s m(c)/x²; its missing
/// contribution from beyond the field edge (~32′ away) is of order γ_t(32′) ≈ 5×10⁻⁴ per pixel,
/// summed coherently over the boundary it shifts κ by at most a few ×10⁻³. We therefore require
/// |Δκ| < 0.005 (1.7 % of the central κ ≈ 0.29) at every pixel within 8′ of the centre except
/// the central 3 × 3 (see below), the B mode below 0.01, and the peak at the cluster pixel.
#[test]
fn kaiser_squires_of_the_simulated_shear_recovers_the_true_kappa() {
    let config = SimConfig {
        sources: Sources::SinglePlane {
            z_s: 1.0,
            n_gal_per_arcmin2: 30.0,
        },
        concentration: Concentration::Fixed(4.0),
        ..SimConfig::paper()
    };
    let sim = FieldSimulator::new(
        &config,
        &FieldSpec::new(0, 5e14, 0.35, (32.0, 32.0)).unwrap(),
    )
    .unwrap();
    let d = sim.noiseless();
    let ks = KaiserSquires::new(64, 64, NyquistPolicy::Complex).unwrap();
    let (ke, kb) = ks
        .shear_to_kappa(
            d.gamma1.index_axis(Axis(0), 0),
            d.gamma2.index_axis(Axis(0), 0),
        )
        .unwrap();
    let truth = sim.truth_kappa(0);
    let mean_t = truth.mean().unwrap();
    let mut worst: f64 = 0.0;
    let mut worst_b: f64 = 0.0;
    for ((y, x), k) in ke.indexed_iter() {
        let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2);
        if r2 <= 64.0 {
            let t = truth[[y, x]] - mean_t;
            let e = (k - t).abs();
            if r2 <= 2.0 {
                // The central 3 × 3 pixels: point-sampled shear of a cusp aliases (the profile
                // changes by a factor 2.5 within one pixel; the spec quotes 19 % between centre
                // and sub-pixel-averaged γ one pixel out), so only 20 % agreement is expected.
                assert!(e < 0.2 * t, "({x}, {y}): κ_KS = {k}, κ_true = {t}");
            } else {
                worst = worst.max(e);
            }
            worst_b = worst_b.max(kb[[y, x]].abs());
        }
    }
    assert!(worst < 0.005, "max |κ_KS − κ_true| within 8′ = {worst}");
    assert!(worst_b < 0.01, "max |κ_B| within 8′ = {worst_b}");
    let (mut best, mut at) = (f64::MIN, (0, 0));
    for ((y, x), v) in ke.indexed_iter() {
        if *v > best {
            best = *v;
            at = (x, y);
        }
    }
    assert_eq!(at, (32, 32));
}
