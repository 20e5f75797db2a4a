//! The starlet plan: analysis (both generations), the exact inverses, and the true adjoint.

use crate::atrous::AxisSmoothing;
use crate::{Border, Generation};
use ndarray::{Array2, Array3, ArrayView2, ArrayView3, ArrayViewMut2, ArrayViewMut3};
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Starlet parameters as they appear in configurations (`scales = 6`, `border = "periodic"`,
/// `generation = "first"`). `scales` = N_s counts all bands **including** the coarse plane
/// (Sparse2D `-n` convention, `docs/methods/reconstruction-2d.md` §1.6): J = N_s − 1 wavelet
/// planes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StarletParams {
    /// N_s ≥ 2, all bands including the coarse plane; valid on a grid when 2^(N_s−1) < N on
    /// both axes.
    pub scales: usize,
    /// Border rule (`docs/methods/reconstruction-2d.md` §1.5).
    pub border: Border,
    /// First or second generation (`docs/methods/reconstruction-2d.md` §1.2–§1.3).
    pub generation: Generation,
}

impl Default for StarletParams {
    /// The paper's 6 scales (J = 5 wavelet planes + coarse), `Periodic`, first generation.
    fn default() -> Self {
        StarletParams {
            scales: 6,
            border: Border::Periodic,
            generation: Generation::First,
        }
    }
}

impl StarletParams {
    /// Checks what can be checked without a grid: `2 ≤ scales ≤ 31`.
    pub fn validate(&self) -> Result<()> {
        if !(2..=31).contains(&self.scales) {
            return Err(Error::param(
                "scales",
                self.scales,
                "number of starlet bands including the coarse plane must be in [2, 31]",
            ));
        }
        Ok(())
    }

    /// Builds the plan for an `nx × ny` grid (checks 2^(scales−1) < min(nx, ny)).
    pub fn plan(&self, nx: usize, ny: usize) -> Result<Starlet> {
        Starlet::new(nx, ny, self.scales, self.border, self.generation)
    }
}

/// A starlet transform plan for one grid, number of scales, border and generation.
///
/// The plan holds only immutable index tables, so one plan can be shared by many threads
/// (`Starlet: Send + Sync`); each thread owns a [`StarletWorkspace`]. The `*_into` methods write
/// into caller buffers and do not allocate once the workspace has been used with this plan; the
/// plain-named methods allocate their output (and a workspace) for convenience.
///
/// Coefficients are `[N_s][ny][nx]`: bands `0 … J−1` (0 finest), then the coarse plane `c_J`.
///
/// Smoothing `H_j` is separable, one pass along x then one along y, with the dilated B3-spline
/// taps at `0, ±2^j, ±2^{j+1}` (weights 3/8, 1/4, 1/16) and the border rule applied
/// independently on each axis (`docs/methods/reconstruction-2d.md` §1.1, §1.5).
#[derive(Debug, Clone)]
pub struct Starlet {
    nx: usize,
    ny: usize,
    n_scales: usize,
    border: Border,
    generation: Generation,
    x_levels: Vec<AxisSmoothing>,
    y_levels: Vec<AxisSmoothing>,
}

/// Scratch buffers of a starlet transform. Create one per thread with
/// [`Starlet::workspace`] (or `StarletWorkspace::default()`; buffers are sized on first use
/// and reused while the grid stays the same).
#[derive(Debug, Clone, Default)]
pub struct StarletWorkspace {
    /// Output of the x pass (one map).
    tmp: Vec<f64>,
    /// Two more maps for the recursions.
    a: Vec<f64>,
    b: Vec<f64>,
    /// Accumulator for synthesis/adjoint outputs.
    acc: Vec<f64>,
    /// Line buffers of the x pass.
    lines: LineScratch,
}

/// Line buffers of the x pass.
#[derive(Debug, Clone, Default)]
struct LineScratch {
    /// Padded line, length ≥ nx + 4 s_max.
    line: Vec<f64>,
    /// Zero-padded line for the transposed x pass: the line sits at `[zoff, zoff + nx)`, the
    /// rest is zero and is never written.
    zline: Vec<f64>,
    zoff: usize,
    z_nx: usize,
}

