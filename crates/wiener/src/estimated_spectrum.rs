//! The data-estimated signal spectrum of `docs/methods/reconstruction-2d.md` §4.4: annulus-averaged
//! KS power minus the noise power.

use wlmap_core::Result;
use wlmap_fourier::{frequency_magnitude, Complex64, IsotropicBinning};

use crate::wiener_params::Interpolation;

/// Estimates P_s,E and P_s,B from one complex KS spectrum and lays them onto the FFT grid.
///
/// - Annuli: `wlmap_fourier::IsotropicBinning` — bin floor(|k| N), N = max(nx, ny), width 1/N
///   cycles per pixel; bin 0 holds k = 0 only.
/// - P̂_{E,i} = mean over annulus i of |κ̂_E(k)|²/N_pix with κ̂_E(k) = ½[κ̂(k) + κ̂(−k)*] (and
///   κ̂_B = [κ̂(k) − κ̂(−k)*]/2i), κ̂ the FFT of the complex KS map κ_E + iκ_B; then
///   P_s,i = max(P̂_i − P_n, 0), E and B separately.
/// - Onto the grid: `Nearest` uses the annulus of each frequency, P_s(k) = P_s,floor(|k|N)
///   (pycs); `Linear` interpolates linearly in |k| between the annuli's mean |k| (bins ≥ 1 that
///   hold frequencies), holding the end values beyond the first and last node.
#[derive(Debug, Clone)]
pub(crate) struct SpectrumEstimator {
    bins: Vec<usize>,
    counts: Vec<usize>,
    interp: Interpolation,
    /// Per FFT index: (lower bin, upper bin, weight of the upper) for `Linear`.
    stencil: Vec<(usize, usize, f64)>,
}

impl SpectrumEstimator {
    pub(crate) fn new(ny: usize, nx: usize, interp: Interpolation) -> Result<Self> {
        let binning = IsotropicBinning::new(ny, nx)?;
        let kmag = frequency_magnitude(ny, nx);
        let kvals: Vec<f64> = kmag.iter().copied().collect();
        let mean_k = binning.average(&kvals)?;
        let counts = binning.counts().to_vec();
        let nodes: Vec<(usize, f64)> = (1..counts.len())
            .filter(|&i| counts[i] > 0)
            .map(|i| (i, mean_k[i]))
            .collect();
        let mut bins = Vec::with_capacity(ny * nx);
        for y in 0..ny {
            for x in 0..nx {
                bins.push(binning.bin_of(y, x));
            }
        }
        let stencil = kvals
            .iter()
            .map(|&k| {
                if nodes.is_empty() {
                    return (0, 0, 0.0);
                }
                let j = nodes.partition_point(|&(_, x)| x <= k);
                if j == 0 {
                    (nodes[0].0, nodes[0].0, 0.0)
                } else if j == nodes.len() {
                    let l = nodes[j - 1].0;
                    (l, l, 0.0)
                } else {
                    let ((i0, x0), (i1, x1)) = (nodes[j - 1], nodes[j]);
                    (i0, i1, (k - x0) / (x1 - x0))
                }
            })
            .collect();
        Ok(SpectrumEstimator {
            bins,
            counts,
            interp,
            stencil,
        })
    }

    /// Number of annuli.
    pub(crate) fn n_bins(&self) -> usize {
        self.counts.len()
    }

    /// Annulus-averaged (P̂_E, P̂_B) of the complex KS spectrum `spec` (pixel units).
    pub(crate) fn measured_power(
        &self,
        spec: &[Complex64],
        mirror: &[usize],
    ) -> (Vec<f64>, Vec<f64>) {
        let n = spec.len() as f64;
        let mut pe = vec![0.0; self.n_bins()];
        let mut pb = vec![0.0; self.n_bins()];
        for (i, (&a, &bin)) in spec.iter().zip(&self.bins).enumerate() {
            let b = spec[mirror[i]].conj();
            pe[bin] += 0.25 * (a + b).norm_sqr();
            pb[bin] += 0.25 * (a - b).norm_sqr();
        }
        for ((e, b), &c) in pe.iter_mut().zip(pb.iter_mut()).zip(&self.counts) {
            if c > 0 {
                *e /= n * c as f64;
                *b /= n * c as f64;
            }
        }
        (pe, pb)
    }

