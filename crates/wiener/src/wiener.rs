//! The Wiener method: validated parameters and the `Reconstructor` implementation.

use std::path::Path;

use wlmap_core::{Dimensionality, Documented, ParamDoc, Plan, Reconstructor, Result, Survey};
use wlmap_fourier::{KaiserSquires, NyquistPolicy};

use crate::estimated_spectrum::SpectrumEstimator;
use crate::iterative_wiener::Schedule;
use crate::signal_prior::{flat_grid, tabulated_grid, theory_grid};
use crate::spectrum_table::SpectrumTable;
use crate::wiener_params::{
    dc_name, interpolation_name, mode_name, spectrum_name, units_name, SpectrumSource, WienerParams,
};
use crate::wiener_plan::{SignalPrior, WienerPlan};
use crate::NAME;

/// Wiener filtering of the KS convergence (`docs/methods/reconstruction-2d.md` §4): the posterior
/// mean of a Gaussian field with signal spectrum P_s under Gaussian noise, κ̂_W = P_s/(P_s + P_n)
/// κ̂_KS for stationary noise (direct), or the proximal-gradient solution with per-pixel weights
/// for masks and non-uniform noise (iterative). H is the unitary `Complex` Kaiser–Squires operator.
///
/// ```
/// use wlmap_core::{Cosmology, Grid, Reconstructor, RedshiftBin, Survey};
/// use wlmap_wiener::{SpectrumSource, Wiener, WienerParams};
/// let survey = Survey::new(Grid::paper(), vec![RedshiftBin::single_plane(1.0, 30.0)], 0.25,
///     Cosmology::paper()).unwrap();
/// let params = WienerParams { spectrum: SpectrumSource::Flat, flat_amplitude: Some(0.002),
///     ..WienerParams::default() };
/// let plan = Wiener::new(params).unwrap().plan(&survey).unwrap();
/// // Flat P_s = A: σ_W = σ A/(A + σ²) sqrt(1 − 1/N).
/// let (s2, a) = (0.25f64.powi(2) / 30.0, 0.002);
/// let want = s2.sqrt() * a / (a + s2) * (1.0 - 1.0 / 4096.0f64).sqrt();
/// assert!((plan.map_noise_sigma().unwrap()[0] / want - 1.0).abs() < 1e-13);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Wiener {
    params: WienerParams,
    /// The table read from `spectrum_file` (tabulated spectra), in file units.
    table: Option<SpectrumTable>,
}

impl Wiener {
    /// A reconstructor with validated parameters; a `spectrum_file` is read and checked here,
    /// so a missing or malformed file is a configuration error.
    pub fn new(params: WienerParams) -> Result<Self> {
        params.validate()?;
        let table = match (&params.spectrum, &params.spectrum_file) {
            (SpectrumSource::Tabulated, Some(f)) => Some(SpectrumTable::read(Path::new(f))?),
            _ => None,
        };
        Ok(Wiener { params, table })
    }

    /// The parameters in force.
    pub fn params(&self) -> &WienerParams {
        &self.params
    }

    /// The typed plan (what [`Reconstructor::plan`] boxes) for `survey.projected()`.
    pub fn plan_typed(&self, survey: &Survey) -> Result<WienerPlan> {
        let survey = survey.projected();
        let (ny, nx) = survey.grid.shape2();
        let p = &self.params;
        let prior = match p.spectrum {
            SpectrumSource::Estimated => {
                SignalPrior::Estimated(SpectrumEstimator::new(ny, nx, p.interpolation)?)
            }
            SpectrumSource::Flat => SignalPrior::Fixed(flat_grid(
                ny,
                nx,
                p.flat_amplitude.expect("validated: flat has an amplitude"),
            )),
            SpectrumSource::Tabulated => SignalPrior::Fixed(tabulated_grid(
                ny,
                nx,
                self.table
                    .as_ref()
                    .expect("validated: tabulated has a table"),
                p.spectrum_units,
                survey.grid.pixel_rad(),
                p.interpolation,
            )),
            SpectrumSource::Theory => SignalPrior::Fixed(theory_grid(&survey, p)?),
        };
        let ks = KaiserSquires::new(ny, nx, NyquistPolicy::Complex)?;
        let schedule = Schedule {
            iterations: p.iterations,
            stop: p.early_stop.then_some(p.tolerance),
        };
        let z_hi = *survey.bins[0]
            .z
            .last()
            .expect("validated bins have ≥ 2 nodes");
        Ok(WienerPlan::new(
            ks,
            prior,
            p.mode,
            schedule,
            p.dc,
            survey.pixel_noise_sigma(0),
            z_hi,
        ))
    }
}

