//! GLIMPSE parameters, their defaults and validation (`docs/methods/glimpse.md` §13, §14).

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, ParamDoc, Result};

/// How the per-(plane, band) noise levels σ_{j,ℓ} of the significance test are obtained
/// (`docs/methods/glimpse.md` §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Thresholds {
    /// Analytic: σ = sqrt(M_ℓℓ) ν_j where the noise is homogeneous in every bin
    /// (`docs/methods/glimpse.md` §7.1), the exact per-pixel variance (the expectation of the
    /// Monte-Carlo estimate of `docs/methods/glimpse.md` §7.2) for per-pixel noise. `"auto"`.
    #[default]
    Auto,
    /// The same as `auto` (kept as an explicit choice). `"analytic"`.
    Analytic,
    /// Always Monte-Carlo propagation of `n_mc` noise realisations through the operator
    /// actually used (pooled per band and plane for homogeneous noise, per pixel otherwise).
    /// `"monte_carlo"`.
    MonteCarlo,
}

/// Which data-term operator the reconstruction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Operator {
    /// The line-of-sight normal matrix M = QᵀS⁻¹Q of `docs/methods/glimpse.md` §5 whenever its
    /// conditions hold (periodic grid, `Complex` KS, homogeneous noise in every bin), the FFT
    /// operator otherwise. `"auto"`.
    #[default]
    Auto,
    /// Always the straightforward FFT operator R†WR (reference and masked-data path). `"fft"`.
    Fft,
}

/// Sampling of the synthesis atoms of each band (see [`crate::AtomDictionary`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AtomLattice {
    /// Band-j atoms on a lattice of spacing 2^max(j−1, 0) pixels (1, 1, 2, 4, 8 for 5 bands):
    /// the B-spline atom of band j is ≈ 2^j pixels wide, so this loses no resolution while
    /// removing the near-collinear neighbours that make the fit ill-posed and slow.
    /// `"decimated"`.
    #[default]
    Decimated,
    /// One atom per significant coefficient position (spacing 1 on every band). `"full"`.
    Full,
}

/// The solver of the non-negative least-squares fit on the support.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Lawson–Hanson active set with lazily computed Gram columns and an incremental
    /// Cholesky factor: exact (terminates at a KKT point to rounding). `"active_set"`.
    #[default]
    ActiveSet,
    /// Accelerated projected gradient (FISTA with gradient restart) on the amplitudes, with
    /// the diagonal preconditioner of `preconditioner`; positivity is an exact projection
    /// because the metric is diagonal. For cross-checks. `"projected_gradient"`.
    ProjectedGradient,
}

/// Preconditioner of the `projected_gradient` solver (the active-set solver factorises the
/// line-of-sight problem exactly and needs none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// Diagonal (Jacobi) scaling by 1/H_pp = 1/(M_ℓℓ ‖φ_j‖²): per-plane and per-band scaling,
    /// which commutes with the positivity projection. `"jacobi"`.
    #[default]
    Jacobi,
    /// Plain gradient steps. `"none"`.
    None,
}

/// Which of the atoms admitted by the significance test take part in the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitSelection {
    /// An atom enters the fit only while it is significant at k σ in the current residual
    /// (w_p/√H_pp > k): the atoms of one line of sight compete for the signal, so a cluster
    /// explained by its own plane leaves the others' atoms out (`docs/results.md` §9).
    /// `"significant"`.
    #[default]
    Significant,
    /// Every admitted atom is fitted (the non-negative least-squares fit runs to
    /// convergence on the whole support; the behaviour before `docs/results.md` §9). `"all"`.
    All,
}

impl FitSelection {
    fn as_str(self) -> &'static str {
        match self {
            FitSelection::Significant => "significant",
            FitSelection::All => "all",
        }
    }
}

/// What the fit may add once the significant atoms are chosen (`fit_selection =
/// "significant"`; `docs/results.md` §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Completion {
    /// No last fit: only significant atoms (default). `"none"`.
    #[default]
    None,
    /// A last fit in which every admitted atom of a chosen atom's plane, at the same or a
    /// coarser band and centred within one lattice spacing of it, may enter without the
    /// significance test: the test decides where and on which plane a structure lies, the fit
    /// then adds its extended profile (atoms of other planes stay out). Recovers the mass of
    /// noise-free clusters within 10 % (the significant atoms alone can hold as little as
    /// 0.54 of it), but at z = 0.05 the added coarse atoms lift δ above δ_min = 1 over much
    /// of the map and the cluster fragments (`docs/results.md` §9), so it is not the
    /// default. `"same_plane"`.
    SamePlane,
}

