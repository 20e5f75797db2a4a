//! One dilated B3-spline smoothing pass along one axis, with its border, as precomputed index
//! tables (the building block of `H_j` and `H_jᵀ`).
//!
//! The bordered 1D operator is factored as `A = S ∘ E`: `E` extends a line of length `n` to
//! `n + 4s` samples by the border rule (`s = 2^j`), `S` is the plain 5-tap stencil with taps at
//! `0, ±s, ±2s` and weights `3/8, 1/4, 1/16`. Its transpose is `Aᵀ = Eᵀ ∘ Sᵀ`: `Sᵀ` is the same
//! symmetric stencil run over the zero-padded line, and `Eᵀ` folds the padded samples back onto
//! the pixels they were copied from (a scatter-add, which is why `H_jᵀ ≠ H_j` for every border
//! but `Periodic`). Both are branch-free loops over slices once the tables exist.
//!
//! For the row direction (y) the same operator is stored as a sparse gather table: output row
//! `y` is `Σ w · input row src` over the (merged) taps of `y`, and the transposed table gives
//! `Aᵀ` in the same gather form.

use crate::Border;

/// Weight of the centre tap.
pub(crate) const W_CENTRE: f64 = 3.0 / 8.0;
/// Weight of the taps at ±2^j.
pub(crate) const W_NEAR: f64 = 1.0 / 4.0;
/// Weight of the taps at ±2^{j+1}.
pub(crate) const W_FAR: f64 = 1.0 / 16.0;

/// Tap offsets in units of `s = 2^j`, and their weights.
pub(crate) const TAPS: [(isize, f64); 5] = [
    (-2, W_FAR),
    (-1, W_NEAR),
    (0, W_CENTRE),
    (1, W_NEAR),
    (2, W_FAR),
];

/// A sparse matrix in row-gather form: row `r` is `entries[start[r]..start[r + 1]]`.
#[derive(Debug, Clone)]
pub(crate) struct GatherTable {
    start: Vec<usize>,
    entries: Vec<(usize, f64)>,
}

impl GatherTable {
    fn from_rows(rows: &[Vec<(usize, f64)>]) -> Self {
        let mut start = Vec::with_capacity(rows.len() + 1);
        let mut entries = Vec::new();
        start.push(0);
        for r in rows {
            entries.extend_from_slice(r);
            start.push(entries.len());
        }
        GatherTable { start, entries }
    }

    /// Row `r` of the matrix.
    #[inline]
    pub(crate) fn row(&self, r: usize) -> &[(usize, f64)] {
        &self.entries[self.start[r]..self.start[r + 1]]
    }

    /// `output[r][:] = Σ_{(src, w) ∈ row r} w · input[src][:]` for a row-major block with
    /// `width` columns (the rows of `input` and `output` are lines of the matrix).
    pub(crate) fn apply_rows(&self, input: &[f64], output: &mut [f64], width: usize) {
        for (r, out) in output.chunks_exact_mut(width).enumerate() {
            let row = self.row(r);
            let line = |src: usize| &input[src * width..(src + 1) * width];
            match *row {
                [(a, wa), (b, wb), (c, wc), (d, wd), (e, we)] => {
                    let (a, b, c, d, e) = (line(a), line(b), line(c), line(d), line(e));
                    // Re-slicing to the common length lets the compiler drop bounds checks
                    // and vectorise.
                    let out = &mut out[..width];
                    let (a, b, c, d, e) = (
                        &a[..width],
                        &b[..width],
                        &c[..width],
                        &d[..width],
                        &e[..width],
                    );
                    for i in 0..width {
                        out[i] = wa * a[i] + wb * b[i] + wc * c[i] + wd * d[i] + we * e[i];
                    }
                }
                [] => out.fill(0.0),
                [(first, w0), ref rest @ ..] => {
                    let f = line(first);
                    for (o, &v) in out.iter_mut().zip(f) {
                        *o = w0 * v;
                    }
                    for &(src, w) in rest {
                        for (o, &v) in out.iter_mut().zip(line(src)) {
                            *o += w * v;
                        }
                    }
                }
            }
        }
    }
}

/// The bordered, dilated B3 smoothing along one axis of length `n` at level `j`.
#[derive(Debug, Clone)]
pub(crate) struct AxisSmoothing {
    n: usize,
    step: usize,
    /// `(m, src)`: padded sample `m` (outside the copied middle `[2s, 2s + n)`) takes line
    /// sample `src`.
    ext_pairs: Vec<(usize, usize)>,
    /// Padded samples outside the middle that are zero (`Zero` border).
    ext_zero: Vec<usize>,
    /// `A` in gather form (rows of the operator).
    forward: GatherTable,
    /// `Aᵀ` in gather form.
    transpose: GatherTable,
}

impl AxisSmoothing {
    /// Tables for level `j` (`s = 2^j`) on an axis of length `n ≥ 1`.
    pub(crate) fn new(n: usize, j: u32, border: Border) -> Self {
        let step = 1usize << j;
        let s = step as isize;
        let mut ext_pairs = Vec::new();
        let mut ext_zero = Vec::new();
        for m in 0..(n + 4 * step) {
            if (2 * step..2 * step + n).contains(&m) {
                continue;
            }
            match border.index(m as isize - 2 * s, n) {
                Some(src) => ext_pairs.push((m, src)),
                None => ext_zero.push(m),
            }
        }
        // Rows of A, merging repeated sources (clamped edges), in tap order.
        let mut rows: Vec<Vec<(usize, f64)>> = Vec::with_capacity(n);
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for i in 0..n {
            let mut row: Vec<(usize, f64)> = Vec::with_capacity(5);
            for &(o, w) in &TAPS {
                if let Some(src) = border.index(i as isize + o * s, n) {
                    match row.iter_mut().find(|(k, _)| *k == src) {
                        Some(e) => e.1 += w,
                        None => row.push((src, w)),
                    }
                }
            }
            for &(src, w) in &row {
                cols[src].push((i, w));
            }
            rows.push(row);
        }
        AxisSmoothing {
            n,
            step,
            ext_pairs,
            ext_zero,
            forward: GatherTable::from_rows(&rows),
            transpose: GatherTable::from_rows(&cols),
        }
    }

