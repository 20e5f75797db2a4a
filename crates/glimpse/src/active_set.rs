//! Exact least squares on the support: the Lawson–Hanson active-set method for
//! min_a q(a) = ½ aᵀHa − cᵀa subject to a ≥ 0 (or unconstrained), with the Gram matrix H
//! accessed column by column and an incremental Cholesky factor of the active block.
//!
//! Lawson & Hanson (1974), *Solving Least Squares Problems*, ch. 23, in the normal-equation
//! form (as `scipy.optimize.nnls` for the QP). Each iteration adds the atom that can lower q
//! the most, w_j²/(2H_jj) with w = c − Ha, solves the unconstrained problem on the active set
//! and, if a component turns non-positive, steps back along the segment to the first bound
//! and drops the atoms that reached it; q decreases strictly at every accepted step. The
//! method stops when no atom can lower q by more than `tol` — for this convex problem the
//! KKT conditions then certify the minimum to that tolerance. The line-of-sight
//! ill-conditioning (cond M ~ 10¹⁶) is handled by the factorisation itself: an atom whose
//! Cholesky pivot falls below `rank_tol · H_jj` is linearly dependent on the active set to
//! working precision and is not added.

use crate::gram::GramColumns;
use crate::Atom;
use wlmap_core::{Error, Result};

/// What one call of [`ActiveSet::solve`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitReport {
    /// Atoms added (outer iterations).
    pub iterations: usize,
    /// Back-steps that dropped atoms from the active set.
    pub removals: usize,
    /// Candidate atoms skipped as numerically dependent.
    pub dependent: usize,
    /// Whether the KKT tolerance was reached (false: iteration limit).
    pub converged: bool,
    /// Largest possible decrease of q by a single atom at exit, max_j w_j⁺²/(2H_jj)
    /// (projected gradient, Jacobi-scaled, in objective units).
    pub kkt: f64,
}

/// State of the fit: amplitudes, the active (passive, in Lawson–Hanson's words) set with its
/// Gram columns and Cholesky factor. Grows as atoms are appended between rounds.
#[derive(Debug, Clone, Default)]
pub struct ActiveSet {
    c: Vec<f64>,
    scale: Vec<f64>,
    a: Vec<f64>,
    w: Vec<f64>,
    active: Vec<usize>,
    /// Full columns H[·][active[k]], each of length n.
    cols: Vec<Vec<f64>>,
    /// Packed lower-triangular Cholesky factor of H restricted to the active set.
    chol: Vec<f64>,
    excluded: Vec<bool>,
    /// Atoms kept out of the fit until [`ActiveSet::bar`] changes it.
    barred: Vec<bool>,
    history: Vec<f64>,
}

impl ActiveSet {
    /// An empty problem.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of atoms.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether there are no atoms.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// Amplitudes a.
    pub fn amplitudes(&self) -> &[f64] {
        &self.a
    }

    /// Indices of the active atoms.
    pub fn active(&self) -> &[usize] {
        &self.active
    }

    /// q after each accepted step of the last [`ActiveSet::solve`] (non-increasing).
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// Appends atoms `atoms[len() ..]` with linear terms `c_new` (c_p = ⟨b, φ_p⟩) and scaling
    /// estimates `scale_new` (≈ H_pp, used to rank candidates); the stored Gram columns of the
    /// active atoms are extended by the new rows. The current amplitudes stay feasible (the new
    /// atoms start at 0), so the next [`ActiveSet::solve`] is warm-started.
    pub fn append(
        &mut self,
        atoms: &[Atom],
        c_new: &[f64],
        scale_new: &[f64],
        oracle: &mut dyn GramColumns,
    ) -> Result<()> {
        let n0 = self.len();
        let n1 = n0 + c_new.len();
        if atoms.len() != n1 || scale_new.len() != c_new.len() {
            return Err(Error::Shape(
                "active set: atom list and new rows disagree".into(),
            ));
        }
        for (k, &q) in self.active.iter().enumerate() {
            let col = &mut self.cols[k];
            col.resize(n1, 0.0);
            oracle.column(atoms, q, n0..n1, &mut col[n0..n1])?;
        }
        self.c.extend_from_slice(c_new);
        self.scale
            .extend(scale_new.iter().map(|&d| d.max(f64::MIN_POSITIVE)));
        self.a.resize(n1, 0.0);
        self.w.resize(n1, 0.0);
        self.excluded.resize(n1, false);
        self.barred.resize(n1, false);
        Ok(())
    }

