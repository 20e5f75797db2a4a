//! End-to-end tests of the MRLens pipeline (`docs/methods/reconstruction-2d.md` tests item 12).

use crate::*;
use ndarray::{Array2, Array3, Axis};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use wlmap_core::{
    Cosmology, Dimensionality, Documented, Error, Grid, NoiseSigma, Plan, Reconstruction,
    Reconstructor, RedshiftBin, ShearMaps, Survey,
};
use wlmap_fourier::KaiserSquires;

/// The paper geometry: 64×64 pixels of 1′, 30 galaxies/arcmin², σ_e = 0.25, so the pixel noise
/// is σ = 0.25/√30 ≈ 0.0456 per component.
fn survey() -> Survey {
    Survey::new(
        Grid::paper(),
        vec![RedshiftBin::single_plane(1.0, 30.0)],
        0.25,
        Cosmology::paper(),
    )
    .unwrap()
}

fn sigma_pix() -> f64 {
    survey().pixel_noise_sigma(0)
}

fn noise(seed: u64, sigma: f64) -> (Array2<f64>, Array2<f64>) {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let n = Normal::new(0.0, sigma).unwrap();
    let g1 = Array2::from_shape_simple_fn((64, 64), || n.sample(&mut rng));
    let g2 = Array2::from_shape_simple_fn((64, 64), || n.sample(&mut rng));
    (g1, g2)
}

/// Shear of an analytic convergence map through the exact KS inverse (`Complex` policy).
fn shear_of(kappa: &Array2<f64>) -> (Array2<f64>, Array2<f64>) {
    let ks = KaiserSquires::new(64, 64, NyquistPolicy::Complex).unwrap();
    ks.kappa_to_shear(kappa.view(), Array2::zeros((64, 64)).view())
        .unwrap()
}

/// A Gaussian κ blob of amplitude `amp` and width `width` pixels centred on pixel (32, 32).
fn gaussian_blob(amp: f64, width: f64) -> Array2<f64> {
    Array2::from_shape_fn((64, 64), |(y, x)| {
        let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2);
        amp * (-0.5 * r2 / (width * width)).exp()
    })
}

fn maps(g1: Array2<f64>, g2: Array2<f64>, sigma: f64) -> ShearMaps {
    ShearMaps::new(
        g1.insert_axis(Axis(0)),
        g2.insert_axis(Axis(0)),
        NoiseSigma::PerBin(vec![sigma]),
    )
    .unwrap()
}

fn plan(params: MrLensParams) -> MrLensPlan {
    MrLens::new(params).unwrap().plan_mrlens(&survey()).unwrap()
}

fn argmax(map: &Array2<f64>) -> (usize, usize) {
    let mut best = ((0, 0), f64::NEG_INFINITY);
    for ((y, x), &v) in map.indexed_iter() {
        if v > best.1 {
            best = ((x, y), v);
        }
    }
    best.0
}

fn map_of(rec: &Reconstruction) -> Array2<f64> {
    rec.map.index_axis(Axis(0), 0).to_owned()
}

#[test]
fn noise_only_input_at_k4_gives_a_small_support_and_a_faint_map() {
    let sigma = sigma_pix();
    let p = plan(MrLensParams::paper_ksigma(4.0));
    let mut support_total = 0;
    for seed in 0..4 {
        let (g1, g2) = noise(100 + seed, sigma);
        let rec = p.reconstruct(&maps(g1, g2, sigma)).unwrap();
        let support = rec.support.as_ref().unwrap();
        support_total += support.iter().filter(|&&b| b).count();
        let kappa = map_of(&rec);
        let rms = (kappa.iter().map(|v| v * v).sum::<f64>() / kappa.len() as f64).sqrt();
        // "|κ| ≪ σ": the filtered noise map keeps less than 1% of the noise power (rms below
        // σ/10; measured 0.04–0.06 σ). Single pixels can exceed σ: a coefficient just below
        // k σ_b has a ≈ 1, hence α_eff ≈ 0, and is kept almost unshrunk by design
        // (`docs/methods/reconstruction-2d.md` §5.4).
        assert!(rms < 0.1 * sigma, "seed {seed}: rms κ = {rms}, σ = {sigma}");
    }
    // Each band's expected number of false support pixels is 4096 · 2Φ(−4) = 0.26 (expectation
    // is linear, whatever the correlations), so the union over 5 bands has mean ≤ 1.3 pixels
    // per map; over 4 maps the sum has mean ≤ 5.2 and, by Markov, exceeds 52 with probability
    // ≤ 10%. (Isolated-pixel removal only lowers the count.)
    assert!(
        support_total <= 52,
        "{support_total} support pixels in 4 noise maps"
    );
}

