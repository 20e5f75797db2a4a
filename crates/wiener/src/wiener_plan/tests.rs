//! Tests of the Wiener plan: the spec's identities (`docs/methods/reconstruction-2d.md` § Tests
//! item 9), noise level, spectra sources and bad input.

use super::*;
use crate::{SpectrumSource, SpectrumUnits, Wiener, WienerParams};
use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use std::io::Write;
use wlmap_core::{Cosmology, Grid, RedshiftBin, Survey};

fn survey(ny: usize, nx: usize) -> Survey {
    Survey::new(
        Grid::new(nx, ny, 1.0).unwrap(),
        vec![RedshiftBin::single_plane(1.0, 30.0)],
        0.25,
        Cosmology::paper(),
    )
    .unwrap()
}

fn flat(a: f64) -> WienerParams {
    WienerParams {
        spectrum: SpectrumSource::Flat,
        flat_amplitude: Some(a),
        ..WienerParams::default()
    }
}

fn plan(params: WienerParams, ny: usize, nx: usize) -> WienerPlan {
    Wiener::new(params)
        .unwrap()
        .plan_typed(&survey(ny, nx))
        .unwrap()
}

fn normal(rng: &mut Pcg64) -> f64 {
    <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
}

fn random_maps(rng: &mut Pcg64, ny: usize, nx: usize, amp: f64, sigma: f64) -> ShearMaps {
    let g1 = Array3::from_shape_fn((1, ny, nx), |_| amp * normal(rng));
    let g2 = Array3::from_shape_fn((1, ny, nx), |_| amp * normal(rng));
    ShearMaps::new(g1, g2, NoiseSigma::PerBin(vec![sigma])).unwrap()
}

/// The complex KS map (E, B) of 1-bin data.
fn ks_maps(data: &ShearMaps) -> (Array2<f64>, Array2<f64>) {
    let (ny, nx) = data.shape2();
    KaiserSquires::new(ny, nx, wlmap_fourier::NyquistPolicy::Complex)
        .unwrap()
        .shear_to_kappa(
            data.gamma1.index_axis(Axis(0), 0),
            data.gamma2.index_axis(Axis(0), 0),
        )
        .unwrap()
}

