//! MRLens parameters, the `Clean`/`Compat` presets and their validation (spec
//! `docs/methods/reconstruction-2d.md` §5.8).

use crate::fdr::FdrRule;
use crate::mem::MemSolver;
use crate::support::Detection;
use crate::NyquistPolicy;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, ParamDoc, Result};
use wlmap_starlet::{Border, NoiseNorms};

/// Which set of switches MRLens starts from (`docs/methods/reconstruction-2d.md` §5.8,
/// §5.9). Serialised as `"paper"` / `"clean"` / `"compat"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The library default (`docs/methods/reconstruction-2d.md` §5.9): the public driver's reconstruction (gen-2 synthesis,
    /// positive-only residual updates) with clean's exact noise model (periodic border, exact
    /// norms, known σ), and coefficients removed from the support as isolated set to 0.
    #[default]
    Paper,
    /// The public driver with its quirks fixed, including its reconstruction (gen-1 sum,
    /// full residual updates): the default before `docs/methods/reconstruction-2d.md` §5.9.
    Clean,
    /// Reproduces the public `wl_t2_filter` driver (Sparse2D).
    Compat,
}

/// How the noise level σ of the input κ map is obtained (`docs/methods/reconstruction-2d.md` §1.9).
/// Serialised as `"known"`, `"mad"`, `"median_residual"`, `"map_std"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseLevel {
    /// The per-component pixel noise σ of the (projected) shear data; the unitary KS maps white
    /// shear noise of σ to white κ_E noise of the same σ (clean default).
    #[default]
    Known,
    /// MAD of the finest starlet band of the κ map (gen 1, the plan's border).
    Mad,
    /// 3σ-clipped standard deviation of the κ map minus its 3×3 median.
    MedianResidual,
    /// Standard deviation of the whole κ map, signal included (compat; `wl_t2_filter` without
    /// `-g`).
    MapStd,
}

/// The synthesis `R` of the support-constrained reconstruction (`docs/methods/reconstruction-2d.md`
/// §5.6, §1.4). Serialised as `"sum"` / `"gen2"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Synthesis {
    /// Gen-1 exact inverse `c_J + Σ_j w_j` (clean).
    #[default]
    Sum,
    /// Gen-2 recursion `c ← H_j c + w_j` applied to gen-1 coefficients (Sparse2D
    /// `rec_adjoint`; compat).
    Gen2,
}

/// How the iterative reconstruction adds its correction (`docs/methods/reconstruction-2d.md` §5.6).
/// Serialised as `"full"` / `"positive_only"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResidualUpdate {
    /// `I ← I + Δ` (clean).
    #[default]
    Full,
    /// `I ← I + max(Δ, 0)` (compat).
    PositiveOnly,
}

/// What happens to a coefficient that passed the k-sigma test but was removed from the support
/// as isolated (`docs/methods/reconstruction-2d.md` §5.3). Serialised as `"keep"` / `"zero"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IsolatedCoefficients {
    /// The MEM rule of `docs/methods/reconstruction-2d.md` §5.4 keeps it unchanged
    /// (|w| ≥ kσ_b), as Sparse2D does: it survives in the map as a lone starlet atom.
    #[default]
    Keep,
    /// It is treated as not significant and set to 0 in the filtered coefficients.
    Zero,
}

