//! Physics and reproducibility tests of the field simulator (`docs/methods/simulation.md`, tests 8,
//! 9, 13–15).

use ndarray::Axis;
use serde_json::Value;
use wlmap_core::NoiseSigma;
use wlmap_cosmo::{SmailNz, TomographyConfig};
use wlmap_halo::Concentration;
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig, Sources};

fn reference() -> Value {
    wlmap_testdata::reference_json("simulation_values.json")
}

fn single_plane_config(supersample: usize) -> SimConfig {
    SimConfig {
        sources: Sources::SinglePlane {
            z_s: 1.0,
            n_gal_per_arcmin2: 30.0,
        },
        concentration: Concentration::Fixed(4.0),
        supersample,
        ..SimConfig::paper()
    }
}

/// `docs/methods/simulation.md` §6.4: the grid reference pixels, centre sampling and 16 × 16
/// supersampling, to 1e-10 absolute (the reference is accurate to ~1e-13; both sides evaluate the
/// same closed forms).
#[test]
fn grid_reference_pixels_match_the_spec() {
    let r = reference();
    let g = &r["grid_example"];
    let field = FieldSpec::new(0, 5e14, 0.35, (32.0, 32.0)).unwrap();
    let centre = FieldSimulator::new(&single_plane_config(1), &field).unwrap();
    let avg = FieldSimulator::new(&single_plane_config(16), &field).unwrap();
    for (sim, cols) in [(&centre, (2, 3, 4)), (&avg, (5, 6, 7))] {
        let kappa = sim.truth_kappa(0);
        let data = sim.noiseless();
        for p in g["pixels"].as_array().unwrap() {
            let p: Vec<f64> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let (i, j) = (p[0] as usize, p[1] as usize);
            let k = kappa[[j, i]];
            let g1 = data.gamma1[[0, j, i]];
            let g2 = data.gamma2[[0, j, i]];
            assert!(
                (k - p[cols.0]).abs() < 1e-10,
                "kappa at ({i},{j}): {k} vs {}",
                p[cols.0]
            );
            assert!(
                (g1 - p[cols.1]).abs() < 1e-10,
                "g1 at ({i},{j}): {g1} vs {}",
                p[cols.1]
            );
            assert!(
                (g2 - p[cols.2]).abs() < 1e-10,
                "g2 at ({i},{j}): {g2} vs {}",
                p[cols.2]
            );
        }
    }
    // The θ = 0 rule value is quoted separately in the spec.
    assert!((centre.truth_kappa(0)[[32, 32]] - 0.28848684).abs() < 5e-9);
}

/// Spec test 9: γ = 0 at the centre, γ_t > 0 elsewhere, γ1 = −γ_t on the +x axis, and the
/// spin-2 symmetry γ(x_c − Δy, y_c + Δx) = −γ(x_c + Δx, y_c + Δy), exactly.
#[test]
fn tangential_shear_is_positive_around_a_halo() {
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(51).unwrap()).unwrap();
    let d = sim.noiseless().projected();
    let (g1, g2) = (
        d.gamma1.index_axis(Axis(0), 0),
        d.gamma2.index_axis(Axis(0), 0),
    );
    assert_eq!((g1[[32, 32]], g2[[32, 32]]), (0.0, 0.0));
    for y in 0..64usize {
        for x in 0..64usize {
            let (dx, dy) = (x as f64 - 32.0, y as f64 - 32.0);
            if dx == 0.0 && dy == 0.0 {
                continue;
            }
            let t2 = dx * dx + dy * dy;
            let gt = -(g1[[y, x]] * (dx * dx - dy * dy) / t2 + g2[[y, x]] * 2.0 * dx * dy / t2);
            assert!(gt > 0.0, "gamma_t = {gt} at ({x}, {y})");
            if dy == 0.0 && dx > 0.0 {
                assert_eq!(g2[[y, x]], 0.0);
                assert!(
                    (g1[[y, x]] + gt).abs() <= 1e-15 * gt,
                    "g1 = -gt on the +x axis"
                );
            }
            // spin-2 rotation by 90°: (Δx, Δy) → (−Δy, Δx)
            let (rx, ry) = (32 - (y as i64 - 32), 32 + (x as i64 - 32));
            if (0..64).contains(&rx) && (0..64).contains(&ry) {
                let (rx, ry) = (rx as usize, ry as usize);
                assert_eq!(g1[[ry, rx]], -g1[[y, x]], "spin-2 g1 at ({x},{y})");
                assert_eq!(g2[[ry, rx]], -g2[[y, x]], "spin-2 g2 at ({x},{y})");
            }
        }
    }
    // γ1(32 + d, 32) = −γ1(32, 32 + d)
    for dd in 1..32 {
        assert_eq!(g1[[32, 32 + dd]], -g1[[32 + dd, 32]]);
    }
}