fn max_abs_diff(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>) -> f64 {
    a.zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn flat_spectrum_scales_the_ks_map_by_a_over_a_plus_sigma2() {
    // Spec test 9: W = A/(A + σ²) on every k ≠ 0 and W(0) = 0 on a zero-mean KS map, so the
    // output is that factor times the KS map (E and B). Same FFT pair on both sides plus one
    // multiplication: rounding ~1e-16 × log N on O(1) values; tolerance 1e-14. Data σ equal to
    // the survey's (cached filter) and different from it (filter rebuilt), even and odd sizes.
    let mut rng = Pcg64::seed_from_u64(1);
    for &(ny, nx) in &[(64, 64), (33, 31), (20, 17)] {
        let s_survey = 0.25 / 30f64.sqrt();
        for &sigma in &[s_survey, 0.3] {
            let a = 0.004;
            let p = plan(flat(a), ny, nx);
            let data = random_maps(&mut rng, ny, nx, 1.0, sigma);
            let rec = p.reconstruct(&data).unwrap();
            let (ke, kb) = ks_maps(&data);
            let f = a / (a + sigma * sigma);
            let e = max_abs_diff(rec.map.iter().copied(), ke.iter().map(|v| f * v));
            let b = max_abs_diff(
                rec.kappa_b.as_ref().unwrap().iter().copied(),
                kb.iter().map(|v| f * v),
            );
            assert!(
                e < 1e-14 && b < 1e-14,
                "{ny}×{nx}, σ = {sigma}: {e:e} {b:e}"
            );
            // Its noise factor: (1/N) Σ_{k≠0} f² = f²(1 − 1/N).
            let n = (ny * nx) as f64;
            let want = sigma * f * (1.0 - 1.0 / n).sqrt();
            assert!((rec.noise_sigma.as_ref().unwrap()[0] / want - 1.0).abs() < 1e-13);
        }
    }
}

#[test]
fn iterative_with_unit_weights_equals_direct_after_one_iteration() {
    // Spec test 9: x₁ = W D* FFT(γ) — the same operations as the direct filter; 1e-14 on O(1)
    // values. Flat (one filter) and estimated (separate E/B filters) spectra, even and odd.
    let mut rng = Pcg64::seed_from_u64(2);
    for params in [flat(0.01), WienerParams::default()] {
        for &(ny, nx) in &[(32, 32), (27, 30)] {
            let data = random_maps(&mut rng, ny, nx, 0.1, 0.05);
            let direct = plan(
                WienerParams {
                    mode: WienerMode::Direct,
                    ..params.clone()
                },
                ny,
                nx,
            );
            let iter = plan(
                WienerParams {
                    mode: WienerMode::Iterative,
                    iterations: 1,
                    ..params.clone()
                },
                ny,
                nx,
            );
            let a = direct.reconstruct(&data).unwrap();
            let b = iter.reconstruct(&data).unwrap();
            assert_eq!(b.diagnostic("iterations"), Some(1.0));
            let d = max_abs_diff(a.map.iter().copied(), b.map.iter().copied()).max(max_abs_diff(
                a.kappa_b.unwrap().iter().copied(),
                b.kappa_b.unwrap().iter().copied(),
            ));
            assert!(d < 1e-14, "{ny}×{nx} {:?}: {d:e}", params.spectrum);
            assert_eq!(a.noise_sigma.is_some(), b.noise_sigma.is_some());
            let (sa, sb) = (a.noise_sigma.unwrap()[0], b.noise_sigma.unwrap()[0]);
            assert!((sa / sb - 1.0).abs() < 1e-14);
        }
    }
}

#[test]
fn unit_weight_iterations_stay_at_the_direct_solution_and_stop_early() {
    // With w ≡ 1, t = x₁ + H†(γ − Hx₁) = x₁ (HH† = I on k ≠ 0 and x̂₁(0) = 0), so the change
    // after iteration 2 is rounding (≪ 1e-6) and early_stop ends there.
    let mut rng = Pcg64::seed_from_u64(3);
    let data = random_maps(&mut rng, 32, 32, 0.1, 0.05);
    let p = plan(
        WienerParams {
            mode: WienerMode::Iterative,
            early_stop: true,
            ..flat(0.01)
        },
        32,
        32,
    );
    let r = p.reconstruct(&data).unwrap();
    assert_eq!(r.diagnostic("iterations"), Some(2.0));
    assert!(r.diagnostic("relative_change").unwrap() < 1e-13);
}

/// τ × the objective of `docs/methods/reconstruction-2d.md` §4.5 at x̂: ½ Σ_x w |γ − Hx|² + ½ (1/N)
/// Σ_k [(1 − W_E)/W_E |x̂_E|² + (1 − W_B)/W_B |x̂_B|²] (P_s/τ = W/(1 − W)); modes with W = 0 must
/// be 0 and contribute 0.
fn objective(
    ks: &KaiserSquires,
    filter: &WienerFilter,
    weights: &[f64],
    gamma: &[Complex64],
    xhat: &[Complex64],
    mirror: &[usize],
) -> f64 {
    let n = xhat.len();
    let mut hx = xhat.to_vec();
    ks.apply_kernel_fourier(&mut hx, false).unwrap();
    ks.fft()
        .inverse_slice(&mut hx, &mut ks.fft().workspace())
        .unwrap();
    let data: f64 = 0.5
        * hx.iter()
            .zip(gamma)
            .zip(weights)
            .map(|((h, g), w)| w * (g - h).norm_sqr())
            .sum::<f64>();
    let mut prior = 0.0;
    for i in 0..n {
        let (a, b) = (xhat[i], xhat[mirror[i]].conj());
        let e2 = 0.25 * (a + b).norm_sqr();
        let b2 = 0.25 * (a - b).norm_sqr();
        for (w, v) in [(filter.e()[i], e2), (filter.b()[i], b2)] {
            if w > 0.0 {
                prior += (1.0 - w) / w * v;
            } else {
                assert!(v < 1e-28, "a mode with W = 0 is non-zero: {v}");
            }
        }
    }
    data + 0.5 * prior / n as f64
}

#[test]
fn masked_iterations_decrease_the_objective_monotonically() {
    // Spec test 9: proximal gradient with step 1/L never increases the objective. Checked after
    // every one of 30 iterations, with a masked block and σ varying by a factor 2 across the
    // map, for a flat (E = B) and an estimated (E ≠ B) spectrum, on even and odd grids.
    // Tolerance: rounding of the O(N) sums, 1e-12 × J₀.
    let mut rng = Pcg64::seed_from_u64(4);
    for params in [flat(0.003), WienerParams::default()] {
        for &(ny, nx) in &[(32, 32), (25, 29)] {
            let sig = Array3::from_shape_fn((1, ny, nx), |(_, y, x)| {
                if (4..12).contains(&y) && (5..15).contains(&x) {
                    f64::INFINITY
                } else {
                    0.05 * (1.0 + rng.random::<f64>())
                }
            });
            // A smooth E signal plus noise of the per-pixel σ (masked shear is NaN).
            let ks = KaiserSquires::new(ny, nx, wlmap_fourier::NyquistPolicy::Complex).unwrap();
            let blob = Array2::from_shape_fn((ny, nx), |(y, x)| {
                let r2 =
                    (x as f64 - nx as f64 / 2.0).powi(2) + (y as f64 - ny as f64 / 2.0).powi(2);
                0.3 * (-r2 / 18.0).exp()
            });
            let (s1, s2) = ks
                .kappa_to_shear(blob.view(), Array2::zeros((ny, nx)).view())
                .unwrap();
            let mut g1 = Array3::zeros((1, ny, nx));
            let mut g2 = Array3::zeros((1, ny, nx));
            for ((_, y, x), s) in sig.indexed_iter() {
                let masked = !s.is_finite();
                g1[[0, y, x]] = if masked {
                    f64::NAN
                } else {
                    s1[[y, x]] + s * normal(&mut rng)
                };
                g2[[0, y, x]] = if masked {
                    f64::NAN
                } else {
                    s2[[y, x]] + s * normal(&mut rng)
                };
            }
            let data = ShearMaps::new(g1, g2, NoiseSigma::PerPixel(sig.clone())).unwrap();
            let p = plan(
                WienerParams {
                    iterations: 30,
                    ..params.clone()
                },
                ny,
                nx,
            );
            let input = p.prepare(&data).unwrap();
            let mut iterates: Vec<Vec<Complex64>> = Vec::new();
            let (rec, fw) = p
                .reconstruct_observed(&data, |_, x| iterates.push(x.to_vec()))
                .unwrap();
            let (filter, weights) = fw.expect("per-pixel noise runs the iterative solver");
            assert_eq!(iterates.len(), 30);
            // Non-uniform weights: the reported σ is the direct filter's at the unmasked pixels'
            // RMS σ, flagged approximate. For the flat (data-independent) prior that is exactly
            // the σ the direct filter reports for homogeneous data of that σ.
            assert_eq!(rec.diagnostic("noise_sigma_approximate"), Some(1.0));
            let s = rec.noise_sigma.as_ref().unwrap()[0];
            assert!(s.is_finite() && s > 0.0);
            if params.spectrum == flat(0.003).spectrum {
                let finite: Vec<f64> = sig.iter().copied().filter(|v| v.is_finite()).collect();
                let rms = (finite.iter().map(|v| v * v).sum::<f64>() / finite.len() as f64).sqrt();
                let zero = |g: &Array3<f64>| g.mapv(|v| if v.is_finite() { v } else { 0.0 });
                let homogeneous = ShearMaps::new(
                    zero(&data.gamma1),
                    zero(&data.gamma2),
                    NoiseSigma::PerBin(vec![rms]),
                )
                .unwrap();
                let direct = p.reconstruct(&homogeneous).unwrap();
                assert!((s / direct.noise_sigma.unwrap()[0] - 1.0).abs() < 1e-12);
            }
            assert!(weights.contains(&0.0) && weights.iter().any(|&w| w < 0.9));
            let zero = vec![Complex64::new(0.0, 0.0); ny * nx];
            let mut last = objective(&p.ks, &filter, &weights, &input.gamma, &zero, &p.mirror);
            let j0 = last;
            for (n, x) in iterates.iter().enumerate() {
                let j = objective(&p.ks, &filter, &weights, &input.gamma, x, &p.mirror);
                assert!(
                    j <= last + 1e-12 * j0,
                    "{:?} {ny}×{nx}: J{} = {j} > {last}",
                    params.spectrum,
                    n + 1
                );
                last = j;
            }
            assert!(
                last < 0.9 * j0,
                "the iterations make progress: {last} vs {j0}"
            );
            // The last iterate is what the map holds.
            let mut x = iterates.last().unwrap().clone();
            p.ks.fft()
                .inverse_slice(&mut x, &mut p.ks.fft().workspace())
                .unwrap();
            assert!(max_abs_diff(rec.map.iter().copied(), x.iter().map(|c| c.re)) < 1e-15);
        }
    }
}

#[test]
fn analytic_noise_sigma_matches_monte_carlo_on_pure_noise() {
    // 200 realisations of 64² white noise through the flat-spectrum direct filter; per
    // realisation, mean(map²) estimates σ_W² (stationary, zero-mean); the realisations are the
    // independent unit, so the standard error is their sample std/√200. Tolerance 4 standard
    // errors (fixed seed).
    let sigma = 0.25 / 30f64.sqrt();
    let p = plan(flat(sigma * sigma), 64, 64);
    let want = p.map_noise_sigma().unwrap()[0].powi(2);
    let mut rng = Pcg64::seed_from_u64(5);
    let v: Vec<f64> = (0..200)
        .map(|_| {
            let r = p
                .reconstruct(&random_maps(&mut rng, 64, 64, sigma, sigma))
                .unwrap();
            r.map.iter().map(|m| m * m).sum::<f64>() / 4096.0
        })
        .collect();
    let mean = v.iter().sum::<f64>() / 200.0;
    let se = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 199.0 / 200.0).sqrt();
    assert!(
        se / want < 0.03,
        "standard error {se} too large for a useful test"
    );
    assert!(
        (mean - want).abs() < 4.0 * se,
        "MC {mean} ± {se} vs analytic {want}"
    );
    // Flat A = σ²: W = ½ on k ≠ 0, σ_W² = σ²/4 (1 − 1/N).
    assert!((want / (sigma * sigma / 4.0 * (1.0 - 1.0 / 4096.0)) - 1.0).abs() < 1e-13);
}

