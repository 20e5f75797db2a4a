//! Parameters of the Wiener filter.

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Direct (Fourier-diagonal) or iterative (proximal-gradient) Wiener filtering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WienerMode {
    /// Direct for homogeneous noise, iterative for per-pixel noise (masks). `"auto"`.
    #[default]
    Auto,
    /// Direct filter κ̂_W = W κ̂_KS (`docs/methods/reconstruction-2d.md` §4.2); requires
    /// homogeneous noise. `"direct"`.
    Direct,
    /// Iterative proximal-gradient solution (`docs/methods/reconstruction-2d.md` §4.5), for masks
    /// and non-uniform noise. `"iterative"`.
    Iterative,
}

/// Where the signal power spectrum P_s comes from (`docs/methods/reconstruction-2d.md` §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumSource {
    /// Isotropic estimate from the data's KS map, P_s = max(P̂ − P_n, 0), E and B separately.
    /// `"estimated"`.
    #[default]
    Estimated,
    /// Constant P_s = `flat_amplitude` (pixel units) for k ≠ 0. `"flat"`.
    Flat,
    /// A two-column text table read from `spectrum_file` (units: `spectrum_units`).
    /// `"tabulated"`.
    Tabulated,
    /// Linear-theory C_ℓ^κκ of the survey's sources and cosmology (Limber, EH98 no-wiggle).
    /// `"theory"`.
    Theory,
}

/// Columns of a `spectrum_file`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumUnits {
    /// Multipole ℓ and the angular spectrum C_ℓ (radians², dimensionless κ); converted with
    /// `docs/methods/reconstruction-2d.md` §0: P(k) = C_ℓ/θ_pix² at ℓ = 2π|k|/θ_pix. `"ell"`.
    #[default]
    Ell,
    /// |k| in cycles per pixel and P(k) in pixel units (white noise σ² has P = σ²). `"pixel"`.
    Pixel,
}

/// Interpolation of a 1D spectrum onto the 2D |k| grid (`docs/methods/reconstruction-2d.md` §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Linear in |k| between table nodes, constant beyond the ends. `"linear"`.
    #[default]
    Linear,
    /// The node at or below |k| — for the estimated spectrum the annulus index floor(|k| N)
    /// (pycs-compatible). `"nearest"`.
    Nearest,
}

/// Treatment of the k = 0 mode (`docs/methods/reconstruction-2d.md` §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DcPolicy {
    /// W(0) = 0 (KS maps have zero mean anyway). `"zero"`.
    #[default]
    Zero,
    /// W(0) = 1. `"pass_through"`.
    PassThrough,
}

/// Parameters of [`crate::Wiener`] (TOML / `--set` keys in snake_case). Defaults: automatic
/// mode, 12 iterations without early stop, the estimated spectrum, linear interpolation,
/// W(0) = 0, and for `spectrum = "theory"` σ8 = 0.8, n_s = 0.96, Ω_b = 0.044.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WienerParams {
    /// `"auto"` (default) | `"direct"` | `"iterative"`.
    pub mode: WienerMode,
    /// Iterations of the iterative solver (≥ 1; default 12, as pycs).
    pub iterations: usize,
    /// Stop the iterative solver once the relative change ‖x_{n+1} − x_n‖/‖x_{n+1}‖ falls
    /// below `tolerance` (default false: always run `iterations`).
    pub early_stop: bool,
    /// Relative-change threshold of `early_stop`, in (0, 1); default 1e-6.
    pub tolerance: f64,
    /// Signal spectrum source: `"estimated"` (default) | `"flat"` | `"tabulated"` |
    /// `"theory"`.
    pub spectrum: SpectrumSource,
    /// P_s for `spectrum = "flat"`, pixel units (> 0); required there, rejected elsewhere.
    pub flat_amplitude: Option<f64>,
    /// Path of the two-column table for `spectrum = "tabulated"`; required there, rejected
    /// elsewhere. Whitespace- or comma-separated, `#` starts a comment, x increasing.
    pub spectrum_file: Option<String>,
    /// Columns of `spectrum_file`: `"ell"` (ℓ, C_ℓ; default) or `"pixel"` (k in cycles/pixel,
    /// P(k) in pixel units).
    pub spectrum_units: SpectrumUnits,
    /// `"linear"` (default) or `"nearest"`.
    pub interpolation: Interpolation,
    /// `"zero"` (default) or `"pass_through"`.
    pub dc: DcPolicy,
    /// σ8 of the linear matter spectrum for `spectrum = "theory"` (> 0; default 0.8).
    pub theory_sigma8: f64,
    /// Primordial spectral index n_s for `spectrum = "theory"` (in (0, 2); default 0.96).
    pub theory_n_s: f64,
    /// Baryon density Ω_b for `spectrum = "theory"` (in [0, Ω_m); default 0.044).
    pub theory_omega_b: f64,
}

