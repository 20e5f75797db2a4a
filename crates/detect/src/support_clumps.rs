//! The paper's MRLens detector (`docs/methods/study.md` §1.1, 2D): CLFIND on the support-connected
//! κ map.

use crate::clumps_detector::check_common;
use crate::detector::{
    check_planes, clumpfind_parameters, clumpfind_planes, default_min_pix, detections_from_clumps,
};
use crate::structure_peaks::structure_peaks;
use crate::{
    support_mask_with, CentroidWeight, ClumpFindParams, Detection, Detector, KappaLim, Levels,
    Variant,
};
use ndarray::Axis;
use serde::{Deserialize, Serialize};
use wlmap_core::{Documented, Error, ParamDoc, Reconstruction, Result};

/// Default minimum clump size of [`SupportClumps`] on 2D maps: 2 pixels, i.e. single-pixel
/// clumps are rejected.
///
/// Reason: on MRLens maps a one-pixel clump is a lone finest-scale starlet atom. Spec
/// `docs/methods/reconstruction-2d.md` §5.3 removes isolated finest-scale pixels from the
/// *support*, but §5.4 keeps every coefficient with |w| ≥ kσ_b unchanged whether or not it is still
/// in the support, so each removed pixel survives as a one-pixel spike in κ (measured: 13.4 spikes
/// per noise-only map at k = 3, of which 0.7 are in the band-0 support). Williams' IDL default
/// (20, `docs/methods/clumpfind.md` §11) was made for beam-sampled molecular-line maps; on the
/// paper's 1′ grid it rejects most clusters near the detection limit (their clumps span a few to
/// ~30 pixels; at k = 3 it gives a detection rate of 0.17 instead of the paper's 0.77 on field 59).
///
/// Measurement (`docs/results.md`; pure noise, 1000 realisations, MRLens clean, 6 scales):
/// false detections per map at k = 3 / 3.5 / 4 are 2.27 / 0.365 / 0.063 with min_pix = 1,
/// **2.09 / 0.361 / 0.063 with 2**, 1.71 / 0.318 / 0.063 with 3 and 0.37 / 0.12 / 0.023 with 20,
/// against the paper's 2.087 / 0.373 / 0.056 (mean over its 96 fields). The value is set by
/// this cluster-independent rate; detection rates were not used to choose it.
pub(crate) const SUPPORT_CLUMPS_MIN_PIX_2D: usize = 2;

/// What `support-clumps` does with the ClumpFind clumps that are not the brightest peak of
/// any significant structure of the multiresolution support (a connected component of one
/// band's support). Serialised as `"drop"` / `"keep"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SubPeaks {
    /// Not detections: every detection is the peak of a significant structure
    /// (`docs/results.md` §7). The structures are the connected components of each band's
    /// support (`rec.support_per_scale`), or of the union support when that is all the
    /// reconstruction carries.
    #[default]
    Drop,
    /// Every clump is a detection (the behaviour before `docs/results.md` §7).
    Keep,
}

/// Parameters of [`SupportClumps`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupportClumpsParams {
    /// κ_floor of the κ_lim rule; the paper's 3×10⁻³.
    pub kappa_floor: f64,
    /// κ_lim rule: `floor` (default; κ_lim = κ_floor, seeds = support pixels with κ ≥ κ_floor)
    /// or `paper` (κ_lim = min(κ_floor, κ_min/2)).
    pub kappa_lim: KappaLim,
    /// Sub-peaks of a significant structure: `drop` (default) or `keep`.
    pub sub_peaks: SubPeaks,
    /// Centroid weights: `background_subtracted` (default; κ − the clump's smallest κ, CUPID's
    /// centroid) or `raw` (κ, the paper's "convergence-weighted centroid").
    pub centroid: CentroidWeight,
    /// Level spacing ΔT in κ; `None` (default) = (κ_max − κ_lim)/`n_levels`.
    pub delta: Option<f64>,
    /// Number of level intervals between κ_lim and the map maximum when `delta` is unset:
    /// default 30, the middle of the 20–40 levels of `docs/methods/clumpfind.md` §11 (MRLens maps
    /// are denoised, so their pixel σ is not the shape-noise σ and "ΔT ≈ 2σ" is not available).
    pub n_levels: usize,
    /// Minimum clump size; `None` (default) = 2 pixels in 2D (`SUPPORT_CLUMPS_MIN_PIX_2D`),
    /// 6 voxels in 3D (Williams' IDL default, `docs/methods/clumpfind.md` §11). The paper does not
    /// give its value; the 2D default is calibrated (see the constant and `docs/results.md`).
    pub min_pix: Option<usize>,
    /// Split rule; default [`Variant::Idl`] (`docs/methods/clumpfind.md` §11).
    pub variant: Variant,
    /// Connectivity of the support growth and of CLFIND; `None` = 8 in 2D, 26 in 3D.
    pub connectivity: Option<u32>,
}