#[test]
fn tabulated_constant_spectra_equal_the_flat_filter() {
    // A constant table in pixel units, or C_ℓ = A θ² in ℓ units, is P_s = A everywhere
    // (interpolation is exact on constants; the unit conversion costs ≤ 2 ulp): same maps to
    // 1e-15 on O(1) values.
    let a = 0.002;
    let theta = Grid::paper().pixel_rad();
    let mut pix = tempfile::NamedTempFile::new().unwrap();
    writeln!(pix, "0 {a}\n0.5 {a}\n1.0 {a}").unwrap();
    let mut ell = tempfile::NamedTempFile::new().unwrap();
    writeln!(ell, "# ell C_ell\n1 {c}\n1e5 {c}", c = a * theta * theta).unwrap();
    let mut rng = Pcg64::seed_from_u64(6);
    let data = random_maps(&mut rng, 64, 64, 1.0, 0.05);
    let reference = plan(flat(a), 64, 64).reconstruct(&data).unwrap();
    for (file, units) in [
        (pix.path(), SpectrumUnits::Pixel),
        (ell.path(), SpectrumUnits::Ell),
    ] {
        for interpolation in [crate::Interpolation::Linear, crate::Interpolation::Nearest] {
            let params = WienerParams {
                spectrum: SpectrumSource::Tabulated,
                spectrum_file: Some(file.display().to_string()),
                spectrum_units: units,
                interpolation,
                ..WienerParams::default()
            };
            let r = plan(params, 64, 64).reconstruct(&data).unwrap();
            assert!(max_abs_diff(r.map.iter().copied(), reference.map.iter().copied()) < 1e-15);
        }
    }
}

