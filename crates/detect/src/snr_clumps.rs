//! The baseline detector for methods without a support (`docs/methods/study.md` §2): CLFIND with
//! the lowest level at k times the map's noise σ.

use crate::clumps_detector::check_common;
use crate::detector::{
    check_planes, clumpfind_parameters, clumpfind_planes, default_min_pix, is_volumetric,
    plane_redshift,
};
use crate::{ClumpFindParams, Detection, Detector, Levels, Variant};
use ndarray::{Array3, Axis};
use serde::{Deserialize, Serialize};
use wlmap_core::{Documented, Error, ParamDoc, Reconstruction, Result};

/// Default minimum clump size of [`SnrClumps`] on 2D maps: 1 pixel, so that a detection is a
/// connected region above kσ of the linear filter's exact noise σ — the textbook "peak above
/// kσ" — and the threshold k alone sets the purity.
///
/// Reason: the 2D maps this detector serves (KS + Gaussian, Wiener) are linear filters of the
/// shear, smooth on the filter scale, with no single-pixel artefacts; a size cut would act as a
/// second, hidden threshold. With Williams' 20 pixels (`docs/methods/clumpfind.md` §11) KS +
/// Gaussian (σ = 2′) at "3σ" gives 0.008 false detections per noise-only map, the rate of a ≈ 4.4σ
/// peak threshold.
///
/// Measurement (`docs/results.md`; pure noise, 1000 realisations, KS + Gaussian σ = 2′, 56 × 56
/// pixels inside the edge cut): 0.763 / 0.156 / 0.028 clumps per map at k = 3 / 3.5 / 4 with
/// min_pix = 1, against 0.848 / 0.194 / 0.034 peaks above kσ predicted for this Gaussian field
/// by Bond & Efstathiou (1987) with the exact discrete spectral moments (γ = 0.711, θ* = 2 px);
/// clumps are fewer than peaks because peaks sharing a region above kσ that no level
/// (k, k + 2, …) separates form one clump.
pub(crate) const SNR_CLUMPS_MIN_PIX_2D: usize = 1;

/// Parameters of [`SnrClumps`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SnrClumpsParams {
    /// Lowest level in units of the plane's noise σ; default 3.
    pub k: f64,
    /// Level spacing in units of σ; default 2, Williams et al.'s (1994) optimum ΔT ≈ 2σ
    /// (`docs/methods/clumpfind.md` §11).
    pub delta_sigma: f64,
    /// Minimum clump size; `None` (default) = 1 pixel in 2D (`SNR_CLUMPS_MIN_PIX_2D`), 6 voxels
    /// in 3D (Williams' IDL default, `docs/methods/clumpfind.md` §11).
    pub min_pix: Option<usize>,
    /// Split rule; default [`Variant::Idl`].
    pub variant: Variant,
    /// Connectivity; `None` = 8 in 2D, 26 in 3D.
    pub connectivity: Option<u32>,
}

impl Default for SnrClumpsParams {
    fn default() -> Self {
        SnrClumpsParams {
            k: 3.0,
            delta_sigma: 2.0,
            min_pix: None,
            variant: Variant::Idl,
            connectivity: None,
        }
    }
}

impl SnrClumpsParams {
    /// Checks the ranges: `k` finite > 0, `delta_sigma` finite > 0, `min_pix ≥ 1` when set,
    /// `connectivity ∈ {4, 8, 6, 18, 26}`.
    pub fn validate(&self) -> Result<()> {
        if !(self.k.is_finite() && self.k > 0.0) {
            return Err(Error::param(
                "k",
                self.k,
                "must be finite and > 0 (units of σ)",
            ));
        }
        if !(self.delta_sigma.is_finite() && self.delta_sigma > 0.0) {
            return Err(Error::param(
                "delta_sigma",
                self.delta_sigma,
                "must be finite and > 0 (units of σ)",
            ));
        }
        check_common(self.min_pix, self.connectivity)
    }
}