impl Completion {
    fn as_str(self) -> &'static str {
        match self {
            Completion::SamePlane => "same_plane",
            Completion::None => "none",
        }
    }
}

/// The significance test next to masked pixels (W_i = 0 in a bin that has data elsewhere).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaskThresholds {
    /// k where the data are complete, raised to k' ≥ k where a coefficient's atom has lost
    /// Fisher information to the mask, so that a noise atom's expected squared error equals
    /// the unmasked one (h(k') = r h(k), see [`crate::equal_risk_factors`]). Exactly the plain
    /// test when nothing is masked. `"equal_risk"`.
    #[default]
    EqualRisk,
    /// The same k everywhere (equal false-alarm probability per coefficient; the map is
    /// noisier next to masks). `"significance"`.
    Significance,
}

impl MaskThresholds {
    fn as_str(self) -> &'static str {
        match self {
            MaskThresholds::EqualRisk => "equal_risk",
            MaskThresholds::Significance => "significance",
        }
    }
}

impl Thresholds {
    fn as_str(self) -> &'static str {
        match self {
            Thresholds::Auto => "auto",
            Thresholds::Analytic => "analytic",
            Thresholds::MonteCarlo => "monte_carlo",
        }
    }
}

impl Operator {
    fn as_str(self) -> &'static str {
        match self {
            Operator::Auto => "auto",
            Operator::Fft => "fft",
        }
    }
}

impl AtomLattice {
    fn as_str(self) -> &'static str {
        match self {
            AtomLattice::Decimated => "decimated",
            AtomLattice::Full => "full",
        }
    }
}

impl Solver {
    fn as_str(self) -> &'static str {
        match self {
            Solver::ActiveSet => "active_set",
            Solver::ProjectedGradient => "projected_gradient",
        }
    }
}

impl Preconditioner {
    fn as_str(self) -> &'static str {
        match self {
            Preconditioner::Jacobi => "jacobi",
            Preconditioner::None => "none",
        }
    }
}

/// Parameters of [`crate::Glimpse`]. Defaults: the paper's k = 4, 6 scales, 20 lens planes on
/// 0 < z < 2, positivity; the solver settings are project choices (`docs/methods/glimpse.md` §14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GlimpseParams {
    /// Significance level k of the kσ test on the gradient-step coefficients (> 0).
    pub k_sigma: f64,
    /// Starlet bands N_s including the coarse plane (≥ 2, 2^(N_s−1) < min(nx, ny)).
    pub scales: usize,
    /// Number of lens planes N_lp (≥ 1, ≤ number of source bins).
    pub lens_planes: usize,
    /// Lower redshift edge of the first lens plane (≥ 0).
    pub z_min: f64,
    /// Upper redshift edge of the last lens plane (> z_min).
    pub z_max: f64,
    /// Non-negative atom amplitudes, hence δ ≥ 0 exactly.
    pub positivity: bool,
    /// Noise levels of the significance test.
    pub thresholds: Thresholds,
    /// The test next to masked pixels.
    pub mask_thresholds: MaskThresholds,
    /// Monte-Carlo noise realisations (≥ 2).
    pub n_mc: usize,
    /// Master seed of the plan's random draws (Monte-Carlo noise, power-iteration start).
    pub seed: u64,
    /// Data-term operator.
    pub operator: Operator,
    /// Synthesis-atom sampling.
    pub atom_lattice: AtomLattice,
    /// Fit solver.
    pub solver: Solver,
    /// Which admitted atoms take part in the fit (active-set solver).
    pub fit_selection: FitSelection,
    /// The last fit after the significant atoms are chosen.
    pub completion: Completion,
    /// Significance an atom needs to enter the fit with `fit_selection = "significant"`, in σ
    /// of its own amplitude; `None` (default) = `k_sigma`.
    pub fit_k: Option<f64>,
    /// Preconditioner of the projected-gradient solver.
    pub preconditioner: Preconditioner,
    /// Maximum support-growth rounds (test, fit, test the residual, …; ≥ 1).
    pub max_rounds: usize,
    /// Maximum number of atoms in the support (≥ 1): a bound on the time and memory of a
    /// reconstruction whatever the data (paper fields use 10²–10³).
    pub max_atoms: usize,
    /// Iteration limit of the fit per round (≥ 1).
    pub max_fit_iterations: usize,
    /// Fit tolerance in units of the objective f = χ²/2: the fit stops when no atom could lower
    /// f by more than this (KKT certificate of the convex problem; > 0).
    pub fit_tol: f64,
    /// Relative Cholesky pivot below which an atom is treated as linearly dependent on the
    /// current active set (numerical rank of the line-of-sight problem; in (0, 1)).
    pub rank_tol: f64,
}