#[test]
fn theory_spectrum_gives_a_data_independent_filter_between_zero_and_one() {
    let p = plan(
        WienerParams {
            spectrum: SpectrumSource::Theory,
            ..WienerParams::default()
        },
        64,
        64,
    );
    let ps = p.signal_spectrum().unwrap();
    assert!(ps[1..].iter().all(|&v| v > 0.0 && v.is_finite()));
    let sigma = p.map_noise_sigma().unwrap()[0];
    let s_pix = 0.25 / 30f64.sqrt();
    assert!(sigma > 0.0 && sigma < s_pix, "{sigma} vs {s_pix}");
    // Linear theory on 1′ pixels: signal below the noise power (σ² = 2.1e-3) at every k ≠ 0
    // except perhaps the largest scales.
    let below = ps[1..].iter().filter(|&&v| v < s_pix * s_pix).count();
    assert!(below > ps.len() / 2, "{below}");
}

#[test]
fn auto_mode_runs_the_iterative_solver_for_per_pixel_noise() {
    // Uniform per-pixel σ: weights are all 1, the solver reproduces the direct filter (first
    // iteration, then fixed point; 1e-14) and σ is reported.
    let mut rng = Pcg64::seed_from_u64(7);
    let d = random_maps(&mut rng, 32, 32, 0.1, 0.05);
    let pp = ShearMaps::new(
        d.gamma1.clone(),
        d.gamma2.clone(),
        NoiseSigma::PerPixel(Array3::from_elem((1, 32, 32), 0.05)),
    )
    .unwrap();
    let p = plan(flat(0.01), 32, 32);
    let a = p.reconstruct(&d).unwrap();
    let b = p.reconstruct(&pp).unwrap();
    assert_eq!(a.diagnostic("iterative"), Some(0.0));
    assert_eq!(b.diagnostic("iterative"), Some(1.0));
    assert!(max_abs_diff(a.map.iter().copied(), b.map.iter().copied()) < 1e-14);
    assert!((a.noise_sigma.unwrap()[0] / b.noise_sigma.unwrap()[0] - 1.0).abs() < 1e-14);
}

