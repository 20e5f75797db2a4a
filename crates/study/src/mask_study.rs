//! The masked-strip study (issue 7): how much a method's reconstruction degrades outside a mask.
//!
//! One simulated cluster field, a strip of columns masked in every bin (no galaxies: σ = +∞,
//! shear 0), and for each noise realisation three reconstructions of the same noise draw:
//! - **full**: the unmasked data;
//! - **masked**: the strip masked, the rest unchanged;
//! - **uniform loss**: no mask, but every pixel's noise scaled by √(N_pix / N_unmasked), i.e.
//!   the same total information Σ 1/σ² as the masked data, lost evenly instead of in a strip
//!   (the noise realisation is the full one scaled, so the three are paired).
//!
//! The error is the squared difference from the true convergence: κ for 2D methods (the
//! galaxy-weighted projection), and for 3D methods the convergence each source bin would see,
//! κ_i = Σ_ℓ Q_iℓ δ_ℓ, against the true κ_i of the field (δ itself is not compared: its
//! low-redshift planes are weakly constrained and carry amplitudes of 10³ that would dominate
//! any sum). Errors are summed over the unmasked pixels in bands of periodic distance from the
//! strip (distance 1 = the columns adjacent to it), and reported as ratios to the full-data
//! error with their standard errors from the realisation-to-realisation scatter (delta method on
//! the ratio of paired sums).
//!
//! A method that handles masks correctly confines the damage to the neighbourhood of the strip:
//! over the unmasked pixels it is not worse than losing the same information uniformly.
//!
//! With a detector ([`MaskStudyConfig::detector`]) the study also counts, per reconstruction,
//! the cluster detections (the paper's truth box, `Classifier::paper()`) and the false
//! detections whose centroid lies outside the strip (its column at distance ≥ 1), and reports
//! their means over the realisations with the paired standard errors of masked − full.

use ndarray::{Array2, Array3, Axis};
use wlmap_core::{Dimensionality, NoiseSigma, Quantity, Reconstruction, ShearMaps};
use wlmap_cosmo::{efficiency_matrix, Distances, LensPlanes};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

use crate::StudyError;

/// What the masked-strip study runs.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskStudyConfig {
    /// Paper field id (1 … 96).
    pub field: u32,
    /// Masked columns `[start, end)` (pixels).
    pub strip: (usize, usize),
    /// Noise realisations (≥ 2: the standard errors need the scatter).
    pub realisations: u64,
    /// Master seed of the noise draws.
    pub master_seed: u64,
    /// Distance bands `[lo, hi]` (pixels from the strip, periodic), each reported separately.
    pub bands: Vec<(usize, usize)>,
    /// A registry detector table (`{ kind = "…", … }`) for the detection counts; `None`: none.
    pub detector: Option<toml::Table>,
}

impl Default for MaskStudyConfig {
    /// Field 53 (M = 5e14 M☉/h at z = 0.25, on the paper grid), columns 6 … 13 masked (8 of 64,
    /// the cluster at x = 32 is 19 px from the strip's edge), 64 realisations, seed 77, bands
    /// 1–4, 5–8, 9–16, 17–32 and all unmasked pixels (1–64).
    fn default() -> Self {
        MaskStudyConfig {
            field: 53,
            strip: (6, 14),
            realisations: 64,
            master_seed: 77,
            bands: vec![(1, 4), (5, 8), (9, 16), (17, 32), (1, 64)],
            detector: None,
        }
    }
}

/// One distance band's result.
#[derive(Debug, Clone, PartialEq)]
pub struct BandRatio {
    /// Band `[lo, hi]`, pixels from the strip.
    pub band: (usize, usize),
    /// Unmasked pixels in the band (per plane or bin).
    pub pixels: usize,
    /// E_masked / E_full and its standard error.
    pub masked: (f64, f64),
    /// E_uniform / E_full and its standard error.
    pub uniform: (f64, f64),
    /// (E_masked − E_uniform) / E_full and its standard error (paired).
    pub masked_minus_uniform: (f64, f64),
}

/// Detection counts per reconstruction (means over the realisations).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionCounts {
    /// Fraction of realisations with the cluster detected: full, masked, uniform.
    pub cluster_rate: [f64; 3],
    /// Mean number of false detections outside the strip: full, masked, uniform.
    pub false_outside: [f64; 3],
    /// Mean of (masked − full) false detections outside the strip, and its standard error.
    pub false_masked_minus_full: (f64, f64),
    /// Mean of (masked − full) cluster detection (0/1), and its standard error.
    pub cluster_masked_minus_full: (f64, f64),
}