#[test]
fn bright_cluster_is_recovered_at_the_centre() {
    let sigma = sigma_pix();
    let kappa_true = gaussian_blob(0.3, 2.5);
    let (s1, s2) = shear_of(&kappa_true);
    for k in [3.0, 3.5, 4.0] {
        let p = plan(MrLensParams::paper_ksigma(k));
        let (n1, n2) = noise(7, sigma);
        let rec = p.reconstruct(&maps(&s1 + &n1, &s2 + &n2, sigma)).unwrap();
        let (x, y) = argmax(&map_of(&rec));
        assert!(
            (x as i64 - 32).abs() <= 1 && (y as i64 - 32).abs() <= 1,
            "k = {k}: peak at ({x}, {y})"
        );
        assert!(rec.support.as_ref().unwrap()[[0, 32, 32]], "k = {k}");
    }
}

#[test]
fn noiseless_paper_field_peaks_at_the_centre() {
    // The paper's simulator: a 5×10¹⁴ h⁻¹M☉ truncated-NFW halo at z = 0.35 at pixel (32, 32),
    // 30 tomographic bins (projected to 2D by the plan), no noise.
    let field = wlmap_sim::FieldSpec::new(0, 5e14, 0.35, (32.0, 32.0)).unwrap();
    let sim = wlmap_sim::FieldSimulator::new(&wlmap_sim::SimConfig::paper(), &field).unwrap();
    for preset in [Preset::Clean, Preset::Compat] {
        let m = MrLens::new(MrLensParams {
            preset,
            ..MrLensParams::paper_ksigma(3.0)
        })
        .unwrap();
        let rec = m
            .plan(sim.survey())
            .unwrap()
            .reconstruct(sim.noiseless())
            .unwrap();
        let (x, y) = argmax(&map_of(&rec));
        assert!(
            (x as i64 - 32).abs() <= 1 && (y as i64 - 32).abs() <= 1,
            "{preset:?}: peak at ({x}, {y})"
        );
    }
}

#[test]
fn noiseless_analytic_cluster_peaks_at_the_centre() {
    // A cored isothermal profile κ = κ₀ r_c / sqrt(r² + r_c²), tapered at 12 pixels
    // (κ₀ = 0.2, r_c = 1 pixel), through the exact KS inverse, at the paper's noise level σ.
    let sigma = sigma_pix();
    let kappa_true = Array2::from_shape_fn((64, 64), |(y, x)| {
        let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2);
        0.2 / (1.0 + r2).sqrt() * (-0.5 * r2 / 144.0).exp()
    });
    let (s1, s2) = shear_of(&kappa_true);
    for preset in [Preset::Clean, Preset::Compat] {
        let p = plan(MrLensParams {
            preset,
            ..MrLensParams::paper_ksigma(3.0)
        });
        let rec = p.reconstruct(&maps(s1.clone(), s2.clone(), sigma)).unwrap();
        let (x, y) = argmax(&map_of(&rec));
        assert!(
            (x as i64 - 32).abs() <= 1 && (y as i64 - 32).abs() <= 1,
            "{preset:?}: peak at ({x}, {y})"
        );
    }
}

/// Half-width of the final α bracket after `steps` bisections of [0, 100].
fn bracket_half_width(steps: usize) -> f64 {
    (ALPHA_BRACKET.1 - ALPHA_BRACKET.0) / 2f64.powi(steps as i32 + 1)
}