    /// P_s = max(P̂ − `pn`, 0) per annulus, laid onto the FFT grid (`out`, length N_pix).
    pub(crate) fn signal_grid(&self, measured: &[f64], pn: f64, out: &mut Vec<f64>) {
        let ps: Vec<f64> = measured.iter().map(|p| (p - pn).max(0.0)).collect();
        out.clear();
        match self.interp {
            Interpolation::Nearest => out.extend(self.bins.iter().map(|&b| ps[b])),
            Interpolation::Linear => out.extend(
                self.stencil
                    .iter()
                    .map(|&(i0, i1, t)| (1.0 - t) * ps[i0] + t * ps[i1]),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wiener_filter::mirror_indices;
    use wlmap_fourier::{isotropic_power_spectrum, Fft2};

    #[test]
    fn measured_e_power_equals_the_fourier_crate_spectrum_of_the_e_map() {
        // P̂_E from the complex spectrum vs isotropic_power_spectrum of the real E map (and B):
        // the same sums, rounding only (1e-13 relative).
        let (ny, nx) = (12, 10);
        let e: Vec<f64> = (0..ny * nx)
            .map(|i| ((i * 7 % 13) as f64 - 6.0) * 0.1)
            .collect();
        let b: Vec<f64> = (0..ny * nx)
            .map(|i| ((i * 5 % 9) as f64 - 4.0) * 0.3)
            .collect();
        let fft = Fft2::new(ny, nx).unwrap();
        let mut spec: Vec<Complex64> = e
            .iter()
            .zip(&b)
            .map(|(&a, &c)| Complex64::new(a, c))
            .collect();
        fft.forward_slice(&mut spec, &mut fft.workspace()).unwrap();
        let est = SpectrumEstimator::new(ny, nx, Interpolation::Nearest).unwrap();
        let (pe, pb) = est.measured_power(&spec, &mirror_indices(ny, nx));
        let view = |v: &Vec<f64>| {
            ndarray::ArrayView2::from_shape((ny, nx), v)
                .unwrap()
                .to_owned()
        };
        let we = isotropic_power_spectrum(view(&e).view()).unwrap();
        let wb = isotropic_power_spectrum(view(&b).view()).unwrap();
        for i in 0..pe.len() {
            assert!(
                (pe[i] - we[i]).abs() <= 1e-13 * we[i].max(1e-300),
                "E bin {i}"
            );
            assert!(
                (pb[i] - wb[i]).abs() <= 1e-13 * wb[i].max(1e-300),
                "B bin {i}"
            );
        }
    }

    #[test]
    fn linear_grid_reproduces_a_spectrum_linear_in_k_between_nodes() {
        // If P_s per annulus equals a·(mean |k| of the annulus) + c, linear interpolation gives
        // a|k| + c at every frequency between the first and last node (rounding: 1e-13).
        let (ny, nx) = (16, 16);
        let est = SpectrumEstimator::new(ny, nx, Interpolation::Linear).unwrap();
        let kmag = frequency_magnitude(ny, nx);
        let binning = IsotropicBinning::new(ny, nx).unwrap();
        let mean_k = binning
            .average(&kmag.iter().copied().collect::<Vec<_>>())
            .unwrap();
        let measured: Vec<f64> = mean_k.iter().map(|k| 2.0 * k + 0.5).collect();
        let mut grid = Vec::new();
        est.signal_grid(&measured, 0.25, &mut grid);
        let (lo, hi) = (mean_k[1], mean_k[mean_k.len() - 1]);
        for (g, &k) in grid.iter().zip(kmag.iter()) {
            if k >= lo && k <= hi {
                assert!((g - (2.0 * k + 0.25)).abs() < 1e-13, "k = {k}");
            }
        }
    }
}