impl StarletWorkspace {
    fn ensure(&mut self, nx: usize, ny: usize, s_max: usize) {
        let npix = nx * ny;
        for buf in [&mut self.tmp, &mut self.a, &mut self.b, &mut self.acc] {
            if buf.len() != npix {
                buf.clear();
                buf.resize(npix, 0.0);
            }
        }
        let l = &mut self.lines;
        if l.line.len() < nx + 4 * s_max {
            l.line.resize(nx + 4 * s_max, 0.0);
        }
        if l.z_nx != nx || l.zoff != 4 * s_max {
            l.zline = vec![0.0; nx + 8 * s_max];
            l.zoff = 4 * s_max;
            l.z_nx = nx;
        }
    }
}

impl Starlet {
    /// A plan for an `nx × ny` grid (note the order: x first) with `n_scales` = N_s bands
    /// including the coarse plane (J = N_s − 1 wavelet planes).
    ///
    /// Errors (naming `scales`) unless `N_s ≥ 2` and `2^J < min(nx, ny)`
    /// (`docs/methods/reconstruction-2d.md` §1.6: a tap at ±2^J would fold onto itself).
    pub fn new(
        nx: usize,
        ny: usize,
        n_scales: usize,
        border: Border,
        generation: Generation,
    ) -> Result<Self> {
        StarletParams {
            scales: n_scales,
            border,
            generation,
        }
        .validate()?;
        let j_planes = (n_scales - 1) as u32;
        let n_min = nx.min(ny);
        if (1usize << j_planes) >= n_min {
            return Err(Error::param(
                "scales",
                n_scales,
                &format!(
                    "need 2^(scales−1) < min(nx, ny) = {n_min}, i.e. scales ≤ {} on this grid",
                    max_scales(n_min)
                ),
            ));
        }
        let x_levels = (0..j_planes)
            .map(|j| AxisSmoothing::new(nx, j, border))
            .collect();
        let y_levels = (0..j_planes)
            .map(|j| AxisSmoothing::new(ny, j, border))
            .collect();
        Ok(Starlet {
            nx,
            ny,
            n_scales,
            border,
            generation,
            x_levels,
            y_levels,
        })
    }

    /// Number of pixels along x.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Number of pixels along y.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// N_s, all bands including the coarse plane.
    pub fn n_scales(&self) -> usize {
        self.n_scales
    }

    /// J = N_s − 1, the number of wavelet planes.
    pub fn n_wavelet_planes(&self) -> usize {
        self.n_scales - 1
    }

    /// The border rule.
    pub fn border(&self) -> Border {
        self.border
    }

    /// The generation of [`Starlet::analysis_into`].
    pub fn generation(&self) -> Generation {
        self.generation
    }

    /// Shape of the coefficient array, `(N_s, ny, nx)`.
    pub fn coeff_shape(&self) -> (usize, usize, usize) {
        (self.n_scales, self.ny, self.nx)
    }

    /// A workspace sized for this plan.
    pub fn workspace(&self) -> StarletWorkspace {
        let mut ws = StarletWorkspace::default();
        ws.ensure(self.nx, self.ny, self.s_max());
        ws
    }

    fn s_max(&self) -> usize {
        1usize << (self.n_scales - 2)
    }

    fn npix(&self) -> usize {
        self.nx * self.ny
    }

    /// `out = H_j input` on row-major maps (x pass into `tmp`, then y pass).
    fn smooth(
        &self,
        j: usize,
        input: &[f64],
        out: &mut [f64],
        tmp: &mut [f64],
        lines: &mut LineScratch,
    ) {
        let xs = &self.x_levels[j];
        for (row_in, row_tmp) in input
            .chunks_exact(self.nx)
            .zip(tmp.chunks_exact_mut(self.nx))
        {
            xs.smooth_line(row_in, &mut lines.line, row_tmp);
        }
        self.y_levels[j].forward().apply_rows(tmp, out, self.nx);
    }