impl Default for SupportClumpsParams {
    fn default() -> Self {
        SupportClumpsParams {
            kappa_floor: 3e-3,
            kappa_lim: KappaLim::Floor,
            sub_peaks: SubPeaks::Drop,
            centroid: CentroidWeight::BackgroundSubtracted,
            delta: None,
            n_levels: 30,
            min_pix: None,
            variant: Variant::Idl,
            connectivity: None,
        }
    }
}

impl SupportClumpsParams {
    /// Checks the ranges: `kappa_floor` finite > 0, `delta` finite > 0 when set,
    /// `1 ≤ n_levels ≤ 10⁷`, `min_pix ≥ 1` when set, `connectivity ∈ {4, 8, 6, 18, 26}`.
    pub fn validate(&self) -> Result<()> {
        if !(self.kappa_floor.is_finite() && self.kappa_floor > 0.0) {
            return Err(Error::param(
                "kappa_floor",
                self.kappa_floor,
                "must be finite and > 0 (κ units)",
            ));
        }
        if let Some(d) = self.delta {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::param("delta", d, "must be finite and > 0 (κ units)"));
            }
        }
        if !(1..=crate::MAX_LEVELS).contains(&self.n_levels) {
            return Err(Error::param(
                "n_levels",
                self.n_levels,
                "must be in 1 … 10^7",
            ));
        }
        check_common(self.min_pix, self.connectivity)
    }
}