/// The study's result for one method.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskStudy {
    /// Realisations used.
    pub realisations: u64,
    /// Fraction of pixels masked.
    pub masked_fraction: f64,
    /// One entry per band of [`MaskStudyConfig::bands`].
    pub bands: Vec<BandRatio>,
    /// Detection counts, when a detector was given.
    pub detections: Option<DetectionCounts>,
}

/// Periodic distance (pixels) of column `x` from the strip `[a, b)` of a row of `nx` columns;
/// 0 inside it.
pub fn strip_distance(x: usize, strip: (usize, usize), nx: usize) -> usize {
    let (a, b) = strip;
    if (a..b).contains(&x) {
        return 0;
    }
    let n = nx as i64;
    let after = (x as i64 - (b as i64 - 1)).rem_euclid(n);
    let before = (a as i64 - x as i64).rem_euclid(n);
    after.min(before) as usize
}

/// The data with columns `[a, b)` masked in every bin: σ = +∞ and shear 0 there, the other
/// pixels' σ as in `d`.
pub fn mask_columns(d: &ShearMaps, strip: (usize, usize)) -> Result<ShearMaps, StudyError> {
    let (nb, ny, nx) = d.gamma1.dim();
    let mut out = d.clone();
    let sig = Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| {
        if (strip.0..strip.1).contains(&x) {
            out.gamma1[[b, y, x]] = 0.0;
            out.gamma2[[b, y, x]] = 0.0;
            f64::INFINITY
        } else {
            d.sigma(b, y, x)
        }
    });
    out.noise = NoiseSigma::PerPixel(sig);
    out.validate()?;
    Ok(out)
}

/// The data with the noise scaled by `f` about the noiseless shear: γ' = s + f (γ − s), σ' = f σ.
fn scale_noise(d: &ShearMaps, noiseless: &ShearMaps, f: f64) -> Result<ShearMaps, StudyError> {
    let mut out = d.clone();
    out.gamma1 = &noiseless.gamma1 + &((&d.gamma1 - &noiseless.gamma1) * f);
    out.gamma2 = &noiseless.gamma2 + &((&d.gamma2 - &noiseless.gamma2) * f);
    out.noise = match &d.noise {
        NoiseSigma::PerBin(s) => NoiseSigma::PerBin(s.iter().map(|v| v * f).collect()),
        NoiseSigma::PerPixel(a) => NoiseSigma::PerPixel(a * f),
    };
    out.validate()?;
    Ok(out)
}

/// Converts a reconstruction to the convergence the error is measured on: the map itself for
/// κ, and κ_i = Σ_ℓ Q_iℓ δ_ℓ per source bin for a density contrast on lens planes.
struct KappaView {
    /// `[bin][plane]`, for density-contrast maps.
    q: Option<Array2<f64>>,
}

impl KappaView {
    fn new(sim: &FieldSimulator, rec: &Reconstruction) -> Result<Self, StudyError> {
        if rec.quantity != Quantity::DensityContrast {
            return Ok(KappaView { q: None });
        }
        let p = &rec.planes;
        let (first, last) = match (p.first(), p.last()) {
            (Some(f), Some(l)) => (f, l),
            _ => {
                return Err(StudyError::Core(wlmap_core::Error::Shape(
                    "density-contrast reconstruction without lens planes".into(),
                )))
            }
        };
        let lens = LensPlanes {
            z_min: first.z_lo,
            z_max: last.z_hi,
            n: p.len(),
        };
        lens.validate()?;
        // The mask study compares κ; only equal-width planes (GLIMPSE's) are rebuilt exactly.
        let width = (lens.z_max - lens.z_min) / lens.n as f64;
        if p.iter()
            .any(|pl| ((pl.z_hi - pl.z_lo) - width).abs() > 1e-9 * width.max(1.0))
        {
            return Err(StudyError::Core(wlmap_core::Error::Shape(
                "lens planes of unequal width are not supported by the mask study".into(),
            )));
        }
        let survey = sim.survey();
        let dist = Distances::new(&survey.cosmology)?;
        Ok(KappaView {
            q: Some(efficiency_matrix(&dist, &survey.bins, &lens)),
        })
    }

    /// `[bin or 1][y][x]`.
    fn kappa(&self, map: &Array3<f64>) -> Array3<f64> {
        match &self.q {
            None => map.clone(),
            Some(q) => {
                let (nl, ny, nx) = map.dim();
                let flat = map
                    .view()
                    .into_shape_with_order((nl, ny * nx))
                    .expect("standard");
                q.dot(&flat)
                    .into_shape_with_order((q.nrows(), ny, nx))
                    .expect("shape")
            }
        }
    }
}

/// One realisation's (cluster detected 0/1, false detections outside the strip) for the full,
/// masked and uniform inputs.
type Counts = [(f64, f64); 3];