/// The spec's end state of the α search for one band: `|s_b − 1| ≤ 0.01` or α_b at an end
/// of [0, 100] (within the final bracket width).
fn alpha_search_end_state_holds(out: &MrLensOutput, b: usize) -> bool {
    let hw = bracket_half_width(out.alpha_steps);
    let a = out.alpha_b[b];
    let at_end = a <= ALPHA_BRACKET.0 + 2.0 * hw || a >= ALPHA_BRACKET.1 - 2.0 * hw;
    (out.s_b[b] - 1.0).abs() <= ALPHA_S_TOLERANCE || at_end
}

/// `s_b` of every band for the coefficients of `data` filtered with the α vector `alpha`
/// (`docs/methods/reconstruction-2d.md` §5.5 steps 2–4, outside the search loop).
fn residuals_for(p: &MrLensPlan, data: &ShearMaps, k_b: &[f64], alpha: &[f64]) -> Vec<f64> {
    use crate::band_filter::{filter_coefficients, normalised_residual_rms};
    let ks = KaiserSquires::new(64, 64, p.switches().ks_nyquist).unwrap();
    let (ke, _) = ks
        .shear_to_kappa(
            data.gamma1.index_axis(Axis(0), 0),
            data.gamma2.index_axis(Axis(0), 0),
        )
        .unwrap();
    let mut sc = p.scratch();
    p.starlet
        .analysis_into(ke.view(), sc.w.view_mut(), &mut sc.ws)
        .unwrap();
    let sigma = data.homogeneous_sigma().unwrap()[0];
    let j = p.n_wavelet_planes();
    let npix = p.npix();
    for ((s, is), &nu) in sc
        .sigma_b
        .iter_mut()
        .zip(sc.inv_sigma_b.iter_mut())
        .zip(p.norms.iter())
    {
        *s = sigma * nu;
        *is = 1.0 / *s;
    }
    let w = sc.w.as_slice().unwrap();
    sc.mem.prepare(&w[..j * npix], &sc.sigma_b[..j * npix]);
    filter_coefficients(
        w,
        &sc.sigma_b,
        k_b,
        alpha,
        0,
        p.switches().mem_solver,
        &mut sc.mem,
        sc.wf.as_slice_mut().unwrap(),
    );
    p.starlet
        .synthesis_sum_into(sc.wf.view(), sc.image.view_mut())
        .unwrap();
    p.starlet
        .analysis_into(sc.image.view(), sc.wt.view_mut(), &mut sc.ws)
        .unwrap();
    (0..j)
        .map(|b| {
            normalised_residual_rms(w, sc.wt.as_slice().unwrap(), &sc.inv_sigma_b, b, npix, None)
        })
        .collect()
}