impl Default for WienerParams {
    fn default() -> Self {
        WienerParams {
            mode: WienerMode::Auto,
            iterations: 12,
            early_stop: false,
            tolerance: 1e-6,
            spectrum: SpectrumSource::Estimated,
            flat_amplitude: None,
            spectrum_file: None,
            spectrum_units: SpectrumUnits::Ell,
            interpolation: Interpolation::Linear,
            dc: DcPolicy::Zero,
            theory_sigma8: 0.8,
            theory_n_s: 0.96,
            theory_omega_b: 0.044,
        }
    }
}

impl WienerParams {
    /// Checks every key and their consistency with `spectrum`. (That the file exists and
    /// parses is checked by [`crate::Wiener::new`]; that Ω_b < Ω_m, at plan time.)
    pub fn validate(&self) -> Result<()> {
        if self.iterations == 0 {
            return Err(Error::param("iterations", 0, "must be ≥ 1"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::param(
                "tolerance",
                self.tolerance,
                "must be in (0, 1)",
            ));
        }
        match (self.spectrum, self.flat_amplitude) {
            (SpectrumSource::Flat, None) => {
                return Err(Error::param(
                    "flat_amplitude",
                    "none",
                    "is required with spectrum = \"flat\" (P_s in pixel units, > 0)",
                ))
            }
            (SpectrumSource::Flat, Some(a)) if !(a.is_finite() && a > 0.0) => {
                return Err(Error::param("flat_amplitude", a, "must be finite and > 0"))
            }
            (s, Some(a)) if s != SpectrumSource::Flat => {
                return Err(Error::param(
                    "flat_amplitude",
                    a,
                    "is only used with spectrum = \"flat\"",
                ))
            }
            _ => {}
        }
        match (self.spectrum, &self.spectrum_file) {
            (SpectrumSource::Tabulated, None) => {
                return Err(Error::param(
                    "spectrum_file",
                    "none",
                    "is required with spectrum = \"tabulated\" (two-column text file)",
                ))
            }
            (SpectrumSource::Tabulated, Some(f)) if f.trim().is_empty() => {
                return Err(Error::param("spectrum_file", "\"\"", "must be a file path"))
            }
            (s, Some(f)) if s != SpectrumSource::Tabulated => {
                return Err(Error::param(
                    "spectrum_file",
                    f,
                    "is only used with spectrum = \"tabulated\"",
                ))
            }
            _ => {}
        }
        if !(self.theory_sigma8.is_finite() && self.theory_sigma8 > 0.0) {
            return Err(Error::param(
                "theory_sigma8",
                self.theory_sigma8,
                "must be finite and > 0",
            ));
        }
        if !(self.theory_n_s.is_finite() && self.theory_n_s > 0.0 && self.theory_n_s < 2.0) {
            return Err(Error::param(
                "theory_n_s",
                self.theory_n_s,
                "must be in (0, 2)",
            ));
        }
        if !(self.theory_omega_b.is_finite()
            && self.theory_omega_b >= 0.0
            && self.theory_omega_b < 1.0)
        {
            return Err(Error::param(
                "theory_omega_b",
                self.theory_omega_b,
                "must be in [0, omega_m) of the survey cosmology",
            ));
        }
        Ok(())
    }
}

/// Serialised names, for `Reconstructor::parameters`.
pub(crate) fn mode_name(m: WienerMode) -> &'static str {
    match m {
        WienerMode::Auto => "auto",
        WienerMode::Direct => "direct",
        WienerMode::Iterative => "iterative",
    }
}