    /// Keeps the atoms with `barred[p]` out of the active set in later solves (`barred` has one
    /// entry per atom; active atoms should not be barred, their amplitudes are not touched).
    pub fn bar(&mut self, barred: &[bool]) {
        self.barred.clear();
        self.barred.extend_from_slice(barred);
        self.barred.resize(self.len(), false);
    }

    /// The linear term c.
    pub fn linear_term(&self) -> &[f64] {
        &self.c
    }

    /// w = c − Ha.
    fn update_gradient(&mut self) {
        self.w.copy_from_slice(&self.c);
        for (k, &q) in self.active.iter().enumerate() {
            let aq = self.a[q];
            if aq == 0.0 {
                continue;
            }
            for (w, &h) in self.w.iter_mut().zip(&self.cols[k]) {
                *w -= h * aq;
            }
        }
    }

    /// q(a) = ½aᵀHa − cᵀa = −½ aᵀ(c + w), with w current.
    fn objective_from_gradient(&self) -> f64 {
        -0.5 * self
            .a
            .iter()
            .zip(self.c.iter().zip(&self.w))
            .map(|(a, (c, w))| a * (c + w))
            .sum::<f64>()
    }

    /// q(a) at the current amplitudes.
    pub fn objective(&mut self) -> f64 {
        self.update_gradient();
        self.objective_from_gradient()
    }

    fn chol_row(&self, k: usize) -> &[f64] {
        let s = k * (k + 1) / 2;
        &self.chol[s..s + k + 1]
    }

    /// Forward solve L y = h over the current factor (size = active.len()).
    fn forward(&self, h: &mut [f64]) {
        for i in 0..h.len() {
            let row = self.chol_row(i);
            let mut s = h[i];
            for (j, &l) in row[..i].iter().enumerate() {
                s -= l * h[j];
            }
            h[i] = s / row[i];
        }
    }

    /// Backward solve Lᵀ z = y in place.
    fn backward(&self, y: &mut [f64]) {
        let p = y.len();
        for i in (0..p).rev() {
            let mut s = y[i];
            for (j, yj) in y.iter().enumerate().take(p).skip(i + 1) {
                s -= self.chol_row(j)[i] * yj;
            }
            y[i] = s / self.chol_row(i)[i];
        }
    }

    /// Rebuilds the Cholesky factor of the active block from the stored columns; atoms whose
    /// pivot is no longer positive (rounding after removals) are dropped.
    fn rebuild(&mut self, rank_tol: f64) {
        let old = std::mem::take(&mut self.active);
        let old_cols = std::mem::take(&mut self.cols);
        self.chol.clear();
        for (q, col) in old.into_iter().zip(old_cols) {
            let mut h: Vec<f64> = self.active.iter().map(|&p| col[p]).collect();
            self.forward(&mut h);
            let d2 = col[q] - h.iter().map(|v| v * v).sum::<f64>();
            if d2 > rank_tol * col[q] && d2 > 0.0 {
                self.chol.extend_from_slice(&h);
                self.chol.push(d2.sqrt());
                self.active.push(q);
                self.cols.push(col);
            } else {
                self.a[q] = 0.0;
            }
        }
    }

    /// Unconstrained minimiser of q on the active set: H_AA z = c_A.
    fn solve_active(&self) -> Vec<f64> {
        let mut z: Vec<f64> = self.active.iter().map(|&p| self.c[p]).collect();
        self.forward(&mut z);
        self.backward(&mut z);
        z
    }

    /// The best candidate and its possible decrease w_j²/(2 s_j).
    fn best_candidate(&self, nonneg: bool) -> Option<(usize, f64)> {
        let mut in_active = vec![false; self.len()];
        for &p in &self.active {
            in_active[p] = true;
        }
        let mut best: Option<(usize, f64)> = None;
        for (j, (&w, &s)) in self.w.iter().zip(&self.scale).enumerate() {
            if self.excluded[j]
                || self.barred[j]
                || in_active[j]
                || (nonneg && w <= 0.0)
                || w == 0.0
            {
                continue;
            }
            let gain = 0.5 * w * w / s;
            if best.is_none_or(|(_, g)| gain > g) {
                best = Some((j, gain));
            }
        }
        best
    }