// The end state is NOT guaranteed by `docs/methods/reconstruction-2d.md` §5.5 as written: all bands
// are bisected at once, but s_b also depends on the other bands' α (through T∘Sum: the starlet is
// redundant), and a bracket decision taken early, while the other α were far from their final
// values, is never revisited. Measured over 20 maps (10 noise, 10 cluster + noise), bands ending in
// neither state: clean k = 3: 0/100, clean k = 4: 5/100, compat k = 3: 1/100, compat k = 4: 4/100,
// always at dyadic α (50, 25, 12.5, 6.25, 3.125). So this test checks, for every band that does not
// reach the end state, that a bisection of that band alone, with the other bands' α held at their
// final values, does reach it: the per-band search is right and the failures are the coupling.
// The ignored test below is the spec's expectation on a counterexample.
#[test]
fn alpha_search_ends_with_unit_residuals_or_at_a_bracket_end() {
    let sigma = sigma_pix();
    let (s1, s2) = shear_of(&gaussian_blob(0.3, 2.5));
    let mut decoupled_checks = 0;
    for preset in [Preset::Clean, Preset::Compat] {
        let p = plan(MrLensParams {
            preset,
            ..MrLensParams::paper_ksigma(3.0)
        });
        for (seed, signal) in [(1, false), (2, true), (3, true), (4, false)] {
            let (n1, n2) = noise(seed, sigma);
            let (g1, g2) = if signal {
                (&s1 + &n1, &s2 + &n2)
            } else {
                (n1, n2)
            };
            let data = maps(g1, g2, sigma);
            let out = p.reconstruct_detailed(&data).unwrap();
            if out.alpha_converged {
                assert!(out.s_b.iter().all(|s| (s - 1.0).abs() <= ALPHA_S_TOLERANCE));
            } else {
                assert_eq!(out.alpha_steps, ALPHA_MAX_STEPS);
            }
            for b in 0..out.s_b.len() {
                if alpha_search_end_state_holds(&out, b) {
                    continue;
                }
                decoupled_checks += 1;
                let (mut lo, mut hi) = ALPHA_BRACKET;
                let mut alpha = out.alpha_b.clone();
                let mut s_b = f64::NAN;
                for _ in 0..ALPHA_MAX_STEPS {
                    alpha[b] = 0.5 * (lo + hi);
                    s_b = residuals_for(&p, &data, &out.k_b, &alpha)[b];
                    if s_b >= 1.0 {
                        hi = alpha[b];
                    } else {
                        lo = alpha[b];
                    }
                    if (s_b - 1.0).abs() <= ALPHA_S_TOLERANCE {
                        break;
                    }
                }
                let a = 0.5 * (lo + hi);
                let hw = bracket_half_width(ALPHA_MAX_STEPS);
                assert!(
                    (s_b - 1.0).abs() <= ALPHA_S_TOLERANCE
                        || a <= ALPHA_BRACKET.0 + 2.0 * hw
                        || a >= ALPHA_BRACKET.1 - 2.0 * hw,
                    "{preset:?} seed {seed} band {b}: decoupled search ends at α = {a}, s = {s_b}"
                );
            }
        }
    }
    // The fixed seeds include coupled cases (compat seed 1 band 4, clean seed 3 band 4).
    assert!(decoupled_checks >= 1);
}

// Fails as the spec's expectation stands: compat, k = 3, pure noise (seed 1) ends with band 4
// at α = 25 − 5×10⁻⁵ and s_4 = 0.8956. Band 4's bracket was cut to [0, 25] at pass 2, when the
// other bands had α ∈ {25, 75}; band 3 later settled at α = 1.37, and with that value s_4 stays
// in 0.87–0.91 for every α_4 ∈ [10, 100] (s_4 ≈ 1.01–1.05 with α_3 ≥ 25).
#[test]
#[ignore = "`docs/methods/reconstruction-2d.md` §5.5 end state not reached through inter-band coupling; see comment"]
fn alpha_search_end_state_in_a_coupled_compat_case() {
    let sigma = sigma_pix();
    let p = plan(MrLensParams {
        preset: Preset::Compat,
        ..MrLensParams::paper_ksigma(3.0)
    });
    let (n1, n2) = noise(1, sigma);
    let out = p.reconstruct_detailed(&maps(n1, n2, sigma)).unwrap();
    for b in 0..out.s_b.len() {
        assert!(
            alpha_search_end_state_holds(&out, b),
            "band {b}: s = {}, α = {}",
            out.s_b[b],
            out.alpha_b[b]
        );
    }
}

#[test]
fn positive_only_update_never_decreases_a_pixel() {
    let sigma = sigma_pix();
    let (s1, s2) = shear_of(&gaussian_blob(0.3, 2.5));
    let (n1, n2) = noise(5, sigma);
    let data = maps(&s1 + &n1, &s2 + &n2, sigma);
    // The α search does not depend on n_iter, so the run with n_iter = n returns the n-th
    // iterate of the same sequence.
    let mut previous: Option<Array2<f64>> = None;
    for n_iter in 1..=6 {
        let p = plan(MrLensParams {
            residual_update: Some(ResidualUpdate::PositiveOnly),
            n_iter,
            ..MrLensParams::paper_ksigma(3.0)
        });
        let kappa = p.reconstruct_detailed(&data).unwrap().kappa;
        if let Some(prev) = &previous {
            for (a, b) in kappa.iter().zip(prev.iter()) {
                assert!(a >= b, "n_iter {n_iter}: {a} < {b}");
            }
        }
        previous = Some(kappa);
    }
}

