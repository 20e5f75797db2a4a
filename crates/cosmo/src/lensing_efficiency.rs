//! The GLIMPSE lensing-efficiency kernel q_ℓ(z_s) and matrix Q (`docs/methods/glimpse.md` §3).

use ndarray::Array2;
use wlmap_core::RedshiftBin;

use crate::table_quadrature::interval_integral;
use crate::{Distances, GaussLegendre, LensPlanes, HUBBLE_DISTANCE};

/// Widest piece of the composite 16-point rule in z (the integrands vary on scales ≳ 1, so a
/// 16-point rule on 0.1 is exact to rounding).
const PIECE: f64 = 0.1;

/// The 16-point rule, built once per process.
fn gauss16() -> &'static GaussLegendre {
    static RULE: std::sync::OnceLock<GaussLegendre> = std::sync::OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(16))
}

fn pieces(a: f64, b: f64) -> usize {
    ((b - a) / PIECE).ceil().max(1.0) as usize
}

/// Lensing efficiency of the slab [z_lo, z_hi) for a source at z_s (`docs/methods/glimpse.md`
/// §3.1):
///
/// q(z_s) = (3/2) Ω_m D_H⁻¹ ∫_{z_lo}^{min(z_hi, z_s)} (1+z) χ(z) [χ_s − χ(z)] / [χ_s E(z)] dz,
///
/// so that κ(z_s) = Σ_ℓ q_ℓ(z_s) δ_ℓ for slab-averaged density contrasts δ_ℓ (flat model,
/// comoving χ). Exactly 0 for z_s ≤ z_lo. Composite 16-point Gauss–Legendre, pieces ≤ 0.1.
pub fn lensing_kernel(dist: &Distances, z_lo: f64, z_hi: f64, z_s: f64) -> f64 {
    let behind_slab = z_s > z_lo && z_hi > z_lo;
    if !behind_slab {
        return 0.0;
    }
    let upper = z_hi.min(z_s);
    let chi_s = dist.comoving(z_s);
    let gl = gauss16();
    let amp = 1.5 * dist.cosmology().omega_m / HUBBLE_DISTANCE;
    amp * gl.integrate_composite(z_lo, upper, pieces(z_lo, upper), |z| {
        let chi = dist.comoving(z);
        (1.0 + z) * chi * (chi_s - chi) / (chi_s * dist.e_of_z(z))
    })
}