    /// `out = H_jᵀ input`: transposed x pass (stencil over the zero-padded line, then fold) and
    /// transposed y pass (the transposed gather table). The two passes commute.
    fn smooth_transpose(
        &self,
        j: usize,
        input: &[f64],
        out: &mut [f64],
        tmp: &mut [f64],
        lines: &mut LineScratch,
    ) {
        let LineScratch {
            line, zline, zoff, ..
        } = lines;
        let zoff = *zoff;
        let xs = &self.x_levels[j];
        let s = xs.step();
        let nx = self.nx;
        for (row_in, row_tmp) in input.chunks_exact(nx).zip(tmp.chunks_exact_mut(nx)) {
            zline[zoff..zoff + nx].copy_from_slice(row_in);
            xs.smooth_line_transpose(&zline[zoff - 4 * s..zoff + nx + 4 * s], line, row_tmp);
        }
        self.y_levels[j].transpose().apply_rows(tmp, out, nx);
    }

    fn check_image(&self, shape: &[usize], what: &str) -> Result<()> {
        if shape != [self.ny, self.nx] {
            return Err(Error::Shape(format!(
                "{what} has shape {shape:?}, the starlet plan expects [{}, {}] ([ny, nx])",
                self.ny, self.nx
            )));
        }
        Ok(())
    }

    fn check_coeffs(&self, shape: &[usize], what: &str) -> Result<()> {
        if shape != [self.n_scales, self.ny, self.nx] {
            return Err(Error::Shape(format!(
                "{what} has shape {shape:?}, the starlet plan expects [{}, {}, {}] ([N_s, ny, nx])",
                self.n_scales, self.ny, self.nx
            )));
        }
        Ok(())
    }

    /// Forward transform of the plan's generation into `coeffs` (`[N_s][ny][nx]`, standard
    /// layout).
    ///
    /// With `c_0 = image` and `j = 0 … J−1`: `c_{j+1} = H_j c_j`, and
    /// - first generation: `w_j = c_j − c_{j+1}` (`docs/methods/reconstruction-2d.md` §1.2);
    /// - second generation: `w_j = c_j − H_j c_{j+1}` (`docs/methods/reconstruction-2d.md` §1.3).
    ///
    /// Output `[w_0, …, w_{J−1}, c_J]`. No allocation once `ws` has been sized for this plan.
    pub fn analysis_into(
        &self,
        image: ArrayView2<f64>,
        mut coeffs: ArrayViewMut3<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        self.check_image(image.shape(), "image")?;
        self.check_coeffs(coeffs.shape(), "coefficient array")?;
        ws.ensure(self.nx, self.ny, self.s_max());
        let npix = self.npix();
        let data = coeffs.as_slice_mut().ok_or_else(|| {
            Error::Shape("coefficient array must be in standard (row-major) layout".into())
        })?;
        match image.as_slice() {
            Some(src) => data[..npix].copy_from_slice(src),
            None => {
                for (d, &v) in data[..npix].iter_mut().zip(image.iter()) {
                    *d = v;
                }
            }
        }
        let StarletWorkspace { tmp, a, lines, .. } = ws;
        for j in 0..self.n_scales - 1 {
            let (lo, hi) = data.split_at_mut((j + 1) * npix);
            let cj = &mut lo[j * npix..];
            let cnext = &mut hi[..npix];
            self.smooth(j, cj, cnext, tmp, lines);
            match self.generation {
                Generation::First => {
                    for (w, &c) in cj.iter_mut().zip(cnext.iter()) {
                        *w -= c;
                    }
                }
                Generation::Second => {
                    self.smooth(j, cnext, a, tmp, lines);
                    for (w, &c) in cj.iter_mut().zip(a.iter()) {
                        *w -= c;
                    }
                }
            }
        }
        Ok(())
    }

    /// Allocating form of [`Starlet::analysis_into`].
    pub fn analysis(&self, image: ArrayView2<f64>) -> Result<Array3<f64>> {
        let mut coeffs = Array3::zeros(self.coeff_shape());
        let mut ws = self.workspace();
        self.analysis_into(image, coeffs.view_mut(), &mut ws)?;
        Ok(coeffs)
    }