/// Every user parameter of MRLens, with the paper's defaults (`MrLensParams::default()` =
/// [`MrLensParams::paper_ksigma`]`(3.0)`).
///
/// **Presets and overrides.** `preset` selects the eight switches of
/// `docs/methods/reconstruction-2d.md` §5.8 (`ks_nyquist`, `border`, `noise_norms`, `noise_level`,
/// `fdr_rule`, `mem_solver`, `synthesis`, `residual_update`). Each switch is an `Option`: `None`
/// (key absent) takes the preset's value, `Some` (key present) overrides it, whatever the preset.
/// [`MrLensParams::switches`] gives the resolved values. All other keys are identical in both
/// presets.
///
/// TOML example: `reconstructor = { name = "mrlens", k_sigma = 3.5, scales = 6 }`, or
/// `{ name = "mrlens", preset = "compat", mem_solver = "root_finder" }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MrLensParams {
    /// `"clean"` (default) or `"compat"`.
    pub preset: Preset,
    /// N_s: starlet bands including the coarse plane (paper: 6, i.e. 5 wavelet planes);
    /// needs `2 ≤ scales` and `2^(scales−1) < min(nx, ny)`.
    pub scales: usize,
    /// `"k_sigma"` (paper) or `"fdr"`.
    pub detection: Detection,
    /// k of the k-sigma support, the same on every band (paper: 3, 3.5 or 4); > 0.
    pub k_sigma: f64,
    /// Added to `k_sigma` on the finest band (Sparse2D's default without `-s` is 1); ≥ −k.
    pub finest_extra: f64,
    /// Only positive coefficients can be significant (`w > k σ_b`).
    pub positive_only: bool,
    /// Bands below this (0-based) are never significant and are zeroed; < scales − 1.
    pub first_detect_scale: usize,
    /// Remove isolated support pixels (`docs/methods/reconstruction-2d.md` §5.3).
    pub remove_isolated: bool,
    /// FDR level α ∈ (0, 0.5] (`detection = "fdr"`).
    pub fdr_alpha: f64,
    /// FDR growth g > 0 of the per-band level `α_b = min(α g^b, 0.5)`.
    pub fdr_growth: f64,
    /// Iterations of the support-constrained reconstruction (`docs/methods/reconstruction-2d.md`
    /// §5.6); ≥ 1.
    pub n_iter: usize,
    /// Zero the coarse plane of the filtered coefficients before reconstructing.
    pub drop_coarse: bool,
    /// Clip the final map (and the maps of the α search) at 0.
    pub positivity: bool,
    /// Multiplier of the α_b found by the search (`docs/methods/reconstruction-2d.md` §5.5);
    /// finite, ≥ 0.
    pub alpha_user: f64,
    /// Monte-Carlo noise realisations for the per-pixel band noise of masked or inhomogeneous
    /// data with a non-periodic border ([`crate::masked_noise`]; relative error of each σ_b(x)
    /// ≈ 1/√(2 N)); ≥ 16. Unused otherwise.
    pub noise_mc: usize,
    /// Master seed of those realisations (realisation r uses the wlmap-core stream
    /// `(noise_seed, 0, r, MonteCarloThresholds)`).
    pub noise_seed: u64,
    /// KS Nyquist policy (preset: `complex` clean, `zero_p2` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ks_nyquist: Option<NyquistPolicy>,
    /// Starlet border (preset: `periodic` clean, `cont` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub border: Option<Border>,
    /// Noise norms (preset: `exact` clean, `sparse2d_table` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_norms: Option<NoiseNorms>,
    /// Noise level σ (preset: `known` clean, `map_std` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_level: Option<NoiseLevel>,
    /// FDR rule (preset: `textbook` clean, `sparse2d_compat` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fdr_rule: Option<FdrRule>,
    /// MEM solver (preset: `root_finder` clean, `bisection` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mem_solver: Option<MemSolver>,
    /// Synthesis R (preset: `sum` clean, `gen2` compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub synthesis: Option<Synthesis>,
    /// Residual update (preset: `positive_only` paper and compat, `full` clean).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_update: Option<ResidualUpdate>,
    /// What the filtered coefficients of support pixels removed as isolated become (preset:
    /// `zero` paper, `keep` clean and compat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isolated_coefficients: Option<IsolatedCoefficients>,
}

impl Default for MrLensParams {
    fn default() -> Self {
        Self::paper_ksigma(3.0)
    }
}

/// The preset switches with every value resolved (`docs/methods/reconstruction-2d.md` §5.8 table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switches {
    /// KS Nyquist policy.
    pub ks_nyquist: NyquistPolicy,
    /// Starlet border.
    pub border: Border,
    /// Noise norms.
    pub noise_norms: NoiseNorms,
    /// Noise level estimator.
    pub noise_level: NoiseLevel,
    /// FDR rule.
    pub fdr_rule: FdrRule,
    /// MEM solver.
    pub mem_solver: MemSolver,
    /// Synthesis R.
    pub synthesis: Synthesis,
    /// Residual update.
    pub residual_update: ResidualUpdate,
    /// Coefficients of removed isolated support pixels.
    pub isolated_coefficients: IsolatedCoefficients,
}