/// Q_iℓ = ∫ p_i(z) q_ℓ(z) dz / ∫ p_i(z) dz, shape (bins, planes) (`docs/methods/glimpse.md` §3.2),
/// with the same tabulated p_i the simulation uses, so that κ_i = Σ_ℓ Q_iℓ δ_ℓ.
///
/// q_ℓ is evaluated at every node of the bin's table — in closed form
/// q_ℓ = (3/2)Ω_m D_H⁻¹ [A_ℓ − B_ℓ/χ_s] with A_ℓ = ∫(1+z)χ/E, B_ℓ = ∫(1+z)χ²/E over the slab
/// when z_s is beyond the slab, by [`lensing_kernel`] inside it — and integrated against p_i with
/// the fourth-order table rule (q_ℓ is C¹ with jumps of q″ at the slab edges: local error
/// O(h³), relative ≪ 10⁻⁸ at h = 5×10⁻⁴). Bins sharing a grid share the q table. The caller
/// validates `planes` and the bins (a bin whose table does not integrate to a positive value
/// gives a NaN row).
pub fn efficiency_matrix(
    dist: &Distances,
    bins: &[RedshiftBin],
    planes: &LensPlanes,
) -> Array2<f64> {
    let edges = planes.edges();
    let n_lp = planes.n;
    let gl = gauss16();
    let amp = 1.5 * dist.cosmology().omega_m / HUBBLE_DISTANCE;
    let (slab_a, slab_b): (Vec<f64>, Vec<f64>) = (0..n_lp)
        .map(|l| {
            let (lo, hi) = (edges[l], edges[l + 1]);
            let k = pieces(lo, hi);
            let a = gl
                .integrate_composite(lo, hi, k, |z| (1.0 + z) * dist.comoving(z) / dist.e_of_z(z));
            let b = gl.integrate_composite(lo, hi, k, |z| {
                let chi = dist.comoving(z);
                (1.0 + z) * chi * chi / dist.e_of_z(z)
            });
            (a, b)
        })
        .unzip();
    let mut q = Array2::zeros((bins.len(), n_lp));
    let mut table: Vec<Vec<f64>> = Vec::new();
    let mut table_z: Option<&[f64]> = None;
    let mut integrand = Vec::new();
    for (i, bin) in bins.iter().enumerate() {
        if table_z != Some(bin.z.as_slice()) {
            table = (0..n_lp)
                .map(|l| {
                    let (lo, hi) = (edges[l], edges[l + 1]);
                    bin.z
                        .iter()
                        .map(|&zs| {
                            if zs <= lo {
                                0.0
                            } else if zs >= hi {
                                amp * (slab_a[l] - slab_b[l] / dist.comoving(zs))
                            } else {
                                lensing_kernel(dist, lo, hi, zs)
                            }
                        })
                        .collect()
                })
                .collect();
            table_z = Some(bin.z.as_slice());
        }
        let n = bin.z.len();
        let norm: f64 = (0..n.saturating_sub(1))
            .map(|j| interval_integral(&bin.z, &bin.pdf, j, 0))
            .sum();
        for l in 0..n_lp {
            integrand.clear();
            integrand.extend(bin.pdf.iter().zip(&table[l]).map(|(p, ql)| p * ql));
            let s: f64 = (0..n.saturating_sub(1))
                .map(|j| interval_integral(&bin.z, &integrand, j, 0))
                .sum();
            q[[i, l]] = if norm > 0.0 { s / norm } else { f64::NAN };
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{equal_count_bins, SmailNz, TomographyConfig};
    use wlmap_core::Cosmology;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    fn paper() -> Distances {
        Distances::new(&Cosmology::paper()).unwrap()
    }

    fn floats(v: &serde_json::Value) -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    }

    #[test]
    fn lens_plane_kernel_matches_the_reference_for_single_sources() {
        let d = paper();
        let r = &reference()["lens_plane_efficiency"];
        let planes = LensPlanes::default();
        let e = planes.edges();
        for (zs, key, sum_key) in [
            (1.0, "q_zs_1.0", "sum_over_planes_zs_1.0"),
            (2.0, "q_zs_2.0", "sum_over_planes_zs_2.0"),
        ] {
            let want = floats(&r[key]);
            let mut sum = 0.0;
            for l in 0..20 {
                let q = lensing_kernel(&d, e[l], e[l + 1], zs);
                sum += q;
                if want[l] == 0.0 {
                    assert_eq!(q, 0.0, "plane {l} behind z_s = {zs}");
                } else {
                    // References printed to 10 significant digits (±5e-10 relative) from
                    // quadratures that agree to 1e-14: tolerance 1e-8 (glimpse test 1).
                    assert!((q / want[l] - 1.0).abs() < 1e-8, "z_s {zs} plane {l}: {q}");
                }
            }
            let s = r[sum_key].as_f64().unwrap();
            assert!((sum / s - 1.0).abs() < 1e-8, "sum {sum} vs {s}");
        }
    }

    #[test]
    fn kernel_is_additive_over_adjacent_slabs() {
        // q_[a,c) = q_[a,b) + q_[b,c) for any a < b < c and source z_s (the integral is
        // additive; both sides are exact to rounding): seeded random triples, relative 1e-13.
        let d = paper();
        let mut state: u64 = 0x2545_F491_4F6C_DD1D;
        let mut uniform = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let mut v = [uniform() * 2.5, uniform() * 2.5, uniform() * 2.5];
            v.sort_by(f64::total_cmp);
            let zs = uniform() * 3.0;
            let whole = lensing_kernel(&d, v[0], v[2], zs);
            let parts = lensing_kernel(&d, v[0], v[1], zs) + lensing_kernel(&d, v[1], v[2], zs);
            assert!(
                (whole - parts).abs() <= 1e-13 * whole.abs() + 1e-18,
                "{v:?}, z_s = {zs}"
            );
        }
    }

    #[test]
    fn kernel_vanishes_for_sources_in_front_of_the_slab() {
        let d = paper();
        assert_eq!(lensing_kernel(&d, 0.3, 0.4, 0.3), 0.0);
        assert_eq!(lensing_kernel(&d, 0.3, 0.4, 0.1), 0.0);
        assert!(lensing_kernel(&d, 0.3, 0.4, 0.3 + 1e-9) >= 0.0);
    }

    #[test]
    fn thin_slab_limit_matches_sigma_crit() {
        let d = paper();
        let r = &reference()["lens_plane_efficiency"];
        let thin = |lo: f64, hi: f64, zs: f64| {
            let z = 0.5 * (lo + hi);
            let dchi_phys = (d.comoving(hi) - d.comoving(lo)) / (1.0 + z);
            d.rho_mean_physical(z) * dchi_phys * d.sigma_crit_inv(z, zs)
        };
        let t = thin(0.3, 0.4, 1.0);
        let want = r["thin_slab_plane3_zs_1.0"].as_f64().unwrap();
        // Closed-form distances only: 1e-10.
        assert!((t / want - 1.0).abs() < 1e-10, "{t} vs {want}");
        // The midpoint rule error is O(Δz²): halving Δz divides the deviation by ≈ 4.
        let dev = |w: f64| {
            lensing_kernel(&d, 0.35 - w, 0.35 + w, 1.0) / thin(0.35 - w, 0.35 + w, 1.0) - 1.0
        };
        let (d1, d2) = (dev(0.05), dev(0.025));
        assert!((d1 + 0.00434).abs() < 1e-4, "ratio − 1 = {d1}");
        let order = d1 / d2;
        assert!(order > 3.8 && order < 4.2, "deviation ratio {order}");
    }

    fn jacobi_eigenvalues(mut a: Array2<f64>) -> Vec<f64> {
        // Cyclic Jacobi rotations (Golub & Van Loan, sect. 8.5) until the off-diagonal norm is
        // below 1e-15 of the total: eigenvalues accurate to ~1e-15 ‖A‖.
        let n = a.nrows();
        for _ in 0..100 {
            let off: f64 = (0..n)
                .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| a[[i, j]] * a[[i, j]])
                .sum();
            let tot: f64 = a.iter().map(|x| x * x).sum();
            if off <= 1e-30 * tot {
                break;
            }
            for p in 0..n {
                for q in p + 1..n {
                    if a[[p, q]] == 0.0 {
                        continue;
                    }
                    let theta = (a[[q, q]] - a[[p, p]]) / (2.0 * a[[p, q]]);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let t = if theta == 0.0 { 1.0 } else { t };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for k in 0..n {
                        let (akp, akq) = (a[[k, p]], a[[k, q]]);
                        a[[k, p]] = c * akp - s * akq;
                        a[[k, q]] = s * akp + c * akq;
                    }
                    for k in 0..n {
                        let (apk, aqk) = (a[[p, k]], a[[q, k]]);
                        a[[p, k]] = c * apk - s * aqk;
                        a[[q, k]] = s * apk + c * aqk;
                    }
                }
            }
        }
        (0..n).map(|i| a[[i, i]]).collect()
    }

    #[test]
    fn efficiency_matrix_matches_the_reference_entries_and_spectrum() {
        let d = paper();
        let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
        let q = efficiency_matrix(&d, &bins, &LensPlanes::default());
        assert_eq!(q.dim(), (30, 20));
        let r = &reference()["lens_plane_efficiency"];
        for row in r["Q_model_A"]["rows"].as_array().unwrap() {
            let (i, l) = (
                row[0].as_u64().unwrap() as usize,
                row[1].as_u64().unwrap() as usize,
            );
            let want = row[2].as_f64().unwrap();
            // Quadrature limited; references good to 1e-8 (glimpse test 2: 1e-6).
            assert!(
                (q[[i, l]] / want - 1.0).abs() < 1e-6,
                "Q[{i}][{l}] = {}",
                q[[i, l]]
            );
        }
        // M = Qᵀ S⁻¹ Q with σ_i = 0.25.
        let m = q.t().dot(&q) / 0.0625;
        let lmax = jacobi_eigenvalues(m.clone())
            .into_iter()
            .fold(f64::MIN, f64::max);
        let want = r["lambda_max_QtSinvQ_sigma0.25"].as_f64().unwrap();
        assert!((lmax / want - 1.0).abs() < 1e-6, "λ_max = {lmax} vs {want}");
        // sqrt(M_ℓℓ) of docs/methods/glimpse.md §3.4, printed to 7 decimals (±5e-8 absolute), plus
        // 1e-6 relative for the quadrature.
        let diag = [
            0.0399246, 0.1056803, 0.1508513, 0.1774338, 0.1885482, 0.1876850, 0.1781952, 0.1630110,
            0.1445258, 0.1245844, 0.1045341, 0.0853070, 0.0675079, 0.0514993, 0.0374771, 0.0255389,
            0.0157448, 0.0081788, 0.0030084, 0.0004218,
        ];
        for (l, want) in diag.iter().enumerate() {
            let got = m[[l, l]].sqrt();
            assert!(
                (got - want).abs() < 5e-8 + 1e-6 * want,
                "plane {l}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn efficiency_matrix_of_a_single_plane_source_is_the_kernel() {
        let d = paper();
        let planes = LensPlanes::default();
        let bin = RedshiftBin::single_plane(1.0, 30.0);
        let q = efficiency_matrix(&d, &[bin], &planes);
        let e = planes.edges();
        for l in 0..20 {
            let k = lensing_kernel(&d, e[l], e[l + 1], 1.0);
            // The ±1e-6 triangle averages q_ℓ over 2e-6 in z_s: relative change ≲ 1e-11
            // (q_ℓ is C¹; near its zero at z_lo = 1 it is exactly 0 on both sides).
            assert!(
                (q[[0, l]] - k).abs() <= 1e-10 * k.abs() + 1e-16,
                "plane {l}"
            );
        }
    }
}
