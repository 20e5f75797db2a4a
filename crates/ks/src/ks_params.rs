//! Parameters of the Kaiser–Squires + Gaussian reconstruction.

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};
use wlmap_fourier::{NyquistPolicy, PadPlacement, SmoothBorder, FWHM_PER_SIGMA};

/// Default Gaussian σ in arcmin when neither `smoothing_arcmin` nor `fwhm_arcmin` is given: the
/// spec's default σ = 2 pixels on the paper's 1′ grid (`docs/methods/reconstruction-2d.md` §3).
pub const DEFAULT_SMOOTHING_ARCMIN: f64 = 2.0;

/// Parameters of [`crate::KsGaussian`] (TOML / `--set` keys in snake_case).
///
/// The smoothing scale is given either as the Gaussian σ (`smoothing_arcmin`) or as its FWHM
/// (`fwhm_arcmin`, σ = FWHM/2.35482), never both; with neither, σ = 2′
/// ([`DEFAULT_SMOOTHING_ARCMIN`]). It is converted to pixels with the survey grid's pixel size
/// at plan time (σ_pix = σ_arcmin/θ_pix). A scale of 0 means no smoothing: plain
/// Kaiser–Squires, as lenspack's `ks93` (with `nyquist = "zero_p2"` for lenspack's Nyquist
/// treatment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KsParams {
    /// Gaussian σ of the smoothing kernel exp(−r²/2σ²), arcmin (≥ 0; 0 = plain KS). Default:
    /// 2′ if `fwhm_arcmin` is not given either.
    pub smoothing_arcmin: Option<f64>,
    /// Alternative to `smoothing_arcmin`: the kernel's FWHM in arcmin (≥ 0; 0 = plain KS).
    pub fwhm_arcmin: Option<f64>,
    /// Nyquist policy of the KS inversion: `"complex"` (default, unitary) or `"zero_p2"`
    /// (lenspack/Sparse2D compatibility).
    pub nyquist: NyquistPolicy,
    /// Border of the smoothing: `"periodic"` (default, consistent with the periodic KS map) or
    /// `"symmetric"` (half-sample reflection, scipy `mode='reflect'`).
    pub border: SmoothBorder,
    /// Optional zero padding of the KS inversion to an FFT grid `[py, px]` ≥ the map shape.
    /// Default none. Padding breaks unitarity (the noise σ is then computed exactly for the
    /// map centre, see [`crate::smoothed_noise_factor`]).
    pub pad: Option<[usize; 2]>,
    /// Placement of the map inside the padded grid: `"corner"` (default) or `"centred"`.
    pub pad_placement: PadPlacement,
}

impl Default for KsParams {
    fn default() -> Self {
        KsParams {
            smoothing_arcmin: None,
            fwhm_arcmin: None,
            nyquist: NyquistPolicy::Complex,
            border: SmoothBorder::Periodic,
            pad: None,
            pad_placement: PadPlacement::Corner,
        }
    }
}

impl KsParams {
    /// Checks every key: σ or FWHM finite and ≥ 0, not both, padding sizes ≥ 1 (that the
    /// padding is at least the map shape is checked at plan time, when the grid is known).
    pub fn validate(&self) -> Result<()> {
        if let (Some(_), Some(f)) = (self.smoothing_arcmin, self.fwhm_arcmin) {
            return Err(Error::param(
                "fwhm_arcmin",
                f,
                "give either smoothing_arcmin (Gaussian σ) or fwhm_arcmin, not both",
            ));
        }
        if let Some(s) = self.smoothing_arcmin {
            if !(s.is_finite() && s >= 0.0) {
                return Err(Error::param(
                    "smoothing_arcmin",
                    s,
                    "Gaussian σ must be finite and ≥ 0 (arcmin; 0 = plain Kaiser–Squires)",
                ));
            }
        }
        if let Some(f) = self.fwhm_arcmin {
            if !(f.is_finite() && f >= 0.0) {
                return Err(Error::param(
                    "fwhm_arcmin",
                    f,
                    "FWHM must be finite and ≥ 0 (arcmin; 0 = plain Kaiser–Squires)",
                ));
            }
        }
        if let Some([py, px]) = self.pad {
            if py == 0 || px == 0 {
                return Err(Error::param(
                    "pad",
                    format!("[{py}, {px}]"),
                    "padded FFT shape [py, px] must be ≥ the map shape",
                ));
            }
        }
        Ok(())
    }