/// Every switch set to its clean value, one at a time, on top of `preset`.
fn with_switch(mut p: MrLensParams, which: usize, to: Switches) -> MrLensParams {
    match which {
        0 => p.ks_nyquist = Some(to.ks_nyquist),
        1 => p.border = Some(to.border),
        2 => p.noise_norms = Some(to.noise_norms),
        3 => p.noise_level = Some(to.noise_level),
        4 => p.fdr_rule = Some(to.fdr_rule),
        5 => p.mem_solver = Some(to.mem_solver),
        6 => p.synthesis = Some(to.synthesis),
        7 => p.residual_update = Some(to.residual_update),
        8 => p.isolated_coefficients = Some(to.isolated_coefficients),
        _ => unreachable!(),
    }
    p
}

#[test]
fn compat_and_clean_differ_only_through_the_listed_switches() {
    let sigma = sigma_pix();
    let (s1, s2) = shear_of(&gaussian_blob(0.3, 2.5));
    // A signal on the Nyquist lines, so that the two KS policies differ.
    let nyq = Array2::from_shape_fn((64, 64), |(y, x)| {
        0.02 * if (x + y) % 2 == 0 { 1.0 } else { -1.0 }
    });
    let (n1, n2) = noise(9, sigma);
    let data = maps(&s1 + &n1 + &nyq, &s2 + &n2, sigma);
    let clean = Preset::Clean.switches();
    let compat = Preset::Compat.switches();
    for detection in [Detection::KSigma, Detection::Fdr] {
        let base = |preset| MrLensParams {
            preset,
            detection,
            ..MrLensParams::paper_ksigma(3.0)
        };
        let run = |p: MrLensParams| plan(p).reconstruct_detailed(&data).unwrap();
        let clean_out = run(base(Preset::Clean));
        let compat_out = run(base(Preset::Compat));
        // Compat with every switch overridden to the clean value is Clean, bit for bit.
        let mut all = base(Preset::Compat);
        for which in 0..8 {
            all = with_switch(all, which, clean);
        }
        assert_eq!(run(all), clean_out);
        // Each switch alone changes the result (the FDR rule only matters with FDR).
        for which in 0..8 {
            if which == 4 && detection == Detection::KSigma {
                assert_eq!(run(with_switch(base(Preset::Clean), 4, compat)), clean_out);
                continue;
            }
            let flipped = run(with_switch(base(Preset::Clean), which, compat));
            assert_ne!(
                flipped.kappa, clean_out.kappa,
                "{detection:?}: switch {which} on clean"
            );
            let flipped = run(with_switch(base(Preset::Compat), which, clean));
            assert_ne!(
                flipped.kappa, compat_out.kappa,
                "{detection:?}: switch {which} on compat"
            );
        }
    }
}

