//! Quadrature of functions known only at the nodes of a table (tabulated n(z)).
//!
//! Each table interval [z_i, z_{i+1}] is integrated exactly for the cubic Lagrange interpolant
//! through the four nearest nodes (i−1 … i+2, shifted inwards at the ends; fewer nodes for tiny
//! tables). On a uniform grid this is the fourth-order rule h/24 (−f_{i−1} + 13f_i + 13f_{i+1} −
//! f_{i+2}) with one-sided end intervals; unlike Simpson it needs no even interval count, works
//! on non-uniform tables and gives every partial (tail) integral with the same accuracy.

/// Abscissa of the two-point Gauss rule on [−1, 1] (exact for cubics).
const GAUSS2: f64 = 0.577_350_269_189_625_8;

/// Start and length of the interpolation stencil of interval `i` (nodes `i`, `i + 1`), using
/// only nodes in `[first, n)`: four nodes centred on the interval where possible.
pub(crate) fn stencil(i: usize, first: usize, n: usize) -> (usize, usize) {
    let len = (n - first).min(4);
    let start = i.saturating_sub(1).max(first).min(n - len);
    (start, len)
}

/// Value at `x` of the Lagrange polynomial through `(zs[k], fs[k])`.
#[inline]
pub(crate) fn lagrange(zs: &[f64], fs: &[f64], x: f64) -> f64 {
    let mut s = 0.0;
    for j in 0..zs.len() {
        let mut l = fs[j];
        for m in 0..zs.len() {
            if m != j {
                l *= (x - zs[m]) / (zs[j] - zs[m]);
            }
        }
        s += l;
    }
    s
}

/// Weights (× h/24) of the exact integral of the cubic through four equispaced nodes over its
/// first, middle and last interval (Adams–Moulton end rule and the central rule).
const UNIFORM_WEIGHTS: [[f64; 4]; 3] = [
    [9.0, 19.0, -5.0, 1.0],
    [-1.0, 13.0, 13.0, -1.0],
    [1.0, -5.0, 19.0, 9.0],
];

/// ∫ over [z_i, z_{i+1}] of the stencil interpolant of `f` (nodes restricted to `[first, n)`).
///
/// Equispaced four-node stencils (spacings equal to 10⁻¹¹ relative, e.g. the bins' grids) use
/// the closed weights; any other stencil integrates its Lagrange polynomial with the two-point
/// Gauss rule (exact for cubics). Both give the same value to rounding on uniform tables.
#[inline]
pub(crate) fn interval_integral(z: &[f64], f: &[f64], i: usize, first: usize) -> f64 {
    let (s, len) = stencil(i, first, z.len());
    let h = z[i + 1] - z[i];
    if len == 4 {
        let (h0, h1, h2) = (z[s + 1] - z[s], z[s + 2] - z[s + 1], z[s + 3] - z[s + 2]);
        let tol = 1e-11 * h.abs();
        if (h0 - h).abs() <= tol && (h1 - h).abs() <= tol && (h2 - h).abs() <= tol {
            let w = &UNIFORM_WEIGHTS[i - s];
            return h / 24.0 * (w[0] * f[s] + w[1] * f[s + 1] + w[2] * f[s + 2] + w[3] * f[s + 3]);
        }
    }
    let zs = &z[s..s + len];
    let fs = &f[s..s + len];
    let half = 0.5 * h;
    let mid = 0.5 * (z[i + 1] + z[i]);
    half * (lagrange(zs, fs, mid - half * GAUSS2) + lagrange(zs, fs, mid + half * GAUSS2))
}

/// ∫ over the whole table of the piecewise interpolant of `f`.
pub(crate) fn table_integral(z: &[f64], f: &[f64]) -> f64 {
    (0..z.len().saturating_sub(1))
        .map(|i| interval_integral(z, f, i, 0))
        .sum()
}