impl Preset {
    /// The switches this preset sets (`docs/methods/reconstruction-2d.md` §5.8).
    pub fn switches(self) -> Switches {
        match self {
            Preset::Paper => Switches {
                synthesis: Synthesis::Gen2,
                residual_update: ResidualUpdate::PositiveOnly,
                isolated_coefficients: IsolatedCoefficients::Zero,
                ..Preset::Clean.switches()
            },
            Preset::Clean => Switches {
                ks_nyquist: NyquistPolicy::Complex,
                border: Border::Periodic,
                noise_norms: NoiseNorms::Exact,
                noise_level: NoiseLevel::Known,
                fdr_rule: FdrRule::Textbook,
                mem_solver: MemSolver::RootFinder,
                synthesis: Synthesis::Sum,
                residual_update: ResidualUpdate::Full,
                isolated_coefficients: IsolatedCoefficients::Keep,
            },
            Preset::Compat => Switches {
                ks_nyquist: NyquistPolicy::ZeroP2,
                border: Border::Cont,
                noise_norms: NoiseNorms::Sparse2dTable,
                noise_level: NoiseLevel::MapStd,
                fdr_rule: FdrRule::Sparse2dCompat,
                mem_solver: MemSolver::Bisection,
                synthesis: Synthesis::Gen2,
                residual_update: ResidualUpdate::PositiveOnly,
                isolated_coefficients: IsolatedCoefficients::Keep,
            },
        }
    }
}

impl MrLensParams {
    /// The paper's configuration (`docs/methods/reconstruction-2d.md` §5.8 `paper_ksigma(k)`): N_s
    /// = 6, k-sigma with the same `k` on every band, isolated-pixel removal on, `Paper` switches
    /// (§5.9), 10 iterations.
    pub fn paper_ksigma(k: f64) -> Self {
        MrLensParams {
            preset: Preset::Paper,
            scales: 6,
            detection: Detection::KSigma,
            k_sigma: k,
            finest_extra: 0.0,
            positive_only: false,
            first_detect_scale: 0,
            remove_isolated: true,
            fdr_alpha: 0.05,
            fdr_growth: 2.0,
            n_iter: 10,
            drop_coarse: false,
            positivity: false,
            alpha_user: 1.0,
            noise_mc: 400,
            noise_seed: 0,
            ks_nyquist: None,
            border: None,
            noise_norms: None,
            noise_level: None,
            fdr_rule: None,
            mem_solver: None,
            synthesis: None,
            residual_update: None,
            isolated_coefficients: None,
        }
    }

    /// The peak-count literature's driver settings (`docs/methods/reconstruction-2d.md` §5.8
    /// `camelus_fdr()`): N_s = 5, FDR with α = 0.05 and growth 2, isolated-pixel removal on,
    /// `Compat` switches.
    pub fn camelus_fdr() -> Self {
        MrLensParams {
            preset: Preset::Compat,
            scales: 5,
            detection: Detection::Fdr,
            ..Self::paper_ksigma(3.0)
        }
    }

    /// The switches in force: each `Some` override, else the preset's value.
    pub fn switches(&self) -> Switches {
        let p = self.preset.switches();
        Switches {
            ks_nyquist: self.ks_nyquist.unwrap_or(p.ks_nyquist),
            border: self.border.unwrap_or(p.border),
            noise_norms: self.noise_norms.unwrap_or(p.noise_norms),
            noise_level: self.noise_level.unwrap_or(p.noise_level),
            fdr_rule: self.fdr_rule.unwrap_or(p.fdr_rule),
            mem_solver: self.mem_solver.unwrap_or(p.mem_solver),
            synthesis: self.synthesis.unwrap_or(p.synthesis),
            residual_update: self.residual_update.unwrap_or(p.residual_update),
            isolated_coefficients: self
                .isolated_coefficients
                .unwrap_or(p.isolated_coefficients),
        }
    }

