//! Significance (S/N) maps of real data from random-rotation noise realisations.
//!
//! The noise of a real catalogue is estimated by rotating every galaxy's ellipticity by an
//! independent uniform angle ([`wlmap_io::BinnedCatalog::rotated_noise`]), which keeps the
//! ellipticity moduli, positions and weights and destroys the lensing signal (van Waerbeke
//! 2000, MNRAS 313, 524; the standard noise model of COSMOS mass maps, Massey et al. 2007).
//! Each realisation is reconstructed with the same plan as the data, and the S/N of a pixel is
//!
//!   S/N(x) = κ(x) / σ(x),   σ(x)² = (1/N) Σ_r κ_r(x)²,
//!
//! the RMS (about zero: rotated noise has zero mean) of the N noise maps κ_r, separately for
//! the E mode (κ) and, where the method gives one, the B mode. Pixels with σ = 0 (no galaxy
//! reaches them) have S/N = NaN. The estimate is meaningful for *linear* methods (KS, Wiener
//! with a fixed prior), whose noise maps add to the signal; a non-linear method (MRLens)
//! filters noise to ~0 and is judged by its support instead.

use crate::{Result, SurveyError};
use ndarray::{Array2, Axis};
use rayon::prelude::*;
use wlmap_core::{Plan, Purpose, Reconstruction};
use wlmap_io::BinnedCatalog;

/// The seed of rotated-noise realisation `realisation`: the chain of `docs/conventions.md`,
/// s = sm(sm(sm(sm(master) ⊕ field) ⊕ r) ⊕ purpose) with field 0 and purpose 0 (shape noise).
pub fn noise_seed(master_seed: u64, realisation: u64) -> u64 {
    wlmap_core::stream_seed(master_seed, 0, realisation, Purpose::ShapeNoise)
}

/// A method's reconstruction of the data and its significance.
#[derive(Debug, Clone)]
pub struct SignificanceMaps {
    /// The reconstruction of the data (what `kappa_<method>.fits` holds).
    pub reconstruction: Reconstruction,
    /// Its first plane, κ_E `[y][x]`.
    pub kappa_e: Array2<f64>,
    /// S/N of κ_E (NaN where the noise RMS is 0).
    pub snr_e: Array2<f64>,
    /// S/N of the B mode, if the method gives one.
    pub snr_b: Option<Array2<f64>>,
    /// Number of noise realisations N behind the S/N.
    pub realisations: u64,
}

/// The first plane of a reconstruction (2D methods have exactly one).
pub(crate) fn first_plane(rec: &Reconstruction, what: &str) -> Result<Array2<f64>> {
    if rec.map.shape()[0] == 0 {
        return Err(SurveyError::core(what.to_string())(
            wlmap_core::Error::InvalidData("the reconstruction has no plane".into()),
        ));
    }
    Ok(rec.map.index_axis(Axis(0), 0).to_owned())
}

