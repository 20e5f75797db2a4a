//! Bin-averaged lensing efficiency of a source bin: ⟨Σ_cr⁻¹⟩_b and ⟨D_ls/D_s⟩_b.

use wlmap_core::{Error, RedshiftBin, Result};

use crate::table_quadrature::{interval_integral, lagrange, stencil, tail_integrals};
use crate::{Distances, GaussLegendre, C2_OVER_4PIG};

/// Precomputed tail integrals of a source bin's true-z table, so that the bin-averaged
/// efficiency of a lens at any z_l costs O(log n) (`docs/methods/simulation.md` §9.1).
///
/// In a flat model D_ls/D_s = 1 − χ_l/χ(z), hence
/// ⟨D_ls/D_s⟩(z_l) = [∫_{z_l} p dz − χ_l ∫_{z_l} p/χ dz] / ∫ p dz,
/// ⟨Σ_cr⁻¹⟩(z_l) = D_l ⟨D_ls/D_s⟩(z_l) / (c²/4πG).
/// Both tails are tabulated once per node with the fourth-order table rule (cubic Lagrange per
/// interval); the interval containing z_l is integrated from z_l exactly — the kink of the
/// integrand at z_l is never straddled — with a 4-point Gauss rule on the cubic interpolant of p
/// times the exact 1 − χ_l/χ. The average is divided by the table's own ∫ p (same rule), so a
/// table normalised to quadrature accuracy gives a consistently weighted mean.
#[derive(Debug, Clone)]
pub struct SourceBinEfficiency {
    dist: Distances,
    z: Vec<f64>,
    pdf: Vec<f64>,
    norm: f64,
    tail_p: Vec<f64>,
    tail_p_over_chi: Vec<f64>,
    gauss4: GaussLegendre,
}

impl SourceBinEfficiency {
    /// Precomputes the tails of `bin` (validated first) for the cosmology of `dist`.
    pub fn new(dist: &Distances, bin: &RedshiftBin) -> Result<Self> {
        bin.validate(0)?;
        let z = bin.z.clone();
        let pdf = bin.pdf.clone();
        let tail_p = tail_integrals(&z, &pdf, 0);
        let norm = tail_p[0];
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(Error::InvalidData(format!(
                "source bin has a non-positive n(z) integral ({norm})"
            )));
        }
        // p/χ is undefined at χ = 0 (z = 0): keep such a node out of every stencil.
        let first = usize::from(z[0] <= 0.0);
        let p_over_chi: Vec<f64> = z
            .iter()
            .zip(&pdf)
            .map(|(&zz, &p)| {
                if zz > 0.0 {
                    p / dist.comoving(zz)
                } else {
                    f64::NAN
                }
            })
            .collect();
        let tail_p_over_chi = tail_integrals(&z, &p_over_chi, first);
        Ok(SourceBinEfficiency {
            dist: dist.clone(),
            z,
            pdf,
            norm,
            tail_p,
            tail_p_over_chi,
            gauss4: GaussLegendre::new(4),
        })
    }

    /// ⟨D_ls/D_s⟩ = ∫ p(z) D_ls/D_s dz over z > z_l (dimensionless); 1 for z_l ≤ 0, 0 for z_l at
    /// or beyond the top of the table.
    pub fn mean_dls_over_ds(&self, z_l: f64) -> f64 {
        if z_l.is_nan() {
            return f64::NAN;
        }
        if z_l <= 0.0 {
            return 1.0;
        }
        let n = self.z.len();
        if z_l >= self.z[n - 1] {
            return 0.0;
        }
        let chi_l = self.dist.comoving(z_l);
        // Index of the first node strictly above z_l.
        let j = self.z.partition_point(|&zz| zz <= z_l);
        let mut total = self.tail_p[j] - chi_l * self.tail_p_over_chi[j];
        if j > 0 {
            // Partial interval [z_l, z_j] of table interval j − 1.
            let i = j - 1;
            let (s, len) = stencil(i, 0, n);
            let zs = &self.z[s..s + len];
            let ps = &self.pdf[s..s + len];
            total += self.gauss4.integrate(z_l, self.z[j], |x| {
                lagrange(zs, ps, x) * (1.0 - chi_l / self.dist.comoving(x))
            });
        }
        total / self.norm
    }

    /// ⟨Σ_cr⁻¹⟩ = ∫ p(z) Σ_cr⁻¹(z_l, z) dz in (h M☉ Mpc⁻²)⁻¹; 0 for z_l ≤ 0 or beyond the table.
    pub fn mean_sigma_crit_inv(&self, z_l: f64) -> f64 {
        if z_l <= 0.0 {
            return 0.0;
        }
        self.dist.angular_diameter(z_l) * self.mean_dls_over_ds(z_l) / C2_OVER_4PIG
    }

    /// ∫ p dz of the table with the rule used for the averages (≈ 1 for a normalised bin).
    pub fn table_norm(&self) -> f64 {
        self.norm
    }
}