#[test]
fn estimated_spectrum_of_pure_noise_is_mostly_zero() {
    // On pure noise P̂ − P_n fluctuates around 0 with relative scatter 1/sqrt(n_k) per annulus,
    // so about half the annuli are clipped to 0 and the filtered map is far below the noise:
    // its rms is < σ/2 (with W ≤ ½ wherever P̂ < 2 P_n, and W = 0 on about half the modes).
    let mut rng = Pcg64::seed_from_u64(8);
    let sigma = 0.05;
    let p = plan(WienerParams::default(), 64, 64);
    let r = p
        .reconstruct(&random_maps(&mut rng, 64, 64, sigma, sigma))
        .unwrap();
    let rms = (r.map.iter().map(|v| v * v).sum::<f64>() / 4096.0).sqrt();
    assert!(rms < 0.5 * sigma, "{rms}");
    assert!(r.noise_sigma.unwrap()[0] < 0.5 * sigma);
}

#[test]
fn bad_input_is_reported_with_its_cause() {
    let p = plan(flat(0.01), 32, 32);
    let wrong = ShearMaps::new(
        Array3::zeros((1, 32, 30)),
        Array3::zeros((1, 32, 30)),
        NoiseSigma::PerBin(vec![0.1]),
    )
    .unwrap();
    assert!(matches!(p.reconstruct(&wrong), Err(Error::Shape(_))));
    let direct = plan(
        WienerParams {
            mode: WienerMode::Direct,
            ..flat(0.01)
        },
        32,
        32,
    );
    let pp = ShearMaps::new(
        Array3::zeros((1, 32, 32)),
        Array3::zeros((1, 32, 32)),
        NoiseSigma::PerPixel(Array3::from_elem((1, 32, 32), 0.1)),
    )
    .unwrap();
    let e = direct.reconstruct(&pp).unwrap_err();
    assert!(e.to_string().contains("mode"), "{e}");
    let masked = ShearMaps::new(
        Array3::zeros((1, 32, 32)),
        Array3::zeros((1, 32, 32)),
        NoiseSigma::PerPixel(Array3::from_elem((1, 32, 32), f64::INFINITY)),
    )
    .unwrap();
    assert!(matches!(p.reconstruct(&masked), Err(Error::InvalidData(_))));
    let e = Wiener::new(WienerParams {
        spectrum: SpectrumSource::Tabulated,
        spectrum_file: Some("/nonexistent/cl.txt".into()),
        ..WienerParams::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("`spectrum_file`"), "{e}");
}

/// (y, x) of the largest value of plane 0.
fn argmax(map: &Array3<f64>) -> (usize, usize) {
    let mut best = ((0, 0), f64::NEG_INFINITY);
    for ((_, y, x), &v) in map.indexed_iter() {
        if v > best.1 {
            best = ((y, x), v);
        }
    }
    best.0
}

#[test]
fn noiseless_paper_field_peaks_at_the_cluster() {
    // Paper field 51 (5×10¹⁴ h⁻¹M☉ at z = 0.35), noiseless tomographic shear from wlmap-sim,
    // projected by the plan. Every spectrum source must put the peak within 1 pixel of (32, 32).
    let sim = wlmap_sim::FieldSimulator::new(
        &wlmap_sim::SimConfig::paper(),
        &wlmap_sim::FieldSpec::paper(51).unwrap(),
    )
    .unwrap();
    let data = sim.noiseless();
    let s2d = data.projected().homogeneous_sigma().unwrap()[0];
    // The estimated spectrum subtracts the *declared* noise power. This cluster's KS power is
    // below σ² = 2.08e-3 in every annulus (1.5e-3 at |k| = 1/64), so with the simulator's
    // declared σ every P_s is clipped to 0 and the map is identically 0 — correct, and checked.
    // Noiseless data are then described truthfully, with a negligible σ (1e-6).
    let estimated = plan(WienerParams::default(), 64, 64);
    let zero = estimated.reconstruct(data).unwrap();
    assert!(zero.map.iter().all(|&v| v == 0.0));
    let p2 = data.projected();
    let truthful = ShearMaps::new(
        p2.gamma1.clone(),
        p2.gamma2.clone(),
        NoiseSigma::PerBin(vec![1e-6]),
    )
    .unwrap();
    for (params, d) in [
        (WienerParams::default(), &truthful),
        (
            WienerParams {
                mode: WienerMode::Iterative,
                ..WienerParams::default()
            },
            &truthful,
        ),
        (flat(s2d * s2d), data),
        (
            WienerParams {
                spectrum: SpectrumSource::Theory,
                ..WienerParams::default()
            },
            data,
        ),
    ] {
        let p = Wiener::new(params.clone())
            .unwrap()
            .plan_typed(sim.survey())
            .unwrap();
        let r = p.reconstruct(d).unwrap();
        let (y, x) = argmax(&r.map);
        assert!(
            x.abs_diff(32) <= 1 && y.abs_diff(32) <= 1,
            "{:?} {:?}: peak at ({x}, {y})",
            params.spectrum,
            params.mode
        );
        assert!(r.map[[0, y, x]] > 0.0);
    }
}
