//! The GLIMPSE iteration as required by `docs/methods/glimpse.md` §14: the kσ threshold is a
//! significance test on the starlet coefficients of the gradient step, the multiresolution support
//! is accumulated over rounds, and the amplitudes are fitted to the data on the support by exact
//! non-negative least squares, without shrinkage.
//!
//! Round n (δ⁰ = 0):
//! 1. residual gradient step r = −∇f(δⁿ) = b − R†WRδⁿ (μ r is the step of §8.2 from δⁿ; its
//!    noise is μσ_{j,ℓ}, so testing r against σ_{j,ℓ} in b-units is the same test);
//! 2. α = Φ_ana(r_ℓ) for every plane; every coefficient of a wavelet band with
//!    |α_{j,ℓ}(θ)| > k σ_{j,ℓ}(θ) is significant (the coarse band is never tested) and brings
//!    the atom φ_{j,ℓ,θ'} (θ' its lattice node) into the support Ω;
//! 3. if no atom is new the support is stable: stop;
//! 4. refit: a = argmin f(Σ_{p∈Ω} a_p φ_p) subject to a ≥ 0 (exact, see [`crate::ActiveSet`]),
//!    δⁿ⁺¹ = Σ a_p φ_p.
//!
//! Testing the residual rather than δ + μr matters: a fitted δ is not noise-limited in the
//! units of σ_{j,ℓ} (a high-redshift plane has μM_ℓℓ ~ 10⁻⁷), so re-testing it would let every
//! fitted spike flood its plane with "significant" coefficients; the residual has exactly the
//! noise the thresholds describe. The coarse band is neither tested nor a free variable: the
//! smooth, positive part of δ (and its mean, which the data do not see) is carried by the
//! fitted atoms, so regions without significant coefficients stay exactly zero and no
//! pedestal can form.

use crate::active_set::ActiveSet;
use crate::fast_gradient::normal_apply_fast;
use crate::fft_operator::{FftOperator, OperatorWorkspace};
use crate::gram::{FastGram, FftGram, GramColumns};
use crate::noise_levels::NoiseLevels;
use crate::projected_gradient::projected_gradient;
use crate::{Atom, AtomDictionary, Completion, FitSelection, GlimpseParams, LineOfSight, Solver};
use ndarray::{Array3, Array4, Axis};
use std::collections::HashSet;
use wlmap_core::Result;
use wlmap_starlet::{Starlet, StarletWorkspace};

/// Which Hessian R†WR the fit uses.
#[derive(Clone, Copy)]
pub enum DataTerm<'a> {
    /// M ⊗ (I − 11ᵀ/N) (`docs/methods/glimpse.md` §5).
    Fast(&'a LineOfSight),
    /// The FFT operator with its weights.
    Fft(&'a FftOperator),
}

/// Everything the iteration needs besides the data.
pub struct SupportFit<'a> {
    /// Synthesis atoms.
    pub dict: &'a AtomDictionary,
    /// Starlet plan (gen 1, periodic).
    pub starlet: &'a Starlet,
    /// Noise levels in b-units.
    pub levels: &'a NoiseLevels,
    /// Data term.
    pub term: DataTerm<'a>,
    /// Line-of-sight algebra used to scale the atom choice on the FFT path.
    pub scaling: &'a LineOfSight,
    /// Parameters.
    pub params: &'a GlimpseParams,
}

