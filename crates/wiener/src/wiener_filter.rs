//! The Fourier-space Wiener filter W = P_s/(P_s + P_n) for the E and B modes of a complex KS
//! map, and the noise level it leaves.

use wlmap_fourier::Complex64;

use crate::wiener_params::DcPolicy;

/// Per-frequency Wiener weights on the unshifted `[ny][nx]` FFT grid: W_E for κ_E and, when the
/// B mode has its own spectrum, W_B for κ_B (otherwise B uses W_E,
/// `docs/methods/reconstruction-2d.md` §4.1).
///
/// W(k) = P_s(k)/(P_s(k) + P_n) with W = 0 where P_s + P_n = 0; W(0) = 0 (`DcPolicy::Zero`) or 1
/// (`PassThrough`). Every W here is even on the grid, W(k) = W(−k) (the weights depend on |k|
/// only, and −k of a Nyquist index is itself), which is what keeps filtered E and B real.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WienerFilter {
    e: Vec<f64>,
    b: Option<Vec<f64>>,
}

/// W = P_s/(P_s + P_n) for one spectrum grid, W(0) from the DC policy.
fn weights(ps: &[f64], pn: f64, dc: DcPolicy) -> Vec<f64> {
    let mut w: Vec<f64> = ps
        .iter()
        .map(|&s| if s + pn > 0.0 { s / (s + pn) } else { 0.0 })
        .collect();
    w[0] = match dc {
        DcPolicy::Zero => 0.0,
        DcPolicy::PassThrough => 1.0,
    };
    w
}

impl WienerFilter {
    /// The filter for signal spectra `ps_e` (and `ps_b`, `None` = same as E) in pixel units on
    /// the FFT grid and white-noise power `pn` (σ² per component for the direct filter, τ for
    /// the iterative one).
    pub(crate) fn new(ps_e: &[f64], ps_b: Option<&[f64]>, pn: f64, dc: DcPolicy) -> Self {
        WienerFilter {
            e: weights(ps_e, pn, dc),
            b: ps_b.map(|p| weights(p, pn, dc)),
        }
    }

    /// W_E.
    #[cfg(test)]
    pub(crate) fn e(&self) -> &[f64] {
        &self.e
    }

    /// W_B (W_E when B has no spectrum of its own).
    #[cfg(test)]
    pub(crate) fn b(&self) -> &[f64] {
        self.b.as_deref().unwrap_or(&self.e)
    }

    /// Applies the filter in place to the FFT `spec` of a complex field κ = κ_E + iκ_B whose E
    /// and B parts are real: with κ̂_E(k) = ½[κ̂(k) + κ̂(−k)*] and κ̂_B(k) = [κ̂(k) − κ̂(−k)*]/2i,
    /// W_E κ̂_E + i W_B κ̂_B = ½(W_E + W_B) κ̂(k) + ½(W_E − W_B) κ̂(−k)*. `mirror[i]` is the index
    /// of −k for index i. With one filter for both this is the plain product W κ̂.
    pub(crate) fn apply(&self, spec: &mut [Complex64], mirror: &[usize]) {
        match &self.b {
            None => {
                for (s, w) in spec.iter_mut().zip(&self.e) {
                    *s *= *w;
                }
            }
            Some(wb) => {
                for i in 0..spec.len() {
                    let m = mirror[i];
                    if m < i {
                        continue; // handled with its partner
                    }
                    let (a, b) = (spec[i], spec[m]);
                    let (pi, qi) = (0.5 * (self.e[i] + wb[i]), 0.5 * (self.e[i] - wb[i]));
                    let (pm, qm) = (0.5 * (self.e[m] + wb[m]), 0.5 * (self.e[m] - wb[m]));
                    spec[i] = a * pi + b.conj() * qi;
                    spec[m] = b * pm + a.conj() * qm;
                }
            }
        }
    }

