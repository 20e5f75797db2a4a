//! Parameters of ClumpFind (`docs/methods/clumpfind.md` §3, §9, §11).

use crate::Levels;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// How a group touching several older clumps is shared out (`docs/methods/clumpfind.md` §2, §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Williams, de Geus & Blitz (1994) as published: the touching clumps grow into the group one
    /// layer of pixels at a time (friends of friends); groups first seen at the lowest level are
    /// dropped, so a peak must reach T_low + ΔT. CUPID's default (`IDLAlg = 0`).
    Apj,
    /// Williams' IDL `clfind` rule as CUPID implements it (`IDLAlg = 1`): each pixel goes to the
    /// nearest peak among the touching clumps; T_low itself is the peak threshold. Project
    /// default (`docs/methods/clumpfind.md` §11).
    #[default]
    Idl,
}

/// How ties in "which older clump is this pixel next to" are settled (`docs/methods/clumpfind.md`
/// §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TieBreak {
    /// CUPID's rule: distances measured from the neighbour being examined. Needed for
    /// pixel-exact parity with CUPID.
    #[default]
    CupidExact,
    /// Distances measured from the pixel itself; scientifically equivalent, not CUPID-exact.
    Natural,
}

/// Weights of the reported centroid (`docs/methods/clumpfind.md` §10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CentroidWeight {
    /// w = v (the study's "density/convergence-weighted centroid"); needs T_low > 0.
    #[default]
    Raw,
    /// w = v − min over the clump (CUPID's default); if every pixel has the same value the
    /// weights are uniform.
    BackgroundSubtracted,
}

/// The data-dependent configuration checks CUPID applies (`docs/methods/clumpfind.md` §3), used
/// only by the parity preset [`ClumpFindParams::cupid`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CupidChecks {
    /// The noise RMS given to CUPID; when set it must lie in (0, max |data|).
    pub rms: Option<f64>,
}

/// Parameters of [`clumpfind_2d`](crate::clumpfind_2d) / [`clumpfind_3d`](crate::clumpfind_3d).
///
/// `levels` and `min_pix` are required (`docs/methods/clumpfind.md` §11: there is no safe default);
/// the other fields default to the project choices of `docs/methods/clumpfind.md` §3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpFindParams {
    /// Contour levels.
    pub levels: Levels,
    /// Clumps with fewer pixels are rejected (≥ 1).
    pub min_pix: usize,
    /// Split rule; default [`Variant::Idl`].
    #[serde(default)]
    pub variant: Variant,
    /// Neighbour count: 4 or 8 for 2D maps, 6, 18 or 26 for 3D cubes ("neighbours may differ by
    /// ±1 on at most n axes", n = 1 … ndim). `None` = all (8 in 2D, 26 in 3D).
    #[serde(default)]
    pub connectivity: Option<u32>,
    /// Keep clumps that contain a boundary pixel (default true).
    #[serde(default = "default_true")]
    pub allow_edge: bool,
    /// Reject clumps whose bounding box is one pixel wide on some axis (default false; CUPID
    /// does this).
    #[serde(default)]
    pub reject_thin: bool,
    /// CUPID's MaxBad: drop a clump if more than this fraction of its pixels have a masked
    /// axis-0 (x) neighbour. `None` (default) disables it; parity only.
    #[serde(default)]
    pub max_bad: Option<f64>,
    /// Tie-break of the "which older clump" rule; default [`TieBreak::CupidExact`].
    #[serde(default)]
    pub tie_break: TieBreak,
    /// Centroid weights; default [`CentroidWeight::Raw`].
    #[serde(default)]
    pub centroid_weight: CentroidWeight,
    /// Apply CUPID's data-dependent checks (parity runs only); default `None`.
    #[serde(default)]
    pub cupid_checks: Option<CupidChecks>,
}

fn default_true() -> bool {
    true
}

impl ClumpFindParams {
    /// Project defaults (`docs/methods/clumpfind.md` §3, §11): IDL split, full connectivity, edge
    /// clumps kept, no thin or MaxBad test, CUPID tie-break, raw-value centroids.
    pub fn new(levels: Levels, min_pix: usize) -> Self {
        ClumpFindParams {
            levels,
            min_pix,
            variant: Variant::Idl,
            connectivity: None,
            allow_edge: true,
            reject_thin: false,
            max_bad: None,
            tie_break: TieBreak::CupidExact,
            centroid_weight: CentroidWeight::Raw,
            cupid_checks: None,
        }
    }