/// Reconstructs the data of `binned` with `plan`, then `realisations` rotated-noise
/// realisations (seeds [`noise_seed`]`(master_seed, r)`, r = 0 … N − 1, in order), and returns
/// the map with its E (and B) S/N (module documentation for the estimator). `label` names the
/// method in errors.
///
/// Errors: `realisations` = 0 ([`SurveyError::Config`]); a failed reconstruction
/// ([`SurveyError::Core`], naming the method and the realisation).
pub fn significance_maps(
    label: &str,
    plan: &dyn Plan,
    binned: &BinnedCatalog,
    realisations: u64,
    master_seed: u64,
) -> Result<SignificanceMaps> {
    if realisations == 0 {
        return Err(SurveyError::config(
            "realisations",
            0,
            "must be >= 1 (the S/N is the map over the RMS of the noise maps)",
        ));
    }
    let rec = plan
        .reconstruct(binned.data())
        .map_err(SurveyError::core(format!(
            "{label}: reconstructing the data"
        )))?;
    let e = first_plane(&rec, label)?;
    let b = rec
        .kappa_b
        .as_ref()
        .map(|b| b.index_axis(Axis(0), 0).to_owned());
    // Noise realisations in parallel, summed in realisation order (bit-identical to a serial
    // loop, for any thread count); chunks bound the memory of the squared maps held at once.
    let mut sum_e2 = Array2::<f64>::zeros(e.dim());
    let mut sum_b2 = Array2::<f64>::zeros(e.dim());
    let one = |r: u64| -> Result<(Array2<f64>, Option<Array2<f64>>)> {
        let noise = binned.rotated_noise(noise_seed(master_seed, r));
        let nr = plan.reconstruct(&noise).map_err(SurveyError::core(format!(
            "{label}: reconstructing noise realisation {r}"
        )))?;
        let sq = |m: ndarray::ArrayView2<f64>| m.mapv(|v| v * v);
        Ok((
            sq(nr.map.index_axis(Axis(0), 0)),
            nr.kappa_b.as_ref().map(|b| sq(b.index_axis(Axis(0), 0))),
        ))
    };
    const CHUNK: u64 = 64;
    for start in (0..realisations).step_by(CHUNK as usize) {
        let end = (start + CHUNK).min(realisations);
        let maps: Vec<_> = (start..end)
            .into_par_iter()
            .map(one)
            .collect::<Result<_>>()?;
        for (e2, b2) in maps {
            sum_e2 += &e2;
            if let Some(b2) = b2 {
                sum_b2 += &b2;
            }
        }
    }
    let n = realisations as f64;
    let snr = |m: &Array2<f64>, sum2: &Array2<f64>| {
        let mut s = m.clone();
        s.zip_mut_with(sum2, |a, s2| {
            let sd = (s2 / n).sqrt();
            *a = if sd > 0.0 { *a / sd } else { f64::NAN };
        });
        s
    };
    Ok(SignificanceMaps {
        snr_e: snr(&e, &sum_e2),
        snr_b: b.as_ref().map(|b| snr(b, &sum_b2)),
        kappa_e: e,
        reconstruction: rec,
        realisations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{bin_synthetic, ks_plan, SyntheticField};

    #[test]
    fn noise_seed_is_the_conventions_chain_with_field_and_purpose_zero() {
        // The chain written out: sm(sm(sm(sm(master)) ^ r)) (⊕ 0 is the identity).
        let sm = wlmap_core::splitmix64;
        for r in [0u64, 1, 99] {
            assert_eq!(noise_seed(2024, r), sm(sm(sm(sm(2024)) ^ r)));
        }
        assert_ne!(noise_seed(2024, 0), noise_seed(2024, 1));
    }

    #[test]
    fn zero_realisations_is_a_configuration_error() {
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let b = bin_synthetic(&f, 1, 1);
        let plan = ks_plan(&b, 1.0);
        let e = significance_maps("ks", plan.as_ref(), &b, 0, 1).unwrap_err();
        assert!(
            matches!(
                e,
                SurveyError::Config {
                    field: "realisations",
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn snr_maps_do_not_depend_on_the_thread_count() {
        // The noise realisations run in parallel and are summed in realisation order: the S/N
        // is bit-identical with 1 and 3 threads (70 realisations: more than one chunk of 64).
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let b = bin_synthetic(&f, 1, 1);
        let p = ks_plan(&b, 1.0);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| significance_maps("ks", p.as_ref(), &b, 70, 9).unwrap())
        };
        let (a, c) = (run(1), run(3));
        assert_eq!(a.snr_e.mapv(f64::to_bits), c.snr_e.mapv(f64::to_bits));
        let (ab, cb) = (a.snr_b.unwrap(), c.snr_b.unwrap());
        assert_eq!(ab.mapv(f64::to_bits), cb.mapv(f64::to_bits));
    }

    #[test]
    fn flipping_both_signs_negates_the_snr_exactly() {
        // e → −e negates the binned shear and every rotated-noise map (same angles), and KS is
        // linear: κ → −κ, σ unchanged, so S/N → −S/N to the last bit (IEEE negation is exact).
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let plus = bin_synthetic(&f, 1, 1);
        let minus = bin_synthetic(&f, -1, -1);
        let p = ks_plan(&plus, 1.0);
        let a = significance_maps("ks", p.as_ref(), &plus, 3, 7).unwrap();
        let b = significance_maps("ks", p.as_ref(), &minus, 3, 7).unwrap();
        let mut n_finite = 0;
        for (x, y) in a.snr_e.iter().zip(b.snr_e.iter()) {
            if x.is_finite() {
                n_finite += 1;
                assert_eq!(*x, -*y);
            }
        }
        assert!(n_finite > a.snr_e.len() / 2);
    }

    #[test]
    fn snr_is_invariant_under_rescaling_the_ellipticities() {
        // Scaling every ellipticity by 2 scales the data and each noise map by 2 (KS is linear,
        // the rotation angles are the same): the S/N is unchanged. Tolerance: a few ulps of
        // relative rounding (≈ 1e-15) accumulated over the sums; 1e-12 is far above it.
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let g = f.scaled(dir.path(), 2.0);
        let a_bin = bin_synthetic(&f, 1, 1);
        let b_bin = bin_synthetic(&g, 1, 1);
        let p = ks_plan(&a_bin, 1.0);
        let a = significance_maps("ks", p.as_ref(), &a_bin, 4, 3).unwrap();
        let b = significance_maps("ks", p.as_ref(), &b_bin, 4, 3).unwrap();
        for (x, y) in a.snr_e.iter().zip(b.snr_e.iter()) {
            if x.is_finite() {
                assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
            }
        }
    }

    #[test]
    fn rotated_noise_snr_has_unit_rms_over_the_field() {
        // The S/N of an independent noise realisation: each pixel is κ_r/σ̂ with σ̂² the mean
        // of N = 40 squares of the same zero-mean distribution, so E[(S/N)²] = N/(N − 2) ≈ 1.05
        // (Student t with N degrees of freedom): RMS ≈ 1.03. The field average over 1600
        // pixels correlated by the 1′ Gaussian (≈ 4πσ² ≈ 12.6 pixels per independent element,
        // so ~130 elements) has a relative scatter of the mean square of √(2/130) ≈ 0.12, i.e.
        // ≈ 0.06 on the RMS; the band [0.75, 1.35] is > 4 such σ on either side.
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let b = bin_synthetic(&f, 1, 1);
        let p = ks_plan(&b, 1.0);
        let m = significance_maps("ks", p.as_ref(), &b, 40, 11).unwrap();
        // A realisation outside the 40 used for σ (seed of realisation 1000).
        let noise = b.rotated_noise(noise_seed(11, 1000));
        let kr = first_plane(&p.reconstruct(&noise).unwrap(), "ks").unwrap();
        let (mut s2, mut k) = (0.0, 0usize);
        for ((kv, e), snr) in kr.iter().zip(m.kappa_e.iter()).zip(m.snr_e.iter()) {
            if snr.is_finite() && *snr != 0.0 {
                let sigma = e / snr;
                s2 += (kv / sigma).powi(2);
                k += 1;
            }
        }
        let rms = (s2 / k as f64).sqrt();
        assert!(
            (0.75..1.35).contains(&rms),
            "RMS S/N of pure noise {rms} over {k} pixels"
        );
    }
}