pub(crate) fn spectrum_name(s: SpectrumSource) -> &'static str {
    match s {
        SpectrumSource::Estimated => "estimated",
        SpectrumSource::Flat => "flat",
        SpectrumSource::Tabulated => "tabulated",
        SpectrumSource::Theory => "theory",
    }
}

pub(crate) fn units_name(u: SpectrumUnits) -> &'static str {
    match u {
        SpectrumUnits::Ell => "ell",
        SpectrumUnits::Pixel => "pixel",
    }
}

pub(crate) fn interpolation_name(i: Interpolation) -> &'static str {
    match i {
        Interpolation::Linear => "linear",
        Interpolation::Nearest => "nearest",
    }
}

pub(crate) fn dc_name(d: DcPolicy) -> &'static str {
    match d {
        DcPolicy::Zero => "zero",
        DcPolicy::PassThrough => "pass_through",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate() {
        WienerParams::default().validate().unwrap();
        assert_eq!(WienerParams::default().iterations, 12);
    }

    #[test]
    fn toml_tables_deserialise_with_snake_case_names() {
        let p: WienerParams = toml::from_str(
            "spectrum = \"flat\"\nflat_amplitude = 0.5\nmode = \"iterative\"\n\
             interpolation = \"nearest\"\ndc = \"pass_through\"\nearly_stop = true",
        )
        .unwrap();
        p.validate().unwrap();
        assert_eq!(p.spectrum, SpectrumSource::Flat);
        assert_eq!(p.mode, WienerMode::Iterative);
        assert_eq!(p.dc, DcPolicy::PassThrough);
        assert!(p.early_stop);
    }

    #[test]
    fn unknown_spectrum_name_is_an_error_naming_the_key() {
        let e = toml::from_str::<WienerParams>("spectrum = \"cosmic\"").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("spectrum") && msg.contains("cosmic"), "{msg}");
        assert!(
            toml::from_str::<WienerParams>("iters = 3").is_err(),
            "unknown keys are errors"
        );
    }

    #[test]
    fn bad_parameters_name_their_key() {
        let d = WienerParams::default;
        for (p, key) in [
            (
                WienerParams {
                    iterations: 0,
                    ..d()
                },
                "iterations",
            ),
            (
                WienerParams {
                    tolerance: 0.0,
                    ..d()
                },
                "tolerance",
            ),
            (
                WienerParams {
                    spectrum: SpectrumSource::Flat,
                    ..d()
                },
                "flat_amplitude",
            ),
            (
                WienerParams {
                    spectrum: SpectrumSource::Flat,
                    flat_amplitude: Some(-1.0),
                    ..d()
                },
                "flat_amplitude",
            ),
            (
                WienerParams {
                    flat_amplitude: Some(1.0),
                    ..d()
                },
                "flat_amplitude",
            ),
            (
                WienerParams {
                    spectrum: SpectrumSource::Tabulated,
                    ..d()
                },
                "spectrum_file",
            ),
            (
                WienerParams {
                    spectrum_file: Some("x.txt".into()),
                    ..d()
                },
                "spectrum_file",
            ),
            (
                WienerParams {
                    theory_sigma8: 0.0,
                    ..d()
                },
                "theory_sigma8",
            ),
            (
                WienerParams {
                    theory_n_s: 3.0,
                    ..d()
                },
                "theory_n_s",
            ),
            (
                WienerParams {
                    theory_omega_b: -0.1,
                    ..d()
                },
                "theory_omega_b",
            ),
        ] {
            let e = p.validate().unwrap_err();
            assert!(e.to_string().contains(&format!("`{key}`")), "{key}: {e}");
        }
    }
}