    /// The CUPID-compatibility preset (`docs/methods/clumpfind.md` §3, "Tests"): linear levels, ApJ
    /// split (`IDLAlg = 0`), full connectivity, `AllowEdge = 0`, thin clumps rejected, MaxBad =
    /// 0.05, CUPID tie-break, background-subtracted centroids, and CUPID's configuration checks
    /// (T_low < max, T_low ≥ min, K ≥ 2, RMS in (0, max |data|) when given). Override the
    /// public fields for IDLAlg, NAXIS or AllowEdge. `min_pix` must be given (see
    /// [`cupid_default_min_pix`] for CUPID's beam-based default).
    pub fn cupid(tlow: f64, delta: f64, min_pix: usize, rms: Option<f64>) -> Self {
        ClumpFindParams {
            levels: Levels::Linear { tlow, delta },
            min_pix,
            variant: Variant::Apj,
            connectivity: None,
            allow_edge: false,
            reject_thin: true,
            max_bad: Some(0.05),
            tie_break: TieBreak::CupidExact,
            centroid_weight: CentroidWeight::BackgroundSubtracted,
            cupid_checks: Some(CupidChecks { rms }),
        }
    }

    /// Checks everything that does not depend on the data: the levels
    /// ([`Levels::validate`]), `min_pix ≥ 1`, `connectivity ∈ {4, 8, 6, 18, 26}`,
    /// `max_bad ∈ [0, 1]`, and T_low > 0 when centroids are raw-value weighted (weights must be
    /// positive). Errors name the parameter and its valid range.
    pub fn validate(&self) -> Result<()> {
        self.levels.validate()?;
        if self.min_pix < 1 {
            return Err(Error::param("min_pix", self.min_pix, "must be at least 1"));
        }
        if let Some(c) = self.connectivity {
            if ![4, 8, 6, 18, 26].contains(&c) {
                return Err(Error::param(
                    "connectivity",
                    c,
                    "must be 4 or 8 (2D maps) or 6, 18 or 26 (3D cubes)",
                ));
            }
        }
        if let Some(m) = self.max_bad {
            if !(0.0..=1.0).contains(&m) {
                return Err(Error::param("max_bad", m, "must be a fraction in [0, 1]"));
            }
        }
        if self.centroid_weight == CentroidWeight::Raw && self.levels.lowest() <= 0.0 {
            return Err(Error::param(
                "levels.tlow",
                self.levels.lowest(),
                "must be > 0 with centroid_weight = raw (raw-value weights must be positive); \
                 use centroid_weight = background_subtracted",
            ));
        }
        if let Some(CupidChecks { rms: Some(rms) }) = self.cupid_checks {
            if !(rms.is_finite() && rms > 0.0) {
                return Err(Error::param(
                    "cupid_checks.rms",
                    rms,
                    "must be finite and > 0",
                ));
            }
        }
        Ok(())
    }
}

/// Number of axes on which neighbours may differ for a neighbour count on an `ndim`-dimensional
/// array: 2D: 4 → 1, 8 → 2; 3D: 6 → 1, 18 → 2, 26 → 3; `None` → `ndim`.
pub fn connectivity_axes(connectivity: Option<u32>, ndim: usize) -> Result<usize> {
    match (ndim, connectivity) {
        (2 | 3, None) => Ok(ndim),
        (2, Some(4)) | (3, Some(6)) => Ok(1),
        (2, Some(8)) | (3, Some(18)) => Ok(2),
        (3, Some(26)) => Ok(3),
        (2, Some(c)) => Err(Error::param(
            "connectivity",
            c,
            "must be 4 or 8 for a 2D map",
        )),
        (3, Some(c)) => Err(Error::param(
            "connectivity",
            c,
            "must be 6, 18 or 26 for a 3D cube",
        )),
        _ => Err(Error::InvalidData(format!(
            "ClumpFind works on 2D or 3D arrays, not {ndim}D"
        ))),
    }
}