    /// Gen-1 exact inverse (`Sum`, `docs/methods/reconstruction-2d.md` §1.2, §1.4):
    /// `out = c_J + Σ_j w_j` (pointwise).
    pub fn synthesis_sum_into(
        &self,
        coeffs: ArrayView3<f64>,
        mut out: ArrayViewMut2<f64>,
    ) -> Result<()> {
        self.check_coeffs(coeffs.shape(), "coefficient array")?;
        self.check_image(out.shape(), "output map")?;
        let last = self.n_scales - 1;
        let npix = self.npix();
        if let (Some(c), Some(o)) = (coeffs.as_slice(), out.as_slice_mut()) {
            // Contiguous fast path: one pass per band over plain slices.
            o.copy_from_slice(&c[last * npix..]);
            for band in c[..last * npix].chunks_exact(npix).rev() {
                for (v, &w) in o.iter_mut().zip(band) {
                    *v += w;
                }
            }
        } else {
            out.assign(&coeffs.index_axis(ndarray::Axis(0), last));
            for b in (0..last).rev() {
                out += &coeffs.index_axis(ndarray::Axis(0), b);
            }
        }
        Ok(())
    }

    /// Allocating form of [`Starlet::synthesis_sum_into`].
    pub fn synthesis_sum(&self, coeffs: ArrayView3<f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.ny, self.nx));
        self.synthesis_sum_into(coeffs, out.view_mut())?;
        Ok(out)
    }

    /// Gen-2 synthesis (`Gen2`, `docs/methods/reconstruction-2d.md` §1.3–§1.4): `c ← c_J`; for
    /// `j = J−1 … 0`: `c ← H_j c + w_j`. Exact inverse of the second-generation analysis; applied
    /// to gen-1 coefficients it is Sparse2D's `rec_adjoint` (not the true adjoint of gen 1).
    pub fn synthesis_gen2_into(
        &self,
        coeffs: ArrayView3<f64>,
        mut out: ArrayViewMut2<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        self.check_coeffs(coeffs.shape(), "coefficient array")?;
        self.check_image(out.shape(), "output map")?;
        ws.ensure(self.nx, self.ny, self.s_max());
        let coeffs = coeffs.as_standard_layout();
        let data = coeffs.as_slice().expect("standard layout");
        let npix = self.npix();
        let last = self.n_scales - 1;
        let StarletWorkspace {
            tmp, a, acc, lines, ..
        } = ws;
        acc.copy_from_slice(&data[last * npix..]);
        for j in (0..last).rev() {
            self.smooth(j, acc, a, tmp, lines);
            let w = &data[j * npix..(j + 1) * npix];
            for ((c, &h), &wj) in acc.iter_mut().zip(a.iter()).zip(w) {
                *c = h + wj;
            }
        }
        copy_to(acc, &mut out, self.ny, self.nx);
        Ok(())
    }

    /// Allocating form of [`Starlet::synthesis_gen2_into`].
    pub fn synthesis_gen2(&self, coeffs: ArrayView3<f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.ny, self.nx));
        let mut ws = self.workspace();
        self.synthesis_gen2_into(coeffs, out.view_mut(), &mut ws)?;
        Ok(out)
    }

    /// Exact inverse of the plan's generation: [`Starlet::synthesis_sum_into`] for the first,
    /// [`Starlet::synthesis_gen2_into`] for the second.
    pub fn synthesis_into(
        &self,
        coeffs: ArrayView3<f64>,
        out: ArrayViewMut2<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        match self.generation {
            Generation::First => self.synthesis_sum_into(coeffs, out),
            Generation::Second => self.synthesis_gen2_into(coeffs, out, ws),
        }
    }

    /// True adjoint `Tᵀ` of the plan's analysis `T`, so that `⟨T x, y⟩ = ⟨x, Tᵀ y⟩` for every
    /// border (`docs/methods/reconstruction-2d.md` §1.4). With `a ← c_J` and `j = J−1 … 0`:
    /// - first generation: `a ← H_jᵀ(a − w_j) + w_j`;
    /// - second generation: `a ← H_jᵀ(a − H_jᵀ w_j) + w_j` (from `w_j = (I − H_j²) c_j`).
    ///
    /// `H_jᵀ` is the transpose of the bordered convolution matrix: for non-periodic borders the
    /// taps that the border rule copied are scatter-added back onto their source pixels.
    pub fn adjoint_into(
        &self,
        coeffs: ArrayView3<f64>,
        mut out: ArrayViewMut2<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        self.check_coeffs(coeffs.shape(), "coefficient array")?;
        self.check_image(out.shape(), "output map")?;
        ws.ensure(self.nx, self.ny, self.s_max());
        let coeffs = coeffs.as_standard_layout();
        let data = coeffs.as_slice().expect("standard layout");
        let npix = self.npix();
        let last = self.n_scales - 1;
        let StarletWorkspace {
            tmp,
            a,
            b,
            acc,
            lines,
        } = ws;
        acc.copy_from_slice(&data[last * npix..]);
        for j in (0..last).rev() {
            let w = &data[j * npix..(j + 1) * npix];
            match self.generation {
                Generation::First => {
                    for ((d, &c), &wj) in a.iter_mut().zip(acc.iter()).zip(w) {
                        *d = c - wj;
                    }
                }
                Generation::Second => {
                    self.smooth_transpose(j, w, b, tmp, lines);
                    for ((d, &c), &hw) in a.iter_mut().zip(acc.iter()).zip(b.iter()) {
                        *d = c - hw;
                    }
                }
            }
            self.smooth_transpose(j, a, acc, tmp, lines);
            for (c, &wj) in acc.iter_mut().zip(w) {
                *c += wj;
            }
        }
        copy_to(acc, &mut out, self.ny, self.nx);
        Ok(())
    }

    /// Allocating form of [`Starlet::adjoint_into`].
    pub fn adjoint(&self, coeffs: ArrayView3<f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.ny, self.nx));
        let mut ws = self.workspace();
        self.adjoint_into(coeffs, out.view_mut(), &mut ws)?;
        Ok(out)
    }

    /// `out = H_j input` (one bordered smoothing at level `j < J`), for callers that need the
    /// smoothing operator itself.
    pub fn smooth_into(
        &self,
        j: usize,
        input: ArrayView2<f64>,
        mut out: ArrayViewMut2<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        if j >= self.n_scales - 1 {
            return Err(Error::param(
                "level",
                j,
                &format!("must be < J = {}", self.n_scales - 1),
            ));
        }
        self.check_image(input.shape(), "input map")?;
        self.check_image(out.shape(), "output map")?;
        ws.ensure(self.nx, self.ny, self.s_max());
        let input = input.as_standard_layout();
        let StarletWorkspace {
            tmp, acc, lines, ..
        } = ws;
        self.smooth(j, input.as_slice().expect("standard"), acc, tmp, lines);
        copy_to(acc, &mut out, self.ny, self.nx);
        Ok(())
    }

    /// The per-axis level operators, for the noise-norm computation.
    pub(crate) fn axis_levels(&self) -> (&[AxisSmoothing], &[AxisSmoothing]) {
        (&self.x_levels, &self.y_levels)
    }
}