impl Documented for SnrClumpsParams {
    fn parameter_docs() -> Vec<ParamDoc> {
        let d = SnrClumpsParams::default();
        vec![
            ParamDoc {
                name: "k",
                default: d.k.to_string(),
                unit: "sigma",
                help: "lowest CLFIND level in units of the map noise σ (> 0)",
            },
            ParamDoc {
                name: "delta_sigma",
                default: d.delta_sigma.to_string(),
                unit: "sigma",
                help: "CLFIND level spacing in units of σ (> 0)",
            },
            ParamDoc {
                name: "min_pix",
                default: "auto".into(),
                unit: "pixels",
                help: "minimum clump size (≥ 1); auto = 1 in 2D (calibrated, docs/results.md), 6 in 3D",
            },
            ParamDoc {
                name: "variant",
                default: "idl".into(),
                unit: "",
                help: "CLFIND split rule: idl (nearest peak) or apj (friends of friends)",
            },
            ParamDoc {
                name: "connectivity",
                default: "auto".into(),
                unit: "",
                help: "4 or 8 (2D), 6, 18 or 26 (3D); auto = 8 / 26",
            },
        ]
    }
}

/// CLFIND on the signal-to-noise map ν = v/σ_p (σ_p = `rec.noise_sigma[p]`, one per plane) with
/// levels `k, k + delta_sigma, …`, registry name `"snr-clumps"`. Working in ν makes one level
/// set serve planes of different noise. Detections report the map itself: centroid weighted by
/// v (positive inside clumps, since ν ≥ k > 0), peak = max v, sum = Σ v.
#[derive(Debug, Clone, PartialEq)]
pub struct SnrClumps {
    params: SnrClumpsParams,
}

impl SnrClumps {
    /// A detector with validated parameters.
    pub fn new(params: SnrClumpsParams) -> Result<Self> {
        params.validate()?;
        Ok(SnrClumps { params })
    }

    /// The parameters in force.
    pub fn params(&self) -> &SnrClumpsParams {
        &self.params
    }
}

impl Documented for SnrClumps {
    fn parameter_docs() -> Vec<ParamDoc> {
        SnrClumpsParams::parameter_docs()
    }
}

impl Detector for SnrClumps {
    fn name(&self) -> &str {
        "snr-clumps"
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let p = &self.params;
        [
            ("k".into(), p.k.to_string()),
            ("delta_sigma".into(), p.delta_sigma.to_string()),
        ]
        .into_iter()
        .chain(clumpfind_parameters(p.min_pix, p.variant, p.connectivity))
        .collect()
    }

    fn detect(&self, rec: &Reconstruction) -> Result<Vec<Detection>> {
        check_planes(rec)?;
        let sigma = rec.noise_sigma.as_ref().ok_or_else(|| {
            Error::InvalidData(
                "snr-clumps needs the map's noise σ (rec.noise_sigma); the method does not \
                 provide it"
                    .into(),
            )
        })?;
        if sigma.len() != rec.n_planes() {
            return Err(Error::Shape(format!(
                "rec.noise_sigma has {} entries for {} planes",
                sigma.len(),
                rec.n_planes()
            )));
        }
        if let Some((p, s)) = sigma
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s > 0.0))
        {
            return Err(Error::InvalidData(format!(
                "rec.noise_sigma[{p}] = {s}: the noise σ must be finite and > 0"
            )));
        }
        let mut snr = rec.map.clone();
        for (mut plane, s) in snr.axis_iter_mut(Axis(0)).zip(sigma) {
            plane.mapv_inplace(|v| v / s);
        }
        let p = &self.params;
        let mut params = ClumpFindParams::new(
            Levels::Linear {
                tlow: p.k,
                delta: p.delta_sigma,
            },
            p.min_pix.unwrap_or(if rec.n_planes() > 1 {
                default_min_pix(rec.n_planes())
            } else {
                SNR_CLUMPS_MIN_PIX_2D
            }),
        );
        params.variant = p.variant;
        params.connectivity = p.connectivity;
        let result = clumpfind_planes(&snr, None, &params)?;
        Ok(
            map_statistics(&rec.map, &result.labels, result.clumps.len())
                .into_iter()
                .map(|m| {
                    let volumetric = is_volumetric(rec);
                    let plane = volumetric.then_some(m.centroid[2]);
                    let [px, py, pp] = m.peak_pos;
                    let peak_plane = volumetric.then_some(pp);
                    Detection {
                        x: m.centroid[0],
                        y: m.centroid[1],
                        plane,
                        z: plane.and_then(|pc| plane_redshift(&rec.planes, pc)),
                        peak_x: px,
                        peak_y: py,
                        peak_plane,
                        peak_z: peak_plane.and_then(|p| plane_redshift(&rec.planes, p as f64)),
                        peak: m.peak,
                        npix: m.npix,
                        sum: m.sum,
                    }
                })
                .collect(),
        )
    }
}