impl Default for GlimpseParams {
    fn default() -> Self {
        GlimpseParams {
            k_sigma: 4.0,
            scales: 6,
            lens_planes: 20,
            z_min: 0.0,
            z_max: 2.0,
            positivity: true,
            thresholds: Thresholds::Auto,
            mask_thresholds: MaskThresholds::EqualRisk,
            n_mc: 100,
            seed: 0,
            operator: Operator::Auto,
            atom_lattice: AtomLattice::Decimated,
            solver: Solver::ActiveSet,
            fit_selection: FitSelection::Significant,
            completion: Completion::None,
            fit_k: None,
            preconditioner: Preconditioner::Jacobi,
            max_rounds: 20,
            max_atoms: 10_000,
            max_fit_iterations: 20_000,
            fit_tol: 1e-9,
            rank_tol: 1e-12,
        }
    }
}

impl GlimpseParams {
    /// Checks every parameter that can be checked without a survey; errors name the key and
    /// its valid range. (The grid-dependent limit on `scales` and the bin-dependent limit on
    /// `lens_planes` are checked by `plan`.)
    pub fn validate(&self) -> Result<()> {
        if !(self.k_sigma.is_finite() && self.k_sigma > 0.0) {
            return Err(Error::param(
                "k_sigma",
                self.k_sigma,
                "must be finite and > 0",
            ));
        }
        if self.scales < 2 {
            return Err(Error::param(
                "scales",
                self.scales,
                "must be ≥ 2 (bands including the coarse plane)",
            ));
        }
        if self.lens_planes < 1 {
            return Err(Error::param("lens_planes", self.lens_planes, "must be ≥ 1"));
        }
        if !(self.z_min.is_finite() && self.z_min >= 0.0) {
            return Err(Error::param("z_min", self.z_min, "must be finite and ≥ 0"));
        }
        if !(self.z_max.is_finite() && self.z_max > self.z_min) {
            return Err(Error::param(
                "z_max",
                self.z_max,
                &format!("must be finite and > z_min = {}", self.z_min),
            ));
        }
        if let Some(k) = self.fit_k {
            if !(k.is_finite() && k > 0.0) {
                return Err(Error::param("fit_k", k, "must be finite and > 0 (σ)"));
            }
        }
        if self.n_mc < 2 {
            return Err(Error::param("n_mc", self.n_mc, "must be ≥ 2"));
        }
        if self.max_rounds < 1 {
            return Err(Error::param("max_rounds", self.max_rounds, "must be ≥ 1"));
        }
        if self.max_atoms < 1 {
            return Err(Error::param("max_atoms", self.max_atoms, "must be ≥ 1"));
        }
        if self.max_fit_iterations < 1 {
            return Err(Error::param(
                "max_fit_iterations",
                self.max_fit_iterations,
                "must be ≥ 1",
            ));
        }
        if !(self.fit_tol.is_finite() && self.fit_tol > 0.0) {
            return Err(Error::param(
                "fit_tol",
                self.fit_tol,
                "must be finite and > 0",
            ));
        }
        if !(self.rank_tol.is_finite() && self.rank_tol > 0.0 && self.rank_tol < 1.0) {
            return Err(Error::param("rank_tol", self.rank_tol, "must be in (0, 1)"));
        }
        Ok(())
    }