impl Reconstructor for Wiener {
    fn name(&self) -> &str {
        NAME
    }

    fn dimensionality(&self) -> Dimensionality {
        Dimensionality::TwoD
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let p = &self.params;
        let opt = |v: Option<String>| v.unwrap_or_else(|| "none".into());
        vec![
            ("mode".into(), mode_name(p.mode).into()),
            ("iterations".into(), p.iterations.to_string()),
            ("early_stop".into(), p.early_stop.to_string()),
            ("tolerance".into(), format!("{}", p.tolerance)),
            ("spectrum".into(), spectrum_name(p.spectrum).into()),
            (
                "flat_amplitude".into(),
                opt(p.flat_amplitude.map(|a| format!("{a}"))),
            ),
            ("spectrum_file".into(), opt(p.spectrum_file.clone())),
            ("spectrum_units".into(), units_name(p.spectrum_units).into()),
            (
                "interpolation".into(),
                interpolation_name(p.interpolation).into(),
            ),
            ("dc".into(), dc_name(p.dc).into()),
            ("theory_sigma8".into(), format!("{}", p.theory_sigma8)),
            ("theory_n_s".into(), format!("{}", p.theory_n_s)),
            ("theory_omega_b".into(), format!("{}", p.theory_omega_b)),
        ]
    }

    fn plan(&self, survey: &Survey) -> Result<Box<dyn Plan>> {
        Ok(Box::new(self.plan_typed(survey)?))
    }
}

impl Documented for Wiener {
    fn parameter_docs() -> Vec<ParamDoc> {
        let d = WienerParams::default();
        vec![
            ParamDoc {
                name: "mode",
                default: "auto".into(),
                unit: "",
                help: "auto (direct for homogeneous noise, iterative for per-pixel noise) | direct | iterative",
            },
            ParamDoc {
                name: "iterations",
                default: d.iterations.to_string(),
                unit: "",
                help: "iterations of the iterative solver, ≥ 1",
            },
            ParamDoc {
                name: "early_stop",
                default: d.early_stop.to_string(),
                unit: "",
                help: "stop the iterative solver once the relative change is below tolerance",
            },
            ParamDoc {
                name: "tolerance",
                default: format!("{}", d.tolerance),
                unit: "",
                help: "relative-change threshold of early_stop, in (0, 1)",
            },
            ParamDoc {
                name: "spectrum",
                default: "estimated".into(),
                unit: "",
                help: "signal spectrum: estimated (from the data's KS map) | flat | tabulated | theory (linear Limber)",
            },
            ParamDoc {
                name: "flat_amplitude",
                default: "none".into(),
                unit: "pixel units",
                help: "P_s for spectrum = flat, > 0 (white noise σ² has P = σ²)",
            },
            ParamDoc {
                name: "spectrum_file",
                default: "none".into(),
                unit: "",
                help: "two-column text table for spectrum = tabulated (see spectrum_units)",
            },
            ParamDoc {
                name: "spectrum_units",
                default: "ell".into(),
                unit: "",
                help: "columns of spectrum_file: ell (ℓ, C_ℓ) | pixel (k in cycles/pixel, P(k))",
            },
            ParamDoc {
                name: "interpolation",
                default: "linear".into(),
                unit: "",
                help: "1D spectrum → 2D |k| grid: linear | nearest (node at or below |k|, pycs)",
            },
            ParamDoc {
                name: "dc",
                default: "zero".into(),
                unit: "",
                help: "k = 0 weight: zero | pass_through",
            },
            ParamDoc {
                name: "theory_sigma8",
                default: format!("{}", d.theory_sigma8),
                unit: "",
                help: "σ8 of the linear matter spectrum (spectrum = theory), > 0",
            },
            ParamDoc {
                name: "theory_n_s",
                default: format!("{}", d.theory_n_s),
                unit: "",
                help: "primordial spectral index (spectrum = theory), in (0, 2)",
            },
            ParamDoc {
                name: "theory_omega_b",
                default: format!("{}", d.theory_omega_b),
                unit: "",
                help: "baryon density Ω_b of the EH98 transfer function (spectrum = theory), in [0, Ω_m)",
            },
        ]
    }
}
