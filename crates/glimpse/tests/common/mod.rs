//! Shared helpers of the integration tests and examples: the paper survey, noiseless cluster
//! shear computed from wlmap-halo and wlmap-cosmo (γ_b = ΔΣ(R)⟨Σ_cr⁻¹⟩_b,
//! `docs/methods/simulation.md` §9.1), Gaussian shape noise, and the clump mass of
//! `docs/methods/glimpse.md` §3.3.
#![allow(dead_code)]

use ndarray::Array3;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use std::sync::OnceLock;
use wlmap_core::{Cosmology, Grid, NoiseSigma, Reconstruction, ShearMaps, Survey};
use wlmap_cosmo::{
    equal_count_bins, mean_sigma_crit_inv, Distances, SmailNz, TomographyConfig, RHO_CRIT0,
};
use wlmap_halo::{Concentration, Overdensity, TruncatedNfw};

/// The paper's survey: 64 × 64 pixels of 1′, 30 model-A bins, σ_e = 0.25 (σ = 0.25 per bin
/// and pixel).
pub fn paper_survey() -> &'static Survey {
    static S: OnceLock<Survey> = OnceLock::new();
    S.get_or_init(|| {
        let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
        Survey::new(Grid::paper(), bins, 0.25, Cosmology::paper()).unwrap()
    })
}

pub fn distances() -> &'static Distances {
    static D: OnceLock<Distances> = OnceLock::new();
    D.get_or_init(|| Distances::new(&Cosmology::paper()).unwrap())
}

/// The paper's truncated NFW halo (WK03 Δ_vir, c(M, z) with c0 = 11, β = 0.13).
pub fn halo(mass: f64, z: f64) -> TruncatedNfw {
    TruncatedNfw::new(
        distances(),
        mass,
        z,
        &Concentration::default(),
        Overdensity::Wk03Mean,
    )
    .unwrap()
}

/// Noiseless tomographic shear of a halo centred on pixel (32, 32), sampled at pixel centres
/// (γ = 0 at the centre), with the survey's per-bin noise σ recorded.
pub fn cluster_shear(survey: &Survey, mass: f64, z: f64) -> ShearMaps {
    let h = halo(mass, z);
    let (ny, nx) = survey.grid.shape2();
    let pix = survey.grid.pixel_rad();
    let nb = survey.n_bins();
    let sci: Vec<f64> = survey
        .bins
        .iter()
        .map(|b| mean_sigma_crit_inv(distances(), b, z))
        .collect();
    let mut g1 = Array3::zeros((nb, ny, nx));
    let mut g2 = Array3::zeros((nb, ny, nx));
    for y in 0..ny {
        for x in 0..nx {
            let dx = (x as f64 - 32.0) * pix;
            let dy = (y as f64 - 32.0) * pix;
            let t2 = dx * dx + dy * dy;
            if t2 == 0.0 {
                continue;
            }
            let ds = h.delta_sigma(h.d_l * t2.sqrt());
            let (c2, s2) = ((dx * dx - dy * dy) / t2, 2.0 * dx * dy / t2);
            for b in 0..nb {
                g1[[b, y, x]] = -ds * sci[b] * c2;
                g2[[b, y, x]] = -ds * sci[b] * s2;
            }
        }
    }
    let sigma = (0..nb).map(|b| survey.pixel_noise_sigma(b)).collect();
    ShearMaps::new(g1, g2, NoiseSigma::PerBin(sigma)).unwrap()
}

/// Pure Gaussian shape noise of the survey (σ per component), seeded.
pub fn noise(survey: &Survey, seed: u64) -> ShearMaps {
    let (ny, nx) = survey.grid.shape2();
    let nb = survey.n_bins();
    let mut rng = Pcg64::seed_from_u64(seed);
    let sigma: Vec<f64> = (0..nb).map(|b| survey.pixel_noise_sigma(b)).collect();
    let mut g1 = Array3::zeros((nb, ny, nx));
    let mut g2 = Array3::zeros((nb, ny, nx));
    for (b, &s) in sigma.iter().enumerate() {
        for v in g1.index_axis_mut(ndarray::Axis(0), b).iter_mut() {
            let n: f64 = StandardNormal.sample(&mut rng);
            *v = n * s;
        }
        for v in g2.index_axis_mut(ndarray::Axis(0), b).iter_mut() {
            let n: f64 = StandardNormal.sample(&mut rng);
            *v = n * s;
        }
    }
    ShearMaps::new(g1, g2, NoiseSigma::PerBin(sigma)).unwrap()
}

/// data + noise.
pub fn add(a: &ShearMaps, b: &ShearMaps) -> ShearMaps {
    ShearMaps::new(
        &a.gamma1 + &b.gamma1,
        &a.gamma2 + &b.gamma2,
        a.noise.clone(),
    )
    .unwrap()
}

/// Mass of the reconstruction within `radius` pixels of (32, 32), per plane:
/// M_ℓ = ρ̄_m,com Σ δ (χ_ℓ θ_pix)² Δχ_ℓ (`docs/methods/glimpse.md` §3.3), χ_ℓ at the plane centre.
pub fn mass_within(rec: &Reconstruction, pixel_rad: f64, radius: f64) -> Vec<f64> {
    let d = distances();
    let rho = Cosmology::paper().omega_m * RHO_CRIT0;
    rec.planes
        .iter()
        .enumerate()
        .map(|(l, p)| {
            let chi = d.comoving(p.z_mid());
            let dchi = d.comoving(p.z_hi) - d.comoving(p.z_lo);
            let mut s = 0.0;
            for ((y, x), v) in rec.map.index_axis(ndarray::Axis(0), l).indexed_iter() {
                let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2);
                if r2 <= radius * radius {
                    s += v;
                }
            }
            rho * s * (chi * pixel_rad).powi(2) * dchi
        })
        .collect()
}

/// The maximum voxel: (plane, y, x, δ).
pub fn peak(rec: &Reconstruction) -> (usize, usize, usize, f64) {
    let mut best = (0, 0, 0, f64::NEG_INFINITY);
    for ((l, y, x), &v) in rec.map.indexed_iter() {
        if v > best.3 {
            best = (l, y, x, v);
        }
    }
    best
}
