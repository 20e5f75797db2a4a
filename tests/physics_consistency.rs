//! Cross-crate physics: the simulator's shear and the Kaiser–Squires inversion agree on the
//! sign and normalisation of κ (`docs/methods/simulation.md` §6.2,
//! `docs/methods/reconstruction-2d.md` §2).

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

/// Issue 3 acceptance: on 200 pure-noise realisations, the per-scale standard deviation of the
/// starlet coefficients (gen 1, periodic, 6 scales) of the KS map equals the predicted
/// σ_j = σ_pix ν_j within 3 %. The KS (Complex policy) maps white shear noise of σ_pix per
/// component to white κ_E noise of the same σ with the mean mode removed, so wavelet bands use
/// the exact periodic 64² norms and the coarse band ν_J,eff = sqrt(ν_J² − 1/N_pix).
/// Statistical error of the measured σ_j: for band j the coefficients are correlated over
/// ~(2^j)² pixels, so N_eff ≈ 200 × 4096 / 4^j and the relative error is ≈ 1/sqrt(2 N_eff):
/// 0.08 % (j = 0) to 2.5 % (j = 4). The coarse band has N_eff of order 200 (one or two
/// independent values per map): relative error ≈ 5 %, so it is checked at 4 × that instead.
#[test]
fn starlet_noise_of_the_ks_map_matches_the_predicted_sigma_per_scale() {
    use wlmap_starlet::{coarse_norm_mean_removed, Border, Generation, Starlet};
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(1).unwrap()).unwrap();
    let signal = sim.noiseless().projected();
    let sigma_pix = signal.homogeneous_sigma().unwrap()[0];
    let ks = KaiserSquires::new(64, 64, NyquistPolicy::Complex).unwrap();
    let st = Starlet::new(64, 64, 6, Border::Periodic, Generation::First).unwrap();
    let norms = st.exact_noise_norms();
    let nu = norms
        .uniform()
        .expect("periodic norms are uniform")
        .to_vec();
    let mut sum2 = [0.0f64; 6];
    let n_real = 200;
    for r in 0..n_real {
        let d = sim.realisation(2024, r).projected();
        let n1 = &d.gamma1.index_axis(Axis(0), 0) - &signal.gamma1.index_axis(Axis(0), 0);
        let n2 = &d.gamma2.index_axis(Axis(0), 0) - &signal.gamma2.index_axis(Axis(0), 0);
        let (ke, _) = ks.shear_to_kappa(n1.view(), n2.view()).unwrap();
        let c = st.analysis(ke.view()).unwrap();
        for (j, s) in sum2.iter_mut().enumerate() {
            *s += c.index_axis(Axis(0), j).iter().map(|v| v * v).sum::<f64>();
        }
    }
    for j in 0..6 {
        let measured = (sum2[j] / (n_real as f64 * 4096.0)).sqrt();
        let nu_j = if j == 5 {
            coarse_norm_mean_removed(nu[5], 4096)
        } else {
            nu[j]
        };
        let predicted = sigma_pix * nu_j;
        let rel = (measured / predicted - 1.0).abs();
        let tol = if j == 5 { 0.2 } else { 0.03 };
        assert!(
            rel < tol,
            "band {j}: measured {measured:.5e}, predicted {predicted:.5e} ({:.2} %)",
            rel * 100.0
        );
    }
}

/// Issue 6 acceptance: Qδ for a single-plane δ equals the lensing-efficiency-weighted κ of the
/// simulator's noiseless data for the same mass distribution within 1 %. The halo at
/// z_l = 0.35 lies in plane 3 = [0.3, 0.4); its slab-averaged density contrast is
/// δ_3(θ) = Σ(R) / (ρ̄_m(z_l) Δχ_3,phys) (`docs/methods/glimpse.md` §3.3). Then (Qδ)_b = Q_b3 δ_3
/// must equal the simulator's κ_b = Σ(R)⟨Σ_cr⁻¹⟩_b up to the variation of the lensing kernel across
/// the slab (0.43 % for z_s = 1, spec §3.3). We compare the galaxy-weighted (2D) κ and every bin
/// that lies wholly behind the slab (mean z ≥ 0.6), where the thin-slab approximation holds.
#[test]
fn q_times_a_single_plane_delta_equals_the_simulated_kappa() {
    use wlmap_cosmo::{efficiency_matrix, Distances, LensPlanes};
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(51).unwrap()).unwrap();
    let survey = sim.survey();
    let dist = Distances::new(&survey.cosmology).unwrap();
    let planes = LensPlanes::default();
    let q = efficiency_matrix(&dist, &survey.bins, &planes);
    let z_l = sim.field().z;
    let (lo, hi) = (0.3, 0.4);
    let dchi_phys = (dist.comoving(hi) - dist.comoving(lo)) / (1.0 + z_l);
    let rho = dist.rho_mean_physical(z_l);
    // κ per unit Σ: Q_b3 / (ρ̄ Δχ) against ⟨Σ_cr⁻¹⟩_b, pixel-independent.
    let mut q2d = 0.0;
    let mut q_mean = 0.0;
    for (b, bin) in survey.bins.iter().enumerate() {
        let from_q = q[[b, 3]] / (rho * dchi_phys);
        q2d += from_q / survey.bins.len() as f64;
        q_mean += q[[b, 3]] / survey.bins.len() as f64;
        if bin.mean_z() >= 0.6 {
            let rel = from_q / sim.sigma_crit_inv()[b] - 1.0;
            assert!(
                rel.abs() < 0.01,
                "bin {b} (⟨z⟩ = {:.3}): {:.3} %",
                bin.mean_z(),
                rel * 100.0
            );
        }
    }
    let rel2d = q2d / sim.sigma_crit_inv_2d() - 1.0;
    assert!(rel2d.abs() < 0.01, "2D: {:.3} %", rel2d * 100.0);
    // And on the maps themselves: (Qδ) summed over the grid equals κ_2D summed over the grid.
    let delta = sim.surface_density().mapv(|s| s / (rho * dchi_phys));
    let kappa_q: f64 = delta.sum() * q_mean;
    let kappa_sim: f64 = sim.truth_kappa_2d().sum();
    assert!((kappa_q / kappa_sim - 1.0).abs() < 0.01);
}