    /// Checks every range that does not need the grid (the grid check of `scales`,
    /// `2^(scales−1) < min(nx, ny)`, is made by `plan`). Errors name the key and its range.
    pub fn validate(&self) -> Result<()> {
        if self.scales < 2 {
            return Err(Error::param(
                "scales",
                self.scales,
                "must be ≥ 2 (starlet bands including the coarse plane; also 2^(scales−1) < grid size)",
            ));
        }
        if self.scales > 31 {
            return Err(Error::param(
                "scales",
                self.scales,
                "must be ≤ 31 and satisfy 2^(scales−1) < grid size",
            ));
        }
        if !(self.k_sigma.is_finite() && self.k_sigma > 0.0) {
            return Err(Error::param(
                "k_sigma",
                self.k_sigma,
                "must be finite and > 0",
            ));
        }
        if !(self.finest_extra.is_finite() && self.k_sigma + self.finest_extra > 0.0) {
            return Err(Error::param(
                "finest_extra",
                self.finest_extra,
                "must be finite with k_sigma + finest_extra > 0",
            ));
        }
        if self.first_detect_scale >= self.scales - 1 {
            return Err(Error::param(
                "first_detect_scale",
                self.first_detect_scale,
                &format!(
                    "must be < scales − 1 = {} (at least one wavelet band must be tested)",
                    self.scales - 1
                ),
            ));
        }
        if !(self.fdr_alpha > 0.0 && self.fdr_alpha <= 0.5) {
            return Err(Error::param(
                "fdr_alpha",
                self.fdr_alpha,
                "must be in (0, 0.5]",
            ));
        }
        if !(self.fdr_growth.is_finite() && self.fdr_growth > 0.0) {
            return Err(Error::param(
                "fdr_growth",
                self.fdr_growth,
                "must be finite and > 0",
            ));
        }
        if self.n_iter < 1 {
            return Err(Error::param("n_iter", self.n_iter, "must be ≥ 1"));
        }
        if self.noise_mc < 16 {
            return Err(Error::param(
                "noise_mc",
                self.noise_mc,
                "must be ≥ 16 (Monte-Carlo realisations of the per-pixel band noise)",
            ));
        }
        if !(self.alpha_user.is_finite() && self.alpha_user >= 0.0) {
            return Err(Error::param(
                "alpha_user",
                self.alpha_user,
                "must be finite and ≥ 0",
            ));
        }
        let sw = self.switches();
        if sw.noise_norms == NoiseNorms::Sparse2dTable
            && self.scales > wlmap_starlet::SPARSE2D_GEN1_NORMS.len()
        {
            return Err(Error::param(
                "scales",
                self.scales,
                "the Sparse2D noise table (noise_norms = \"sparse2d_table\") covers at most 7 bands",
            ));
        }
        Ok(())
    }

    /// `(key, value)` of every parameter, switches resolved, for manifests and headers.
    pub fn to_pairs(&self) -> Vec<(String, String)> {
        let sw = self.switches();
        let kv = |k: &str, v: String| (k.to_string(), v);
        vec![
            kv("preset", preset_name(self.preset).into()),
            kv("scales", self.scales.to_string()),
            kv("detection", detection_name(self.detection).into()),
            kv("k_sigma", self.k_sigma.to_string()),
            kv("finest_extra", self.finest_extra.to_string()),
            kv("positive_only", self.positive_only.to_string()),
            kv("first_detect_scale", self.first_detect_scale.to_string()),
            kv("remove_isolated", self.remove_isolated.to_string()),
            kv("fdr_alpha", self.fdr_alpha.to_string()),
            kv("fdr_growth", self.fdr_growth.to_string()),
            kv("n_iter", self.n_iter.to_string()),
            kv("drop_coarse", self.drop_coarse.to_string()),
            kv("positivity", self.positivity.to_string()),
            kv("alpha_user", self.alpha_user.to_string()),
            kv("noise_mc", self.noise_mc.to_string()),
            kv("noise_seed", self.noise_seed.to_string()),
            kv("ks_nyquist", nyquist_name(sw.ks_nyquist).into()),
            kv("border", border_name(sw.border).into()),
            kv("noise_norms", noise_norms_name(sw.noise_norms).into()),
            kv("noise_level", noise_level_name(sw.noise_level).into()),
            kv("fdr_rule", fdr_rule_name(sw.fdr_rule).into()),
            kv("mem_solver", mem_solver_name(sw.mem_solver).into()),
            kv("synthesis", synthesis_name(sw.synthesis).into()),
            kv(
                "residual_update",
                residual_update_name(sw.residual_update).into(),
            ),
            kv(
                "isolated_coefficients",
                isolated_coefficients_name(sw.isolated_coefficients).into(),
            ),
        ]
    }