/// `docs/methods/simulation.md` §9: the 2D signal is the galaxy-weighted mean of the 30 bins,
/// ⟨Σ_cr⁻¹⟩_2D equals (1/30)Σ_b⟨Σ_cr⁻¹⟩_b, and the example values of κ_2D and γ_t,2D at R = 0.5
/// h⁻¹Mpc hold to 1e-6 (the efficiency integrals are quadrature-limited at ~1e-7).
#[test]
fn projected_signal_matches_the_example_2d_values() {
    let r = reference();
    let e = &r["example_2D"];
    // The reference values are for the [0, 2] distribution of the tables (SmailNz::paper).
    let config = SimConfig {
        concentration: Concentration::Fixed(4.0),
        sources: Sources::Tomographic {
            nz: SmailNz::paper(),
            bins: TomographyConfig::default(),
        },
        ..SimConfig::paper()
    };
    let sim = FieldSimulator::new(
        &config,
        &FieldSpec::new(0, 2e14, 0.35, (32.0, 32.0)).unwrap(),
    )
    .unwrap();
    // The study's sources run to z = 4: the 2D efficiency of a lens at 0.35 is higher by
    // ⟨D_ls/D_s⟩ on [0, 4] over [0, 2] = 0.5320647 / 0.5195176 = 1.0241515 (an independent
    // adaptive quadrature of the flat-ΛCDM distances, Ω_m = 0.264, to 1e-9); the bins'
    // tables are good to ~1e-7.
    let untruncated = FieldSimulator::new(
        &SimConfig {
            concentration: Concentration::Fixed(4.0),
            ..SimConfig::paper()
        },
        &FieldSpec::new(0, 2e14, 0.35, (32.0, 32.0)).unwrap(),
    )
    .unwrap();
    let ratio = untruncated.sigma_crit_inv_2d() / sim.sigma_crit_inv_2d();
    assert!((ratio - 1.0241515).abs() < 1e-5, "efficiency ratio {ratio}");
    let sigma = sim.halo().sigma(0.5);
    let dsigma = sim.halo().delta_sigma(0.5);
    let k2d = sigma * sim.sigma_crit_inv_2d();
    let gt2d = dsigma * sim.sigma_crit_inv_2d();
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(k2d, e["kappa_2D"].as_f64().unwrap()) < 1e-6,
        "kappa_2D {k2d}"
    );
    assert!(
        rel(gt2d, e["gammat_2D"].as_f64().unwrap()) < 1e-6,
        "gammat_2D {gt2d}"
    );
    let bins: Vec<f64> = e["gammat_model_A_bins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (b, want) in bins.iter().enumerate().skip(1) {
        // Bin 0 is skipped: its reference efficiency differs from our converged quadrature by
        // 1.36e-5 relative (investigated in wlmap-cosmo, `bin_0_efficiency_matches_the_reference`).
        let got = dsigma * sim.sigma_crit_inv()[b];
        assert!(rel(got, *want) < 1e-5, "bin {b}: {got} vs {want}");
    }
    let mean: f64 = sim.sigma_crit_inv().iter().sum::<f64>() / 30.0;
    assert!(rel(mean, sim.sigma_crit_inv_2d()) < 1e-12);
}

/// Spec test 14: with a fixed seed, the noise of 2000 realisations has zero mean and the
/// variance of `NOISE`. For N draws the sample mean has standard error σ/√N and the sample
/// variance a relative standard error √(2/N); we allow 4 standard errors (a false failure has
/// probability ~6e-5 per check for a correct generator, and the seed is fixed).
#[test]
fn noise_has_zero_mean_and_the_stated_sigma() {
    // 2000 realisations of a small single-plane field: 2000 × 8 × 8 × 2 draws.
    let config = SimConfig {
        grid: wlmap_core::Grid::new(8, 8, 1.0).unwrap(),
        ..single_plane_config(1)
    };
    let field = FieldSpec::new(7, 1e14, 0.3, (4.0, 4.0)).unwrap();
    let sim = FieldSimulator::new(&config, &field).unwrap();
    let sigma = match &sim.noiseless().noise {
        NoiseSigma::PerBin(s) => s[0],
        _ => unreachable!(),
    };
    assert!((sigma - 0.25 / 30f64.sqrt()).abs() < 1e-15);
    let (mut n, mut s1, mut s2) = (0.0, 0.0, 0.0);
    let mut out = sim.noiseless().clone();
    for r in 0..2000 {
        sim.realisation_into(99, r, &mut out);
        for (a, b) in out.gamma1.iter().zip(sim.noiseless().gamma1.iter()) {
            let d = a - b;
            n += 1.0;
            s1 += d;
            s2 += d * d;
        }
        for (a, b) in out.gamma2.iter().zip(sim.noiseless().gamma2.iter()) {
            let d = a - b;
            n += 1.0;
            s1 += d;
            s2 += d * d;
        }
    }
    let mean = s1 / n;
    let var = s2 / n - mean * mean;
    assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "mean {mean}");
    let rel = (var / (sigma * sigma) - 1.0).abs();
    assert!(rel < 4.0 * (2.0 / n).sqrt(), "variance ratio off by {rel}");
}

