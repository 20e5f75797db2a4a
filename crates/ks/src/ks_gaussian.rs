//! The KS + Gaussian method: validated parameters and the `Reconstructor` implementation.

use wlmap_core::{
    Dimensionality, Documented, Error, ParamDoc, Plan, Reconstructor, Result, Survey,
};
use wlmap_fourier::{GaussianSmoother, KaiserSquires};

use crate::ks_gaussian_plan::KsGaussianPlan;
use crate::ks_params::{border_name, nyquist_name, placement_name, KsParams};
use crate::smoothed_noise::smoothed_noise_factor;
use crate::NAME;

/// Kaiser–Squires inversion followed by Gaussian smoothing (`docs/methods/reconstruction-2d.md`
/// §2–§3): the baseline 2D mass map κ = G_σ * κ_E,KS, with the smoothed B mode and the exact pixel
/// noise σ of the map for white shear noise.
///
/// ```
/// use wlmap_core::{Cosmology, Grid, Reconstructor, RedshiftBin, Survey};
/// use wlmap_ks::{KsGaussian, KsParams};
/// let survey = Survey::new(Grid::paper(), vec![RedshiftBin::single_plane(1.0, 30.0)], 0.25,
///     Cosmology::paper()).unwrap();
/// let plan = KsGaussian::new(KsParams::default()).unwrap().plan(&survey).unwrap();
/// let sigma = plan.map_noise_sigma().unwrap()[0];
/// // σ_pix = 0.25/√30, times sqrt(0.1410524² − 1/4096) for σ = 2 px on 64².
/// assert!((sigma / (0.25 / 30f64.sqrt()) - 0.140184).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct KsGaussian {
    params: KsParams,
}

impl KsGaussian {
    /// A reconstructor with validated parameters.
    pub fn new(params: KsParams) -> Result<Self> {
        params.validate()?;
        Ok(KsGaussian { params })
    }

    /// The parameters in force.
    pub fn params(&self) -> &KsParams {
        &self.params
    }

    /// The typed plan (what [`Reconstructor::plan`] boxes): KS plan, smoother and noise
    /// factor for `survey.projected()`.
    pub fn plan_typed(&self, survey: &Survey) -> Result<KsGaussianPlan> {
        let survey = survey.projected();
        let grid = survey.grid;
        let (ny, nx) = grid.shape2();
        let sigma_pix = self.params.sigma_arcmin() / grid.pixel_arcmin;
        let largest = nx.max(ny) as f64;
        if sigma_pix > largest {
            return Err(Error::param(
                if self.params.fwhm_arcmin.is_some() { "fwhm_arcmin" } else { "smoothing_arcmin" },
                self.params.sigma_arcmin(),
                &format!(
                    "the Gaussian σ ({sigma_pix} pixels) must not exceed the map size ({largest} pixels)"
                ),
            ));
        }
        let ks = match self.params.pad {
            None => KaiserSquires::new(ny, nx, self.params.nyquist)?,
            Some([py, px]) => KaiserSquires::with_padding(
                ny,
                nx,
                self.params.nyquist,
                (py, px),
                self.params.pad_placement,
            )?,
        };
        let smoother = GaussianSmoother::new(ny, nx, sigma_pix, self.params.border)?;
        let factor = smoothed_noise_factor(&ks, &smoother)?;
        let z_hi = *survey.bins[0]
            .z
            .last()
            .expect("validated bins have ≥ 2 nodes");
        KsGaussianPlan::new(ks, smoother, factor, survey.pixel_noise_sigma(0), z_hi)
    }
}

impl Reconstructor for KsGaussian {
    fn name(&self) -> &str {
        NAME
    }

    fn dimensionality(&self) -> Dimensionality {
        Dimensionality::TwoD
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let p = &self.params;
        vec![
            ("smoothing_arcmin".into(), format!("{}", p.sigma_arcmin())),
            (
                "fwhm_arcmin".into(),
                p.fwhm_arcmin
                    .map_or_else(|| "none".into(), |f| format!("{f}")),
            ),
            ("nyquist".into(), nyquist_name(p.nyquist).into()),
            ("border".into(), border_name(p.border).into()),
            (
                "pad".into(),
                p.pad
                    .map_or_else(|| "none".into(), |[py, px]| format!("[{py}, {px}]")),
            ),
            (
                "pad_placement".into(),
                placement_name(p.pad_placement).into(),
            ),
        ]
    }