    /// Documentation of every key (for `wlmap methods`).
    pub fn docs() -> Vec<ParamDoc> {
        let d = Self::default();
        let pd = |name, default: String, unit, help| ParamDoc {
            name,
            default,
            unit,
            help,
        };
        vec![
            pd("preset", "paper".into(), "", "switch set: \"paper\" (library default, docs/methods/reconstruction-2d.md §5.9), \"clean\" (the default before §5.9) or \"compat\" (reproduces Sparse2D wl_t2_filter); the nine switch keys below override it one by one (their defaults are listed as paper | clean | compat)"),
            pd("scales", d.scales.to_string(), "", "starlet bands N_s including the coarse plane (paper: 6); 2 ≤ scales, 2^(scales−1) < min(nx, ny)"),
            pd("detection", "k_sigma".into(), "", "multiresolution support rule: \"k_sigma\" (paper) or \"fdr\""),
            pd("k_sigma", d.k_sigma.to_string(), "σ", "k of the k-sigma support, same on every band (paper: 3, 3.5, 4); > 0"),
            pd("finest_extra", d.finest_extra.to_string(), "σ", "added to k_sigma on the finest band; k_sigma + finest_extra > 0"),
            pd("positive_only", d.positive_only.to_string(), "", "only positive coefficients can be significant"),
            pd("first_detect_scale", d.first_detect_scale.to_string(), "", "bands below this (0-based) are never significant and are zeroed; < scales − 1"),
            pd("remove_isolated", d.remove_isolated.to_string(), "", "remove isolated support pixels"),
            pd("fdr_alpha", d.fdr_alpha.to_string(), "", "FDR level α in (0, 0.5] (detection = \"fdr\")"),
            pd("fdr_growth", d.fdr_growth.to_string(), "", "FDR growth g > 0: α_b = min(α g^b, 0.5)"),
            pd("n_iter", d.n_iter.to_string(), "", "iterations of the support-constrained reconstruction; ≥ 1"),
            pd("drop_coarse", d.drop_coarse.to_string(), "", "zero the coarse plane of the filtered coefficients"),
            pd("positivity", d.positivity.to_string(), "", "clip the map at 0 (final map and the α search)"),
            pd("alpha_user", d.alpha_user.to_string(), "", "multiplier of the α_b found by the search; ≥ 0"),
            pd("noise_mc", d.noise_mc.to_string(), "", "Monte-Carlo realisations of the per-pixel band noise (masks or per-pixel σ with a non-periodic border); ≥ 16"),
            pd("noise_seed", d.noise_seed.to_string(), "", "master seed of those Monte-Carlo realisations"),
            pd("ks_nyquist", "preset (complex | complex | zero_p2)".into(), "", "Kaiser–Squires Nyquist policy: \"complex\" or \"zero_p2\""),
            pd("border", "preset (periodic | periodic | cont)".into(), "", "starlet border: \"cont\", \"mirror\", \"periodic\", \"zero\", \"symmetric\""),
            pd("noise_norms", "preset (exact | exact | sparse2d_table)".into(), "", "band noise norms: \"exact\" or \"sparse2d_table\" (≤ 7 bands)"),
            pd("noise_level", "preset (known | known | map_std)".into(), "", "σ of the κ map: \"known\", \"mad\", \"median_residual\", \"map_std\""),
            pd("fdr_rule", "preset (textbook | textbook | sparse2d_compat)".into(), "", "Benjamini–Hochberg variant: \"textbook\" or \"sparse2d_compat\""),
            pd("mem_solver", "preset (root_finder | root_finder | bisection)".into(), "", "MEM root solver: \"root_finder\" (1e-10) or \"bisection\" ([0, y+3], width 1e-3)"),
            pd("synthesis", "preset (gen2 | sum | gen2)".into(), "", "synthesis of the iterative reconstruction: \"sum\" or \"gen2\""),
            pd("residual_update", "preset (positive_only | full | positive_only)".into(), "", "residual update: \"full\" or \"positive_only\""),
            pd("isolated_coefficients", "preset (zero | keep | keep)".into(), "", "coefficients of support pixels removed as isolated: \"zero\" or \"keep\" (unchanged, as Sparse2D)"),
        ]
    }
}