    /// `s = 2^j`.
    pub(crate) fn step(&self) -> usize {
        self.step
    }

    /// `A` in gather form.
    pub(crate) fn forward(&self) -> &GatherTable {
        &self.forward
    }

    /// `Aᵀ` in gather form.
    pub(crate) fn transpose(&self) -> &GatherTable {
        &self.transpose
    }

    /// `out = A v` for one line; `pad` is scratch of length ≥ `n + 4s`.
    #[inline]
    pub(crate) fn smooth_line(&self, v: &[f64], pad: &mut [f64], out: &mut [f64]) {
        let (n, s) = (self.n, self.step);
        let pad = &mut pad[..n + 4 * s];
        pad[2 * s..2 * s + n].copy_from_slice(v);
        for &(m, src) in &self.ext_pairs {
            pad[m] = v[src];
        }
        for &m in &self.ext_zero {
            pad[m] = 0.0;
        }
        b3_stencil(pad, out, s);
    }

    /// `out = Aᵀ v` for one line. `zpad` must hold `v` at `[4s, 4s + n)` and zeros at
    /// `[0, 4s)` and `[4s + n, 8s + n)` (the caller keeps those zero); `pad` is scratch of
    /// length ≥ `n + 4s`.
    #[inline]
    pub(crate) fn smooth_line_transpose(&self, zpad: &[f64], pad: &mut [f64], out: &mut [f64]) {
        let (n, s) = (self.n, self.step);
        let pad = &mut pad[..n + 4 * s];
        // Sᵀ v: the symmetric stencil over the zero-padded line.
        b3_stencil(&zpad[..n + 8 * s], pad, s);
        // Eᵀ: the middle maps to itself, padded samples fold back onto their sources.
        out.copy_from_slice(&pad[2 * s..2 * s + n]);
        for &(m, src) in &self.ext_pairs {
            out[src] += pad[m];
        }
    }
}

/// `dst[i] = 3/8 src[i+2s] + 1/4 (src[i+s] + src[i+3s]) + 1/16 (src[i] + src[i+4s])`, with
/// `src.len() ≥ dst.len() + 4s`.
#[inline]
fn b3_stencil(src: &[f64], dst: &mut [f64], s: usize) {
    let n = dst.len();
    let dst = &mut dst[..n];
    let a = &src[..n];
    let b = &src[s..s + n];
    let c = &src[2 * s..2 * s + n];
    let d = &src[3 * s..3 * s + n];
    let e = &src[4 * s..4 * s + n];
    for i in 0..n {
        dst[i] = W_CENTRE * c[i] + W_NEAR * (b[i] + d[i]) + W_FAR * (a[i] + e[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense matrix of the bordered 1D operator from the definition (taps + border rule).
    fn dense(n: usize, j: u32, border: Border) -> Vec<Vec<f64>> {
        let s = 1isize << j;
        let mut a = vec![vec![0.0; n]; n];
        for (i, row) in a.iter_mut().enumerate() {
            for &(o, w) in &TAPS {
                if let Some(k) = border.index(i as isize + o * s, n) {
                    row[k] += w;
                }
            }
        }
        a
    }

    #[test]
    fn line_smoothing_and_its_transpose_match_the_dense_matrix() {
        // Exact arithmetic up to rounding: every output is a sum of ≤ 5 products (or a fold of
        // a few more), so agreement to 1e-15 absolute on O(1) data is the rounding level.
        for border in Border::ALL {
            for &(n, j) in &[(7usize, 0u32), (7, 1), (7, 2), (16, 3), (5, 3), (2, 0)] {
                let op = AxisSmoothing::new(n, j, border);
                let a = dense(n, j, border);
                let v: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 4.5).collect();
                let s = op.step();
                let mut pad = vec![0.0; n + 4 * s];
                let mut out = vec![0.0; n];
                op.smooth_line(&v, &mut pad, &mut out);
                let mut zpad = vec![0.0; n + 8 * s];
                zpad[4 * s..4 * s + n].copy_from_slice(&v);
                let mut out_t = vec![0.0; n];
                op.smooth_line_transpose(&zpad, &mut pad, &mut out_t);
                // gather tables on a single-column block
                let mut out_g = vec![0.0; n];
                op.forward().apply_rows(&v, &mut out_g, 1);
                let mut out_gt = vec![0.0; n];
                op.transpose().apply_rows(&v, &mut out_gt, 1);
                for i in 0..n {
                    let want: f64 = (0..n).map(|k| a[i][k] * v[k]).sum();
                    let want_t: f64 = (0..n).map(|k| a[k][i] * v[k]).sum();
                    assert!((out[i] - want).abs() < 1e-15, "{border:?} n={n} j={j}");
                    assert!((out_g[i] - want).abs() < 1e-15, "{border:?} n={n} j={j}");
                    assert!((out_t[i] - want_t).abs() < 1e-14, "{border:?} n={n} j={j}");
                    assert!((out_gt[i] - want_t).abs() < 1e-14, "{border:?} n={n} j={j}");
                }
            }
        }
    }
}