    /// Noise σ of the filtered E map per unit σ of white shear noise (per component), for the
    /// unitary `Complex` KS on a periodic grid without padding.
    ///
    /// The KS E map of white shear noise σ² has covariance σ²(I − J/N) (white, k = 0 removed;
    /// see `wlmap-ks`), i.e. E|κ̂_E(k)|² = N σ² for k ≠ 0 and 0 at k = 0. The filtered map is
    /// F⁻¹(W_E κ̂_E), whose pixel variance is (1/N²) Σ_k W_E(k)² E|κ̂_E(k)|², so
    ///
    ///   σ_W² = (σ²/N) Σ_{k≠0} W_E(k)²,
    ///
    /// the same at every pixel (the DC weight never matters). This returns sqrt((1/N) Σ_{k≠0}
    /// W_E²); the B map has the same expression with W_B.
    pub(crate) fn noise_factor(&self) -> f64 {
        let n = self.e.len() as f64;
        (self.e[1..].iter().map(|w| w * w).sum::<f64>() / n).sqrt()
    }
}

/// `mirror[i]` = unshifted index of −k for index i on a `[ny][nx]` grid.
pub(crate) fn mirror_indices(ny: usize, nx: usize) -> Vec<usize> {
    let mut m = Vec::with_capacity(ny * nx);
    for y in 0..ny {
        for x in 0..nx {
            m.push(((ny - y) % ny) * nx + (nx - x) % nx);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_fourier::Fft2;

    fn fft_real(f: &[f64], fft: &Fft2) -> Vec<Complex64> {
        let mut v: Vec<Complex64> = f.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        fft.forward_slice(&mut v, &mut fft.workspace()).unwrap();
        v
    }

    #[test]
    fn separate_e_and_b_filters_act_on_each_mode_alone() {
        // Mixing formula vs filtering the real E and B maps separately (each a real, even
        // filter): equal to rounding, 1e-13 on O(1) values, on even and odd sizes.
        for &(ny, nx) in &[(8usize, 8usize), (7, 10), (9, 9)] {
            let n = ny * nx;
            let fft = Fft2::new(ny, nx).unwrap();
            let e: Vec<f64> = (0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.1).collect();
            let b: Vec<f64> = (0..n).map(|i| ((i * 13 % 7) as f64 - 3.0) * 0.2).collect();
            let k = wlmap_fourier::frequency_magnitude(ny, nx);
            let pe: Vec<f64> = k.iter().map(|k| 1.0 / (0.01 + k * k)).collect();
            let pb: Vec<f64> = k.iter().map(|k| 0.3 + k).collect();
            let f = WienerFilter::new(&pe, Some(&pb), 2.0, DcPolicy::PassThrough);
            let mut spec: Vec<Complex64> = e
                .iter()
                .zip(&b)
                .map(|(&a, &c)| Complex64::new(a, c))
                .collect();
            fft.forward_slice(&mut spec, &mut fft.workspace()).unwrap();
            f.apply(&mut spec, &mirror_indices(ny, nx));
            fft.inverse_slice(&mut spec, &mut fft.workspace()).unwrap();
            let single = |field: &[f64], w: &[f64]| {
                let mut s = fft_real(field, &fft);
                for (v, w) in s.iter_mut().zip(w) {
                    *v *= *w;
                }
                fft.inverse_slice(&mut s, &mut fft.workspace()).unwrap();
                s
            };
            let fe = single(&e, f.e());
            let fb = single(&b, f.b());
            for i in 0..n {
                assert!((spec[i].re - fe[i].re).abs() < 1e-13, "{ny}×{nx} E at {i}");
                assert!((spec[i].im - fb[i].re).abs() < 1e-13, "{ny}×{nx} B at {i}");
                assert!(fe[i].im.abs() < 1e-13, "even filter keeps E real");
            }
        }
    }

    #[test]
    fn dc_policy_sets_the_zero_mode_only() {
        let ps = vec![1.0; 6];
        assert_eq!(
            WienerFilter::new(&ps, None, 1.0, DcPolicy::Zero).e(),
            &[0.0, 0.5, 0.5, 0.5, 0.5, 0.5]
        );
        assert_eq!(
            WienerFilter::new(&ps, None, 1.0, DcPolicy::PassThrough).e()[0],
            1.0
        );
        let zero = vec![0.0; 3];
        assert_eq!(
            WienerFilter::new(&zero, None, 0.0, DcPolicy::Zero).e(),
            &[0.0, 0.0, 0.0]
        );
    }

    #[test]
    fn mirror_is_an_involution_fixing_the_nyquist_corner() {
        let m = mirror_indices(4, 6);
        assert!(m.iter().enumerate().all(|(i, &j)| m[j] == i));
        assert_eq!(m[0], 0);
        assert_eq!(m[2 * 6 + 3], 2 * 6 + 3);
    }
}