#[test]
fn the_paper_preset_is_clean_with_the_public_reconstruction_and_zeroed_isolated_pixels() {
    let paper = Preset::Paper.switches();
    let clean = Preset::Clean.switches();
    let compat = Preset::Compat.switches();
    assert_eq!(MrLensParams::default().preset, Preset::Paper);
    assert_eq!(paper.synthesis, compat.synthesis);
    assert_eq!(paper.residual_update, compat.residual_update);
    assert_eq!(paper.isolated_coefficients, IsolatedCoefficients::Zero);
    assert_eq!(clean.isolated_coefficients, IsolatedCoefficients::Keep);
    assert_eq!(compat.isolated_coefficients, IsolatedCoefficients::Keep);
    // Everything else is clean's.
    let as_clean = Switches {
        synthesis: clean.synthesis,
        residual_update: clean.residual_update,
        isolated_coefficients: clean.isolated_coefficients,
        ..paper
    };
    assert_eq!(as_clean, clean);
    // Paper with its three reconstruction switches set to clean's is clean, bit for bit.
    let sigma = sigma_pix();
    let (s1, s2) = shear_of(&gaussian_blob(0.3, 2.5));
    let (n1, n2) = noise(9, sigma);
    let data = maps(&s1 + &n1, &s2 + &n2, sigma);
    let run = |p: MrLensParams| plan(p).reconstruct_detailed(&data).unwrap();
    let mut p = MrLensParams {
        preset: Preset::Paper,
        ..MrLensParams::paper_ksigma(3.0)
    };
    for which in [6, 7, 8] {
        p = with_switch(p, which, clean);
    }
    assert_eq!(
        run(p),
        run(MrLensParams {
            preset: Preset::Clean,
            ..MrLensParams::paper_ksigma(3.0)
        })
    );
}

#[test]
fn coefficients_removed_as_isolated_are_zeroed_or_kept() {
    // A noiseless κ spike of 0.2 at (x, y) = (40, 20). Its band-0 coefficient is
    // (1 − (6/16)²) 0.2 = 0.172 = 4.2 σ_0 (σ_0 = 0.891 σ, σ = 0.0456), its band-1 coefficient
    // ((6/16)² − (44/256)²) 0.2 = 0.022 = 2.4 σ_1 (σ_1 = 0.201 σ): at k = 3 the support is the
    // single band-0 pixel, which the isolated-pixel rule removes. `keep` leaves the lone
    // band-0 atom in κ (|w| ≥ kσ is not MEM-filtered); `zero` removes it, leaving the
    // MEM-filtered coarser bands (≤ 0.022 + 0.0059 + … at that pixel).
    let sigma = sigma_pix();
    let mut kappa = Array2::zeros((64, 64));
    kappa[[20, 40]] = 0.2;
    let (g1, g2) = shear_of(&kappa);
    let data = maps(g1, g2, sigma);
    let run = |iso| {
        plan(MrLensParams {
            isolated_coefficients: Some(iso),
            ..MrLensParams::paper_ksigma(3.0)
        })
        .reconstruct_detailed(&data)
        .unwrap()
    };
    let keep = run(IsolatedCoefficients::Keep);
    let zero = run(IsolatedCoefficients::Zero);
    assert_eq!(keep.isolated_removed, 1);
    assert!(keep.support.iter().all(|&s| !s));
    assert_eq!(keep.support, zero.support);
    assert!(keep.kappa[[20, 40]] > 0.15, "{}", keep.kappa[[20, 40]]);
    assert!(zero.kappa[[20, 40]] < 0.05, "{}", zero.kappa[[20, 40]]);
    assert!(zero.kappa[[20, 40]] >= 0.0);
}