    fn plan(&self, survey: &Survey) -> Result<Box<dyn Plan>> {
        Ok(Box::new(self.plan_typed(survey)?))
    }
}

impl Documented for KsGaussian {
    fn parameter_docs() -> Vec<ParamDoc> {
        vec![
            ParamDoc {
                name: "smoothing_arcmin",
                default: "2.0".into(),
                unit: "arcmin",
                help: "Gaussian σ of the smoothing kernel exp(-r²/2σ²), ≥ 0 and ≤ the map size \
                       (0 = plain Kaiser–Squires, no smoothing); default 2′ (2 pixels of the \
                       paper grid) unless fwhm_arcmin is given",
            },
            ParamDoc {
                name: "fwhm_arcmin",
                default: "none".into(),
                unit: "arcmin",
                help:
                    "alternative to smoothing_arcmin: FWHM of the kernel (σ = FWHM/2.35482), ≥ 0; \
                       giving both is an error",
            },
            ParamDoc {
                name: "nyquist",
                default: "complex".into(),
                unit: "",
                help: "KS Nyquist policy: complex (unitary) | zero_p2 (lenspack/Sparse2D)",
            },
            ParamDoc {
                name: "border",
                default: "periodic".into(),
                unit: "",
                help: "smoothing border: periodic | symmetric (half-sample, scipy reflect)",
            },
            ParamDoc {
                name: "pad",
                default: "none".into(),
                unit: "pixels",
                help: "optional zero padding of the KS FFT grid, [py, px] ≥ the map shape",
            },
            ParamDoc {
                name: "pad_placement",
                default: "corner".into(),
                unit: "",
                help: "where the map sits in the padded grid: corner | centred",
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::{Cosmology, Grid, RedshiftBin};

    fn survey(grid: Grid) -> Survey {
        Survey::new(
            grid,
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap()
    }

    #[test]
    fn parameters_list_every_documented_key() {
        let m = KsGaussian::new(KsParams::default()).unwrap();
        let keys: Vec<String> = m.parameters().into_iter().map(|(k, _)| k).collect();
        let docs: Vec<&str> = KsGaussian::parameter_docs()
            .iter()
            .map(|d| d.name)
            .collect();
        assert_eq!(keys, docs);
        assert_eq!(m.name(), "ks");
        assert_eq!(m.dimensionality(), Dimensionality::TwoD);
    }

    #[test]
    fn smoothing_is_converted_with_the_pixel_size() {
        // 2′ on 0.5′ pixels = 4 pixels.
        let m = KsGaussian::new(KsParams::default()).unwrap();
        let p = m
            .plan_typed(&survey(Grid::new(32, 32, 0.5).unwrap()))
            .unwrap();
        assert_eq!(p.smoother().sigma_pix(), 4.0);
    }

    #[test]
    fn smoothing_wider_than_the_map_is_rejected_at_plan_time() {
        let m = KsGaussian::new(KsParams {
            smoothing_arcmin: Some(100.0),
            ..KsParams::default()
        })
        .unwrap();
        let e = m.plan(&survey(Grid::paper())).err().unwrap();
        assert!(e.to_string().contains("`smoothing_arcmin`"), "{e}");
    }

    #[test]
    fn padding_smaller_than_the_map_is_rejected_at_plan_time() {
        let m = KsGaussian::new(KsParams {
            pad: Some([32, 32]),
            ..KsParams::default()
        })
        .unwrap();
        let e = m.plan(&survey(Grid::paper())).err().unwrap();
        assert!(e.to_string().contains("`pad`"), "{e}");
    }

    #[test]
    fn new_rejects_invalid_parameters() {
        assert!(KsGaussian::new(KsParams {
            smoothing_arcmin: Some(-1.0),
            ..KsParams::default()
        })
        .is_err());
    }
}