/// Result of [`SupportFit::run`].
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// δ, `[plane][y][x]`.
    pub delta: Array3<f64>,
    /// Atoms of the support, in order of entry.
    pub atoms: Vec<Atom>,
    /// Their amplitudes.
    pub amplitudes: Vec<f64>,
    /// Significant coefficients accumulated over rounds, `[plane][band][y][x]` (N_s bands,
    /// the coarse plane never set).
    pub significant: Array4<bool>,
    /// Rounds run (each is one significance test).
    pub rounds: usize,
    /// Whether the last test found nothing new.
    pub support_converged: bool,
    /// q(a) = f(δ) − f(0) at exit.
    pub q: f64,
    /// Fit iterations over all rounds.
    pub iterations: usize,
    /// Active-set back-steps.
    pub removals: usize,
    /// Atoms skipped as dependent.
    pub dependent: usize,
    /// Momentum restarts (projected gradient).
    pub restarts: usize,
    /// Whether every fit reached its tolerance.
    pub fit_converged: bool,
    /// Largest single-atom decrease of f still available at exit.
    pub kkt: f64,
    /// q after each round's fit (non-increasing).
    pub q_rounds: Vec<f64>,
    /// Atoms that entered in the same-plane completion fit (`completion = "same_plane"`).
    pub completion_atoms: usize,
    /// Whether the support hit `max_atoms` (the rounds then stop).
    pub atom_cap_reached: bool,
}

enum Gram<'a> {
    Fast(FastGram<'a>),
    Fft(Box<FftGram<'a>>),
}

impl Gram<'_> {
    fn oracle(&mut self) -> &mut dyn GramColumns {
        match self {
            Gram::Fast(g) => g,
            Gram::Fft(g) => g.as_mut(),
        }
    }
}

