//! Acceptance on noise-free paper fields (`docs/methods/glimpse.md` §14): position, plane and mass
//! of the reconstructed cluster, and a certified fit.

mod common;

use wlmap_core::{Plan, Reconstruction, Reconstructor};
use wlmap_glimpse::{Glimpse, GlimpseParams};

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

fn reconstruct(mass: f64, z: f64) -> Reconstruction {
    plan()
        .reconstruct(&common::cluster_shear(common::paper_survey(), mass, z))
        .unwrap()
}

fn assert_certified(rec: &Reconstruction) {
    let d = |k: &str| rec.diagnostic(k).unwrap();
    // The support stabilised (the last test found nothing new) and every fit reached the KKT
    // tolerance: no atom could lower f = χ²/2 by more than fit_tol = 1e-9.
    assert_eq!(d("support_converged"), 1.0);
    assert_eq!(d("fit_converged"), 1.0);
    assert!(d("kkt_residual") <= 1e-9, "kkt {}", d("kkt_residual"));
    assert!(d("rounds") >= 2.0);
    assert!(d("objective") < d("objective_initial"));
}

#[test]
fn noiseless_clusters_peak_at_the_centre_in_the_right_plane() {
    // 7×10¹⁴ at every study redshift up to 0.75, and 2×10¹⁴ where it is significant at k = 4.
    for &(mass, z) in &[
        (7e14, 0.15),
        (7e14, 0.35),
        (7e14, 0.55),
        (7e14, 0.75),
        (2e14, 0.15),
        (2e14, 0.35),
    ] {
        let rec = reconstruct(mass, z);
        let (l, y, x, v) = common::peak(&rec);
        let true_plane = (z / 0.1).floor() as i64;
        eprintln!("M = {mass:e}, z = {z}: peak δ = {v:.3} at plane {l}, (x, y) = ({x}, {y})");
        assert!(v > 0.0);
        assert!((l as i64 - true_plane).abs() <= 1, "plane {l} for z = {z}");
        assert!(
            (x as i64 - 32).abs() <= 1 && (y as i64 - 32).abs() <= 1,
            "({x}, {y})"
        );
        assert_certified(&rec);
    }
}

#[test]
fn insignificant_clusters_leave_an_exactly_empty_map() {
    // The noise-free 2×10¹⁴ cluster at z = 0.75 has a best single-coefficient S/N of 2.3 in
    // the first gradient step (docs/methods/glimpse.md §14 item 8): nothing passes k = 4, so δ ≡ 0.
    let rec = reconstruct(2e14, 0.75);
    assert!(rec.map.iter().all(|&v| v == 0.0));
    assert_eq!(rec.diagnostic("atoms"), Some(0.0));
}

#[test]
fn noiseless_cluster_masses_are_recovered_within_a_factor_1_5() {
    let pix = common::paper_survey().grid.pixel_rad();
    for &mass in &[2e14, 7e14] {
        let rec = reconstruct(mass, 0.35);
        let m: f64 = common::mass_within(&rec, pix, 5.0).iter().sum();
        let h = common::halo(mass, 0.35);
        let m2d = h.mass_2d_within(h.d_l * 5.0 * pix);
        eprintln!(
            "M = {mass:e}: M(<5′) = {m:.4e}, ratio to M_vir {:.3}, to true M_2D(<5′) {:.3}",
            m / mass,
            m / m2d
        );
        assert!(
            m / mass > 1.0 / 1.5 && m / mass < 1.5,
            "mass ratio {}",
            m / mass
        );
        assert_certified(&rec);
    }
}
