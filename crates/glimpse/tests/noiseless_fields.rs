//! Acceptance on noise-free paper fields (`docs/methods/glimpse.md` §14): position, plane and mass
//! of the reconstructed cluster, and a certified fit.

mod common;

use wlmap_core::{Plan, Reconstruction, Reconstructor};
use wlmap_glimpse::{Completion, FitSelection, Glimpse, GlimpseParams};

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

/// The default with the same-plane completion fit (`completion = "same_plane"`).
fn plan_completed() -> &'static dyn Plan {
    static P: std::sync::OnceLock<Box<dyn Plan>> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        Glimpse::new(GlimpseParams {
            completion: Completion::SamePlane,
            ..Default::default()
        })
        .unwrap()
        .plan(common::paper_survey())
        .unwrap()
    })
    .as_ref()
}

/// The fit of every admitted atom (`fit_selection = "all"`, the scheme before
/// docs/results.md §9).
fn plan_all() -> &'static dyn Plan {
    static P: std::sync::OnceLock<Box<dyn Plan>> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        Glimpse::new(GlimpseParams {
            fit_selection: FitSelection::All,
            ..Default::default()
        })
        .unwrap()
        .plan(common::paper_survey())
        .unwrap()
    })
    .as_ref()
}

fn reconstruct_with(plan: &dyn Plan, mass: f64, z: f64) -> Reconstruction {
    plan.reconstruct(&common::cluster_shear(common::paper_survey(), mass, z))
        .unwrap()
}

fn reconstruct(mass: f64, z: f64) -> Reconstruction {
    reconstruct_with(plan(), mass, z)
}

/// The support stabilised (the last test found nothing new) and every fit stopped on its
/// certificate: no atom could lower f = χ²/2 by more than `max_gain` (fit_tol = 1e-9 for the
/// plain fit; k²/2 = 8 with the significance stop at k = 4, where w/√H is the atom's
/// signal-to-noise ratio and a gain w²/(2H) ≤ k²/2 means |w|/√H ≤ k).
fn assert_certified(rec: &Reconstruction, max_gain: f64) {
    let d = |k: &str| rec.diagnostic(k).unwrap();
    assert_eq!(d("support_converged"), 1.0);
    assert_eq!(d("fit_converged"), 1.0);
    assert!(d("kkt_residual") <= max_gain, "kkt {}", d("kkt_residual"));
    assert!(d("rounds") >= 2.0);
    assert!(d("objective") < d("objective_initial"));
}

/// Planes holding any δ ≠ 0.
fn planes_in_use(rec: &Reconstruction) -> Vec<usize> {
    (0..rec.n_planes())
        .filter(|&l| {
            rec.map
                .index_axis(ndarray::Axis(0), l)
                .iter()
                .any(|&v| v != 0.0)
        })
        .collect()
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
        // No atom more than 2 planes from the truth (measured: every atom in the true plane).
        for l in planes_in_use(&rec) {
            assert!(
                (l as i64 - true_plane).abs() <= 2,
                "δ ≠ 0 in plane {l} for z = {z}"
            );
        }
        assert_certified(&rec, 8.0);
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
    // The mass ρ̄ ∫ δ dV within 5′ of (32, 32), all planes, against the true projected mass
    // within 5′ (the cylinder an aperture of 5′ holds; M_vir where r_vir < 5′). With the
    // same-plane completion: within ×1.5 for every significant case at z ≤ 0.55 (measured
    // 0.94–1.09). The significant atoms alone can hold much less (7×10¹⁴ at z = 0.35: one
    // band-1 atom, 0.57 of it), which is why the completion exists.
    let pix = common::paper_survey().grid.pixel_rad();
    for &(mass, z) in &[
        (2e14, 0.05),
        (2e14, 0.15),
        (2e14, 0.35),
        (7e14, 0.05),
        (7e14, 0.15),
        (7e14, 0.35),
        (7e14, 0.55),
    ] {
        let rec = reconstruct_with(plan_completed(), mass, z);
        let m: f64 = common::mass_within(&rec, pix, 5.0).iter().sum();
        let h = common::halo(mass, z);
        let m2d = h.mass_2d_within(h.d_l * 5.0 * pix);
        eprintln!(
            "M = {mass:e}, z = {z}: M(<5′) = {m:.4e}, ratio to M_vir {:.3}, to true M_2D(<5′) {:.3}",
            m / mass,
            m / m2d
        );
        assert!(
            m / m2d > 1.0 / 1.5 && m / m2d < 1.5,
            "mass ratio {}",
            m / m2d
        );
        let true_plane = (z / 0.1).floor() as i64;
        for l in planes_in_use(&rec) {
            assert!(
                (l as i64 - true_plane).abs() <= 2,
                "δ ≠ 0 in plane {l} for z = {z}"
            );
        }
        // The completion fit is a plain fit: certified to fit_tol.
        assert_certified(&rec, 1e-9);
    }
}

#[test]
fn the_plain_fit_of_every_admitted_atom_stays_reachable() {
    // fit_selection = "all": the scheme before docs/results.md §9 (measured: 7×10¹⁴ at
    // z = 0.35 puts δ on planes 2 and 3, mass 1.005 of M_2D(<5′)); certified to fit_tol.
    let rec = reconstruct_with(plan_all(), 7e14, 0.35);
    let (l, y, x, _) = common::peak(&rec);
    assert_eq!((l, y, x), (3, 32, 32));
    assert!(planes_in_use(&rec).len() >= 2);
    assert_certified(&rec, 1e-9);
}