    /// Every parameter as `(key, value)` text, in declaration order.
    pub fn pairs(&self) -> Vec<(String, String)> {
        let kv = |k: &str, v: String| (k.to_string(), v);
        vec![
            kv("k_sigma", self.k_sigma.to_string()),
            kv("scales", self.scales.to_string()),
            kv("lens_planes", self.lens_planes.to_string()),
            kv("z_min", self.z_min.to_string()),
            kv("z_max", self.z_max.to_string()),
            kv("positivity", self.positivity.to_string()),
            kv("thresholds", self.thresholds.as_str().to_string()),
            kv("mask_thresholds", self.mask_thresholds.as_str().to_string()),
            kv("n_mc", self.n_mc.to_string()),
            kv("seed", self.seed.to_string()),
            kv("operator", self.operator.as_str().to_string()),
            kv("atom_lattice", self.atom_lattice.as_str().to_string()),
            kv("solver", self.solver.as_str().to_string()),
            kv("fit_selection", self.fit_selection.as_str().to_string()),
            kv("completion", self.completion.as_str().to_string()),
            kv(
                "fit_k",
                self.fit_k.map_or("k_sigma".into(), |k| k.to_string()),
            ),
            kv("preconditioner", self.preconditioner.as_str().to_string()),
            kv("max_rounds", self.max_rounds.to_string()),
            kv("max_atoms", self.max_atoms.to_string()),
            kv("max_fit_iterations", self.max_fit_iterations.to_string()),
            kv("fit_tol", self.fit_tol.to_string()),
            kv("rank_tol", self.rank_tol.to_string()),
        ]
    }

