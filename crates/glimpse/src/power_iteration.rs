//! Largest eigenvalue of the data-term Hessian R†WR by power iteration on the operator actually
//! used (`docs/methods/glimpse.md` §8.1).

use crate::seeds::{stream_seed, PURPOSE_POWER_ITERATION};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use wlmap_core::Result;

/// Outcome of [`power_iteration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerIteration {
    /// The Rayleigh quotient at exit, λ ≈ λ_max.
    pub lambda: f64,
    /// Iterations run.
    pub iterations: usize,
}

/// Power iteration for the largest eigenvalue of the symmetric positive semi-definite operator
/// `apply` (out = A v) on vectors of length `n`, from a Gaussian start vector drawn from
/// `Pcg64::seed_from_u64(stream_seed(seed, 0, 0, 3))`. Stops when the Rayleigh quotient
/// changes by less than `tol` relative, or after `max_iter` iterations.
pub fn power_iteration(
    n: usize,
    seed: u64,
    tol: f64,
    max_iter: usize,
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<PowerIteration> {
    let mut rng = Pcg64::seed_from_u64(stream_seed(seed, 0, 0, PURPOSE_POWER_ITERATION));
    let mut v: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
    let mut av = vec![0.0; n];
    let norm = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>().sqrt();
    let nv = norm(&v);
    v.iter_mut().for_each(|a| *a /= nv);
    let mut lambda = 0.0;
    let mut it = 0;
    while it < max_iter {
        it += 1;
        apply(&v, &mut av)?;
        let rq: f64 = v.iter().zip(&av).map(|(a, b)| a * b).sum();
        let na = norm(&av);
        let done = it > 1 && (rq - lambda).abs() <= tol * rq.abs();
        lambda = rq;
        if done || na == 0.0 {
            break;
        }
        for (a, b) in v.iter_mut().zip(&av) {
            *a = b / na;
        }
    }
    Ok(PowerIteration {
        lambda,
        iterations: it,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_iteration_finds_the_top_eigenvalue_of_a_diagonal_operator() {
        let d = [0.5, 3.0, 1.0, 2.9, 0.1];
        let p = power_iteration(5, 1, 1e-14, 10_000, |v, out| {
            for i in 0..5 {
                out[i] = d[i] * v[i];
            }
            Ok(())
        })
        .unwrap();
        // Rayleigh quotient error decays like (2.9/3)^(2k); tolerance 1e-14 on the change
        // leaves an error ≲ 1e-12 relative.
        assert!((p.lambda - 3.0).abs() < 1e-10 * 3.0, "{p:?}");
    }
}
