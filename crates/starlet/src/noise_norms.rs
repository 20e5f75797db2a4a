//! Noise norms: the standard deviation of each starlet band for unit white noise
//! (`docs/methods/reconstruction-2d.md` §1.7).
//!
//! For unit white noise the coefficient `w_b(x) = Σ_x′ A_b(x, x′) n(x′)` has variance
//! `ν_b(x)² = Σ_x′ A_b(x, x′)²`, the squared l2 norm of row `x` of the band operator `A_b`.
//!
//! **How it is computed exactly.** Every operator here is separable: the bordered smoothing is
//! `H_j = A_jʸ ⊗ A_jˣ` (the border rule acts per axis), so the cumulative smoothing is
//! `C_j = C_jʸ ⊗ C_jˣ` with the 1D products `C_j = A_{j−1} ⋯ A_0`. A band is a difference of
//! two Kronecker products, `A_b = C_jʸ ⊗ C_jˣ − B_jʸ ⊗ B_jˣ` with `B_j = C_{j+1}` (gen 1) or
//! `B_j = A_j C_{j+1}` (gen 2), hence
//!
//! `ν_b(y,
//! x)² = ‖C_jʸ[y]‖² ‖C_jˣ[x]‖² − 2 ⟨C_jʸ[y], B_jʸ[y]⟩ ⟨C_jˣ[x], B_jˣ[x]⟩ + ‖B_jʸ[y]‖² ‖B_jˣ[x]‖²`
//!
//! and the coarse plane has `ν_J(y, x)² = ‖C_Jʸ[y]‖² ‖C_Jˣ[x]‖²`. This is the same quantity as
//! transforming all N_pix Diracs and accumulating squares (the spec's recipe), for
//! `O(J (nx² + ny²))` work instead of `O(J N_pix²)`; the tests check the two agree.