/// Tails T_j = ∫_{z_j}^{z_end} (interpolant of f) for every node j (T_{n−1} = 0), computed only
/// for j ≥ `first` (entries below are NaN: the stencil must not touch unusable nodes).
pub(crate) fn tail_integrals(z: &[f64], f: &[f64], first: usize) -> Vec<f64> {
    let n = z.len();
    let mut tails = vec![f64::NAN; n];
    if n == 0 || first >= n {
        return tails;
    }
    tails[n - 1] = 0.0;
    let mut acc = 0.0;
    for i in (first..n - 1).rev() {
        acc += interval_integral(z, f, i, first);
        tails[i] = acc;
    }
    tails
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_quadrature_is_exact_for_cubics_on_non_uniform_tables() {
        let z = [0.0f64, 0.1, 0.25, 0.3, 0.55, 0.6, 0.9, 1.0];
        let f: Vec<f64> = z
            .iter()
            .map(|&x| 1.0 - 2.0 * x + 3.0 * x * x - 4.0 * x.powi(3))
            .collect();
        let exact = |x: f64| x - x * x + x.powi(3) - x.powi(4);
        let got = table_integral(&z, &f);
        assert!((got - (exact(1.0) - exact(0.0))).abs() < 1e-15);
        let tails = tail_integrals(&z, &f, 0);
        for (j, t) in tails.iter().enumerate() {
            assert!((t - (exact(1.0) - exact(z[j]))).abs() < 1e-15, "tail {j}");
        }
    }

    #[test]
    fn closed_uniform_weights_equal_the_lagrange_integral() {
        // On a uniform table the closed weights and the Gauss-integrated Lagrange cubic are the
        // same quadrature: agreement to rounding (1e-15) for every interval position.
        let z: Vec<f64> = (0..9).map(|i| 0.3 + 0.125 * i as f64).collect();
        let f: Vec<f64> = z.iter().map(|&x: &f64| (3.0 * x).sin() + x.exp()).collect();
        let mut zp = z.clone();
        for (k, v) in zp.iter_mut().enumerate() {
            *v += 1e-9 * (k % 2) as f64; // just non-uniform enough to take the Lagrange path
        }
        for i in 0..8 {
            let closed = interval_integral(&z, &f, i, 0);
            let general = interval_integral(&zp, &f, i, 0);
            // The perturbation moves the integral by O(1e-9 · max|f|): compare at 1e-8.
            assert!((closed - general).abs() < 1e-8, "interval {i}");
            let (s, len) = stencil(i, 0, z.len());
            let half = 0.5 * (z[i + 1] - z[i]);
            let mid = 0.5 * (z[i + 1] + z[i]);
            let exact_cubic = half
                * (lagrange(&z[s..s + len], &f[s..s + len], mid - half * GAUSS2)
                    + lagrange(&z[s..s + len], &f[s..s + len], mid + half * GAUSS2));
            assert!((closed - exact_cubic).abs() < 1e-15, "interval {i}");
        }
    }

    #[test]
    fn table_quadrature_is_fourth_order() {
        // Halving h must divide the error of ∫₀¹ eˣ sin 5x by ≈ 16 (fourth order).
        let err = |n: usize| {
            let z: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
            let f: Vec<f64> = z.iter().map(|&x| x.exp() * (5.0 * x).sin()).collect();
            // ∫ eˣ sin 5x = eˣ (sin 5x − 5 cos 5x)/26
            let anti = |x: f64| x.exp() * ((5.0 * x).sin() - 5.0 * (5.0 * x).cos()) / 26.0;
            (table_integral(&z, &f) - (anti(1.0) - anti(0.0))).abs()
        };
        // (Pre-asymptotic ratios are 19.8, 18.5 for n = 32, 64; they tend to 16 from above.)
        let e: Vec<f64> = [128, 256, 512].iter().map(|&n| err(n)).collect();
        for w in e.windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 14.0 && ratio < 18.0, "ratio {ratio}");
        }
    }

    #[test]
    fn tails_skip_nodes_below_first() {
        let z = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        let f = [f64::NAN, 1.0, 1.0, 1.0, 1.0, 1.0];
        let t = tail_integrals(&z, &f, 1);
        assert!(t[0].is_nan());
        assert!((t[1] - 0.4).abs() < 1e-15);
    }
}