/// Per-label statistics of `values` over a label map.
struct LabelStats {
    npix: usize,
    sum: f64,
    peak: f64,
    /// (x, y, p) of the largest value (the first in memory order on equal values).
    peak_pos: [usize; 3],
    centroid: [f64; 3],
}

/// npix, Σ v, max v and its pixel, and Σ v r / Σ v for labels 1 … n (r = (x, y, p)).
fn map_statistics(values: &Array3<f64>, labels: &Array3<u32>, n: usize) -> Vec<LabelStats> {
    let mut acc: Vec<LabelStats> = (0..n)
        .map(|_| LabelStats {
            npix: 0,
            sum: 0.0,
            peak: f64::NEG_INFINITY,
            peak_pos: [0; 3],
            centroid: [0.0; 3],
        })
        .collect();
    for (((p, y, x), &l), &v) in labels.indexed_iter().zip(values.iter()) {
        if l != 0 {
            let a = &mut acc[l as usize - 1];
            a.npix += 1;
            a.sum += v;
            if v > a.peak {
                a.peak = v;
                a.peak_pos = [x, y, p];
            }
            a.centroid[0] += v * x as f64;
            a.centroid[1] += v * y as f64;
            a.centroid[2] += v * p as f64;
        }
    }
    for a in &mut acc {
        let sum = a.sum;
        a.centroid = a.centroid.map(|s| s / sum);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::{Plane, Quantity};

    fn kappa_map(sigma: f64) -> Reconstruction {
        let map = Array3::from_shape_fn((1, 40, 40), |(_, y, x)| {
            let r2 = (x as f64 - 20.0).powi(2) + (y as f64 - 15.0).powi(2);
            0.05 * (-r2 / (2.0 * 3.0 * 3.0)).exp()
        });
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 3.0,
            }],
            map,
        );
        rec.noise_sigma = Some(vec![sigma]);
        rec
    }

    #[test]
    fn the_threshold_scales_with_the_noise() {
        let d = SnrClumps::new(SnrClumpsParams::default()).unwrap();
        // Peak 0.05: with σ = 0.01 the peak is 5σ (detected), with σ = 0.02 it is 2.5σ < 3σ.
        let found = d.detect(&kappa_map(0.01)).unwrap();
        assert_eq!(found.len(), 1);
        assert!((found[0].x - 20.0).abs() < 1e-12 && (found[0].y - 15.0).abs() < 1e-12);
        assert_eq!(found[0].peak, 0.05);
        assert!(found[0].plane.is_none());
        assert!(d.detect(&kappa_map(0.02)).unwrap().is_empty());
    }

    #[test]
    fn the_clump_holds_the_pixels_above_k_sigma() {
        let rec = kappa_map(0.01);
        let d = SnrClumps::new(SnrClumpsParams::default()).unwrap();
        let found = d.detect(&rec).unwrap();
        let above = rec.map.iter().filter(|&&v| v / 0.01 >= 3.0).count();
        assert_eq!(found[0].npix, above);
        let sum: f64 = rec.map.iter().filter(|&&v| v / 0.01 >= 3.0).sum();
        // Same terms summed in the same (memory) order.
        assert_eq!(found[0].sum, sum);
    }

    #[test]
    fn each_plane_is_thresholded_in_units_of_its_own_sigma() {
        // A δ blob centred on plane 4 of 12; plane 4 is very noisy (σ = 1, ν ≤ 1 < 3), the
        // others have σ = 0.1. The blob splits into the planes below (2–3) and above (5–6):
        // two clumps mirror images about p = 4.
        let map = Array3::from_shape_fn((12, 24, 24), |(p, y, x)| {
            let r2 =
                (x as f64 - 12.0).powi(2) + (y as f64 - 12.0).powi(2) + (p as f64 - 4.0).powi(2);
            (-r2 / (2.0 * 1.5 * 1.5)).exp()
        });
        let planes = (0..12)
            .map(|i| Plane {
                z_lo: 0.1 * i as f64,
                z_hi: 0.1 * (i + 1) as f64,
            })
            .collect();
        let mut rec = Reconstruction::new(Quantity::DensityContrast, planes, map);
        let mut sigma = vec![0.1; 12];
        sigma[4] = 1.0;
        rec.noise_sigma = Some(sigma);
        let found = SnrClumps::new(SnrClumpsParams::default())
            .unwrap()
            .detect(&rec)
            .unwrap();
        assert_eq!(found.len(), 2);
        let (lo, hi) = (found[0].plane.unwrap(), found[1].plane.unwrap());
        let (lo, hi) = (lo.min(hi), lo.max(hi));
        // Mirror symmetry: sums of the same terms in mirrored order agree to rounding.
        assert!((lo + hi - 8.0).abs() < 1e-12 && lo < 4.0 && hi > 4.0);
        for f in &found {
            assert!((f.x - 12.0).abs() < 1e-12 && (f.y - 12.0).abs() < 1e-12);
            // Regular planes: z = (p + ½)·0.1.
            assert!((f.z.unwrap() - 0.1 * (f.plane.unwrap() + 0.5)).abs() < 1e-12);
            assert_eq!(f.peak, (-1.0f64 / 4.5).exp());
        }
    }

    #[test]
    fn the_2d_default_keeps_a_single_pixel_above_k_sigma() {
        // One pixel at 3.5σ on a zero map: a clump of one pixel, kept by the 2D default.
        let mut rec = kappa_map(0.01);
        rec.map.fill(0.0);
        rec.map[[0, 7, 9]] = 0.035;
        let found = SnrClumps::new(SnrClumpsParams::default())
            .unwrap()
            .detect(&rec)
            .unwrap();
        assert_eq!(found.len(), 1);
        assert_eq!((found[0].npix, found[0].x, found[0].y), (1, 9.0, 7.0));
    }

    #[test]
    fn missing_or_bad_noise_is_an_error() {
        let d = SnrClumps::new(SnrClumpsParams::default()).unwrap();
        let mut rec = kappa_map(0.01);
        rec.noise_sigma = None;
        assert!(matches!(d.detect(&rec), Err(Error::InvalidData(_))));
        rec.noise_sigma = Some(vec![0.01, 0.02]);
        assert!(matches!(d.detect(&rec), Err(Error::Shape(_))));
        rec.noise_sigma = Some(vec![0.0]);
        assert!(matches!(d.detect(&rec), Err(Error::InvalidData(_))));
    }

    #[test]
    fn invalid_parameters_are_rejected_by_name() {
        assert!(matches!(
            SnrClumps::new(SnrClumpsParams { k: -1.0, ..Default::default() }),
            Err(Error::InvalidParameter { name, .. }) if name == "k"
        ));
        assert!(matches!(
            SnrClumps::new(SnrClumpsParams { delta_sigma: 0.0, ..Default::default() }),
            Err(Error::InvalidParameter { name, .. }) if name == "delta_sigma"
        ));
    }
}