use crate::atrous::TAPS;
use crate::{Border, Generation, Starlet};
use ndarray::Array3;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Which noise norms a method uses (`docs/methods/reconstruction-2d.md` §1.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseNorms {
    /// Exact norms for the actual grid, border and generation (clean default): a scalar per
    /// band for `Periodic`, a per-pixel map otherwise.
    #[default]
    Exact,
    /// Sparse2D's empirical gen-1 table ([`SPARSE2D_GEN1_NORMS`]), scalar per band
    /// (compatibility; gen 1 only, at most 7 bands).
    Sparse2dTable,
}

/// Sparse2D's empirical noise table for the gen-1 B3 starlet (`TabNormPaveB3Spline`, the
/// "Sparse2D empirical" column of `docs/methods/reconstruction-2d.md` §1.7), bands 0–6. Sparse2D
/// uses entry `J` for the coarse plane of a J-plane transform.
pub const SPARSE2D_GEN1_NORMS: [f64; 7] = [
    0.889434, 0.200105, 0.0857724, 0.0413447, 0.0202689, 0.00995628, 0.00513504,
];

/// Per-band noise standard deviation for unit white noise, bands `0 … J−1` then the coarse
/// plane (N_s entries).
#[derive(Debug, Clone, PartialEq)]
pub enum BandNorms {
    /// The same value at every pixel of a band: `[band]`.
    Uniform(Vec<f64>),
    /// One value per pixel: `[band][y][x]`.
    PerPixel(Array3<f64>),
}

impl BandNorms {
    /// Number of bands N_s (including the coarse plane).
    pub fn n_bands(&self) -> usize {
        match self {
            BandNorms::Uniform(v) => v.len(),
            BandNorms::PerPixel(a) => a.shape()[0],
        }
    }

    /// ν of `band` at pixel `(y, x)`.
    pub fn at(&self, band: usize, y: usize, x: usize) -> f64 {
        match self {
            BandNorms::Uniform(v) => v[band],
            BandNorms::PerPixel(a) => a[[band, y, x]],
        }
    }

    /// The per-band scalars if the norms are uniform.
    pub fn uniform(&self) -> Option<&[f64]> {
        match self {
            BandNorms::Uniform(v) => Some(v),
            BandNorms::PerPixel(_) => None,
        }
    }

    /// The norms as a `[band][y][x]` array (broadcasting uniform values).
    pub fn to_array(&self, ny: usize, nx: usize) -> Array3<f64> {
        match self {
            BandNorms::Uniform(v) => Array3::from_shape_fn((v.len(), ny, nx), |(b, _, _)| v[b]),
            BandNorms::PerPixel(a) => a.clone(),
        }
    }
}

/// Noise norm of the coarse plane of a **zero-mean** map (every KS output) with `Periodic`
/// borders: the periodic coarse filter sums to 1, so removing the mean removes `1/N_pix` of its
/// squared norm: `ν_J,eff = sqrt(ν_J² − 1/N_pix)` (`docs/methods/reconstruction-2d.md` §1.7;
/// 0.0052107841 for 64×64, J = 5). Clamped at 0 against rounding. Wavelet bands are unaffected
/// (their filters vanish at k = 0).
pub fn coarse_norm_mean_removed(nu_coarse: f64, n_pix: usize) -> f64 {
    (nu_coarse * nu_coarse - 1.0 / n_pix as f64).max(0.0).sqrt()
}

/// Row statistics of the 1D operators along one axis: for each pixel and band,
/// `‖C_j[x]‖²`, `⟨C_j[x], B_j[x]⟩`, `‖B_j[x]‖²`, and `‖C_J[x]‖²` for the coarse plane.
struct AxisRowStats {
    /// `[band][x]` for j < J.
    cc: Vec<Vec<f64>>,
    cb: Vec<Vec<f64>>,
    bb: Vec<Vec<f64>>,
    /// `‖C_J[x]‖²`.
    coarse: Vec<f64>,
}

/// Products of the 1D operators along one axis; `levels` are `A_0 … A_{J−1}`.
///
/// General borders: the dense `n × n` matrices `C_j` (row `x` = the weights of output pixel
/// `x`), `O(J n²)`. `Periodic` (`row0_only`): every `A_j` is a symmetric circulant and they
/// commute, so row 0 of `C_j` equals `C_j e_0` — one vector per level, `O(J n)` — and the
/// statistics are returned for pixel 0 only.
fn axis_row_stats(
    levels: &[crate::atrous::AxisSmoothing],
    n: usize,
    generation: Generation,
    row0_only: bool,
) -> AxisRowStats {
    // Lines of the working block: `n` rows of width `n`, or a single column of height `n`.
    let (width, n_lines) = if row0_only { (1, 1) } else { (n, n) };
    let line_dots = |p: &[f64], q: &[f64]| -> Vec<f64> {
        if row0_only {
            vec![p.iter().zip(q).map(|(u, v)| u * v).sum()]
        } else {
            p.chunks_exact(n)
                .zip(q.chunks_exact(n))
                .map(|(a, b)| a.iter().zip(b).map(|(u, v)| u * v).sum())
                .collect()
        }
    };
    let len = n * width;
    let mut c = vec![0.0; len];
    for i in 0..n_lines {
        c[i * n + i] = 1.0;
    }
    let mut next = vec![0.0; len];
    let mut b2 = vec![0.0; len];
    let (mut cc, mut cb, mut bb) = (Vec::new(), Vec::new(), Vec::new());
    for level in levels {
        // C_{j+1} = A_j C_j: the gather table acts on the rows of the block.
        level.forward().apply_rows(&c, &mut next, width);
        let b: &[f64] = match generation {
            Generation::First => &next,
            Generation::Second => {
                level.forward().apply_rows(&next, &mut b2, width);
                &b2
            }
        };
        cc.push(line_dots(&c, &c));
        cb.push(line_dots(&c, b));
        bb.push(line_dots(b, b));
        std::mem::swap(&mut c, &mut next);
    }
    AxisRowStats {
        coarse: line_dots(&c, &c),
        cc,
        cb,
        bb,
    }
}

impl Starlet {
    /// Exact noise norms for this plan's grid, border and generation
    /// (`docs/methods/reconstruction-2d.md` §1.7, `NoiseNorms::Exact`):
    /// `ν_b(x) = sqrt(Σ_x′ A_b(x, x′)²)`, bands `0 … J−1` then the coarse plane. `Periodic` gives
    /// [`BandNorms::Uniform`] (all pixels are equivalent); every other border gives
    /// [`BandNorms::PerPixel`]. Computed at plan time from the separable structure (module docs);
    /// cost `O(J (nx² + ny²))` (`O(J (nx + ny))` for `Periodic`), e.g. < 1 ms for 64².
    pub fn exact_noise_norms(&self) -> BandNorms {
        let (xl, yl) = self.axis_levels();
        let periodic = self.border() == Border::Periodic;
        let sx = axis_row_stats(xl, self.nx(), self.generation(), periodic);
        let sy = axis_row_stats(yl, self.ny(), self.generation(), periodic);
        let n_bands = self.n_scales();
        let j_planes = n_bands - 1;
        let value = |b: usize, y: usize, x: usize| -> f64 {
            let v2 = if b < j_planes {
                sy.cc[b][y] * sx.cc[b][x] - 2.0 * sy.cb[b][y] * sx.cb[b][x]
                    + sy.bb[b][y] * sx.bb[b][x]
            } else {
                sy.coarse[y] * sx.coarse[x]
            };
            v2.max(0.0).sqrt()
        };
        match self.border() {
            Border::Periodic => BandNorms::Uniform((0..n_bands).map(|b| value(b, 0, 0)).collect()),
            _ => BandNorms::PerPixel(Array3::from_shape_fn(
                (n_bands, self.ny(), self.nx()),
                |(b, y, x)| value(b, y, x),
            )),
        }
    }

    /// The noise norms of the chosen kind. `Sparse2dTable` is the gen-1 empirical table
    /// ([`SPARSE2D_GEN1_NORMS`], entry J for the coarse plane as in Sparse2D); it errors for
    /// the second generation (never use a gen-1 table with gen-2 coefficients) and for more
    /// than 7 bands (the table has no entry).
    pub fn noise_norms(&self, kind: NoiseNorms) -> Result<BandNorms> {
        match kind {
            NoiseNorms::Exact => Ok(self.exact_noise_norms()),
            NoiseNorms::Sparse2dTable => {
                if self.generation() != Generation::First {
                    return Err(Error::param(
                        "noise_norms",
                        "sparse2d_table",
                        "the Sparse2D table is for first-generation coefficients; use `exact`",
                    ));
                }
                if self.n_scales() > SPARSE2D_GEN1_NORMS.len() {
                    return Err(Error::param(
                        "scales",
                        self.n_scales(),
                        "the Sparse2D noise table covers at most 7 bands; use `exact` norms",
                    ));
                }
                Ok(BandNorms::Uniform(
                    SPARSE2D_GEN1_NORMS[..self.n_scales()].to_vec(),
                ))
            }
        }
    }
}

/// Full 1D convolution.
fn convolve(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &u) in a.iter().enumerate() {
        for (k, &v) in b.iter().enumerate() {
            out[i + k] += u * v;
        }
    }
    out
}