impl SupportFit<'_> {
    /// Runs the rounds on b = R†Wγ (`[plane][y][x]`).
    pub fn run(&self, b: &Array3<f64>) -> Result<FitOutcome> {
        let (n_lp, ny, nx) = b.dim();
        let npix = ny * nx;
        let (n_s, _, _) = self.starlet.coeff_shape();
        let n_bands = n_s - 1;
        let k = self.params.k_sigma;
        let nonneg = self.params.positivity;
        let mut gram = match self.term {
            DataTerm::Fast(los) => Gram::Fast(FastGram::new(los, self.dict, npix)),
            DataTerm::Fft(op) => Gram::Fft(Box::new(FftGram::new(
                op,
                self.dict,
                self.scaling,
                (n_lp, ny, nx),
            ))),
        };
        let mut op_ws: Option<OperatorWorkspace> = match self.term {
            DataTerm::Fft(op) => Some(op.workspace()),
            DataTerm::Fast(_) => None,
        };
        let b_flat = b.as_slice().expect("standard layout");
        let mut atoms: Vec<Atom> = Vec::new();
        let mut seen: HashSet<Atom> = HashSet::new();
        let mut significant = Array4::from_elem((n_lp, n_s, ny, nx), false);
        let mut set = ActiveSet::new();
        let mut amplitudes: Vec<f64> = Vec::new();
        let mut delta = Array3::<f64>::zeros((n_lp, ny, nx));
        let mut hd = Array3::<f64>::zeros((n_lp, ny, nx));
        let mut r = b.clone();
        let mut coeffs = Array3::<f64>::zeros((n_s, ny, nx));
        let mut sws: StarletWorkspace = self.starlet.workspace();
        let mut out = FitOutcome {
            delta: Array3::zeros((0, 0, 0)),
            atoms: Vec::new(),
            amplitudes: Vec::new(),
            significant: Array4::from_elem((0, 0, 0, 0), false),
            rounds: 0,
            support_converged: false,
            q: 0.0,
            iterations: 0,
            removals: 0,
            dependent: 0,
            restarts: 0,
            fit_converged: true,
            kkt: 0.0,
            q_rounds: Vec::new(),
            completion_atoms: 0,
            atom_cap_reached: false,
        };
        for _round in 0..self.params.max_rounds {
            out.rounds += 1;
            // New atoms with the significance |α|/σ of the coefficient that brought them in.
            let mut new_atoms: Vec<(Atom, f64)> = Vec::new();
            for l in 0..n_lp {
                self.starlet.analysis_into(
                    r.index_axis(Axis(0), l),
                    coeffs.view_mut(),
                    &mut sws,
                )?;
                let c = coeffs.as_slice().expect("standard layout");
                for j in 0..n_bands {
                    let band = &c[j * npix..(j + 1) * npix];
                    let mut sig = significant.index_axis_mut(Axis(0), l);
                    let mut sig = sig.index_axis_mut(Axis(0), j);
                    let sig = sig.as_slice_mut().expect("standard layout");
                    let mut flag = |p: usize, snr: f64| {
                        sig[p] = true;
                        let atom = self.dict.lattice_atom(l, j, p / nx, p % nx);
                        if seen.insert(atom) {
                            new_atoms.push((atom, snr));
                        }
                    };
                    match self.levels {
                        NoiseLevels::Uniform(a) => {
                            let thr = k * a[[l, j]];
                            for (p, &v) in band.iter().enumerate() {
                                if v.abs() > thr {
                                    flag(p, v.abs() / a[[l, j]]);
                                }
                            }
                        }
                        NoiseLevels::PerPixel(a) => {
                            let lv = a.slice(ndarray::s![l, j, .., ..]);
                            let lv = lv.as_slice().expect("standard layout");
                            for (p, (&v, &s)) in band.iter().zip(lv).enumerate() {
                                if v.abs() > k * s {
                                    flag(p, v.abs() / s);
                                }
                            }
                        }
                    }
                }
            }
            if new_atoms.is_empty() {
                out.support_converged = true;
                break;
            }
            // The support cap (`max_atoms`): on data no survey produces (e.g. |γ| of several
            // everywhere) every coefficient is significant and the fit would grow without
            // bound; keep the most significant atoms that fit under the cap and stop after
            // this round.
            let room = self.params.max_atoms.saturating_sub(atoms.len());
            if new_atoms.len() > room {
                new_atoms.sort_by(|a, b| b.1.total_cmp(&a.1));
                new_atoms.truncate(room);
                out.atom_cap_reached = true;
            }
            let new_atoms: Vec<Atom> = new_atoms.into_iter().map(|(a, _)| a).collect();
            let c_new: Vec<f64> = new_atoms
                .iter()
                .map(|a| {
                    self.dict
                        .project(a, &b_flat[a.plane * npix..(a.plane + 1) * npix])
                })
                .collect();
            let scale_new: Vec<f64> = new_atoms
                .iter()
                .map(|a| gram.oracle().diagonal_estimate(a))
                .collect();
            atoms.extend_from_slice(&new_atoms);
            set.append(&atoms, &c_new, &scale_new, gram.oracle())?;
            match self.params.solver {
                Solver::ActiveSet => {
                    let min_gain = match self.params.fit_selection {
                        FitSelection::Significant => {
                            let kf = self.params.fit_k.unwrap_or(k);
                            0.5 * kf * kf
                        }
                        FitSelection::All => 0.0,
                    };
                    let rep = set.solve_significant(
                        &atoms,
                        gram.oracle(),
                        nonneg,
                        self.params.fit_tol,
                        min_gain,
                        self.params.rank_tol,
                        self.params.max_fit_iterations,
                    )?;
                    out.iterations += rep.iterations;
                    out.removals += rep.removals;
                    out.dependent += rep.dependent;
                    out.fit_converged &= rep.converged;
                    out.kkt = rep.kkt;
                    amplitudes = set.amplitudes().to_vec();
                    out.q = set.objective();
                }
                Solver::ProjectedGradient => {
                    amplitudes.resize(atoms.len(), 0.0);
                    let rep = projected_gradient(
                        &atoms,
                        gram.oracle(),
                        set.linear_term(),
                        &amplitudes,
                        nonneg,
                        self.params.preconditioner,
                        self.params.fit_tol,
                        self.params.max_fit_iterations,
                    )?;
                    out.iterations += rep.iterations;
                    out.restarts += rep.restarts;
                    out.fit_converged &= rep.converged;
                    out.kkt = rep.kkt;
                    out.q = *rep.history.last().expect("history starts with q(a0)");
                    amplitudes = rep.a;
                }
            }
            out.q_rounds.push(out.q);
            synthesise(self.dict, &atoms, &amplitudes, &mut delta);
            let d = delta.as_slice().expect("standard layout");
            match self.term {
                DataTerm::Fast(los) => {
                    normal_apply_fast(los, npix, d, hd.as_slice_mut().expect("standard layout"))
                }
                DataTerm::Fft(op) => op.normal_apply(
                    delta.view(),
                    hd.view_mut(),
                    op_ws.as_mut().expect("workspace of the FFT path"),
                )?,
            }
            ndarray::Zip::from(&mut r)
                .and(b)
                .and(&hd)
                .for_each(|r, &bv, &h| *r = bv - h);
            if out.atom_cap_reached {
                break;
            }
        }
        let complete = self.params.fit_selection == FitSelection::Significant
            && self.params.completion == Completion::SamePlane
            && self.params.solver == Solver::ActiveSet
            && amplitudes.iter().any(|&a| a != 0.0);
        if complete {
            // The test chose the structures and their planes; now every admitted atom of the
            // same plane, at the same or a coarser band, centred within one lattice spacing of
            // a chosen atom (the structure's own extended profile) may enter the fit freely.
            let chosen: Vec<usize> = (0..atoms.len()).filter(|&p| amplitudes[p] != 0.0).collect();
            let barred: Vec<bool> = atoms
                .iter()
                .enumerate()
                .map(|(p, a)| {
                    amplitudes[p] == 0.0
                        && !chosen.iter().any(|&q| {
                            let c = &atoms[q];
                            let s = self.dict.spacing(a.band);
                            let d = |u: usize, v: usize, n: usize| {
                                let d = u.abs_diff(v);
                                d.min(n - d)
                            };
                            c.plane == a.plane
                                && a.band >= c.band
                                && d(a.x, c.x, nx) <= s
                                && d(a.y, c.y, ny) <= s
                        })
                })
                .collect();
            set.bar(&barred);
            let rep = set.solve_significant(
                &atoms,
                gram.oracle(),
                nonneg,
                self.params.fit_tol,
                0.0,
                self.params.rank_tol,
                self.params.max_fit_iterations,
            )?;
            out.iterations += rep.iterations;
            out.removals += rep.removals;
            out.dependent += rep.dependent;
            out.fit_converged &= rep.converged;
            out.kkt = rep.kkt;
            amplitudes = set.amplitudes().to_vec();
            out.completion_atoms = amplitudes
                .iter()
                .zip(&chosen_mask(&chosen, atoms.len()))
                .filter(|(&a, &c)| a != 0.0 && !c)
                .count();
            out.q = set.objective();
            out.q_rounds.push(out.q);
            synthesise(self.dict, &atoms, &amplitudes, &mut delta);
        }
        out.delta = delta;
        out.atoms = atoms;
        out.amplitudes = amplitudes;
        out.significant = significant;
        Ok(out)
    }
}

fn chosen_mask(chosen: &[usize], n: usize) -> Vec<bool> {
    let mut m = vec![false; n];
    for &p in chosen {
        m[p] = true;
    }
    m
}

/// δ = Σ_p a_p φ_p (only atoms with a_p ≠ 0 are stamped, so δ is exactly 0.0 outside their
/// footprints, and ≥ 0 whenever every a_p ≥ 0).
pub fn synthesise(dict: &AtomDictionary, atoms: &[Atom], amps: &[f64], delta: &mut Array3<f64>) {
    let (_, ny, nx) = delta.dim();
    let npix = ny * nx;
    delta.fill(0.0);
    let d = delta.as_slice_mut().expect("standard layout");
    for (atom, &a) in atoms.iter().zip(amps) {
        if a != 0.0 {
            dict.stamp(atom, a, &mut d[atom.plane * npix..(atom.plane + 1) * npix]);
        }
    }
}