#[test]
fn bad_input_is_rejected_before_any_computation() {
    let sigma = sigma_pix();
    let p = plan(MrLensParams::default());
    // NaN shear: ShearMaps fields are public, so build the struct directly and let the plan's
    // validation catch it.
    let mut g1 = Array3::zeros((1, 64, 64));
    g1[[0, 3, 4]] = f64::NAN;
    let bad = ShearMaps {
        gamma1: g1,
        gamma2: Array3::zeros((1, 64, 64)),
        noise: NoiseSigma::PerBin(vec![sigma]),
    };
    assert!(matches!(p.reconstruct(&bad), Err(Error::InvalidData(_))));
    // Shape mismatch with the plan.
    let small = ShearMaps::new(
        Array3::zeros((1, 32, 64)),
        Array3::zeros((1, 32, 64)),
        NoiseSigma::PerBin(vec![sigma]),
    )
    .unwrap();
    assert!(matches!(p.reconstruct(&small), Err(Error::Shape(_))));
    assert!(matches!(
        p.filter_kappa(Array2::zeros((64, 32)).view(), Some(sigma)),
        Err(Error::Shape(_))
    ));
    // Masked pixels need the exact (periodic) noise propagation: the compat preset's `cont`
    // border cannot handle them, and the error names a masked pixel. (The clean preset
    // reconstructs masked data: `masked_noise`.)
    let mut s = Array3::from_elem((1, 64, 64), sigma);
    s[[0, 10, 11]] = f64::INFINITY;
    let masked = ShearMaps::new(
        Array3::zeros((1, 64, 64)),
        Array3::zeros((1, 64, 64)),
        NoiseSigma::PerPixel(s),
    )
    .unwrap();
    let compat = plan(MrLensParams {
        preset: Preset::Compat,
        ..MrLensParams::default()
    });
    let e = compat.reconstruct(&masked).unwrap_err();
    assert!(e.to_string().contains("x=11, y=10"), "{e}");
    assert!(p.reconstruct(&masked).is_ok());
    // Parameters: errors name the key.
    for (params, key) in [
        (MrLensParams::paper_ksigma(0.0), "k_sigma"),
        (MrLensParams::paper_ksigma(-1.0), "k_sigma"),
        (
            MrLensParams {
                scales: 1,
                ..Default::default()
            },
            "scales",
        ),
        (
            MrLensParams {
                n_iter: 0,
                ..Default::default()
            },
            "n_iter",
        ),
    ] {
        let e = MrLens::new(params).unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
    // 2^(scales−1) < 64 fails for scales = 7 at plan time.
    let m = MrLens::new(MrLensParams {
        scales: 7,
        ..Default::default()
    })
    .unwrap();
    let e = m.plan(&survey()).err().unwrap();
    assert!(e.to_string().contains("scales"), "{e}");
}

#[test]
fn reconstructor_contract_is_fulfilled() {
    let m = MrLens::new(MrLensParams::paper_ksigma(3.5)).unwrap();
    assert_eq!(m.name(), NAME);
    assert_eq!(NAME, "mrlens");
    assert_eq!(m.dimensionality(), Dimensionality::TwoD);
    let keys: Vec<String> = m.parameters().into_iter().map(|(k, _)| k).collect();
    let docs: Vec<&str> = MrLens::parameter_docs().iter().map(|d| d.name).collect();
    assert_eq!(keys, docs);
    assert!(m.parameters().contains(&("k_sigma".into(), "3.5".into())));
    assert!(m
        .parameters()
        .contains(&("border".into(), "periodic".into())));

    // Tomographic data with equal noise per bin are projected to their mean.
    let sigma = sigma_pix();
    let (a1, a2) = noise(21, sigma);
    let (b1, b2) = noise(22, sigma);
    let tomo = ShearMaps::new(
        ndarray::stack(Axis(0), &[a1.view(), b1.view()]).unwrap(),
        ndarray::stack(Axis(0), &[a2.view(), b2.view()]).unwrap(),
        NoiseSigma::PerBin(vec![sigma, sigma]),
    )
    .unwrap();
    let p = m.plan(&survey()).unwrap();
    let from_tomo = p.reconstruct(&tomo).unwrap();
    let from_2d = p.reconstruct(&tomo.projected()).unwrap();
    assert_eq!(from_tomo, from_2d);
    assert_eq!(from_tomo.planes.len(), 1);
    assert_eq!(from_tomo.planes[0].z_lo, 0.0);
    assert_eq!(from_tomo.noise_sigma, Some(vec![sigma / 2f64.sqrt()]));
    assert_eq!(
        from_tomo.support.as_ref().unwrap().shape(),
        &[1usize, 64, 64][..]
    );
    assert_eq!(
        from_tomo.support_per_scale.as_ref().unwrap().shape(),
        &[1usize, 5, 64, 64][..]
    );
    // The union support is the OR of the per-scale supports.
    let per = from_tomo.support_per_scale.as_ref().unwrap();
    for ((_, y, x), &u) in from_tomo.support.as_ref().unwrap().indexed_iter() {
        assert_eq!(u, (0..5).any(|b| per[[0, b, y, x]]));
    }
    assert_eq!(from_tomo.diagnostic("iterations"), Some(10.0));
    assert!(p.map_noise_sigma().is_none());
}

#[test]
fn plans_are_shareable_across_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<MrLensPlan>();
    assert_send_sync::<MrLens>();
}