/// The dilated 1D B3 kernel of level j (length 4·2^j + 1).
fn dilated_b3(j: usize) -> Vec<f64> {
    let s = 1usize << j;
    let mut h = vec![0.0; 4 * s + 1];
    for &(o, w) in &TAPS {
        h[(2 * s as isize + o * s as isize) as usize] = w;
    }
    h
}

/// `⟨p, q⟩` of two odd-length kernels aligned on their centres.
fn centred_dot(p: &[f64], q: &[f64]) -> f64 {
    let (short, long) = if p.len() <= q.len() { (p, q) } else { (q, p) };
    let off = (long.len() - short.len()) / 2;
    short.iter().zip(&long[off..]).map(|(a, b)| a * b).sum()
}

/// Noise norms on an infinite grid (no border effects), bands `0 … J−1` then the coarse plane
/// after J = `n_scales − 1` planes: the same separable formula as
/// [`Starlet::exact_noise_norms`] with the 1D cumulative kernels `c_j = h_{j−1} * ⋯ * h_0`
/// computed by full convolution. Equals the `docs/methods/reconstruction-2d.md` §1.7 table (e.g.
/// gen 1: 0.8907963103, 0.2006638510, …; coarse after 1 plane: 70/256).
pub fn infinite_grid_noise_norms(generation: Generation, n_scales: usize) -> Result<Vec<f64>> {
    if !(2..=24).contains(&n_scales) {
        return Err(Error::param(
            "scales",
            n_scales,
            "infinite-grid noise norms are available for 2 ≤ scales ≤ 24",
        ));
    }
    let mut out = Vec::with_capacity(n_scales);
    let mut c = vec![1.0];
    for j in 0..n_scales - 1 {
        let h = dilated_b3(j);
        let next = convolve(&h, &c);
        let b = match generation {
            Generation::First => next.clone(),
            Generation::Second => convolve(&h, &next),
        };
        let (cc, cb, bb) = (
            centred_dot(&c, &c),
            centred_dot(&c, &b),
            centred_dot(&b, &b),
        );
        out.push((cc * cc - 2.0 * cb * cb + bb * bb).max(0.0).sqrt());
        c = next;
    }
    out.push(centred_dot(&c, &c));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, Axis};

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("reconstruction_2d_values.json")
    }

    fn floats(v: &serde_json::Value) -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    }

    /// Relative agreement at 1e-12 (spec test 4): the norms are sums of O(10⁶) positive
    /// squares at most, whose rounding is ~1e-14 relative.
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs()
    }

    /// Band norms of one Dirac transform: sqrt(Σ_x A_b(x, x0)²) = column norms.
    fn dirac_column_norms(t: &Starlet, y0: usize, x0: usize) -> Vec<f64> {
        let mut d = Array2::zeros((t.ny(), t.nx()));
        d[[y0, x0]] = 1.0;
        let c = t.analysis(d.view()).unwrap();
        c.axis_iter(Axis(0))
            .map(|p| p.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect()
    }

    #[test]
    fn infinite_grid_norms_match_the_reference_table() {
        let r = &reference()["starlet_noise_norms"];
        let g1 = floats(&r["infinite_grid_gen1"]);
        let g2 = floats(&r["infinite_grid_gen2"]);
        let coarse = floats(&r["infinite_grid_coarse_after_J_planes"]["norm"]);
        let n1 = infinite_grid_noise_norms(Generation::First, 10).unwrap();
        let n2 = infinite_grid_noise_norms(Generation::Second, 10).unwrap();
        for j in 0..9 {
            assert!(close(n1[j], g1[j]), "gen1 band {j}: {} vs {}", n1[j], g1[j]);
        }
        // Gen-2 band 8 is left out: its filter (C_8 then δ − h_8*h_8) has half-width
        // 510 + 1024 = 1534 and wraps on the 2048² grid the reference was computed on; see
        // `gen2_band8_reference_is_the_wrapped_2048_value`.
        for j in 0..8 {
            assert!(close(n2[j], g2[j]), "gen2 band {j}: {} vs {}", n2[j], g2[j]);
        }
        for (jj, &want) in coarse.iter().enumerate() {
            let n = infinite_grid_noise_norms(Generation::First, jj + 2).unwrap();
            assert!(close(n[jj + 1], want), "coarse after {} planes", jj + 1);
        }
    }

    #[test]
    fn dirac_on_512_grid_matches_infinite_grid_norms_for_bands_0_to_6() {
        // A centred Dirac on 512² with a Zero border: band j's filter has half-width
        // Σ_{k≤j} 2^{k+1} = 2^{j+2} − 2 ≤ 254 for j ≤ 6, so bands 0–6 and the coarse plane
        // after 7 planes never reach the border and equal the infinite-grid values
        // (1e-12 relative), here with a `Zero` border.
        let t = Starlet::new(512, 512, 8, Border::Zero, Generation::First).unwrap();
        let got = dirac_column_norms(&t, 256, 256);
        let r = &reference()["starlet_noise_norms"];
        let g1 = floats(&r["infinite_grid_gen1"]);
        for j in 0..7 {
            assert!(close(got[j], g1[j]), "band {j}: {} vs {}", got[j], g1[j]);
        }
        let coarse = floats(&r["infinite_grid_coarse_after_J_planes"]["norm"]);
        assert!(close(got[7], coarse[6]));
    }

    #[test]
    fn dirac_on_1024_grid_matches_infinite_grid_norms() {
        // Spec test 4 on a 1024² periodic grid (~0.5 s in the dev profile). A band fits when
        // its filter's full width is ≤ 1024: gen 1 band j has half-width 2^{j+2} − 2, so
        // bands 0–7 fit (510); gen 2 adds h_j*h_j (half-width 2^{j+2}), so only bands 0–6 fit
        // (382; band 7 needs 766). The coarse plane after 8 planes has half-width 510.
        let r = &reference()["starlet_noise_norms"];
        for (generation, key, n_fit) in [
            (Generation::First, "infinite_grid_gen1", 8),
            (Generation::Second, "infinite_grid_gen2", 7),
        ] {
            let t = Starlet::new(1024, 1024, 9, Border::Periodic, generation).unwrap();
            let got = dirac_column_norms(&t, 512, 512);
            let want = floats(&r[key]);
            for j in 0..n_fit {
                assert!(
                    close(got[j], want[j]),
                    "{key} band {j}: {} vs {}",
                    got[j],
                    want[j]
                );
            }
            let coarse = floats(&r["infinite_grid_coarse_after_J_planes"]["norm"]);
            assert!(close(got[8], coarse[7]));
        }
    }

    #[test]
    fn gen2_band8_reference_is_the_wrapped_2048_value() {
        // Measured discrepancy: JSON infinite_grid_gen2[8] = 0.0015041814000 vs the true
        // infinite-grid value 0.0015037727426 (−2.7e-4 relative; the latter is also what a
        // 4096² or 8192² periodic grid gives, checked independently with numpy). The JSON
        // value is exactly the 2048² periodic one, which our exact periodic norms reproduce.
        let want = floats(&reference()["starlet_noise_norms"]["infinite_grid_gen2"])[8];
        let t = Starlet::new(2048, 2048, 10, Border::Periodic, Generation::Second).unwrap();
        let wrapped = t.exact_noise_norms().uniform().unwrap()[8];
        assert!(close(wrapped, want), "{wrapped} vs {want}");
        let t = Starlet::new(4096, 4096, 10, Border::Periodic, Generation::Second).unwrap();
        let unwrapped = t.exact_noise_norms().uniform().unwrap()[8];
        let inf = infinite_grid_noise_norms(Generation::Second, 10).unwrap()[8];
        assert!(close(unwrapped, inf), "{unwrapped} vs {inf}");
        assert!((inf / want - 1.0).abs() > 1e-4);
    }

    #[test]
    fn periodic_64_norms_match_the_reference() {
        let r = &reference()["starlet_noise_norms"];
        for (generation, key) in [
            (Generation::First, "grid64_periodic_J5_gen1"),
            (Generation::Second, "grid64_periodic_J5_gen2"),
        ] {
            let t = Starlet::new(64, 64, 6, Border::Periodic, generation).unwrap();
            let n = t.exact_noise_norms();
            let u = n.uniform().expect("periodic norms are uniform");
            let bands = floats(&r[key]["bands"]);
            for j in 0..5 {
                assert!(
                    close(u[j], bands[j]),
                    "{key} band {j}: {} vs {}",
                    u[j],
                    bands[j]
                );
            }
            let coarse = r[key]["coarse"].as_f64().unwrap();
            assert!(close(u[5], coarse), "{key} coarse {} vs {coarse}", u[5]);
            // The Dirac recipe of the spec (periodic: one Dirac, column norm = row norm).
            let d = dirac_column_norms(&t, 0, 0);
            for b in 0..6 {
                assert!(close(d[b], u[b]), "{key} Dirac band {b}");
            }
        }
        let nu_j = r["grid64_periodic_J5_gen1"]["coarse"].as_f64().unwrap();
        let want = r["grid64_periodic_J5_gen1"]["coarse_mean_removed"]
            .as_f64()
            .unwrap();
        assert!(close(coarse_norm_mean_removed(nu_j, 64 * 64), want));
    }

    #[test]
    fn cont_64_per_pixel_norms_match_the_reference_at_centre_and_corner() {
        let r = &reference()["starlet_noise_norms"]["grid64_cont_J5_gen1_row_norms"];
        let t = Starlet::new(64, 64, 6, Border::Cont, Generation::First).unwrap();
        let n = t.exact_noise_norms();
        assert!(n.uniform().is_none());
        for (key, y, x) in [("pixel_32_32", 32, 32), ("pixel_0_0", 0, 0)] {
            let want = floats(&r[key]);
            for (b, &w) in want.iter().enumerate() {
                let got = n.at(b, y, x);
                assert!(close(got, w), "{key} band {b}: {got} vs {w}");
            }
        }
    }

    #[test]
    fn separable_norms_equal_accumulated_dirac_transforms() {
        // The spec's recipe: transform every Dirac e_x′, accumulate A_b(x, x′)² over x′. On a
        // small non-square grid, every border and both generations, the two must agree to
        // rounding (1e-12 relative; sums of ≤ 400 squares).
        let (ny, nx) = (12, 17);
        for border in Border::ALL {
            for generation in [Generation::First, Generation::Second] {
                let t = Starlet::new(nx, ny, 4, border, generation).unwrap();
                let mut acc = Array3::<f64>::zeros(t.coeff_shape());
                let mut ws = t.workspace();
                let mut c = Array3::zeros(t.coeff_shape());
                for y0 in 0..ny {
                    for x0 in 0..nx {
                        let mut d = Array2::zeros((ny, nx));
                        d[[y0, x0]] = 1.0;
                        t.analysis_into(d.view(), c.view_mut(), &mut ws).unwrap();
                        acc.zip_mut_with(&c, |a, v| *a += v * v);
                    }
                }
                let exact = t.exact_noise_norms().to_array(ny, nx);
                for ((b, y, x), &v2) in acc.indexed_iter() {
                    let want = v2.sqrt();
                    let got = exact[[b, y, x]];
                    assert!(
                        (got - want).abs() <= 1e-12 * want.max(1e-300),
                        "{border:?} {generation:?} band {b} ({y},{x}): {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn monte_carlo_band_std_agrees_with_exact_periodic_norms() {
        // Std of each band over 64² pixels × 8 realisations of unit white noise. The sample
        // variance of n correlated values has relative standard error ~ sqrt(2/n_eff); for
        // bands up to 2 (correlation length ≲ 8 px) n_eff ≳ 8·64²/64 = 512, i.e. ≲ 6.3% in
        // variance, 3.1% in σ. Bound: 4 standard errors → 12.5% on σ for bands 0–2.
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let t = Starlet::new(64, 64, 4, Border::Periodic, Generation::First).unwrap();
        let nu = t.exact_noise_norms();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(42);
        let mut sumsq = [0.0f64; 3];
        let reps = 8;
        for _ in 0..reps {
            let x = Array2::from_shape_fn((64, 64), |_| StandardNormal.sample(&mut rng));
            let c = t.analysis(x.view()).unwrap();
            for (b, s) in sumsq.iter_mut().enumerate() {
                *s += c.index_axis(Axis(0), b).iter().map(|v| v * v).sum::<f64>();
            }
        }
        for (b, s) in sumsq.iter().enumerate() {
            let sd = (s / (reps * 64 * 64) as f64).sqrt();
            let want = nu.at(b, 0, 0);
            assert!((sd / want - 1.0).abs() < 0.125, "band {b}: {sd} vs {want}");
        }
    }

    #[test]
    fn sparse2d_table_is_gen1_only_and_limited_to_seven_bands() {
        let t = Starlet::new(64, 64, 6, Border::Cont, Generation::First).unwrap();
        let n = t.noise_norms(NoiseNorms::Sparse2dTable).unwrap();
        assert_eq!(n.uniform().unwrap(), &SPARSE2D_GEN1_NORMS[..6]);
        let t2 = Starlet::new(64, 64, 6, Border::Cont, Generation::Second).unwrap();
        assert!(t2.noise_norms(NoiseNorms::Sparse2dTable).is_err());
        let t8 = Starlet::new(256, 256, 8, Border::Cont, Generation::First).unwrap();
        assert!(t8.noise_norms(NoiseNorms::Sparse2dTable).is_err());
        // The empirical table is close to (within 2.5% of) the exact infinite-grid values it
        // was measured for: the spec table shows at most 2.3% (band 5).
        let inf = infinite_grid_noise_norms(Generation::First, 8).unwrap();
        for b in 0..7 {
            assert!(
                (SPARSE2D_GEN1_NORMS[b] / inf[b] - 1.0).abs() < 0.025,
                "band {b}"
            );
        }
    }
}