/// ⟨Σ_cr⁻¹⟩_b = ∫ p_b(z) Σ_cr⁻¹(z_l, z) dz for one lens redshift (`docs/methods/simulation.md`
/// §9.1), split at z_l; relative accuracy ~10⁻¹⁰ on a 5×10⁻⁴ grid. Returns NaN for an invalid bin
/// table. For many lens redshifts build a [`SourceBinEfficiency`] once.
pub fn mean_sigma_crit_inv(dist: &Distances, bin: &RedshiftBin, z_l: f64) -> f64 {
    SourceBinEfficiency::new(dist, bin)
        .map(|e| e.mean_sigma_crit_inv(z_l))
        .unwrap_or(f64::NAN)
}

/// ⟨D_ls/D_s⟩_b = ∫ p_b(z) D_ls/D_s dz over z > z_l (see [`mean_sigma_crit_inv`]).
pub fn mean_dls_over_ds(dist: &Distances, bin: &RedshiftBin, z_l: f64) -> f64 {
    SourceBinEfficiency::new(dist, bin)
        .map(|e| e.mean_dls_over_ds(z_l))
        .unwrap_or(f64::NAN)
}

/// ∫ p dz of a bin's table with the fourth-order table rule (cubic Lagrange per interval).
pub fn pdf_integral(bin: &RedshiftBin) -> f64 {
    (0..bin.z.len().saturating_sub(1))
        .map(|i| interval_integral(&bin.z, &bin.pdf, i, 0))
        .sum()
}

