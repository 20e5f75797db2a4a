//! Theoretical convergence power spectrum C_ℓ^κκ of a source distribution (flat-sky Limber,
//! linear matter power).

use wlmap_core::{Error, RedshiftBin, Result, Survey};
use wlmap_cosmo::{Distances, GaussLegendre, SourceBinEfficiency, HUBBLE_DISTANCE};

use crate::matter_power::LinearMatterPower;

/// Width in z of one piece of the composite 16-point Gauss–Legendre Limber rule.
const DZ_PIECE: f64 = 0.025;

/// C_ℓ^κκ of the sources of a (projected) survey, from the flat-sky Limber approximation:
///
/// C_ℓ = ∫₀^{z_max} dz D_H/E(z) · [(3/2) Ω_m (1+z) ⟨D_ls/D_s⟩(z) / D_H²]² · P_lin(ℓ/χ(z), z),
///
/// i.e. C_ℓ = ∫ dχ q(χ)²/χ² P(ℓ/χ) with the lensing efficiency q(χ) = (3/2) Ω_m (H0/c)² χ (1+z)
/// ⟨1 − χ/χ_s⟩ averaged over the source n(z) (`wlmap_cosmo::SourceBinEfficiency`), D_H = c/H0
/// in h⁻¹ Mpc, P_lin the EH98 no-wiggle linear spectrum ([`LinearMatterPower`]), z_max the top of
/// the n(z) table. Flat-sky Limber uses k = ℓ/χ (the 2D Fourier wavenumber of a flat map), not
/// (ℓ + ½)/χ. Linear theory: small-scale (high-ℓ) power is underestimated, by a factor that
/// grows from ~1 at ℓ ≲ 100 to ≳ 10 at ℓ ~ 10⁴ for z_s ~ 1.
///
/// Quadrature: composite 16-point Gauss–Legendre in z with pieces of width 0.025; nodes and
/// the ℓ-independent factors are precomputed, so each ℓ costs one pass over the nodes.
#[derive(Debug, Clone)]
pub(crate) struct ConvergenceSpectrum {
    /// (χ(z_i) in h⁻¹ Mpc, z_i, weight_i × all ℓ-independent factors) per quadrature node.
    nodes: Vec<(f64, f64, f64)>,
    power: LinearMatterPower,
}

impl ConvergenceSpectrum {
    /// Precomputes the Limber kernel of the first (2D: the only) bin of `survey.projected()`.
    pub(crate) fn new(survey: &Survey, power: LinearMatterPower) -> Result<Self> {
        let projected = survey.projected();
        let bin: &RedshiftBin = &projected.bins[0];
        let dist = Distances::new(&survey.cosmology)?;
        let eff = SourceBinEfficiency::new(&dist, bin)?;
        let z_max = *bin.z.last().expect("validated bins have ≥ 2 nodes");
        if z_max.is_nan() || z_max <= 0.0 {
            return Err(Error::InvalidData(format!(
                "theory spectrum: the source n(z) ends at z = {z_max}; it needs sources at z > 0"
            )));
        }
        let gl = GaussLegendre::new(16);
        let pieces = (z_max / DZ_PIECE).ceil().max(1.0) as usize;
        let h = z_max / pieces as f64;
        let om = survey.cosmology.omega_m;
        let mut nodes = Vec::with_capacity(pieces * 16);
        for p in 0..pieces {
            let mid = (p as f64 + 0.5) * h;
            for (x, w) in gl.nodes().iter().zip(gl.weights()) {
                let z = mid + 0.5 * h * x;
                let chi = dist.comoving(z);
                let q_over_chi = 1.5 * om * (1.0 + z) * eff.mean_dls_over_ds(z)
                    / (HUBBLE_DISTANCE * HUBBLE_DISTANCE);
                let weight =
                    0.5 * h * w * HUBBLE_DISTANCE / dist.e_of_z(z) * q_over_chi * q_over_chi;
                if weight > 0.0 {
                    nodes.push((chi, z, weight));
                }
            }
        }
        Ok(ConvergenceSpectrum { nodes, power })
    }

    /// C_ℓ (dimensionless, per steradian) at multipole `ell` ≥ 0 (0 at ℓ = 0).
    pub(crate) fn c_ell(&self, ell: f64) -> f64 {
        if ell.is_nan() || ell <= 0.0 {
            return 0.0;
        }
        self.nodes
            .iter()
            .map(|&(chi, z, w)| w * self.power.power(ell / chi, z))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::{Cosmology, Grid};

    fn survey(bin: RedshiftBin) -> Survey {
        Survey::new(Grid::paper(), vec![bin], 0.25, Cosmology::paper()).unwrap()
    }

    fn power() -> LinearMatterPower {
        LinearMatterPower::new(&Cosmology::paper(), 0.044, 0.96, 0.8).unwrap()
    }

    #[test]
    fn limber_single_plane_matches_a_direct_integral_in_comoving_distance() {
        // Independent route for sources at one redshift z_s: C_ℓ = ∫₀^{χ_s} dχ q²/χ² P(ℓ/χ, z(χ))
        // with q/χ = 1.5 Ω_m (1+z)(1 − χ/χ_s)/D_H², integrated in χ (z(χ) by bisection on the
        // distance table). Both are converged quadratures of the same smooth integrand (the
        // triangle n(z) of width 2e-6 changes ⟨D_ls/D_s⟩ by < 1e-6): relative 1e-5.
        let zs = 1.0;
        let s = ConvergenceSpectrum::new(&survey(RedshiftBin::single_plane(zs, 30.0)), power())
            .unwrap();
        let dist = Distances::new(&Cosmology::paper()).unwrap();
        let p = power();
        let chi_s = dist.comoving(zs);
        let z_of_chi = |chi: f64| {
            let (mut lo, mut hi) = (0.0, zs);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if dist.comoving(m) < chi {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            0.5 * (lo + hi)
        };
        let gl = GaussLegendre::new(16);
        let om = Cosmology::paper().omega_m;
        for &ell in &[30.0, 300.0, 3000.0, 15000.0] {
            let direct = gl.integrate_composite(0.0, chi_s, 200, |chi| {
                let z = z_of_chi(chi);
                let q = 1.5 * om * (1.0 + z) * (1.0 - chi / chi_s) / HUBBLE_DISTANCE.powi(2);
                q * q * p.power(ell / chi, z)
            });
            let c = s.c_ell(ell);
            assert!(
                (c / direct - 1.0).abs() < 1e-5,
                "ℓ = {ell}: {c} vs {direct}"
            );
        }
    }

    #[test]
    fn convergence_power_has_the_textbook_amplitude() {
        // Linear ΛCDM, σ8 = 0.8, sources at z_s = 1: the published convergence spectra give
        // ℓ²C_ℓ/2π of a few 1e-5 at ℓ ~ 10³ in linear theory (the nonlinear curve lies a factor
        // ~2–3 above). An order-of-magnitude window, not a golden value.
        let s = ConvergenceSpectrum::new(&survey(RedshiftBin::single_plane(1.0, 30.0)), power())
            .unwrap();
        let ell = 1000.0;
        let d = ell * ell * s.c_ell(ell) / (2.0 * std::f64::consts::PI);
        assert!((3e-6..3e-4).contains(&d), "ℓ²C_ℓ/2π = {d}");
        // More distant sources are lensed more.
        let far = ConvergenceSpectrum::new(&survey(RedshiftBin::single_plane(2.0, 30.0)), power())
            .unwrap();
        assert!(far.c_ell(ell) > s.c_ell(ell));
    }
}
