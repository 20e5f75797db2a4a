//! Columns of the Gram matrix H_pq = ⟨φ_p, R†WR φ_q⟩ of the fit on the support, for the fast
//! line-of-sight path (closed form) and for the FFT operator (one operator application per
//! column).

use crate::fft_operator::{FftOperator, OperatorWorkspace};
use crate::{Atom, AtomDictionary, LineOfSight};
use ndarray::Array3;
use std::ops::Range;
use wlmap_core::Result;

/// Access to the Gram matrix of the atoms `0 … n−1` of a fit.
pub trait GramColumns {
    /// Writes H_pq for p in `rows` into `out` (`out.len() == rows.len()`).
    fn column(
        &mut self,
        atoms: &[Atom],
        q: usize,
        rows: Range<usize>,
        out: &mut [f64],
    ) -> Result<()>;

    /// A positive estimate of H_pp used to scale the choice of the next atom (exact on the
    /// fast path).
    fn diagonal_estimate(&self, atom: &Atom) -> f64;
}

/// Fast path (`docs/methods/glimpse.md` §5): R†WR = M ⊗ (I − 11ᵀ/N_pix), so
/// H_pq = M_{ℓp ℓq} (⟨φ_p, φ_q⟩ − 1/N_pix) (each atom has unit sum).
pub struct FastGram<'a> {
    los: &'a LineOfSight,
    dict: &'a AtomDictionary,
    inv_npix: f64,
}

impl<'a> FastGram<'a> {
    /// The closed-form Gram matrix for `los` and `dict` on a grid of `npix` pixels.
    pub fn new(los: &'a LineOfSight, dict: &'a AtomDictionary, npix: usize) -> Self {
        FastGram {
            los,
            dict,
            inv_npix: 1.0 / npix as f64,
        }
    }

    /// H_pq.
    #[inline]
    pub fn entry(&self, p: &Atom, q: &Atom) -> f64 {
        self.los.m(p.plane, q.plane) * (self.dict.overlap(p, q) - self.inv_npix)
    }
}

impl GramColumns for FastGram<'_> {
    fn column(
        &mut self,
        atoms: &[Atom],
        q: usize,
        rows: Range<usize>,
        out: &mut [f64],
    ) -> Result<()> {
        let aq = atoms[q];
        for (o, p) in out.iter_mut().zip(&atoms[rows]) {
            *o = self.entry(p, &aq);
        }
        Ok(())
    }

    fn diagonal_estimate(&self, atom: &Atom) -> f64 {
        self.entry(atom, atom)
    }
}

/// General path: H_pq = ⟨φ_p, (R†WR φ_q)_{ℓp}⟩ with the FFT operator (masks, per-pixel noise).
/// The scaling estimate is the homogeneous formula with the mean weight of each bin.
pub struct FftGram<'a> {
    op: &'a FftOperator,
    dict: &'a AtomDictionary,
    approx: FastGram<'a>,
    ws: OperatorWorkspace,
    delta: Array3<f64>,
    out: Array3<f64>,
}

impl<'a> FftGram<'a> {
    /// `approx` is the line-of-sight algebra with the bins' mean weights (scaling only).
    pub fn new(
        op: &'a FftOperator,
        dict: &'a AtomDictionary,
        approx: &'a LineOfSight,
        shape: (usize, usize, usize),
    ) -> Self {
        FftGram {
            op,
            dict,
            approx: FastGram::new(approx, dict, shape.1 * shape.2),
            ws: op.workspace(),
            delta: Array3::zeros(shape),
            out: Array3::zeros(shape),
        }
    }
}

impl GramColumns for FftGram<'_> {
    fn column(
        &mut self,
        atoms: &[Atom],
        q: usize,
        rows: Range<usize>,
        out: &mut [f64],
    ) -> Result<()> {
        let aq = atoms[q];
        let (_, ny, nx) = self.delta.dim();
        let npix = ny * nx;
        self.delta.fill(0.0);
        {
            let d = self.delta.as_slice_mut().expect("standard layout");
            self.dict
                .stamp(&aq, 1.0, &mut d[aq.plane * npix..(aq.plane + 1) * npix]);
        }
        self.op
            .normal_apply(self.delta.view(), self.out.view_mut(), &mut self.ws)?;
        let v = self.out.as_slice().expect("standard layout");
        for (o, p) in out.iter_mut().zip(&atoms[rows]) {
            *o = self
                .dict
                .project(p, &v[p.plane * npix..(p.plane + 1) * npix]);
        }
        Ok(())
    }

    fn diagonal_estimate(&self, atom: &Atom) -> f64 {
        self.approx.entry(atom, atom)
    }
}
