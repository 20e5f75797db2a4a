//! Which ClumpFind clumps are the peak of a significant structure of the multiresolution
//! support (the `sub_peaks = "drop"` rule of `support-clumps`, `docs/results.md` §7).
//!
//! A *structure* is a connected component of the support of one wavelet band. A structure
//! belongs to the clump that holds its brightest pixel (the largest map value among its pixels
//! that lie in a clump). A clump is a detection if it owns at least one structure; the others
//! are sub-peaks: local maxima of the map inside structures whose brightest pixel lies in
//! another clump (noise bumps on a bright cluster's extended wings, level-quantisation
//! fragments), or maxima of regions that hold no structure's brightest pixel.

use crate::clumpfind_params::connectivity_axes;
use crate::neighbourhood::Neighbourhood;
use crate::ClumpResult;
use ndarray::{ArrayView3, ArrayView4, Axis};
use wlmap_core::{Error, Result};

/// Labels the connected components of `mask` (linear `[plane][y][x]` order): 0 outside, 1 … N
/// inside, numbered in scan order.
fn components(mask: &[bool], nb: &Neighbourhood, out: &mut [u32], stack: &mut Vec<usize>) {
    out.fill(0);
    let mut next = 0;
    for start in 0..mask.len() {
        if !mask[start] || out[start] != 0 {
            continue;
        }
        next += 1;
        out[start] = next;
        stack.clear();
        stack.push(start);
        while let Some(i) = stack.pop() {
            nb.for_each(i, nb.coords(i), |q, _| {
                if mask[q] && out[q] == 0 {
                    out[q] = next;
                    stack.push(q);
                }
            });
        }
    }
}