fn preset_name(v: Preset) -> &'static str {
    match v {
        Preset::Paper => "paper",
        Preset::Clean => "clean",
        Preset::Compat => "compat",
    }
}
fn detection_name(v: Detection) -> &'static str {
    match v {
        Detection::KSigma => "k_sigma",
        Detection::Fdr => "fdr",
    }
}
fn nyquist_name(v: NyquistPolicy) -> &'static str {
    match v {
        NyquistPolicy::Complex => "complex",
        NyquistPolicy::ZeroP2 => "zero_p2",
    }
}
fn border_name(v: Border) -> &'static str {
    match v {
        Border::Cont => "cont",
        Border::Mirror => "mirror",
        Border::Periodic => "periodic",
        Border::Zero => "zero",
        Border::Symmetric => "symmetric",
    }
}
fn noise_norms_name(v: NoiseNorms) -> &'static str {
    match v {
        NoiseNorms::Exact => "exact",
        NoiseNorms::Sparse2dTable => "sparse2d_table",
    }
}
fn noise_level_name(v: NoiseLevel) -> &'static str {
    match v {
        NoiseLevel::Known => "known",
        NoiseLevel::Mad => "mad",
        NoiseLevel::MedianResidual => "median_residual",
        NoiseLevel::MapStd => "map_std",
    }
}
fn fdr_rule_name(v: FdrRule) -> &'static str {
    match v {
        FdrRule::Textbook => "textbook",
        FdrRule::Sparse2dCompat => "sparse2d_compat",
    }
}
fn mem_solver_name(v: MemSolver) -> &'static str {
    match v {
        MemSolver::RootFinder => "root_finder",
        MemSolver::Bisection => "bisection",
    }
}
fn synthesis_name(v: Synthesis) -> &'static str {
    match v {
        Synthesis::Sum => "sum",
        Synthesis::Gen2 => "gen2",
    }
}
fn isolated_coefficients_name(v: IsolatedCoefficients) -> &'static str {
    match v {
        IsolatedCoefficients::Keep => "keep",
        IsolatedCoefficients::Zero => "zero",
    }
}
fn residual_update_name(v: ResidualUpdate) -> &'static str {
    match v {
        ResidualUpdate::Full => "full",
        ResidualUpdate::PositiveOnly => "positive_only",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_keys_override_the_preset_one_by_one() {
        let p: MrLensParams =
            toml::from_str("preset = \"compat\"\nmem_solver = \"root_finder\"\nk_sigma = 3.5")
                .unwrap();
        let sw = p.switches();
        assert_eq!(sw.mem_solver, MemSolver::RootFinder);
        assert_eq!(sw.border, Border::Cont);
        assert_eq!(sw.synthesis, Synthesis::Gen2);
        assert_eq!(p.k_sigma, 3.5);
        assert_eq!(p.scales, 6);
        let clean: MrLensParams = toml::from_str("border = \"cont\"").unwrap();
        assert_eq!(clean.switches().border, Border::Cont);
        assert_eq!(clean.switches().noise_norms, NoiseNorms::Exact);
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let e = toml::from_str::<MrLensParams>("k_sgima = 3.0").unwrap_err();
        assert!(e.to_string().contains("k_sgima"), "{e}");
    }

    #[test]
    fn out_of_range_values_are_rejected_naming_the_key() {
        let cases: Vec<(MrLensParams, &str)> = vec![
            (
                MrLensParams {
                    k_sigma: 0.0,
                    ..Default::default()
                },
                "k_sigma",
            ),
            (
                MrLensParams {
                    k_sigma: f64::NAN,
                    ..Default::default()
                },
                "k_sigma",
            ),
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
            (
                MrLensParams {
                    fdr_alpha: 0.6,
                    ..Default::default()
                },
                "fdr_alpha",
            ),
            (
                MrLensParams {
                    fdr_alpha: 0.0,
                    ..Default::default()
                },
                "fdr_alpha",
            ),
            (
                MrLensParams {
                    first_detect_scale: 5,
                    ..Default::default()
                },
                "first_detect_scale",
            ),
            (
                MrLensParams {
                    alpha_user: -1.0,
                    ..Default::default()
                },
                "alpha_user",
            ),
            (
                MrLensParams {
                    finest_extra: -3.0,
                    ..Default::default()
                },
                "finest_extra",
            ),
            (
                MrLensParams {
                    scales: 8,
                    preset: Preset::Compat,
                    ..Default::default()
                },
                "scales",
            ),
        ];
        for (p, key) in cases {
            let e = p.validate().unwrap_err();
            assert!(e.to_string().contains(&format!("`{key}`")), "{key}: {e}");
        }
        MrLensParams::default().validate().unwrap();
        MrLensParams::camelus_fdr().validate().unwrap();
        MrLensParams {
            fdr_alpha: 0.5,
            ..Default::default()
        }
        .validate()
        .unwrap();
    }

    #[test]
    fn pairs_list_every_parameter_once() {
        let pairs = MrLensParams::default().to_pairs();
        let docs = MrLensParams::docs();
        assert_eq!(pairs.len(), docs.len());
        for ((k, _), d) in pairs.iter().zip(&docs) {
            assert_eq!(k, d.name);
        }
        // The struct round-trips through TOML, overrides included.
        let p = MrLensParams {
            preset: Preset::Compat,
            border: Some(Border::Mirror),
            ..MrLensParams::paper_ksigma(3.5)
        };
        let back: MrLensParams = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }
}