    /// Documentation of every parameter (name, default, unit, help with range).
    pub fn docs() -> Vec<ParamDoc> {
        let d = GlimpseParams::default();
        let doc = |name: &'static str, default: String, unit: &'static str, help: &'static str| {
            ParamDoc {
                name,
                default,
                unit,
                help,
            }
        };
        vec![
            doc("k_sigma", d.k_sigma.to_string(), "σ",
                "significance level of the kσ test on gradient-step starlet coefficients (> 0)"),
            doc("scales", d.scales.to_string(), "",
                "starlet bands including the coarse plane (≥ 2, 2^(scales−1) < min(nx, ny))"),
            doc("lens_planes", d.lens_planes.to_string(), "",
                "number of lens planes (≥ 1, ≤ number of source bins)"),
            doc("z_min", d.z_min.to_string(), "", "lower redshift edge of the first lens plane (≥ 0)"),
            doc("z_max", d.z_max.to_string(), "", "upper redshift edge of the last lens plane (> z_min)"),
            doc("positivity", d.positivity.to_string(), "",
                "non-negative atom amplitudes, so δ ≥ 0 exactly (true|false)"),
            doc("thresholds", "auto".into(), "",
                "noise levels of the test: auto|analytic (exact, uniform or per pixel) | monte_carlo (n_mc draws)"),
            doc("mask_thresholds", "equal_risk".into(), "",
                "test next to masked pixels: equal_risk (k raised where the mask removes information, so the map is not worse there) | significance (same k everywhere)"),
            doc("n_mc", d.n_mc.to_string(), "", "Monte-Carlo noise realisations for the thresholds (≥ 2)"),
            doc("seed", d.seed.to_string(), "",
                "master seed of the plan's draws (Monte-Carlo noise, power-iteration start)"),
            doc("operator", "auto".into(), "",
                "data-term operator: auto (line-of-sight fast path when valid) | fft"),
            doc("atom_lattice", "decimated".into(), "",
                "synthesis atoms of band j on a 2^max(j−1,0) lattice (decimated) or every pixel (full)"),
            doc("solver", "active_set".into(), "",
                "fit solver: active_set (exact Lawson–Hanson) | projected_gradient (FISTA)"),
            doc("fit_selection", "significant".into(), "",
                "atoms in the fit (active_set): significant (an atom enters only while w/√H > k in the residual, so the planes of a line of sight compete) | all (every admitted atom)"),
            doc("completion", "none".into(), "",
                "last fit with fit_selection = significant: none | same_plane (admitted atoms of a chosen atom's plane, same or coarser band, centred within one lattice spacing, enter freely: masses within 10 % on noise-free clusters, low-z clusters fragment in noise)"),
            doc("fit_k", "k_sigma".into(), "σ",
                "significance an atom needs to enter the fit with fit_selection = significant (> 0); default k_sigma"),
            doc("preconditioner", "jacobi".into(), "",
                "preconditioner of the projected_gradient solver: jacobi | none"),
            doc("max_rounds", d.max_rounds.to_string(), "",
                "maximum support-growth rounds (test, fit, retest residual) (≥ 1)"),
            doc("max_atoms", d.max_atoms.to_string(), "",
                "maximum atoms in the support, a bound on time and memory for any data (≥ 1); the most significant are kept"),
            doc("max_fit_iterations", d.max_fit_iterations.to_string(), "",
                "iteration limit of the fit in each round (≥ 1)"),
            doc("fit_tol", d.fit_tol.to_string(), "χ²/2",
                "stop the fit when no atom can lower f = χ²/2 by more than this (> 0)"),
            doc("rank_tol", d.rank_tol.to_string(), "",
                "relative Cholesky pivot below which an atom counts as dependent (in (0, 1))"),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_paper() {
        let p = GlimpseParams::default();
        p.validate().unwrap();
        assert_eq!((p.k_sigma, p.scales, p.lens_planes), (4.0, 6, 20));
        assert_eq!((p.z_min, p.z_max), (0.0, 2.0));
        assert!(p.positivity);
    }

    #[test]
    fn every_parameter_is_listed_and_documented() {
        let p = GlimpseParams::default();
        let keys: Vec<String> = p.pairs().into_iter().map(|(k, _)| k).collect();
        let docs: Vec<&str> = GlimpseParams::docs().iter().map(|d| d.name).collect();
        assert_eq!(keys, docs);
        // The serialised struct has exactly these keys.
        let v = serde_json::to_value(&p).unwrap();
        let mut ser: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        let mut k2 = keys.clone();
        ser.sort();
        k2.sort();
        assert_eq!(ser, k2);
    }

    #[test]
    fn toml_table_deserialises_with_defaults_and_rejects_unknown_keys() {
        let p: GlimpseParams = toml::from_str(
            "k_sigma = 3.5\nthresholds = \"monte_carlo\"\nsolver = \"projected_gradient\"",
        )
        .unwrap();
        assert_eq!(p.k_sigma, 3.5);
        assert_eq!(p.thresholds, Thresholds::MonteCarlo);
        assert_eq!(p.solver, Solver::ProjectedGradient);
        assert_eq!(p.lens_planes, 20);
        assert!(toml::from_str::<GlimpseParams>("k = 4").is_err());
    }

    #[test]
    fn bad_values_are_rejected_naming_the_key() {
        let cases: Vec<(GlimpseParams, &str)> = vec![
            (
                GlimpseParams {
                    k_sigma: 0.0,
                    ..Default::default()
                },
                "k_sigma",
            ),
            (
                GlimpseParams {
                    k_sigma: -1.0,
                    ..Default::default()
                },
                "k_sigma",
            ),
            (
                GlimpseParams {
                    k_sigma: f64::NAN,
                    ..Default::default()
                },
                "k_sigma",
            ),
            (
                GlimpseParams {
                    lens_planes: 0,
                    ..Default::default()
                },
                "lens_planes",
            ),
            (
                GlimpseParams {
                    z_max: 0.0,
                    ..Default::default()
                },
                "z_max",
            ),
            (
                GlimpseParams {
                    z_min: 2.5,
                    ..Default::default()
                },
                "z_max",
            ),
            (
                GlimpseParams {
                    z_min: -0.1,
                    ..Default::default()
                },
                "z_min",
            ),
            (
                GlimpseParams {
                    scales: 1,
                    ..Default::default()
                },
                "scales",
            ),
            (
                GlimpseParams {
                    n_mc: 1,
                    ..Default::default()
                },
                "n_mc",
            ),
            (
                GlimpseParams {
                    max_rounds: 0,
                    ..Default::default()
                },
                "max_rounds",
            ),
            (
                GlimpseParams {
                    fit_tol: 0.0,
                    ..Default::default()
                },
                "fit_tol",
            ),
            (
                GlimpseParams {
                    rank_tol: 1.0,
                    ..Default::default()
                },
                "rank_tol",
            ),
        ];
        for (p, key) in cases {
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
        }
    }
}