impl Documented for SupportClumpsParams {
    fn parameter_docs() -> Vec<ParamDoc> {
        let d = SupportClumpsParams::default();
        vec![
            ParamDoc {
                name: "kappa_floor",
                default: d.kappa_floor.to_string(),
                unit: "",
                help: "κ floor of the mask (> 0): κ_lim = kappa_floor (kappa_lim = floor) or min(kappa_floor, κ_min/2) (paper)",
            },
            ParamDoc {
                name: "kappa_lim",
                default: "floor".into(),
                unit: "",
                help: "κ_lim rule: floor (seeds = support pixels with κ ≥ kappa_floor) or paper (κ_min over support pixels with κ > 0)",
            },
            ParamDoc {
                name: "sub_peaks",
                default: "drop".into(),
                unit: "",
                help: "clumps that are not the brightest peak of a connected support component of some band: drop or keep",
            },
            ParamDoc {
                name: "centroid",
                default: "background_subtracted".into(),
                unit: "",
                help: "centroid weights: background_subtracted (κ − clump minimum, CUPID) or raw (κ)",
            },
            ParamDoc {
                name: "delta",
                default: "auto".into(),
                unit: "",
                help: "CLFIND level spacing in κ (> 0); auto = (κ_max − κ_lim)/n_levels",
            },
            ParamDoc {
                name: "n_levels",
                default: d.n_levels.to_string(),
                unit: "",
                help: "level intervals between κ_lim and κ_max when delta is auto (1 … 10^7)",
            },
            ParamDoc {
                name: "min_pix",
                default: "auto".into(),
                unit: "pixels",
                help: "minimum clump size (≥ 1); auto = 2 in 2D (calibrated, docs/results.md), 6 in 3D",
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

/// The `min_pix` in force for a map of `n_planes` planes: the explicit value, else
/// `SUPPORT_CLUMPS_MIN_PIX_2D` in 2D and the 3D default of `docs/methods/clumpfind.md` §11.
fn effective_min_pix(min_pix: Option<usize>, n_planes: usize) -> usize {
    min_pix.unwrap_or(if n_planes > 1 {
        default_min_pix(n_planes)
    } else {
        SUPPORT_CLUMPS_MIN_PIX_2D
    })
}

/// CLFIND on the support-connected κ map (`docs/methods/study.md` §1.1, steps 1–4;
/// [`support_mask`]), registry name `"support-clumps"`. Needs `rec.support` of the map's shape.
/// Peak position = κ-weighted centroid.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportClumps {
    params: SupportClumpsParams,
}

impl SupportClumps {
    /// A detector with validated parameters.
    pub fn new(params: SupportClumpsParams) -> Result<Self> {
        params.validate()?;
        Ok(SupportClumps { params })
    }

    /// The parameters in force.
    pub fn params(&self) -> &SupportClumpsParams {
        &self.params
    }
}

impl Documented for SupportClumps {
    fn parameter_docs() -> Vec<ParamDoc> {
        SupportClumpsParams::parameter_docs()
    }
}

impl Detector for SupportClumps {
    fn name(&self) -> &str {
        "support-clumps"
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let p = &self.params;
        [
            ("kappa_floor".into(), p.kappa_floor.to_string()),
            ("kappa_lim".into(), kappa_lim_name(p.kappa_lim).into()),
            ("sub_peaks".into(), sub_peaks_name(p.sub_peaks).into()),
            ("centroid".into(), centroid_name(p.centroid).into()),
            (
                "delta".into(),
                p.delta.map_or("auto".into(), |d| d.to_string()),
            ),
            ("n_levels".into(), p.n_levels.to_string()),
        ]
        .into_iter()
        .chain(clumpfind_parameters(p.min_pix, p.variant, p.connectivity))
        .collect()
    }

    fn detect(&self, rec: &Reconstruction) -> Result<Vec<Detection>> {
        check_planes(rec)?;
        let support = rec.support.as_ref().ok_or_else(|| {
            Error::InvalidData(
                "support-clumps needs a reconstruction with a multiresolution support \
                 (rec.support); use `clumps` or `snr-clumps` for methods without one"
                    .into(),
            )
        })?;
        let p = &self.params;
        // Structures of the sub-peak rule: the connected support components of each band, or
        // of the union support when the reconstruction carries no per-band support.
        let union_as_band;
        let per_scale = match (p.sub_peaks, rec.support_per_scale.as_ref()) {
            (SubPeaks::Keep, _) => None,
            (SubPeaks::Drop, Some(s)) => Some(s.view()),
            (SubPeaks::Drop, None) => {
                union_as_band = support.clone().insert_axis(Axis(1));
                Some(union_as_band.view())
            }
        };
        let Some(mask) = support_mask_with(
            rec.map.view(),
            support.view(),
            p.kappa_floor,
            p.kappa_lim,
            p.connectivity,
        )?
        else {
            return Ok(Vec::new());
        };
        let kappa_max = mask
            .masked
            .iter()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let delta = p
            .delta
            .unwrap_or((kappa_max - mask.kappa_lim) / p.n_levels as f64);
        let levels = if delta > 0.0 && delta.is_finite() {
            Levels::Linear {
                tlow: mask.kappa_lim,
                delta,
            }
        } else {
            // κ_max = κ_lim: a single level.
            Levels::Explicit(vec![mask.kappa_lim])
        };
        let mut params = ClumpFindParams::new(levels, effective_min_pix(p.min_pix, rec.n_planes()));
        params.variant = p.variant;
        params.connectivity = p.connectivity;
        params.centroid_weight = p.centroid;
        let mut result = clumpfind_planes(&rec.map, Some(&mask.keep), &params)?;
        if let Some(per_scale) = per_scale {
            let owns = structure_peaks(&result, rec.map.view(), per_scale, p.connectivity)?;
            let mut keep = owns.into_iter();
            result.clumps.retain(|_| keep.next().unwrap_or(false));
        }
        Ok(detections_from_clumps(&result, rec))
    }
}

fn kappa_lim_name(v: KappaLim) -> &'static str {
    match v {
        KappaLim::Floor => "floor",
        KappaLim::Paper => "paper",
    }
}

fn sub_peaks_name(v: SubPeaks) -> &'static str {
    match v {
        SubPeaks::Drop => "drop",
        SubPeaks::Keep => "keep",
    }
}

fn centroid_name(v: CentroidWeight) -> &'static str {
    match v {
        CentroidWeight::Raw => "raw",
        CentroidWeight::BackgroundSubtracted => "background_subtracted",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array3;
    use wlmap_core::{Plane, Quantity};

    fn kappa_rec(with_support: bool) -> Reconstruction {
        // Two κ bumps; only the first is in the support. A weak positive background of
        // 2.9e-3 everywhere (below κ_lim = 3e-3) keeps the bumps apart.
        let map = Array3::from_shape_fn((1, 32, 32), |(_, y, x)| {
            let g = |x0: f64, y0: f64, a: f64| {
                let r2 = (x as f64 - x0).powi(2) + (y as f64 - y0).powi(2);
                a * (-r2 / (2.0 * 2.0 * 2.0)).exp()
            };
            2.9e-3 + g(10.0, 12.0, 0.05) + g(26.0, 26.0, 0.04)
        });
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 3.0,
            }],
            map,
        );
        if with_support {
            let mut s = Array3::from_elem((1, 32, 32), false);
            for y in 11..14 {
                for x in 9..12 {
                    s[[0, y, x]] = true;
                }
            }
            rec.support = Some(s);
        }
        rec
    }

    #[test]
    fn only_support_connected_bumps_are_detected() {
        let d = SupportClumps::new(SupportClumpsParams::default()).unwrap();
        let found = d.detect(&kappa_rec(true)).unwrap();
        assert_eq!(found.len(), 1);
        let f = &found[0];
        // The clump is the pixels of bump 1 with g ≥ 1e-4 (κ ≥ κ_lim = 3e-3 over the 2.9e-3
        // background), symmetric about (10, 12). Bump 2's tail there is ≲ 0.04 e^{−196/8}
        // ≈ 1e-12, shifting the centroid by ≲ 1e-12 × 10 px / Σκ (≈ 1.7): far below 1e-9.
        assert!((f.x - 10.0).abs() < 1e-9 && (f.y - 12.0).abs() < 1e-9);
        assert!(f.plane.is_none() && f.z.is_none());
        assert!((f.peak - (0.05 + 2.9e-3)).abs() < 1e-15);
    }

    #[test]
    fn clfind_on_the_hand_built_mask_gives_the_hand_worked_clumps() {
        // Step 4 on the fixture of `support_mask` (κ in 10⁻³ below): kept pixels
        // {(3,1) 10, (2,1) 8, (1,2) 4, (2,2) 3, (0,3) 5} and {(4,5) 7, (5,4) 6, (5,5) 3.5};
        // ΔT = (10 − 3)/30 separates every distinct value. Descending: (3,1) starts A; (2,1)
        // joins A; (4,5) starts B; (5,4) joins B; (0,3) starts C (its neighbour (1,2) = 4 is
        // lower); (1,2) touches A via (2,1) and C via (0,3): R_old measures from the neighbour,
        // |peak A − (0,3)|² = 13 > |peak C − (0,3)|² = 0, so only C is a candidate → C;
        // (5,5) → B; (2,2) = κ_lim: R_old finds C at (1,2) then A at (2,1) (1 < 8) and (3,1)
        // (0) → A.
        let (kappa, support) = crate::support_mask::hand_built_fixture();
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 3.0,
            }],
            kappa.insert_axis(ndarray::Axis(0)),
        );
        rec.support = Some(support.insert_axis(ndarray::Axis(0)));
        // The pipeline before docs/results.md §7: every clump, raw κ-weighted centroids, the
        // paper's κ_lim (here κ_min = 6e-3, so both rules give 3e-3).
        let old = SupportClumps::new(SupportClumpsParams {
            min_pix: Some(1),
            kappa_lim: KappaLim::Paper,
            sub_peaks: SubPeaks::Keep,
            centroid: CentroidWeight::Raw,
            ..Default::default()
        })
        .unwrap();
        let found = old.detect(&rec).unwrap();
        let want = [
            (0.010, 3, 52.0 / 21.0, 24.0 / 21.0),
            (0.007, 3, 75.5 / 16.5, 76.5 / 16.5),
            (0.005, 2, 4.0 / 9.0, 23.0 / 9.0),
        ];
        assert_eq!(found.len(), want.len());
        for (f, &(peak, npix, x, y)) in found.iter().zip(&want) {
            assert_eq!(f.peak, peak);
            assert_eq!(f.npix, npix);
            // Ratios of sums of a few κ values: rounding ≲ 1e-15 relative.
            assert!((f.x - x).abs() < 1e-12 && (f.y - y).abs() < 1e-12, "{f:?}");
        }
        // The defaults: C (peak 5e-3 at (0, 3)) holds the brightest pixel of no support
        // structure (the two structures are {(2, 1), (3, 1)}, brightest (3, 1) in A, and
        // {(5, 4), (6, 4)}, brightest (5, 4) = 6e-3 in B), so it is a sub-peak and dropped.
        // Centroids are background subtracted: A = {(3,1) 10, (2,1) 8, (2,2) 3} has minimum 3,
        // weights 7, 5, 0 → (3·7 + 2·5)/12, (1·12)/12; B = {(4,5) 7, (5,4) 6, (5,5) 3.5},
        // weights 3.5, 2.5, 0 → (4·3.5 + 5·2.5)/6, (5·3.5 + 4·2.5)/6.
        let new = SupportClumps::new(SupportClumpsParams {
            min_pix: Some(1),
            ..Default::default()
        })
        .unwrap();
        let found = new.detect(&rec).unwrap();
        let want = [
            (0.010, 3, 31.0 / 12.0, 1.0),
            (0.007, 3, 26.5 / 6.0, 27.5 / 6.0),
        ];
        assert_eq!(found.len(), want.len());
        for (f, &(peak, npix, x, y)) in found.iter().zip(&want) {
            assert_eq!(f.peak, peak);
            assert_eq!(f.npix, npix);
            assert!((f.x - x).abs() < 1e-12 && (f.y - y).abs() < 1e-12, "{f:?}");
        }
    }

    #[test]
    fn the_2d_default_rejects_single_pixel_clumps_only() {
        // A lone support pixel (a finest-scale spike) and a two-pixel pair on a zero
        // background; κ_min = 0.04 → κ_lim = 3e-3, so the kept pixels are exactly these three.
        let mut map = Array3::zeros((1, 32, 32));
        let mut s = Array3::from_elem((1, 32, 32), false);
        for (y, x, v) in [(5, 5, 0.05), (20, 20, 0.05), (20, 21, 0.04)] {
            map[[0, y, x]] = v;
            s[[0, y, x]] = true;
        }
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: 3.0,
            }],
            map,
        );
        rec.support = Some(s);
        let found = SupportClumps::new(SupportClumpsParams::default())
            .unwrap()
            .detect(&rec)
            .unwrap();
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].npix, 2);
        let all = SupportClumps::new(SupportClumpsParams {
            min_pix: Some(1),
            ..Default::default()
        })
        .unwrap()
        .detect(&rec)
        .unwrap();
        assert_eq!(all.len(), 2);
        assert_eq!(effective_min_pix(None, 1), SUPPORT_CLUMPS_MIN_PIX_2D);
        assert_eq!(effective_min_pix(None, 20), default_min_pix(20));
        assert_eq!(effective_min_pix(Some(7), 1), 7);
    }

    #[test]
    fn a_missing_or_misshapen_support_is_an_error() {
        let d = SupportClumps::new(SupportClumpsParams::default()).unwrap();
        assert!(matches!(
            d.detect(&kappa_rec(false)),
            Err(Error::InvalidData(_))
        ));
        let mut rec = kappa_rec(true);
        rec.support = Some(Array3::from_elem((1, 32, 31), true));
        assert!(matches!(d.detect(&rec), Err(Error::Shape(_))));
    }

    #[test]
    fn an_empty_support_gives_no_detection() {
        let d = SupportClumps::new(SupportClumpsParams::default()).unwrap();
        let mut rec = kappa_rec(true);
        rec.support = Some(Array3::from_elem((1, 32, 32), false));
        assert!(d.detect(&rec).unwrap().is_empty());
    }

    #[test]
    fn invalid_parameters_are_rejected_by_name() {
        for (p, name) in [
            (
                SupportClumpsParams {
                    kappa_floor: 0.0,
                    ..Default::default()
                },
                "kappa_floor",
            ),
            (
                SupportClumpsParams {
                    delta: Some(-1.0),
                    ..Default::default()
                },
                "delta",
            ),
            (
                SupportClumpsParams {
                    n_levels: 0,
                    ..Default::default()
                },
                "n_levels",
            ),
            (
                SupportClumpsParams {
                    connectivity: Some(3),
                    ..Default::default()
                },
                "connectivity",
            ),
        ] {
            assert!(matches!(
                SupportClumps::new(p),
                Err(Error::InvalidParameter { name: n, .. }) if n == name
            ));
        }
    }

    #[test]
    fn parameters_deserialise_with_defaults() {
        let p: SupportClumpsParams = serde_json::from_str(r#"{"min_pix": 8}"#).unwrap();
        assert_eq!(p.min_pix, Some(8));
        assert_eq!(p.kappa_floor, 3e-3);
        assert!(serde_json::from_str::<SupportClumpsParams>(r#"{"kappa": 1}"#).is_err());
        assert_eq!(p.kappa_lim, KappaLim::Floor);
        assert_eq!(p.sub_peaks, SubPeaks::Drop);
        assert_eq!(p.centroid, CentroidWeight::BackgroundSubtracted);
        let old: SupportClumpsParams = serde_json::from_str(
            r#"{"kappa_lim": "paper", "sub_peaks": "keep", "centroid": "raw"}"#,
        )
        .unwrap();
        assert_eq!(
            (old.kappa_lim, old.sub_peaks, old.centroid),
            (KappaLim::Paper, SubPeaks::Keep, CentroidWeight::Raw)
        );
        assert!(serde_json::from_str::<SupportClumpsParams>(r#"{"sub_peaks": "merge"}"#).is_err());
        assert_eq!(SupportClumpsParams::parameter_docs().len(), 9);
    }
}
