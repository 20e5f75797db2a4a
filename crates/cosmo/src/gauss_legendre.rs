//! Gauss–Legendre quadrature rules.

/// An n-point Gauss–Legendre rule on [−1, 1]: ∫₋₁¹ f ≈ Σ wᵢ f(xᵢ), exact for polynomials of
/// degree ≤ 2n − 1.
///
/// Nodes are the roots of the Legendre polynomial Pₙ, found by Newton's method from the
/// asymptotic guess xᵢ ≈ cos(π(i − ¼)/(n + ½)); weights wᵢ = 2/[(1 − xᵢ²) Pₙ′(xᵢ)²]
/// (Abramowitz & Stegun 25.4.29). Nodes are accurate to a few ulp.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// The `n`-point rule (`n ≥ 1`; `n = 0` gives the empty rule, whose integrals are 0).
    pub fn new(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre_and_derivative(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() <= 1e-16 * x.abs().max(1.0) {
                    break;
                }
            }
            let (_, d) = legendre_and_derivative(n, x);
            if d.is_finite() {
                dp = d;
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            // Symmetric pair: −x at the front, +x at the back, so nodes increase.
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        GaussLegendre { nodes, weights }
    }

    /// Nodes on [−1, 1], increasing.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// Weights, summing to 2.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// ∫ₐᵇ f(x) dx with the rule mapped affinely onto [a, b] (b < a gives the negative).
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut s = 0.0;
        for (x, w) in self.nodes.iter().zip(&self.weights) {
            s += w * f(mid + half * x);
        }
        s * half
    }

    /// ∫ₐᵇ f with the interval cut into `pieces` equal parts, the rule on each.
    pub fn integrate_composite(
        &self,
        a: f64,
        b: f64,
        pieces: usize,
        mut f: impl FnMut(f64) -> f64,
    ) -> f64 {
        let pieces = pieces.max(1);
        let h = (b - a) / pieces as f64;
        (0..pieces)
            .map(|k| {
                let lo = a + h * k as f64;
                let hi = if k + 1 == pieces { b } else { lo + h };
                self.integrate(lo, hi, &mut f)
            })
            .sum()
    }
}

/// Pₙ(x) and Pₙ′(x) by the three-term recurrence (n + 1)Pₙ₊₁ = (2n + 1)x Pₙ − n Pₙ₋₁.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    if n == 0 {
        return (1.0, 0.0);
    }
    let (mut p0, mut p1) = (1.0, x);
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_polynomials_of_degree_2n_minus_1() {
        for n in [1usize, 2, 3, 5, 8, 16, 48] {
            let gl = GaussLegendre::new(n);
            let wsum: f64 = gl.weights().iter().sum();
            // Weights sum to 2 (degree 0), to rounding: n terms of O(1/n), ≲ n ulp.
            assert!((wsum - 2.0).abs() < 1e-14, "n = {n}: Σw = {wsum}");
            for deg in 0..(2 * n) {
                let exact = if deg % 2 == 0 {
                    2.0 / (deg as f64 + 1.0)
                } else {
                    0.0
                };
                let got = gl.integrate(-1.0, 1.0, |x| x.powi(deg as i32));
                assert!(
                    (got - exact).abs() < 2e-14,
                    "n = {n}, degree {deg}: {got} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn gauss_legendre_nodes_increase_and_are_symmetric() {
        let gl = GaussLegendre::new(17);
        for w in gl.nodes().windows(2) {
            assert!(w[1] > w[0]);
        }
        for i in 0..17 {
            assert_eq!(gl.nodes()[i], -gl.nodes()[16 - i]);
        }
    }

    #[test]
    fn composite_rule_integrates_an_exponential() {
        let gl = GaussLegendre::new(8);
        let got = gl.integrate_composite(0.0, 3.0, 5, f64::exp);
        // ∫₀³ eˣ = e³ − 1; 8-point rule on width 0.6: error ~ 0.6¹⁷/… ≪ 1e-14.
        assert!((got / (3f64.exp() - 1.0) - 1.0).abs() < 1e-14);
    }
}
