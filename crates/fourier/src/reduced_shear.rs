//! Kaiser–Squires from reduced shear g = γ/(1 − κ), by fixed-point iteration
//! (`docs/methods/reconstruction-2d.md` §2.5).

use crate::kaiser_squires::{KaiserSquires, KsWorkspace};
use ndarray::{Array2, ArrayView2, ArrayViewMut2, Zip};
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Parameters of the reduced-shear iteration (default off in the methods: simulated data are
/// shear).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReducedShear {
    /// Stop when `max |κ_E,n+1 − κ_E,n| <` this (default 1e-5).
    pub tolerance: f64,
    /// Iteration cap (default 100).
    pub max_iterations: usize,
    /// κ is capped at this value in `1 − min(κ, cap)` (default 0.99).
    pub kappa_cap: f64,
}

impl Default for ReducedShear {
    fn default() -> Self {
        ReducedShear {
            tolerance: 1e-5,
            max_iterations: 100,
            kappa_cap: 0.99,
        }
    }
}

impl ReducedShear {
    /// `tolerance > 0`, `max_iterations ≥ 1`, `kappa_cap < 1`.
    pub fn validate(&self) -> Result<()> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(Error::param(
                "reduced_shear.tolerance",
                self.tolerance,
                "must be finite and > 0",
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::param(
                "reduced_shear.max_iterations",
                0,
                "must be ≥ 1",
            ));
        }
        if !(self.kappa_cap.is_finite() && self.kappa_cap < 1.0) {
            return Err(Error::param(
                "reduced_shear.kappa_cap",
                self.kappa_cap,
                "must be finite and < 1 (1 − κ must stay positive)",
            ));
        }
        Ok(())
    }
}

/// How the reduced-shear iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedShearOutcome {
    /// Number of KS inversions performed.
    pub iterations: usize,
    /// `max |Δκ_E|` of the last iteration.
    pub max_change: f64,
    /// Whether `max_change < tolerance` was reached.
    pub converged: bool,
}

/// Convergence from reduced shear (`docs/methods/reconstruction-2d.md` §2.5): starting from κ = 0,
/// iterate `γ = (1 − min(κ_E, cap)) g`, `(κ_E, κ_B) = KS(γ)` until `max |Δκ_E| < tolerance`
/// (or `max_iterations`). Writes the final `κ_E`, `κ_B`; allocates four maps per call (it is
/// called once per reconstruction). Non-convergence is reported in the outcome, not an error.
#[allow(clippy::too_many_arguments)]
pub fn reduced_shear_to_kappa(
    ks: &KaiserSquires,
    g1: ArrayView2<f64>,
    g2: ArrayView2<f64>,
    params: &ReducedShear,
    mut kappa_e: ArrayViewMut2<f64>,
    mut kappa_b: ArrayViewMut2<f64>,
    ws: &mut KsWorkspace,
) -> Result<ReducedShearOutcome> {
    params.validate()?;
    let shape = ks.shape();
    let mut ke = Array2::<f64>::zeros(shape);
    let mut kb = Array2::<f64>::zeros(shape);
    let mut gamma1 = Array2::<f64>::zeros(shape);
    let mut gamma2 = Array2::<f64>::zeros(shape);
    let mut outcome = ReducedShearOutcome {
        iterations: 0,
        max_change: f64::INFINITY,
        converged: false,
    };
    if g1.dim() != shape || g2.dim() != shape {
        return Err(Error::Shape(format!(
            "reduced shear maps {:?}, {:?} do not match the plan shape {shape:?}",
            g1.shape(),
            g2.shape()
        )));
    }
    while outcome.iterations < params.max_iterations {
        Zip::from(&mut gamma1)
            .and(&mut gamma2)
            .and(&g1)
            .and(&g2)
            .and(&kappa_e)
            .for_each(|a, b, &u, &v, &k| {
                let f = if outcome.iterations == 0 {
                    1.0
                } else {
                    1.0 - k.min(params.kappa_cap)
                };
                *a = f * u;
                *b = f * v;
            });
        ks.shear_to_kappa_into(
            gamma1.view(),
            gamma2.view(),
            ke.view_mut(),
            kb.view_mut(),
            ws,
        )?;
        let change = if outcome.iterations == 0 {
            ke.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        } else {
            ke.iter()
                .zip(kappa_e.iter())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        };
        kappa_e.assign(&ke);
        kappa_b.assign(&kb);
        outcome.iterations += 1;
        outcome.max_change = change;
        if change < params.tolerance {
            outcome.converged = true;
            break;
        }
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NyquistPolicy;

    #[test]
    fn reduced_shear_iteration_recovers_kappa_from_g() {
        // Build g = γ/(1 − κ) from a known κ (zero-mean blob), invert, compare. The fixed
        // point is κ up to the tolerance times the contraction factor (~max|κ| ≈ 0.2).
        let n = 33;
        let blob = Array2::from_shape_fn((n, n), |(y, x)| {
            let r2 = (x as f64 - 16.0).powi(2) + (y as f64 - 16.0).powi(2);
            0.2 * (-r2 / 18.0).exp()
        });
        let kappa = &blob - blob.mean().unwrap();
        let ks = KaiserSquires::new(n, n, NyquistPolicy::Complex).unwrap();
        let (gm1, gm2) = ks
            .kappa_to_shear(kappa.view(), Array2::zeros((n, n)).view())
            .unwrap();
        let g1 = Array2::from_shape_fn((n, n), |i| gm1[i] / (1.0 - kappa[i]));
        let g2 = Array2::from_shape_fn((n, n), |i| gm2[i] / (1.0 - kappa[i]));
        let mut ws = ks.workspace();
        let (mut ke, mut kb) = (Array2::zeros((n, n)), Array2::zeros((n, n)));
        let out = reduced_shear_to_kappa(
            &ks,
            g1.view(),
            g2.view(),
            &ReducedShear::default(),
            ke.view_mut(),
            kb.view_mut(),
            &mut ws,
        )
        .unwrap();
        assert!(out.converged && out.iterations > 1);
        let err = ke
            .iter()
            .zip(kappa.iter())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-4, "{err}");
        assert!(kb.iter().all(|v| v.abs() < 1e-4));
    }

    #[test]
    fn reduced_shear_params_are_validated() {
        assert!(ReducedShear {
            tolerance: 0.0,
            ..Default::default()
        }
        .validate()
        .is_err());
        assert!(ReducedShear {
            kappa_cap: 1.0,
            ..Default::default()
        }
        .validate()
        .is_err());
        assert!(ReducedShear {
            max_iterations: 0,
            ..Default::default()
        }
        .validate()
        .is_err());
    }
}