    /// The Gaussian σ in arcmin in force: `smoothing_arcmin`, else `fwhm_arcmin`/2.35482,
    /// else 2′.
    pub fn sigma_arcmin(&self) -> f64 {
        match (self.smoothing_arcmin, self.fwhm_arcmin) {
            (Some(s), _) => s,
            (None, Some(f)) => f / FWHM_PER_SIGMA,
            (None, None) => DEFAULT_SMOOTHING_ARCMIN,
        }
    }
}

/// Serialised (snake_case) name of a Nyquist policy.
pub(crate) fn nyquist_name(p: NyquistPolicy) -> &'static str {
    match p {
        NyquistPolicy::Complex => "complex",
        NyquistPolicy::ZeroP2 => "zero_p2",
    }
}

/// Serialised name of a smoothing border.
pub(crate) fn border_name(b: SmoothBorder) -> &'static str {
    match b {
        SmoothBorder::Periodic => "periodic",
        SmoothBorder::Symmetric => "symmetric",
    }
}

/// Serialised name of a padding placement.
pub(crate) fn placement_name(p: PadPlacement) -> &'static str {
    match p {
        PadPlacement::Corner => "corner",
        PadPlacement::Centred => "centred",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_two_arcmin_complex_periodic_unpadded() {
        let p = KsParams::default();
        p.validate().unwrap();
        assert_eq!(p.sigma_arcmin(), 2.0);
        assert_eq!(p.nyquist, NyquistPolicy::Complex);
        assert_eq!(p.border, SmoothBorder::Periodic);
        assert_eq!(p.pad, None);
    }

    #[test]
    fn fwhm_converts_to_sigma() {
        // σ = FWHM / (2 sqrt(2 ln 2)); rounding only.
        let p = KsParams {
            fwhm_arcmin: Some(FWHM_PER_SIGMA * 1.5),
            ..KsParams::default()
        };
        assert!((p.sigma_arcmin() - 1.5).abs() < 1e-15);
    }

    #[test]
    fn toml_tables_deserialise_with_snake_case_keys() {
        let p: KsParams =
            toml::from_str("smoothing_arcmin = 3.0\nnyquist = \"zero_p2\"\nborder = \"symmetric\"")
                .unwrap();
        assert_eq!(p.smoothing_arcmin, Some(3.0));
        assert_eq!(p.nyquist, NyquistPolicy::ZeroP2);
        assert_eq!(p.border, SmoothBorder::Symmetric);
        assert!(
            toml::from_str::<KsParams>("smoothing = 3.0").is_err(),
            "unknown keys are errors"
        );
    }

    #[test]
    fn bad_parameters_name_their_key() {
        for (p, key) in [
            (
                KsParams {
                    smoothing_arcmin: Some(f64::INFINITY),
                    ..KsParams::default()
                },
                "smoothing_arcmin",
            ),
            (
                KsParams {
                    smoothing_arcmin: Some(-1.0),
                    ..KsParams::default()
                },
                "smoothing_arcmin",
            ),
            (
                KsParams {
                    smoothing_arcmin: Some(f64::NAN),
                    ..KsParams::default()
                },
                "smoothing_arcmin",
            ),
            (
                KsParams {
                    fwhm_arcmin: Some(-2.0),
                    ..KsParams::default()
                },
                "fwhm_arcmin",
            ),
            (
                KsParams {
                    smoothing_arcmin: Some(1.0),
                    fwhm_arcmin: Some(2.0),
                    ..KsParams::default()
                },
                "fwhm_arcmin",
            ),
            (
                KsParams {
                    pad: Some([0, 64]),
                    ..KsParams::default()
                },
                "pad",
            ),
        ] {
            let e = p.validate().unwrap_err();
            assert!(e.to_string().contains(&format!("`{key}`")), "{e}");
        }
    }
}