/// Mean true redshift ∫ z p dz / ∫ p dz of a bin's table with the fourth-order table rule
/// (more accurate than the trapezoid of [`RedshiftBin::mean_z`]).
pub fn mean_true_z(bin: &RedshiftBin) -> f64 {
    let zp: Vec<f64> = bin.z.iter().zip(&bin.pdf).map(|(z, p)| z * p).collect();
    let num: f64 = (0..bin.z.len().saturating_sub(1))
        .map(|i| interval_integral(&bin.z, &zp, i, 0))
        .sum();
    num / pdf_integral(bin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{equal_count_bins, PhotoZModel, SmailNz, TomographyConfig};
    use wlmap_core::{Cosmology, Survey};

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    fn setup() -> (Distances, Vec<RedshiftBin>) {
        let d = Distances::new(&Cosmology::paper()).unwrap();
        let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
        (d, bins)
    }

    /// ∫_{z_l}^{2} p_b(z) w(z) dz for model-A bin b directly from the analytic n(z) and the
    /// edges (independent of the table and its quadrature): composite 16-point Gauss–Legendre
    /// in z on 400 pieces (the integrand varies on σ_z ≥ 0.05 ≫ piece width 0.004).
    fn direct_bin_average(b: usize, zl: f64, w: impl Fn(f64) -> f64) -> f64 {
        let nz = SmailNz::paper();
        let edges = crate::photo_z_edges(&nz, &TomographyConfig::default()).unwrap();
        let phi = |x: f64| 0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2);
        let gl = GaussLegendre::new(16);
        gl.integrate_composite(zl, nz.z_max, 400, |z| {
            let s = 0.05 * (1.0 + z);
            let frac = phi((edges[b + 1] - z) / s) - phi((edges[b] - z) / s);
            30.0 * nz.pdf(z) * frac * w(z)
        })
    }

    #[test]
    fn per_bin_efficiencies_match_a_direct_quadrature() {
        // Table rule with the z_l split vs an independent direct integral: relative 1e-8
        // (the table rule's error is (h/σ_z)⁴-limited, ~1e-10).
        let (d, bins) = setup();
        for b in [0usize, 1, 2, 3, 4, 15, 29] {
            let want = direct_bin_average(b, 0.35, |z| d.sigma_crit_inv(0.35, z));
            let got = mean_sigma_crit_inv(&d, &bins[b], 0.35);
            assert!((got / want - 1.0).abs() < 1e-8, "bin {b}: {got} vs {want}");
        }
    }

    #[test]
    fn per_bin_efficiencies_match_the_reference_at_z_035() {
        let (d, bins) = setup();
        let r = reference();
        for row in r["tomographic_bins_model_A"]["selected_bins"]["rows"]
            .as_array()
            .unwrap()
        {
            let b = row[0].as_u64().unwrap() as usize;
            if b == 0 {
                continue; // see `bin_0_efficiency_matches_the_reference` (ignored)
            }
            let inv = row[4].as_f64().unwrap();
            let dls = row[5].as_f64().unwrap();
            // JSON values good to 1e-6 (spec test 12: tolerance 1e-5 relative).
            let got = mean_sigma_crit_inv(&d, &bins[b], 0.35);
            assert!((got / inv - 1.0).abs() < 1e-5, "bin {b}: {got} vs {inv}");
            let got = mean_dls_over_ds(&d, &bins[b], 0.35);
            assert!((got / dls - 1.0).abs() < 1e-5, "bin {b}: {got} vs {dls}");
        }
    }

    /// Bin 0 disagrees with the reference by 1.36e-5 relative: ours ⟨Σ_cr⁻¹⟩ = 3.5119295e-18
    /// and ⟨D_ls/D_s⟩ = 8.1132986e-3 (converged: dz = 5e-4, 2.5e-4, 1e-4 agree to 5e-10, and the
    /// direct analytic-n(z) quadrature above agrees to 1e-9), reference 3.5118818e-18 and
    /// 8.1131883e-3. Only ~5% of bin 0 lies behind z_l = 0.35, so the integral is dominated by
    /// the kink of Σ_cr⁻¹ at z_l: a Simpson rule straddling it (h = 5e-4) errs by
    /// ~p_0(z_l) Σ_cr⁻¹′(z_l) h²/… ≈ 1e-5 relative, the size and sign of the discrepancy (bin 1
    /// shows the same effect at 4e-6). We split at z_l; the test is kept honest and ignored.
    #[test]
    #[ignore = "reference bin 0 efficiency differs by 1.36e-5 relative (see comment)"]
    fn bin_0_efficiency_matches_the_reference() {
        let (d, bins) = setup();
        let r = reference();
        let row = &r["tomographic_bins_model_A"]["selected_bins"]["rows"][0];
        let got = mean_sigma_crit_inv(&d, &bins[0], 0.35);
        assert!((got / row[4].as_f64().unwrap() - 1.0).abs() < 1e-5, "{got}");
    }

    #[test]
    fn the_2d_efficiency_is_the_mean_of_the_bins() {
        let (d, bins) = setup();
        let r = reference();
        let survey = Survey::new(
            wlmap_core::Grid::paper(),
            bins.clone(),
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        let projected = &survey.projected().bins[0];
        for row in r["lensing_efficiency_2D"]["rows"].as_array().unwrap() {
            let zl = row[0].as_f64().unwrap();
            let inv2d = row[1].as_f64().unwrap();
            let dls2d = row[3].as_f64().unwrap();
            let mean: f64 = bins
                .iter()
                .map(|b| mean_sigma_crit_inv(&d, b, zl))
                .sum::<f64>()
                / 30.0;
            // Spec test 13: 1e-6 (quadrature limited) against the reference, and the bins'
            // mean equals the projected bin's value (same grid, linear in p) to rounding.
            assert!(
                (mean / inv2d - 1.0).abs() < 1e-6,
                "z_l = {zl}: {mean} vs {inv2d}"
            );
            let proj = mean_sigma_crit_inv(&d, projected, zl);
            assert!((proj / mean - 1.0).abs() < 1e-12);
            let direct = mean_sigma_crit_inv_of_nz(&d, &SmailNz::paper(), zl);
            assert!(
                (direct / inv2d - 1.0).abs() < 1e-6,
                "z_l = {zl}: direct {direct}"
            );
            let dls = mean_dls_over_ds(&d, projected, zl);
            assert!((dls / dls2d - 1.0).abs() < 1e-6);
        }
    }

    /// ∫₀² p(z) Σ_cr⁻¹(z_l, z) dz directly from the analytic n(z) (independent check):
    /// u = √z substitution and a 48-point rule on 8 pieces above z_l.
    fn mean_sigma_crit_inv_of_nz(d: &Distances, nz: &SmailNz, zl: f64) -> f64 {
        let gl = GaussLegendre::new(48);
        gl.integrate_composite(zl.sqrt(), nz.z_max.sqrt(), 8, |u| {
            2.0 * u * nz.pdf(u * u) * d.sigma_crit_inv(zl, u * u)
        })
    }

    #[test]
    fn gamma_t_in_model_a_bins_matches_the_example() {
        // γ_t,b = ΔΣ ⟨Σ_cr⁻¹⟩_b at R = 0.5 (docs/methods/simulation.md §9.1) with the reference ΔΣ:
        // tests all 30 efficiencies to 1e-5 (the reference values are good to 1e-6).
        let (d, bins) = setup();
        let ex = &reference()["example_2D"];
        let dsig = ex["DeltaSigma_h_Msun_per_Mpc2"].as_f64().unwrap();
        for (b, g) in ex["gammat_model_A_bins"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .skip(1)
        {
            // Bin 0: the reference's 1.36e-5 kink error (see the ignored test above).
            let g = g.as_f64().unwrap();
            let got = dsig * mean_sigma_crit_inv(&d, &bins[b], 0.35);
            assert!((got / g - 1.0).abs() < 1e-5, "bin {b}: {got} vs {g}");
        }
    }

    #[test]
    fn a_single_plane_bin_gives_the_point_source_efficiency() {
        let d = Distances::new(&Cosmology::paper()).unwrap();
        let bin = RedshiftBin::single_plane(1.0, 30.0);
        let got = mean_sigma_crit_inv(&d, &bin, 0.35);
        // The 2e-6-wide triangle averages Σ_cr⁻¹ over ±1e-6: relative change ~1e-12.
        assert!((got / d.sigma_crit_inv(0.35, 1.0) - 1.0).abs() < 1e-10);
        assert_eq!(mean_sigma_crit_inv(&d, &bin, 1.5), 0.0);
    }

    #[test]
    fn efficiency_is_continuous_in_the_lens_redshift() {
        // Crossing a node must not jump: the partial interval and the tails meet (relative
        // 1e-9 for a 1e-12 step; the derivative is O(1)).
        let (d, bins) = setup();
        let e = SourceBinEfficiency::new(&d, &bins[10]).unwrap();
        for &node in &[0.35, 0.5, 0.7805] {
            let a = e.mean_sigma_crit_inv(node - 1e-12);
            let b = e.mean_sigma_crit_inv(node + 1e-12);
            assert!((a / b - 1.0).abs() < 1e-9, "node {node}");
        }
        // and it decreases with z_l beyond the peak, vanishing at the top of the table.
        assert_eq!(e.mean_sigma_crit_inv(2.0), 0.0);
        assert!(e.mean_sigma_crit_inv(0.0) == 0.0 && e.mean_dls_over_ds(0.0) == 1.0);
    }

    #[test]
    fn model_c_efficiencies_match_the_spec_rows() {
        let d = Distances::new(&Cosmology::paper()).unwrap();
        let cfg = TomographyConfig {
            model: PhotoZModel::Inverse,
            ..TomographyConfig::default()
        };
        let bins = equal_count_bins(&SmailNz::paper(), &cfg).unwrap();
        // Printed to 6 significant digits: ±0.5e-21 absolute rounding, plus 1e-7 for quadrature.
        for (b, inv) in [(15usize, 2.52891e-16), (29, 3.17075e-16)] {
            let got = mean_sigma_crit_inv(&d, &bins[b], 0.35);
            assert!(
                (got / inv - 1.0).abs() < 0.5e-21 / inv + 1e-7,
                "bin {b}: {got} vs {inv}"
            );
        }
    }
}
