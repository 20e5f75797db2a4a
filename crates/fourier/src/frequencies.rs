//! FFT sample frequencies in cycles per pixel, numpy `fftfreq` order.

use ndarray::Array2;

/// The frequency of each FFT index on an axis of length `n`, in cycles per pixel, in numpy
/// `fftfreq` order: `i/n` for `i < ⌈n/2⌉`, `(i − n)/n` after, so for even `n` the index `n/2`
/// is `−½` (`docs/methods/reconstruction-2d.md` §0).
pub fn fftfreq(n: usize) -> Vec<f64> {
    let half = n.div_ceil(2);
    (0..n)
        .map(|i| {
            if i < half {
                i as f64 / n as f64
            } else {
                (i as f64 - n as f64) / n as f64
            }
        })
        .collect()
}

/// The signed integer frequency index of FFT index `i` (`i` or `i − n`, fftfreq order).
pub fn signed_index(i: usize, n: usize) -> isize {
    if i < n.div_ceil(2) {
        i as isize
    } else {
        i as isize - n as isize
    }
}

/// `|k| = sqrt(k1² + k2²)` in cycles per pixel for every FFT index of a `[ny][nx]` array, in
/// unshifted (fftfreq) order: `k1` along x (axis 1), `k2` along y (axis 0). No `fftshift`, so
/// odd sizes are handled like even ones (`docs/methods/reconstruction-2d.md` §4.3).
pub fn frequency_magnitude(ny: usize, nx: usize) -> Array2<f64> {
    let (fx, fy) = (fftfreq(nx), fftfreq(ny));
    Array2::from_shape_fn((ny, nx), |(y, x)| fx[x].hypot(fy[y]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fftfreq_matches_numpy_order() {
        assert_eq!(fftfreq(4), vec![0.0, 0.25, -0.5, -0.25]);
        assert_eq!(fftfreq(5), vec![0.0, 0.2, 0.4, -0.4, -0.2]);
        assert_eq!(signed_index(2, 4), -2);
        assert_eq!(signed_index(2, 5), 2);
    }

    #[test]
    fn frequency_magnitude_is_unshifted() {
        let k = frequency_magnitude(4, 5);
        assert_eq!(k[[0, 0]], 0.0);
        assert_eq!(k[[2, 0]], 0.5);
        assert!((k[[1, 1]] - (0.25f64.hypot(0.2))).abs() < 1e-16);
    }
}