/// For each clump of `result` (in its order), whether it owns a structure of
/// `support_per_scale` (`[plane][scale][y][x]`, the planes and grid of `result.labels`) on the
/// map `values` that ClumpFind ran on, with `connectivity` (`None` = 8 in 2D, 26 in 3D) for the
/// components. Ties between equal brightest values go to the first pixel in scan order.
///
/// Errors: a map or support whose planes or grid differ from the labels', or a connectivity
/// unfit for the dimensionality.
pub fn structure_peaks(
    result: &ClumpResult,
    values: ArrayView3<f64>,
    support_per_scale: ArrayView4<bool>,
    connectivity: Option<u32>,
) -> Result<Vec<bool>> {
    let (np, ny, nx) = result.labels.dim();
    if values.dim() != (np, ny, nx) {
        return Err(Error::Shape(format!(
            "the map is {:?} but the ClumpFind labels are {:?}",
            values.dim(),
            result.labels.dim()
        )));
    }
    let (sp, n_scales, sy, sx) = support_per_scale.dim();
    if (sp, sy, sx) != (np, ny, nx) {
        return Err(Error::Shape(format!(
            "the per-scale support is {:?} ([plane][scale][y][x]) but the map is {:?}",
            support_per_scale.dim(),
            result.labels.dim()
        )));
    }
    let ndim = if np > 1 { 3 } else { 2 };
    let axes = connectivity_axes(connectivity, ndim)?;
    let nb = Neighbourhood::new(nx, ny, np, ndim, axes);
    let n = np * ny * nx;
    let mut mask = vec![false; n];
    let mut comp = vec![0u32; n];
    let mut stack = Vec::new();
    let values = values.as_standard_layout();
    let v = values.as_slice().expect("standard layout is contiguous");
    let labels = result.labels.as_standard_layout();
    let lab = labels.as_slice().expect("standard layout is contiguous");
    let mut owns = vec![false; result.clumps.len()];
    // Per component: (brightest value, its label) among the component's labelled pixels.
    let mut best: Vec<(f64, u32)> = Vec::new();
    for s in 0..n_scales {
        let band = support_per_scale.index_axis(Axis(1), s);
        for (m, &b) in mask.iter_mut().zip(band.iter()) {
            *m = b;
        }
        if !mask.iter().any(|&m| m) {
            continue;
        }
        components(&mask, &nb, &mut comp, &mut stack);
        let n_comp = comp.iter().copied().max().unwrap_or(0) as usize;
        best.clear();
        best.resize(n_comp + 1, (f64::NEG_INFINITY, 0));
        for i in 0..n {
            let c = comp[i] as usize;
            if c != 0 && lab[i] != 0 && v[i] > best[c].0 {
                best[c] = (v[i], lab[i]);
            }
        }
        for &(_, l) in &best[1..] {
            if l != 0 {
                owns[l as usize - 1] = true;
            }
        }
    }
    Ok(owns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{clumpfind_2d, ClumpFindParams, Levels};
    use ndarray::{Array2, Array4};

    /// A bright peak at (10, 10) with a faint bump at (19, 10) on its wing, and a separate
    /// peak at (30, 10).
    fn map() -> Array2<f64> {
        Array2::from_shape_fn((20, 40), |(y, x)| {
            let g = |x0: f64, a: f64, s: f64| {
                let r2 = (x as f64 - x0).powi(2) + (y as f64 - 10.0).powi(2);
                a * (-r2 / (2.0 * s * s)).exp()
            };
            g(10.0, 1.0, 3.0) + g(19.0, 0.2, 1.0) + g(30.0, 0.5, 2.0)
        })
    }

    /// ClumpFind on `m` with levels 0.01, 0.02, … and no size cut.
    fn clumps(m: &Array2<f64>) -> ClumpResult {
        let params = ClumpFindParams::new(
            Levels::Linear {
                tlow: 0.01,
                delta: 0.01,
            },
            1,
        );
        clumpfind_2d(m.view(), None, &params).unwrap()
    }

    #[test]
    fn a_bump_inside_a_brighter_structure_is_a_sub_peak() {
        let m = map();
        let res = clumps(&m);
        assert_eq!(res.clumps.len(), 3, "ClumpFind splits off the wing bump");
        // Band 0: one structure over both left peaks and one on the right peak; band 1: only
        // the wing bump's own pixel (a structure it owns).
        let mut s = Array4::from_elem((1, 2, 20, 40), false);
        for x in 5..23 {
            s[[0, 0, 10, x]] = true;
        }
        s[[0, 0, 10, 30]] = true;
        let m3 = m.clone().insert_axis(Axis(0));
        let run = |s: &Array4<bool>| structure_peaks(&res, m3.view(), s.view(), None).unwrap();
        let peak_x: Vec<usize> = res.clumps.iter().map(|c| c.peak_pos[0]).collect();
        assert_eq!(peak_x, vec![10, 30, 19]);
        assert_eq!(run(&s), vec![true, true, false]);
        s[[0, 1, 10, 19]] = true;
        assert_eq!(run(&s), vec![true, true, true]);
        // A region that holds no structure's brightest pixel owns nothing; a structure whose
        // brightest pixel is next to (not at) the clump's peak still belongs to that clump.
        s.fill(false);
        s[[0, 0, 10, 11]] = true;
        s[[0, 0, 10, 12]] = true;
        assert_eq!(run(&s), vec![true, false, false]);
    }

    #[test]
    fn shapes_must_agree() {
        let m = map();
        let res = clumps(&m);
        let m3 = m.insert_axis(Axis(0));
        let s = Array4::from_elem((1, 2, 20, 39), false);
        assert!(matches!(
            structure_peaks(&res, m3.view(), s.view(), None),
            Err(Error::Shape(_))
        ));
        let s = Array4::from_elem((1, 2, 20, 40), false);
        assert!(structure_peaks(&res, m3.view(), s.view(), Some(6)).is_err());
        let short = m3.slice(ndarray::s![.., ..19, ..]);
        assert!(matches!(
            structure_peaks(&res, short, s.view(), None),
            Err(Error::Shape(_))
        ));
    }
}