/// Runs the study for the method built from `method` (a registry table).
pub fn mask_study(method: &toml::Table, cfg: &MaskStudyConfig) -> Result<MaskStudy, StudyError> {
    let label = method
        .get("name")
        .and_then(|v| v.as_str())
        .unwrap_or("?")
        .to_string();
    let config_err = |message: String| StudyError::Config {
        origin: "mask study".into(),
        message,
    };
    if cfg.realisations < 2 {
        return Err(config_err(format!(
            "realisations = {} (needs ≥ 2 for standard errors)",
            cfg.realisations
        )));
    }
    let rec = crate::registry::build_reconstructor(method).map_err(config_err)?;
    let field = FieldSpec::paper(cfg.field)?;
    let sim = FieldSimulator::new(&SimConfig::paper(), &field)?;
    let (_, nx) = sim.survey().grid.shape2();
    if cfg.strip.0 >= cfg.strip.1 || cfg.strip.1 > nx {
        return Err(config_err(format!(
            "strip = [{}, {}) is not a non-empty column range of a {nx}-column grid",
            cfg.strip.0, cfg.strip.1
        )));
    }
    let method_err = |source| StudyError::Method {
        label: label.clone(),
        source,
    };
    let detector = match &cfg.detector {
        Some(t) => Some(crate::registry::build_detector(t).map_err(config_err)?),
        None => None,
    };
    let classifier = wlmap_detect::Classifier::paper();
    let plan = rec.plan(sim.survey()).map_err(method_err)?;
    let two_d = rec.dimensionality() == Dimensionality::TwoD;
    let prepare = |d: &ShearMaps| if two_d { d.projected() } else { d.clone() };
    let noiseless = sim.noiseless();
    let probe = plan.reconstruct(&prepare(noiseless)).map_err(method_err)?;
    let view = KappaView::new(&sim, &probe)?;
    let truth: Array3<f64> = if view.q.is_some() {
        let nb = sim.survey().bins.len();
        let mut t = Array3::zeros((nb, sim.survey().grid.ny, nx));
        for b in 0..nb {
            t.index_axis_mut(Axis(0), b).assign(&sim.truth_kappa(b));
        }
        t
    } else {
        sim.truth_kappa_2d().insert_axis(Axis(0))
    };
    let masked_cols = cfg.strip.1 - cfg.strip.0;
    let f = (nx as f64 / (nx - masked_cols) as f64).sqrt();
    let dist: Vec<usize> = (0..nx).map(|x| strip_distance(x, cfg.strip, nx)).collect();
    let nbands = cfg.bands.len();
    // sums[band][realisation] = (full, masked, uniform)
    let mut sums = vec![vec![[0.0f64; 3]; cfg.realisations as usize]; nbands];
    // counts[realisation][input] = (cluster detected, false detections outside the strip)
    let mut counts: Vec<Counts> = vec![[(0.0, 0.0); 3]; cfg.realisations as usize];
    for r in 0..cfg.realisations {
        let d = sim.realisation(cfg.master_seed, r);
        let inputs = [
            prepare(&d),
            prepare(&mask_columns(&d, cfg.strip)?),
            prepare(&scale_noise(&d, noiseless, f)?),
        ];
        for (k, input) in inputs.iter().enumerate() {
            let rec = plan.reconstruct(input).map_err(method_err)?;
            if let Some(det) = &detector {
                let found = det.detect(&rec).map_err(method_err)?;
                let c = classifier.classify(&found, nx, sim.survey().grid.ny);
                let outside = found
                    .iter()
                    .zip(&c.labels)
                    .filter(|(d, l)| {
                        **l == wlmap_detect::DetectionClass::False && {
                            let x = (d.x.round() as i64).rem_euclid(nx as i64) as usize;
                            dist[x] != 0
                        }
                    })
                    .count();
                counts[r as usize][k] = (f64::from(u8::from(c.detected())), outside as f64);
            }
            let kappa = view.kappa(&rec.map);
            for ((b, y, x), v) in kappa.indexed_iter() {
                let dd = dist[x];
                if dd == 0 {
                    continue;
                }
                let e = (v - truth[[b, y, x]]).powi(2);
                for (i, &(lo, hi)) in cfg.bands.iter().enumerate() {
                    if (lo..=hi).contains(&dd) {
                        sums[i][r as usize][k] += e;
                    }
                }
            }
        }
    }
    let bands = cfg
        .bands
        .iter()
        .zip(&sums)
        .map(|(&band, s)| {
            let pixels = dist
                .iter()
                .filter(|&&d| d != 0 && (band.0..=band.1).contains(&d))
                .count()
                * sim.survey().grid.ny;
            BandRatio {
                band,
                pixels,
                masked: paired_ratio(s, |e| e[1]),
                uniform: paired_ratio(s, |e| e[2]),
                masked_minus_uniform: paired_ratio(s, |e| e[1] - e[2]),
            }
        })
        .collect();
    let detections = detector.as_ref().map(|_| {
        let n = counts.len() as f64;
        let mean = |f: &dyn Fn(&Counts) -> f64| counts.iter().map(f).sum::<f64>() / n;
        let paired = |f: &dyn Fn(&Counts) -> f64| {
            let m = mean(f);
            let var = counts.iter().map(|c| (f(c) - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m, (var / n).sqrt())
        };
        DetectionCounts {
            cluster_rate: [0, 1, 2].map(|k| mean(&|c| c[k].0)),
            false_outside: [0, 1, 2].map(|k| mean(&|c| c[k].1)),
            false_masked_minus_full: paired(&|c| c[1].1 - c[0].1),
            cluster_masked_minus_full: paired(&|c| c[1].0 - c[0].0),
        }
    });
    Ok(MaskStudy {
        realisations: cfg.realisations,
        masked_fraction: masked_cols as f64 / nx as f64,
        bands,
        detections,
    })
}

/// R = Σ_r a_r / Σ_r full_r with its delta-method standard error
/// SE = sqrt(Var_r(a_r − R full_r) / n) / mean_r(full_r).
fn paired_ratio(s: &[[f64; 3]], a: impl Fn(&[f64; 3]) -> f64) -> (f64, f64) {
    let n = s.len() as f64;
    let full: f64 = s.iter().map(|e| e[0]).sum();
    let num: f64 = s.iter().map(&a).sum();
    if full <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let r = num / full;
    let var = s.iter().map(|e| (a(e) - r * e[0]).powi(2)).sum::<f64>() / (n - 1.0);
    (r, (var / n).sqrt() / (full / n))
}

/// The study as a Markdown table row per band.
pub fn mask_study_table(label: &str, s: &MaskStudy) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for b in &s.bands {
        let _ = writeln!(
            out,
            "| {label} | {}–{} | {:.4} ± {:.4} | {:.4} ± {:.4} | {:+.4} ± {:.4} |",
            b.band.0,
            b.band.1,
            b.masked.0,
            b.masked.1,
            b.uniform.0,
            b.uniform.1,
            b.masked_minus_uniform.0,
            b.masked_minus_uniform.1
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_distance_is_periodic_and_zero_inside() {
        let s = (6, 14);
        assert_eq!(strip_distance(6, s, 64), 0);
        assert_eq!(strip_distance(13, s, 64), 0);
        assert_eq!(strip_distance(14, s, 64), 1);
        assert_eq!(strip_distance(5, s, 64), 1);
        assert_eq!(strip_distance(0, s, 64), 6);
        assert_eq!(strip_distance(63, s, 64), 7);
        // The farthest column from a strip of 8 on 64 columns: 28 from one edge, 29 from the other.
        let max = (0..64).map(|x| strip_distance(x, s, 64)).max().unwrap();
        assert_eq!(max, 28);
    }

    #[test]
    fn paired_ratio_of_proportional_errors_is_exact_with_zero_error() {
        let s: Vec<[f64; 3]> = (1..6)
            .map(|i| [i as f64, 2.0 * i as f64, 0.5 * i as f64])
            .collect();
        let (r, se) = paired_ratio(&s, |e| e[1]);
        assert!((r - 2.0).abs() < 1e-15 && se.abs() < 1e-15);
        let (r, _) = paired_ratio(&s, |e| e[1] - e[2]);
        assert!((r - 1.5).abs() < 1e-15);
    }

    #[test]
    fn bad_configurations_are_errors_naming_the_value() {
        let t: toml::Table = toml::from_str("name = \"ks\"").unwrap();
        let cfg = MaskStudyConfig {
            realisations: 1,
            ..Default::default()
        };
        let e = mask_study(&t, &cfg).unwrap_err().to_string();
        assert!(e.contains("realisations = 1"), "{e}");
        let cfg = MaskStudyConfig {
            strip: (60, 70),
            ..Default::default()
        };
        let e = mask_study(&t, &cfg).unwrap_err().to_string();
        assert!(e.contains("[60, 70)"), "{e}");
    }

    #[test]
    fn masking_sets_infinite_sigma_and_zero_shear_in_the_strip_only() {
        let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(53).unwrap()).unwrap();
        let d = sim.realisation(1, 0);
        let m = mask_columns(&d, (6, 14)).unwrap();
        for ((b, y, x), &g) in m.gamma1.indexed_iter() {
            if (6..14).contains(&x) {
                assert_eq!(g, 0.0);
                assert_eq!(m.gamma2[[b, y, x]], 0.0);
                assert!(m.sigma(b, y, x).is_infinite());
            } else {
                assert_eq!(g, d.gamma1[[b, y, x]]);
                assert_eq!(m.sigma(b, y, x), d.sigma(b, y, x));
            }
        }
    }
}