/// CUPID's default MinPix (`docs/methods/clumpfind.md` §9.1) for descending `levels` on an `ndim`
/// array with beam FWHM `fwhm` pixels per axis (CUPID: 2 on every axis, the third being VeloRes):
/// with K ≥ 2 and f = log₂(L\[K−2\]/L\[K−1\]),
/// 2D: ⌊π·F₀·F₁·f/4⌋ raised to at least 7; 3D: ⌊π·F₀·F₁·F₂·f^{1.5}/4⌋ raised to at least 16;
/// K = 1 gives 5. Undefined (error) when T_low ≤ 0.
pub fn cupid_default_min_pix(levels: &[f64], ndim: usize, fwhm: [f64; 3]) -> Result<usize> {
    let k = levels.len();
    if k == 0 {
        return Err(Error::InvalidData("no contour level".into()));
    }
    if k == 1 {
        return Ok(5);
    }
    let (lo, next) = (levels[k - 1], levels[k - 2]);
    if !(lo.is_finite() && lo > 0.0) {
        return Err(Error::param(
            "levels.tlow",
            lo,
            "CUPID's beam-based MinPix needs T_low > 0; give min_pix explicitly",
        ));
    }
    let f = (next / lo).log2();
    let (raw, floor) = match ndim {
        2 => (std::f64::consts::PI * fwhm[0] * fwhm[1] * f / 4.0, 7),
        3 => (
            std::f64::consts::PI * fwhm[0] * fwhm[1] * fwhm[2] * f.powf(1.5) / 4.0,
            16,
        ),
        _ => {
            return Err(Error::InvalidData(format!(
                "ClumpFind works on 2D or 3D arrays, not {ndim}D"
            )))
        }
    };
    Ok((raw.trunc().max(0.0) as usize).max(floor))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> ClumpFindParams {
        ClumpFindParams::new(
            Levels::Linear {
                tlow: 1.0,
                delta: 1.0,
            },
            5,
        )
    }

    fn err_name(r: Result<()>) -> String {
        match r {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("expected an invalid-parameter error, got {other:?}"),
        }
    }

    #[test]
    fn project_defaults_validate() {
        base().validate().unwrap();
        ClumpFindParams::cupid(1.0, 1.0, 5, Some(0.5))
            .validate()
            .unwrap();
    }

    #[test]
    fn bad_parameters_are_errors_naming_them() {
        let mut p = base();
        p.min_pix = 0;
        assert_eq!(err_name(p.validate()), "min_pix");
        let mut p = base();
        p.connectivity = Some(7);
        assert_eq!(err_name(p.validate()), "connectivity");
        let mut p = base();
        p.max_bad = Some(1.5);
        assert_eq!(err_name(p.validate()), "max_bad");
        let mut p = base();
        p.levels = Levels::Linear {
            tlow: 0.0,
            delta: 1.0,
        };
        assert_eq!(err_name(p.validate()), "levels.tlow");
        p.centroid_weight = CentroidWeight::BackgroundSubtracted;
        p.validate().unwrap();
    }

    #[test]
    fn connectivity_must_fit_the_dimensionality() {
        assert_eq!(connectivity_axes(None, 2).unwrap(), 2);
        assert_eq!(connectivity_axes(Some(4), 2).unwrap(), 1);
        assert_eq!(connectivity_axes(Some(18), 3).unwrap(), 2);
        assert_eq!(connectivity_axes(Some(26), 3).unwrap(), 3);
        assert!(connectivity_axes(Some(26), 2).is_err());
        assert!(connectivity_axes(Some(8), 3).is_err());
    }

    #[test]
    fn cupid_default_min_pix_follows_the_beam_formula() {
        // Levels 3, 2, 1 → f = log2(2) = 1; 2D: π·2·2/4 = 3.14 → 3 → raised to 7.
        assert_eq!(
            cupid_default_min_pix(&[3.0, 2.0, 1.0], 2, [2.0; 3]).unwrap(),
            7
        );
        // 3D with FWHM 4: π·64/4 = 50.3 → 50.
        assert_eq!(
            cupid_default_min_pix(&[3.0, 2.0, 1.0], 3, [4.0; 3]).unwrap(),
            50
        );
        assert_eq!(cupid_default_min_pix(&[1.0], 2, [2.0; 3]).unwrap(), 5);
        assert!(cupid_default_min_pix(&[1.0, 0.0], 2, [2.0; 3]).is_err());
    }

    #[test]
    fn params_deserialise_with_defaults_and_reject_unknown_keys() {
        let p: ClumpFindParams = serde_json::from_str(
            r#"{"levels": {"linear": {"tlow": 1.0, "delta": 1.0}}, "min_pix": 5}"#,
        )
        .unwrap();
        assert_eq!(p, base());
        let e = serde_json::from_str::<ClumpFindParams>(
            r#"{"levels": {"explicit": [1.0]}, "min_pix": 5, "colour": 1}"#,
        );
        assert!(e.is_err());
    }
}