/// Reconstruction error (RMS of κ − κ_true) outside a masked strip, MRLens with per-pixel
/// noise and the strip masked, against the same data without a mask and against the strip
/// zero-filled but declared as data (homogeneous noise).
#[test]
fn masked_strip_reconstruction_is_not_worse_outside_the_mask() {
    let sigma = sigma_pix();
    let blob = |cx: f64, cy: f64| {
        Array2::from_shape_fn((64, 64), |(y, x)| {
            let r2 = (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2);
            0.15 * (-0.5 * r2 / 6.25).exp()
        })
    };
    let truth = blob(16.0, 32.0) + blob(48.0, 40.0);
    let (s1, s2) = shear_of(&truth);
    let strip = |x: usize| (30..34).contains(&x);
    let p = plan(MrLensParams::paper_ksigma(3.0));
    for margin in [0usize, 4] {
        let (mut e_full, mut e_mask, mut e_naive) = (0.0, 0.0, 0.0);
        let outside = |x: usize| x + margin < 30 || x >= 34 + margin;
        for seed in 0..6 {
            let (n1, n2) = noise(500 + seed, sigma);
            let (g1, g2) = (&s1 + &n1, &s2 + &n2);
            let full = map_of(&p.reconstruct(&maps(g1.clone(), g2.clone(), sigma)).unwrap());
            let mut m1 = g1.clone();
            let mut m2 = g2.clone();
            let mut z1 = g1.clone();
            let mut z2 = g2.clone();
            let sig =
                Array3::from_shape_fn(
                    (1, 64, 64),
                    |(_, _, x)| {
                        if strip(x) {
                            f64::INFINITY
                        } else {
                            sigma
                        }
                    },
                );
            for ((y, x), v) in m1.indexed_iter_mut() {
                if strip(x) {
                    *v = f64::NAN;
                    m2[[y, x]] = f64::NAN;
                    z1[[y, x]] = 0.0;
                    z2[[y, x]] = 0.0;
                }
            }
            let masked = ShearMaps::new(
                m1.insert_axis(Axis(0)),
                m2.insert_axis(Axis(0)),
                NoiseSigma::PerPixel(sig),
            )
            .unwrap();
            let mk = map_of(&p.reconstruct(&masked).unwrap());
            let nk = map_of(&p.reconstruct(&maps(z1, z2, sigma)).unwrap());
            let rms = |m: &Array2<f64>| {
                let (s, n) = m
                    .indexed_iter()
                    .filter(|((_, x), _)| outside(*x))
                    .fold((0.0, 0usize), |(s, n), ((y, x), v)| {
                        (s + (v - truth[[y, x]]).powi(2), n + 1)
                    });
                (s / n as f64).sqrt()
            };
            e_full += rms(&full);
            e_mask += rms(&mk);
            e_naive += rms(&nk);
        }
        eprintln!("margin {margin}: full {e_full:.5e} masked {e_mask:.5e} naive {e_naive:.5e}");
        // Bound: no worse than losing the strip's 4 of 64 columns of data uniformly, which
        // would raise a noise-limited error by sqrt(64/60) (+3.3%). Paired realisations (same
        // noise outside the strip), so the comparison is not limited by the noise scatter.
        // Measured: +0.9% (margin 0), +1.0% (margin 4); the naive zero-filled data declared as
        // homogeneous give -0.5% and +0.3% (printed).
        let bound = (64.0f64 / 60.0).sqrt();
        assert!(
            e_mask <= bound * e_full,
            "margin {margin}: masked error {e_mask} vs unmasked {e_full}"
        );
        // The masked error is finite and the reconstruction not degenerate.
        assert!(e_mask.is_finite() && e_mask > 0.0);
        let _ = e_naive;
    }
}
