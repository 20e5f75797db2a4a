//! The two fit solvers agree; the general (FFT, per-pixel noise) path and the unconstrained
//! variant work.

mod common;

use ndarray::Array3;
use wlmap_core::{NoiseSigma, Reconstructor, ShearMaps};
use wlmap_glimpse::{FitSelection, Glimpse, GlimpseParams, Preconditioner, Solver};

#[test]
fn projected_gradient_reaches_the_active_set_optimum() {
    // Both minimise the same convex q on the same support (the support only depends on the
    // first test and on the fitted residual). The active set is exact; FISTA converges slowly
    // along the ill-conditioned line of sight, so compare the objective (χ²/2): after 20000
    // iterations it is within 1e-3 of the optimum — far below the noise scale Δχ² ~ 1 — and
    // never below it (up to rounding). The active set runs the plain fit (fit_selection =
    // "all"): the significance stop of the default is a property of the active-set solver only.
    let survey = common::paper_survey();
    let data = common::add(
        &common::cluster_shear(survey, 5e14, 0.35),
        &common::noise(survey, 21),
    );
    let exact = Glimpse::new(GlimpseParams {
        max_rounds: 1,
        fit_selection: FitSelection::All,
        ..Default::default()
    })
    .unwrap()
    .plan(survey)
    .unwrap()
    .reconstruct(&data)
    .unwrap();
    let params = GlimpseParams {
        max_rounds: 1,
        solver: Solver::ProjectedGradient,
        preconditioner: Preconditioner::Jacobi,
        max_fit_iterations: 20_000,
        ..Default::default()
    };
    let pg = Glimpse::new(params)
        .unwrap()
        .plan(survey)
        .unwrap()
        .reconstruct(&data)
        .unwrap();
    let (fa, fp) = (
        exact.diagnostic("objective").unwrap(),
        pg.diagnostic("objective").unwrap(),
    );
    eprintln!(
        "objective: active set {fa:.6}, projected gradient {fp:.6} after {} iterations ({} restarts)",
        pg.diagnostic("fit_iterations").unwrap(),
        pg.diagnostic("fit_restarts").unwrap()
    );
    assert!(fp >= fa - 1e-9 * fa.abs());
    assert!(fp - fa < 1e-3, "{fp} vs {fa}");
    assert!(pg.map.iter().all(|&v| v >= 0.0));
}

#[test]
fn masked_per_pixel_data_use_the_fft_path() {
    let survey = common::paper_survey();
    // Noise-free 7e14 at z = 0.35; a 10-row strip masked in every bin (NaN shear there is
    // ignored) and one bin with twice the noise.
    let clean = common::cluster_shear(survey, 7e14, 0.35);
    let mut sigma = Array3::from_elem((30, 64, 64), 0.25);
    sigma
        .slice_mut(ndarray::s![.., 0..10, ..])
        .fill(f64::INFINITY);
    sigma
        .slice_mut(ndarray::s![7, .., ..])
        .mapv_inplace(|v| v * 2.0);
    let mut g1 = clean.gamma1.clone();
    g1.slice_mut(ndarray::s![.., 0..10, ..]).fill(f64::NAN);
    let data = ShearMaps::new(g1, clean.gamma2.clone(), NoiseSigma::PerPixel(sigma)).unwrap();
    // Default thresholds: exact per-pixel variance.
    let plan = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan(survey)
        .unwrap();
    let rec = plan.reconstruct(&data).unwrap();
    assert_eq!(rec.diagnostic("fast_path"), Some(0.0));
    assert_eq!(rec.diagnostic("monte_carlo_thresholds"), Some(0.0));
    assert_eq!(rec.diagnostic("fit_converged"), Some(1.0));
    let support = rec.support.as_ref().unwrap();
    assert!(rec
        .map
        .iter()
        .zip(support.iter())
        .all(|(&v, &s)| v >= 0.0 && (v == 0.0 || s)));
    let (l, y, x, v) = common::peak(&rec);
    eprintln!("masked noise-free 7e14: peak {v:.2} at plane {l} ({x}, {y})");
    assert!((l as i64 - 3).abs() <= 1 && (x as i64 - 32).abs() <= 1 && (y as i64 - 32).abs() <= 1);
    // Monte-Carlo per-pixel thresholds (few draws: a functional check of the path).
    let mc = Glimpse::new(GlimpseParams {
        thresholds: wlmap_glimpse::Thresholds::MonteCarlo,
        n_mc: 8,
        ..Default::default()
    })
    .unwrap()
    .plan(survey)
    .unwrap()
    .reconstruct(&data)
    .unwrap();
    assert_eq!(mc.diagnostic("monte_carlo_thresholds"), Some(1.0));
    assert!(mc.map.iter().all(|&v| v >= 0.0));
    // Homogeneous per-pixel noise equal to the survey's is recognised as the fast path.
    let homog = ShearMaps::new(
        clean.gamma1.clone(),
        clean.gamma2.clone(),
        NoiseSigma::PerPixel(Array3::from_elem((30, 64, 64), 0.25)),
    )
    .unwrap();
    let a = plan.reconstruct(&homog).unwrap();
    let b = plan.reconstruct(&clean).unwrap();
    assert_eq!(a.diagnostic("fast_path"), Some(1.0));
    assert_eq!(a.map, b.map);
}

#[test]
fn without_positivity_the_fit_is_signed_but_still_confined_to_the_support() {
    let survey = common::paper_survey();
    let data = common::add(
        &common::cluster_shear(survey, 5e14, 0.35),
        &common::noise(survey, 8),
    );
    // The plain fit (fit_selection = "all"): with the significance stop only atoms beyond
    // ±4σ enter, and on this field none is negative.
    let params = GlimpseParams {
        positivity: false,
        fit_selection: FitSelection::All,
        ..Default::default()
    };
    let rec = Glimpse::new(params)
        .unwrap()
        .plan(survey)
        .unwrap()
        .reconstruct(&data)
        .unwrap();
    let support = rec.support.as_ref().unwrap();
    assert!(rec
        .map
        .iter()
        .zip(support.iter())
        .all(|(&v, &s)| v == 0.0 || s));
    assert!(rec.map.iter().any(|&v| v < 0.0));
    assert_eq!(rec.diagnostic("fit_converged"), Some(1.0));
}
