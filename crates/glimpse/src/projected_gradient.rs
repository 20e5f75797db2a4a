//! Accelerated projected gradient for the same fit as [`crate::ActiveSet`]:
//! min ½aᵀHa − cᵀa (a ≥ 0 with positivity), FISTA (Beck & Teboulle 2009) with gradient restart
//! (O'Donoghue & Candès 2015) in the metric of a diagonal preconditioner D. Because D is
//! diagonal, the D-metric projection onto {a ≥ 0} is the plain clip, so positivity is exact —
//! no clip-and-map-back. Used as an independent cross-check of the active-set solution.

use crate::gram::GramColumns;
use crate::{Atom, Preconditioner};
use wlmap_core::Result;

/// Outcome of [`projected_gradient`].
#[derive(Debug, Clone, PartialEq)]
pub struct PgReport {
    /// Amplitudes.
    pub a: Vec<f64>,
    /// Iterations run.
    pub iterations: usize,
    /// Momentum restarts.
    pub restarts: usize,
    /// Whether the KKT tolerance was reached.
    pub converged: bool,
    /// Largest single-coordinate decrease still available, max_j g_j⁺²/(2H_jj).
    pub kkt: f64,
    /// q(a) = ½aᵀHa − cᵀa per iteration (non-increasing up to restarts).
    pub history: Vec<f64>,
}

fn matvec(h: &[f64], n: usize, x: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = h[i * n..(i + 1) * n]
            .iter()
            .zip(x)
            .map(|(a, b)| a * b)
            .sum();
    }
}

/// Solves the fit on the dense Gram matrix of `atoms` (built column by column from `oracle`;
/// n² memory, meant for moderate supports), starting from `a0`, with linear term `c`.
/// Stops when no coordinate can lower q by more than `tol` or after `max_iter` iterations.
#[allow(clippy::too_many_arguments)]
pub fn projected_gradient(
    atoms: &[Atom],
    oracle: &mut dyn GramColumns,
    c: &[f64],
    a0: &[f64],
    nonneg: bool,
    preconditioner: Preconditioner,
    tol: f64,
    max_iter: usize,
) -> Result<PgReport> {
    let n = atoms.len();
    let mut h = vec![0.0; n * n];
    let mut col = vec![0.0; n];
    for q in 0..n {
        oracle.column(atoms, q, 0..n, &mut col)?;
        for p in 0..n {
            h[p * n + q] = col[p];
        }
    }
    let diag: Vec<f64> = (0..n)
        .map(|i| h[i * n + i].max(f64::MIN_POSITIVE))
        .collect();
    let d: Vec<f64> = match preconditioner {
        Preconditioner::Jacobi => diag.iter().map(|v| 1.0 / v).collect(),
        Preconditioner::None => vec![1.0; n],
    };
    // λ_max of D^{1/2} H D^{1/2} by power iteration (deterministic start), with a 10 %
    // margin; a monotonicity safeguard below doubles L if the estimate was still too low.
    let mut v: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64 * 0.1).collect();
    let mut hv = vec![0.0; n];
    let mut lip = 0.0;
    for _ in 0..100 {
        let sv: Vec<f64> = v.iter().zip(&d).map(|(x, di)| x * di.sqrt()).collect();
        matvec(&h, n, &sv, &mut hv);
        let w: Vec<f64> = hv.iter().zip(&d).map(|(x, di)| x * di.sqrt()).collect();
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let new = norm / vn.max(f64::MIN_POSITIVE);
        v = w.iter().map(|x| x / norm.max(f64::MIN_POSITIVE)).collect();
        if (new - lip).abs() <= 1e-10 * new {
            lip = new;
            break;
        }
        lip = new;
    }
    let mut lip = 1.1 * lip.max(f64::MIN_POSITIVE);
    let proj = |x: f64| if nonneg { x.max(0.0) } else { x };
    let q_of = |a: &[f64], ha: &[f64]| -> f64 {
        a.iter()
            .zip(ha)
            .zip(c)
            .map(|((ai, hi), ci)| ai * (0.5 * hi - ci))
            .sum()
    };
    let mut x: Vec<f64> = a0.iter().map(|&v| proj(v)).collect();
    let mut hx = vec![0.0; n];
    matvec(&h, n, &x, &mut hx);
    let mut qx = q_of(&x, &hx);
    let mut y = x.clone();
    let mut hy = hx.clone();
    let mut t = 1.0f64;
    let mut rep = PgReport {
        a: Vec::new(),
        iterations: 0,
        restarts: 0,
        converged: false,
        kkt: f64::INFINITY,
        history: vec![qx],
    };
    let mut xn = vec![0.0; n];
    let mut hxn = vec![0.0; n];
    let kkt_of = |a: &[f64], ha: &[f64]| -> f64 {
        let mut k = 0.0f64;
        for i in 0..n {
            let g = ha[i] - c[i];
            let pg = if nonneg && a[i] == 0.0 { g.min(0.0) } else { g };
            k = k.max(0.5 * pg * pg / diag[i]);
        }
        k
    };
    while rep.iterations < max_iter {
        if kkt_of(&x, &hx) <= tol {
            rep.converged = true;
            break;
        }
        rep.iterations += 1;
        for i in 0..n {
            xn[i] = proj(y[i] - d[i] / lip * (hy[i] - c[i]));
        }
        matvec(&h, n, &xn, &mut hxn);
        let qn = q_of(&xn, &hxn);
        if qn > qx {
            // Not a descent step: restart the momentum from x; if even the plain step from x
            // fails, the Lipschitz estimate was low.
            rep.restarts += 1;
            t = 1.0;
            if y == x {
                lip *= 2.0;
            }
            y.copy_from_slice(&x);
            hy.copy_from_slice(&hx);
            continue;
        }
        let tn = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        let restart: f64 = (0..n).map(|i| (y[i] - xn[i]) * (xn[i] - x[i])).sum();
        if restart > 0.0 {
            rep.restarts += 1;
            t = 1.0;
            y.copy_from_slice(&xn);
            hy.copy_from_slice(&hxn);
        } else {
            let beta = (t - 1.0) / tn;
            for i in 0..n {
                y[i] = xn[i] + beta * (xn[i] - x[i]);
                hy[i] = hxn[i] + beta * (hxn[i] - hx[i]);
            }
            t = tn;
        }
        x.copy_from_slice(&xn);
        hx.copy_from_slice(&hxn);
        qx = qn;
        rep.history.push(qx);
    }
    rep.kkt = kkt_of(&x, &hx);
    rep.a = x;
    Ok(rep)
}
