//! Data-independent signal spectra laid onto the FFT grid: flat, tabulated and theory.

use wlmap_core::{Error, Result, Survey};
use wlmap_fourier::{fftfreq, frequency_magnitude};

use crate::convergence_spectrum::ConvergenceSpectrum;
use crate::matter_power::LinearMatterPower;
use crate::spectrum_table::SpectrumTable;
use crate::wiener_params::{Interpolation, SpectrumUnits, WienerParams};

/// P_s = `amplitude` at every k (pixel units).
pub(crate) fn flat_grid(ny: usize, nx: usize, amplitude: f64) -> Vec<f64> {
    vec![amplitude; ny * nx]
}

/// A tabulated spectrum converted to pixel units (`docs/methods/reconstruction-2d.md` §0) and
/// evaluated at |k| of every FFT index with the chosen interpolation.
pub(crate) fn tabulated_grid(
    ny: usize,
    nx: usize,
    table: &SpectrumTable,
    units: SpectrumUnits,
    pixel_rad: f64,
    interp: Interpolation,
) -> Vec<f64> {
    let t = table.to_pixel_units(units, pixel_rad);
    frequency_magnitude(ny, nx)
        .iter()
        .map(|&k| t.eval(k, interp))
        .collect()
}

/// The linear-theory convergence spectrum of the survey's (projected) sources on the FFT
/// grid: P(k) = C_ℓ/θ_pix² at ℓ = 2π|k|/θ_pix (`docs/methods/reconstruction-2d.md` §0), C_ℓ from
/// [`ConvergenceSpectrum`] with the EH98 no-wiggle linear P(k) normalised to `theory_sigma8`.
/// Evaluated exactly at every distinct |k| (once per (|k1|, |k2|) index pair), so no interpolation
/// is involved.
pub(crate) fn theory_grid(survey: &Survey, params: &WienerParams) -> Result<Vec<f64>> {
    let cosmo = survey.cosmology;
    if params.theory_omega_b >= cosmo.omega_m {
        return Err(Error::param(
            "theory_omega_b",
            params.theory_omega_b,
            &format!(
                "must be below omega_m = {} of the survey cosmology",
                cosmo.omega_m
            ),
        ));
    }
    let power = LinearMatterPower::new(
        &cosmo,
        params.theory_omega_b,
        params.theory_n_s,
        params.theory_sigma8,
    )?;
    let spectrum = ConvergenceSpectrum::new(survey, power)?;
    let (ny, nx) = survey.grid.shape2();
    let theta = survey.grid.pixel_rad();
    let (fx, fy) = (fftfreq(nx), fftfreq(ny));
    // Cache by (|index along y|, |index along x|): |k| depends on them only.
    let (hy, hx) = (ny / 2 + 1, nx / 2 + 1);
    let mut cache = vec![f64::NAN; hy * hx];
    let mut grid = Vec::with_capacity(ny * nx);
    for (y, ky) in fy.iter().enumerate() {
        let iy = y.min(ny - y);
        for (x, kx) in fx.iter().enumerate() {
            let ix = x.min(nx - x);
            let c = &mut cache[iy * hx + ix];
            if c.is_nan() {
                let k = kx.hypot(*ky);
                let ell = 2.0 * std::f64::consts::PI * k / theta;
                *c = spectrum.c_ell(ell) / (theta * theta);
            }
            grid.push(*c);
        }
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::{Cosmology, Grid, RedshiftBin};

    #[test]
    fn theory_grid_is_isotropic_and_decreasing_in_k_at_high_k() {
        let survey = Survey::new(
            Grid::new(16, 16, 1.0).unwrap(),
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        let g = theory_grid(&survey, &WienerParams::default()).unwrap();
        // (k1, k2) = (3, 1) and (1, 3) /16 are the same |k|: identical values.
        let at = |ky: usize, kx: usize| g[ky * 16 + kx];
        assert_eq!(at(1, 3), at(3, 1));
        assert_eq!(g[0], 0.0, "C_0 = 0");
        // At ℓ ≳ 10³ (|k| ≥ 1/16 on 1′ pixels is ℓ ≥ 1350) the linear C_ℓ falls with ℓ.
        assert!(g[1] > g[2] && g[2] > g[8], "{} {} {}", g[1], g[2], g[8]);
    }

    #[test]
    fn theory_rejects_more_baryons_than_matter() {
        let survey = Survey::new(
            Grid::paper(),
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        let p = WienerParams {
            theory_omega_b: 0.5,
            ..WienerParams::default()
        };
        let e = theory_grid(&survey, &p).unwrap_err();
        assert!(e.to_string().contains("`theory_omega_b`"), "{e}");
    }
}