/// Per-bin noise of the tomographic data is 0.25 and the 2D noise 0.25/√30; the 2D data are
/// the plain mean of the 30 noisy bins (equal counts), to rounding.
#[test]
fn tomographic_noise_and_its_projection() {
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(20).unwrap()).unwrap();
    let d = sim.realisation(5, 3);
    assert_eq!(d.homogeneous_sigma().unwrap(), &[0.25; 30][..]);
    let n = (d.gamma1.len() * 2) as f64;
    let mut s2 = 0.0;
    for (a, b) in d.gamma1.iter().zip(sim.noiseless().gamma1.iter()) {
        s2 += (a - b).powi(2);
    }
    for (a, b) in d.gamma2.iter().zip(sim.noiseless().gamma2.iter()) {
        s2 += (a - b).powi(2);
    }
    let rel = (s2 / n / 0.0625 - 1.0).abs();
    assert!(
        rel < 4.0 * (2.0 / n).sqrt(),
        "per-bin variance off by {rel}"
    );
    let p = d.projected();
    assert!((p.homogeneous_sigma().unwrap()[0] - 0.04564354645876384).abs() < 1e-15);
    let mean = d.gamma1.mean_axis(Axis(0)).unwrap();
    for ((y, x), m) in mean.indexed_iter() {
        assert!((p.gamma1[[0, y, x]] - m).abs() <= 4.0 * f64::EPSILON * m.abs().max(0.01));
    }
}

/// Spec test 15: realisation r is bit-identical drawn alone, inside a batch, or on another
/// thread; a different r changes the noise and not the signal.
#[test]
fn realisation_is_bit_identical_alone_or_in_a_batch() {
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(33).unwrap()).unwrap();
    let alone = sim.realisation(2015, 7);
    let batch: Vec<_> = (0..10).map(|r| sim.realisation(2015, r)).collect();
    assert_eq!(alone, batch[7]);
    let threaded = std::thread::scope(|s| {
        let h: Vec<_> = (0..4u64)
            .map(|t| {
                s.spawn({
                    let sim = &sim;
                    move || sim.realisation(2015, 4 + t)
                })
            })
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect::<Vec<_>>()
    });
    assert_eq!(threaded[3], alone);
    assert_ne!(batch[6].gamma1, batch[7].gamma1);
    // Same signal: the difference of two realisations is pure noise, and the noiseless data
    // do not depend on r.
    assert_eq!(
        sim.noiseless(),
        FieldSimulator::new(&SimConfig::paper(), sim.field())
            .unwrap()
            .noiseless()
    );
}

/// Option: Poisson counts give per-pixel σ = σ_e/√N, with empty pixels masked (σ = ∞, γ = 0).
#[test]
fn poisson_counts_give_per_pixel_noise_and_masks() {
    let config = SimConfig {
        poisson_counts: true,
        ..SimConfig::paper()
    };
    let sim = FieldSimulator::new(&config, &FieldSpec::paper(51).unwrap()).unwrap();
    let d = sim.realisation(1, 0);
    let NoiseSigma::PerPixel(sig) = &d.noise else {
        panic!("expected per-pixel noise")
    };
    let empty = sig.iter().filter(|s| s.is_infinite()).count() as f64;
    // P(N = 0) = e^{-1} for a mean of one galaxy per pixel and bin.
    let n = sig.len() as f64;
    let p0 = (-1.0f64).exp();
    assert!((empty / n - p0).abs() < 4.0 * (p0 * (1.0 - p0) / n).sqrt());
    for ((b, y, x), s) in sig.indexed_iter() {
        if s.is_infinite() {
            assert_eq!(d.gamma1[[b, y, x]], 0.0);
        } else {
            let count = (0.25 / s).powi(2);
            assert!((count - count.round()).abs() < 1e-9 && count >= 1.0);
        }
    }
    d.validate().unwrap();
}