    /// Largest single-atom decrease still available, over all atoms that are not barred
    /// (active ones use |w|).
    fn kkt(&self, nonneg: bool) -> f64 {
        let mut k = 0.0f64;
        for (j, (&w, &s)) in self.w.iter().zip(&self.scale).enumerate() {
            if self.barred[j] {
                continue;
            }
            let g = if self.a[j] != 0.0 || !nonneg {
                w.abs()
            } else {
                w.max(0.0)
            };
            k = k.max(0.5 * g * g / s);
        }
        k
    }

    /// Runs Lawson–Hanson from the current state until no atom can lower q by more than
    /// `tol`, or `max_iter` additions.
    pub fn solve(
        &mut self,
        atoms: &[Atom],
        oracle: &mut dyn GramColumns,
        nonneg: bool,
        tol: f64,
        rank_tol: f64,
        max_iter: usize,
    ) -> Result<FitReport> {
        self.solve_significant(atoms, oracle, nonneg, tol, 0.0, rank_tol, max_iter)
    }

    /// [`ActiveSet::solve`] in which an atom enters the active set only while it is
    /// significant: its single-atom decrease w_j²/(2H_jj), with the exact H_jj, must exceed
    /// `min_gain` (= k²/2 for a k-sigma test: w_j/√H_jj is the atom's signal-to-noise ratio in
    /// the current residual, since a noise-only residual has var w_j = H_jj). Candidates
    /// that fail are set aside until the next back-step changes the residual. With
    /// `min_gain = 0` this is the plain method.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_significant(
        &mut self,
        atoms: &[Atom],
        oracle: &mut dyn GramColumns,
        nonneg: bool,
        tol: f64,
        min_gain: f64,
        rank_tol: f64,
        max_iter: usize,
    ) -> Result<FitReport> {
        let mut rep = FitReport::default();
        let n = self.len();
        self.history.clear();
        self.update_gradient();
        self.history.push(self.objective_from_gradient());
        loop {
            let Some((j, gain)) = self.best_candidate(nonneg) else {
                rep.converged = true;
                break;
            };
            if gain <= tol.max(min_gain) {
                rep.converged = true;
                break;
            }
            if rep.iterations >= max_iter {
                break;
            }
            rep.iterations += 1;
            let mut col = vec![0.0; n];
            oracle.column(atoms, j, 0..n, &mut col)?;
            let significant = 0.5 * self.w[j] * self.w[j] > min_gain * col[j];
            if min_gain > 0.0 && !significant {
                // Not significant with the exact H_jj (the ranking used an estimate).
                self.excluded[j] = true;
                continue;
            }
            let mut h: Vec<f64> = self.active.iter().map(|&p| col[p]).collect();
            self.forward(&mut h);
            let d2 = col[j] - h.iter().map(|v| v * v).sum::<f64>();
            // NaN-safe: a NaN pivot also counts as dependent.
            let independent = d2 > rank_tol * col[j] && col[j] > 0.0;
            if !independent {
                self.excluded[j] = true;
                rep.dependent += 1;
                continue;
            }
            self.chol.extend_from_slice(&h);
            self.chol.push(d2.sqrt());
            self.active.push(j);
            self.cols.push(col);
            loop {
                let z = self.solve_active();
                if !nonneg || z.iter().all(|&v| v > 0.0) {
                    for (&p, &v) in self.active.iter().zip(&z) {
                        self.a[p] = v;
                    }
                    break;
                }
                // Step from a towards z up to the first bound.
                let mut alpha = 1.0;
                let mut first = 0;
                for (k, (&p, &zk)) in self.active.iter().zip(&z).enumerate() {
                    if zk <= 0.0 {
                        let ap = self.a[p];
                        let t = if ap - zk > 0.0 { ap / (ap - zk) } else { 0.0 };
                        if t < alpha {
                            alpha = t;
                            first = k;
                        }
                    }
                }
                let first_atom = self.active[first];
                for (&p, &zk) in self.active.iter().zip(&z) {
                    self.a[p] += alpha * (zk - self.a[p]);
                }
                self.a[first_atom] = 0.0;
                let (keep, drop): (Vec<usize>, Vec<usize>) =
                    (0..self.active.len()).partition(|&k| self.a[self.active[k]] > 0.0);
                for &k in &drop {
                    self.a[self.active[k]] = 0.0;
                }
                rep.removals += 1;
                if drop.iter().any(|&k| self.active[k] == j) && self.a[j] == 0.0 {
                    // The newly added atom left at once: only rounding can do that (w_j > 0);
                    // keep it out to avoid cycling.
                    self.excluded[j] = true;
                } else {
                    self.excluded.iter_mut().for_each(|e| *e = false);
                }
                let old_active = std::mem::take(&mut self.active);
                let old_cols = std::mem::take(&mut self.cols);
                for (k, (p, col)) in old_active.into_iter().zip(old_cols).enumerate() {
                    if keep.contains(&k) {
                        self.active.push(p);
                        self.cols.push(col);
                    }
                }
                self.rebuild(rank_tol);
                if self.active.is_empty() {
                    break;
                }
            }
            self.update_gradient();
            self.history.push(self.objective_from_gradient());
        }
        self.update_gradient();
        rep.kkt = self.kkt(nonneg);
        Ok(rep)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ops::Range;

    /// A dense H given explicitly.
    struct Dense {
        h: Vec<f64>,
        n: usize,
    }

    impl GramColumns for Dense {
        fn column(
            &mut self,
            _: &[Atom],
            q: usize,
            rows: Range<usize>,
            out: &mut [f64],
        ) -> Result<()> {
            for (o, p) in out.iter_mut().zip(rows) {
                *o = self.h[p * self.n + q];
            }
            Ok(())
        }
        fn diagonal_estimate(&self, _: &Atom) -> f64 {
            1.0
        }
    }

    fn problem(n: usize, m: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        // H = BᵀB, c = Bᵀy with random B (m × n), y.
        let mut s = seed;
        let mut next = || {
            s = crate::seeds::splitmix64(s);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let b: Vec<f64> = (0..m * n).map(|_| next()).collect();
        let y: Vec<f64> = (0..m).map(|_| next()).collect();
        let mut h = vec![0.0; n * n];
        let mut c = vec![0.0; n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (0..m).map(|k| b[k * n + i] * b[k * n + j]).sum();
            }
            c[i] = (0..m).map(|k| b[k * n + i] * y[k]).sum();
        }
        (h, c)
    }

    fn atoms(n: usize) -> Vec<Atom> {
        (0..n)
            .map(|i| Atom {
                plane: 0,
                band: 0,
                y: i,
                x: 0,
            })
            .collect()
    }

    #[test]
    fn the_significance_stop_leaves_only_insignificant_atoms_out() {
        // Exit of solve_significant: every atom outside the active set (not barred) has
        // w²/(2H_jj) ≤ min_gain, and every active atom solves the normal equations of the
        // active block (w = 0 there); with min_gain = 0 it is the plain solve; barred atoms
        // never enter.
        let n = 30;
        let (h, c) = problem(n, 40, 5);
        let at = atoms(n);
        let diag: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
        let run = |min_gain: f64, barred: Option<&[bool]>| {
            let mut g = Dense { h: h.clone(), n };
            let mut s = ActiveSet::new();
            s.append(&at, &c, &diag, &mut g).unwrap();
            if let Some(b) = barred {
                s.bar(b);
            }
            let rep = s
                .solve_significant(&at, &mut g, true, 1e-20, min_gain, 1e-12, 1000)
                .unwrap();
            assert!(rep.converged);
            s.amplitudes().to_vec()
        };
        let gain = |a: &[f64], i: usize| {
            let w: f64 = c[i] - (0..n).map(|j| h[i * n + j] * a[j]).sum::<f64>();
            (w, 0.5 * w * w / h[i * n + i])
        };
        let plain = run(0.0, None);
        let active_plain = plain.iter().filter(|&&v| v > 0.0).count();
        // A threshold between the largest and the smallest initial gains, so the stop acts.
        let g0: Vec<f64> = (0..n).map(|i| gain(&vec![0.0; n], i).1).collect();
        let min_gain = 0.25 * g0.iter().cloned().fold(0.0, f64::max);
        let sig = run(min_gain, None);
        let active_sig = sig.iter().filter(|&&v| v > 0.0).count();
        assert!(
            active_sig >= 1 && active_sig < active_plain,
            "{active_sig} vs {active_plain}"
        );
        for i in 0..n {
            let (w, g) = gain(&sig, i);
            if sig[i] > 0.0 {
                assert!(w.abs() < 1e-10, "active atom {i}: w = {w}");
            } else if w > 0.0 {
                assert!(
                    g <= min_gain * (1.0 + 1e-12),
                    "atom {i}: gain {g} > {min_gain}"
                );
            }
        }
        assert_eq!(run(0.0, None), plain);
        let mut barred = vec![false; n];
        let top = (0..n)
            .max_by(|&a, &b| plain[a].total_cmp(&plain[b]))
            .unwrap();
        barred[top] = true;
        let without_top = run(0.0, Some(&barred));
        assert_eq!(without_top[top], 0.0);
    }

    #[test]
    fn nonnegative_solution_satisfies_the_kkt_conditions() {
        let n = 30;
        let (h, c) = problem(n, 40, 3);
        let mut g = Dense { h: h.clone(), n };
        let at = atoms(n);
        let mut s = ActiveSet::new();
        let diag: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
        s.append(&at, &c, &diag, &mut g).unwrap();
        let rep = s.solve(&at, &mut g, true, 1e-20, 1e-12, 1000).unwrap();
        assert!(rep.converged);
        let a = s.amplitudes().to_vec();
        // KKT: a ≥ 0, w = c − Ha ≤ 0 where a = 0 and w = 0 where a > 0. The Gram matrix is
        // well conditioned here (40 × 30 random B), so rounding is ~1e-14.
        for i in 0..n {
            let w: f64 = c[i] - (0..n).map(|j| h[i * n + j] * a[j]).sum::<f64>();
            assert!(a[i] >= 0.0);
            if a[i] > 0.0 {
                assert!(w.abs() < 1e-12, "active w = {w}");
            } else {
                assert!(w < 1e-12, "inactive w = {w}");
            }
        }
        // q decreased monotonically.
        assert!(s.history().windows(2).all(|w| w[1] <= w[0] + 1e-14));
        assert!(rep.kkt < 1e-20);
    }

    #[test]
    fn unconstrained_solution_solves_the_normal_equations() {
        let n = 10;
        let (h, c) = problem(n, 25, 9);
        let mut g = Dense { h: h.clone(), n };
        let at = atoms(n);
        let mut s = ActiveSet::new();
        let diag: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
        s.append(&at, &c, &diag, &mut g).unwrap();
        s.solve(&at, &mut g, false, 1e-24, 1e-12, 1000).unwrap();
        let a = s.amplitudes();
        for i in 0..n {
            let r: f64 = (0..n).map(|j| h[i * n + j] * a[j]).sum::<f64>() - c[i];
            assert!(r.abs() < 1e-12);
        }
    }

    #[test]
    fn appending_atoms_warm_starts_to_the_same_solution() {
        let n = 24;
        let (h, c) = problem(n, 30, 17);
        let at = atoms(n);
        let diag: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
        // All at once.
        let mut g = Dense { h: h.clone(), n };
        let mut s1 = ActiveSet::new();
        s1.append(&at, &c, &diag, &mut g).unwrap();
        s1.solve(&at, &mut g, true, 1e-24, 1e-12, 1000).unwrap();
        // In two rounds, warm-started.
        let mut s2 = ActiveSet::new();
        s2.append(&at[..10], &c[..10], &diag[..10], &mut g).unwrap();
        s2.solve(&at[..10], &mut g, true, 1e-24, 1e-12, 1000)
            .unwrap();
        s2.append(&at, &c[10..], &diag[10..], &mut g).unwrap();
        s2.solve(&at, &mut g, true, 1e-24, 1e-12, 1000).unwrap();
        let q1 = s1.objective();
        let q2 = s2.objective();
        assert!((q1 - q2).abs() < 1e-12 * q1.abs(), "{q1} {q2}");
    }

    #[test]
    fn dependent_columns_are_skipped_not_fatal() {
        // Column 1 = column 0: H is singular; the solution must still be a minimiser.
        let n = 3;
        let b = [1.0, 1.0, 0.0, 0.5, 0.5, 1.0]; // rows of B (2 × 3), columns 0 and 1 equal
        let y = [1.0, 2.0];
        let mut h = vec![0.0; 9];
        let mut c = vec![0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                h[i * 3 + j] = b[i] * b[j] + b[3 + i] * b[3 + j];
            }
            c[i] = b[i] * y[0] + b[3 + i] * y[1];
        }
        let mut g = Dense { h: h.clone(), n };
        let at = atoms(n);
        let mut s = ActiveSet::new();
        let diag: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
        s.append(&at, &c, &diag, &mut g).unwrap();
        let rep = s.solve(&at, &mut g, true, 1e-24, 1e-12, 100).unwrap();
        assert!(rep.converged);
        // Minimum of ½‖Ba − y‖² over a ≥ 0 is 0 here (y is in the cone): q* = −½‖y‖².
        let q = s.objective();
        assert!((q + 0.5 * 5.0).abs() < 1e-12, "{q}");
    }
}