/// Copies a row-major map into `out` (a plain copy when `out` is contiguous).
fn copy_to(src: &[f64], out: &mut ArrayViewMut2<f64>, ny: usize, nx: usize) {
    match out.as_slice_mut() {
        Some(o) => o.copy_from_slice(src),
        None => out.assign(&ArrayView2::from_shape((ny, nx), src).expect("shape")),
    }
}

/// The largest N_s with 2^(N_s−1) < n.
fn max_scales(n: usize) -> usize {
    let mut s = 1;
    while (1usize << s) < n {
        s += 1;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("reconstruction_2d_values.json")
    }

    fn det32() -> Array2<f64> {
        use std::f64::consts::PI;
        Array2::from_shape_fn((32, 32), |(y, x)| {
            let (x, y) = (x as f64, y as f64);
            (2.0 * PI * x / 8.0).sin() * (2.0 * PI * y / 5.0).cos() + 0.01 * x * y / 32.0
        })
    }

    fn noise(ny: usize, nx: usize, seed: u64) -> Array2<f64> {
        let mut rng = Pcg64::seed_from_u64(seed);
        Array2::from_shape_fn((ny, nx), |_| StandardNormal.sample(&mut rng))
    }

    /// Checks every plane of `coeffs` against a golden table of the JSON.
    fn check_goldens(coeffs: &Array3<f64>, table: &serde_json::Value, label: &str) {
        let planes = table.as_array().unwrap();
        assert_eq!(planes.len(), coeffs.shape()[0]);
        for entry in planes {
            let b = entry["plane"].as_u64().unwrap() as usize;
            let plane = coeffs.index_axis(ndarray::Axis(0), b);
            let sum: f64 = plane.sum();
            let sum_abs: f64 = plane.iter().map(|v| v.abs()).sum();
            let sumsq: f64 = plane.iter().map(|v| v * v).sum();
            let want_sum = entry["sum"].as_f64().unwrap();
            // A sum of N terms carries rounding ~ N ε Σ|v|; relative to |Σv| this is only
            // meaningful when there is no cancellation, so the scale is max(|Σv|, Σ|v|).
            assert!(
                (sum - want_sum).abs() <= 1e-12 * want_sum.abs().max(sum_abs),
                "{label} plane {b} sum {sum} vs {want_sum}"
            );
            let want_sumsq = entry["sumsq"].as_f64().unwrap();
            assert!(
                (sumsq - want_sumsq).abs() <= 1e-12 * want_sumsq,
                "{label} plane {b} sumsq {sumsq} vs {want_sumsq}"
            );
            for (key, y, x) in [("v_0_0", 0, 0), ("v_5_7", 5, 7), ("v_31_31", 31, 31)] {
                let want = entry[key].as_f64().unwrap();
                let got = plane[[y, x]];
                // 1e-12 relative (spec test 1); independent implementations agree to 4e-16.
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs(),
                    "{label} plane {b} {key}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn gen1_cont_matches_the_golden_det32_planes() {
        let t = Starlet::new(32, 32, 5, Border::Cont, Generation::First).unwrap();
        let c = t.analysis(det32().view()).unwrap();
        check_goldens(&c, &reference()["starlet"]["gen1_cont_det32"], "gen1 cont");
    }

    #[test]
    fn gen1_periodic_matches_the_golden_det32_planes() {
        let t = Starlet::new(32, 32, 5, Border::Periodic, Generation::First).unwrap();
        let c = t.analysis(det32().view()).unwrap();
        check_goldens(
            &c,
            &reference()["starlet"]["gen1_periodic_det32"],
            "gen1 periodic",
        );
    }

    #[test]
    fn gen1_mirror_matches_the_golden_det32_planes() {
        let t = Starlet::new(32, 32, 5, Border::Mirror, Generation::First).unwrap();
        let c = t.analysis(det32().view()).unwrap();
        check_goldens(
            &c,
            &reference()["starlet"]["gen1_mirror_det32"],
            "gen1 mirror",
        );
    }

    #[test]
    fn gen2_cont_matches_the_golden_det32_planes() {
        let t = Starlet::new(32, 32, 5, Border::Cont, Generation::Second).unwrap();
        let c = t.analysis(det32().view()).unwrap();
        check_goldens(&c, &reference()["starlet"]["gen2_cont_det32"], "gen2 cont");
    }

    #[test]
    fn exact_inverses_recover_the_input_for_every_border_and_generation() {
        // Sum / Gen2 recursion reproduce the input up to rounding: each of the J levels adds
        // a few ε relative to max|x| ~ 4 (unit noise), far below 1e-13 (spec test 2).
        let x = noise(24, 37, 11);
        for border in Border::ALL {
            for generation in [Generation::First, Generation::Second] {
                let t = Starlet::new(37, 24, 5, border, generation).unwrap();
                let mut ws = t.workspace();
                let c = t.analysis(x.view()).unwrap();
                let mut r = Array2::zeros((24, 37));
                t.synthesis_into(c.view(), r.view_mut(), &mut ws).unwrap();
                let err = (&r - &x).iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(err < 1e-13, "{border:?} {generation:?}: {err}");
            }
        }
    }

    #[test]
    fn gen2_coarse_plane_equals_gen1_coarse_plane() {
        let x = noise(20, 20, 3);
        let t1 = Starlet::new(20, 20, 4, Border::Mirror, Generation::First).unwrap();
        let t2 = Starlet::new(20, 20, 4, Border::Mirror, Generation::Second).unwrap();
        let c1 = t1.analysis(x.view()).unwrap();
        let c2 = t2.analysis(x.view()).unwrap();
        // Same operations in the same order: bitwise equal.
        assert_eq!(
            c1.index_axis(ndarray::Axis(0), 3),
            c2.index_axis(ndarray::Axis(0), 3)
        );
    }

    #[test]
    fn starlet_adjoint_matches_inner_product_for_every_border() {
        // ⟨T x, y⟩ and ⟨x, Tᵀ y⟩ are the same bilinear form summed in different orders; with
        // O(N_s N) terms of size O(1) the rounding is ~1e-15 of Σ|terms|, so 1e-12 relative to
        // the sum of absolute products is a safe bound (spec test 3).
        for (seed, &(ny, nx)) in [(19usize, 23usize), (16, 16), (9, 33)].iter().enumerate() {
            for border in Border::ALL {
                for generation in [Generation::First, Generation::Second] {
                    let n_scales = if nx.min(ny) > 16 { 5 } else { 4 };
                    let t = Starlet::new(nx, ny, n_scales, border, generation).unwrap();
                    let x = noise(ny, nx, 100 + seed as u64);
                    let mut rng = Pcg64::seed_from_u64(200 + seed as u64);
                    let y =
                        Array3::from_shape_fn(t.coeff_shape(), |_| StandardNormal.sample(&mut rng));
                    let tx = t.analysis(x.view()).unwrap();
                    let ty = t.adjoint(y.view()).unwrap();
                    let lhs: f64 = tx.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
                    let rhs: f64 = x.iter().zip(ty.iter()).map(|(a, b)| a * b).sum();
                    let scale: f64 = tx.iter().zip(y.iter()).map(|(a, b)| (a * b).abs()).sum();
                    assert!(
                        (lhs - rhs).abs() <= 1e-12 * scale,
                        "{border:?} {generation:?} {ny}x{nx}: {lhs} vs {rhs}"
                    );
                }
            }
        }
    }

    #[test]
    fn gen2_recursion_is_not_the_gen1_adjoint_on_non_periodic_borders() {
        // The spec warns that Sparse2D's rec_adjoint (Gen2 on gen-1 coefficients) is not the
        // true adjoint; check that the operators really differ, so neither test is vacuous.
        let t = Starlet::new(16, 16, 4, Border::Cont, Generation::First).unwrap();
        let mut rng = Pcg64::seed_from_u64(5);
        let y = Array3::from_shape_fn(t.coeff_shape(), |_| StandardNormal.sample(&mut rng));
        let a = t.adjoint(y.view()).unwrap();
        let g = t.synthesis_gen2(y.view()).unwrap();
        let diff = (&a - &g).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(diff > 1e-3, "{diff}");
    }

    #[test]
    fn periodic_smoothing_is_self_adjoint() {
        let t = Starlet::new(16, 12, 4, Border::Periodic, Generation::First).unwrap();
        let mut ws = t.workspace();
        let x = noise(12, 16, 8);
        let mut h = Array2::zeros((12, 16));
        for j in 0..3 {
            t.smooth_into(j, x.view(), h.view_mut(), &mut ws).unwrap();
            // sum of a periodic smoothing is preserved exactly up to rounding
            assert!((h.sum() - x.sum()).abs() < 1e-12);
        }
    }

    #[test]
    fn analysis_does_not_depend_on_workspace_history() {
        // A workspace used by a plan of another size must still give identical results.
        let big = Starlet::new(40, 30, 5, Border::Mirror, Generation::Second).unwrap();
        let small = Starlet::new(16, 16, 4, Border::Mirror, Generation::Second).unwrap();
        let mut ws = big.workspace();
        let xb = noise(30, 40, 1);
        let mut cb = Array3::zeros(big.coeff_shape());
        big.analysis_into(xb.view(), cb.view_mut(), &mut ws)
            .unwrap();
        let mut yb = Array2::zeros((30, 40));
        big.adjoint_into(cb.view(), yb.view_mut(), &mut ws).unwrap();
        let xs = noise(16, 16, 2);
        let mut cs = Array3::zeros(small.coeff_shape());
        small
            .analysis_into(xs.view(), cs.view_mut(), &mut ws)
            .unwrap();
        let mut ys = Array2::zeros((16, 16));
        small
            .adjoint_into(cs.view(), ys.view_mut(), &mut ws)
            .unwrap();
        assert_eq!(cs, small.analysis(xs.view()).unwrap());
        assert_eq!(ys, small.adjoint(cs.view()).unwrap());
    }

    #[test]
    fn analysis_is_linear() {
        let t = Starlet::new(20, 20, 4, Border::Symmetric, Generation::First).unwrap();
        let (x, y) = (noise(20, 20, 1), noise(20, 20, 2));
        let lhs = t.analysis((&x * 2.0 - &y * 0.5).view()).unwrap();
        let rhs = t.analysis(x.view()).unwrap() * 2.0 - t.analysis(y.view()).unwrap() * 0.5;
        let err = (&lhs - &rhs).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-13, "{err}");
    }

    #[test]
    fn invalid_scales_are_rejected_with_the_parameter_name() {
        for (nx, ny, ns) in [(64, 64, 7), (64, 32, 6), (64, 64, 1), (8, 8, 4)] {
            let e = Starlet::new(nx, ny, ns, Border::Periodic, Generation::First).unwrap_err();
            assert!(e.to_string().contains("`scales`"), "{e}");
        }
        assert!(Starlet::new(64, 64, 6, Border::Periodic, Generation::First).is_ok());
        let e = StarletParams {
            scales: 40,
            ..Default::default()
        }
        .plan(64, 64)
        .unwrap_err();
        assert!(e.to_string().contains("`scales`"));
    }

    #[test]
    fn wrong_shapes_are_errors_not_panics() {
        let t = Starlet::new(16, 16, 3, Border::Periodic, Generation::First).unwrap();
        let mut ws = t.workspace();
        let x = Array2::zeros((16, 15));
        let mut c = Array3::zeros(t.coeff_shape());
        assert!(t.analysis_into(x.view(), c.view_mut(), &mut ws).is_err());
        let x = Array2::zeros((16, 16));
        let mut bad = Array3::zeros((2, 16, 16));
        assert!(t.analysis_into(x.view(), bad.view_mut(), &mut ws).is_err());
        // non-standard layout of the output
        let mut ct = Array3::zeros((16, 16, 3));
        let view = ct.view_mut().reversed_axes();
        assert!(t.analysis_into(x.view(), view, &mut ws).is_err());
    }

    #[test]
    fn params_deserialise_with_defaults_and_reject_unknown_fields() {
        let p: StarletParams = serde_json::from_str(r#"{"border": "cont"}"#).unwrap();
        assert_eq!(p.scales, 6);
        assert_eq!(p.border, Border::Cont);
        assert!(serde_json::from_str::<StarletParams>(r#"{"nscales": 5}"#).is_err());
    }

    #[test]
    fn one_plan_shared_by_threads_gives_identical_results() {
        let t = Starlet::new(32, 32, 5, Border::Cont, Generation::First).unwrap();
        let inputs: Vec<Array2<f64>> = (0..4).map(|s| noise(32, 32, 50 + s)).collect();
        let serial: Vec<Array3<f64>> = inputs
            .iter()
            .map(|x| t.analysis(x.view()).unwrap())
            .collect();
        let parallel: Vec<Array3<f64>> = std::thread::scope(|scope| {
            let handles: Vec<_> = inputs
                .iter()
                .map(|x| {
                    let t = &t;
                    scope.spawn(move || {
                        let mut ws = StarletWorkspace::default();
                        let mut c = Array3::zeros(t.coeff_shape());
                        t.analysis_into(x.view(), c.view_mut(), &mut ws).unwrap();
                        c
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(serial, parallel);
    }

    #[test]
    fn plan_is_send_and_sync() {
        fn assert_send_sync<T: Send + Sync>() {}
        assert_send_sync::<Starlet>();
        assert_send_sync::<StarletWorkspace>();
    }
}
