//! Steps 1–3 of the paper's 2D peak identification (`docs/methods/study.md` §1.1): the
//! support-connected κ mask that CLFIND then runs on.

use crate::clumpfind_params::connectivity_axes;
use crate::neighbourhood::Neighbourhood;
use ndarray::{Array3, ArrayView3, Zip};
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// How the lowest κ of the mask, κ_lim, is set (`docs/methods/study.md` §1.1; `docs/results.md`
/// §7).
/// Serialised as `"floor"` / `"paper"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KappaLim {
    /// κ_lim = κ_floor; the seeds are the support pixels with κ ≥ κ_floor. On noise-dominated
    /// maps this is the paper's rule (there κ_min ≥ 2 κ_floor); on clusters whose coarse-band
    /// support reaches outskirts with κ ≈ 0 it keeps the mask from percolating over the map.
    #[default]
    Floor,
    /// The paper's literal rule: κ_lim = min(κ_floor, κ_min/2), κ_min the smallest κ over the
    /// support pixels with κ > 0 (the seeds).
    Paper,
}
/// The intermediate products of the support pipeline, for plots and reports.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportMask {
    /// κ_min: the smallest κ over support pixels with κ > 0.
    pub kappa_min: f64,
    /// κ_lim = min(κ_floor, κ_min/2).
    pub kappa_lim: f64,
    /// Pixels kept: κ ≥ κ_lim and connected through such pixels to a support pixel with κ > 0.
    pub keep: Array3<bool>,
    /// The masked map: κ where kept, NaN elsewhere.
    pub masked: Array3<f64>,
}

/// The support-connected mask of Leonard, Lanusse & Starck (2015), `docs/methods/study.md` §1.1:
/// 1. S = support pixels (union over scales) with κ > 0 (project choice: a negative κ_min would
///    make the limit meaningless); κ_min = min over S of κ; κ_lim = min(κ_floor, κ_min/2)
///    (the paper's κ_floor = 3×10⁻³);
/// 2. keep every pixel with κ ≥ κ_lim connected to S through pixels with κ ≥ κ_lim
///    (`connectivity`: `None` = 8 in 2D, 26 in 3D; maps are `[plane][y][x]`, 2D with one plane);
/// 3. mask all other pixels.
///
/// Returns `Ok(None)` when S is empty (nothing significant: no detection). Errors: shapes that
/// differ, `kappa_floor` not finite and > 0, a connectivity unfit for the dimensionality.
/// Non-finite κ pixels are never kept.
pub fn support_mask(
    map: ArrayView3<f64>,
    support: ArrayView3<bool>,
    kappa_floor: f64,
    connectivity: Option<u32>,
) -> Result<Option<SupportMask>> {
    support_mask_with(map, support, kappa_floor, KappaLim::Paper, connectivity)
}

/// [`support_mask`] with the κ_lim rule `rule` ([`KappaLim`]). With [`KappaLim::Floor`] the
/// seeds are the support pixels with κ ≥ κ_floor, κ_lim = κ_floor, and `kappa_min` still
/// reports the smallest κ over the support pixels with κ > 0. Returns `Ok(None)` when there is
/// no seed.
pub fn support_mask_with(
    map: ArrayView3<f64>,
    support: ArrayView3<bool>,
    kappa_floor: f64,
    rule: KappaLim,
    connectivity: Option<u32>,
) -> Result<Option<SupportMask>> {
    if map.dim() != support.dim() {
        return Err(Error::Shape(format!(
            "the support is {:?} ([plane][y][x]) but the map is {:?}",
            support.dim(),
            map.dim()
        )));
    }
    if !(kappa_floor.is_finite() && kappa_floor > 0.0) {
        return Err(Error::param(
            "kappa_floor",
            kappa_floor,
            "must be finite and > 0 (κ units)",
        ));
    }
    let (np, ny, nx) = map.dim();
    let ndim = if np > 1 { 3 } else { 2 };
    let axes = connectivity_axes(connectivity, ndim)?;
    let map = map.as_standard_layout();
    let support = support.as_standard_layout();
    let k = map.as_slice().expect("standard layout is contiguous");
    let s = support.as_slice().expect("standard layout is contiguous");
    let positive = |i: usize| s[i] && k[i] > 0.0 && k[i].is_finite();
    let kappa_min = (0..k.len())
        .filter(|&i| positive(i))
        .map(|i| k[i])
        .fold(f64::INFINITY, f64::min);
    if kappa_min == f64::INFINITY {
        return Ok(None);
    }
    let kappa_lim = match rule {
        KappaLim::Paper => kappa_floor.min(0.5 * kappa_min),
        KappaLim::Floor => kappa_floor,
    };
    // Paper: every positive support pixel (κ ≥ κ_min > κ_lim); floor: those with κ ≥ κ_floor.
    let seeds = |i: usize| positive(i) && k[i] >= kappa_lim;
    if !(0..k.len()).any(seeds) {
        return Ok(None);
    }
    let nb = Neighbourhood::new(nx, ny, np, ndim, axes);
    let mut keep = vec![false; k.len()];
    let mut stack: Vec<usize> = (0..k.len()).filter(|&i| seeds(i)).collect();
    // Every seed has κ ≥ κ_lim.
    for &i in &stack {
        keep[i] = true;
    }
    while let Some(i) = stack.pop() {
        nb.for_each(i, nb.coords(i), |q, _| {
            if !keep[q] && k[q] >= kappa_lim && k[q].is_finite() {
                keep[q] = true;
                stack.push(q);
            }
        });
    }
    let keep = Array3::from_shape_vec((np, ny, nx), keep).expect("length is np·ny·nx");
    let mut masked = map.to_owned();
    Zip::from(&mut masked).and(&keep).for_each(|v, &kept| {
        if !kept {
            *v = f64::NAN;
        }
    });
    Ok(Some(SupportMask {
        kappa_min,
        kappa_lim,
        keep,
        masked,
    }))
}

/// The hand-built 6 × 8 κ map `[y][x]` and support of the support-pipeline tests (worked by
/// hand in `support_pipeline_reproduces_the_hand_worked_mask`).
#[cfg(test)]
pub(crate) fn hand_built_fixture() -> (ndarray::Array2<f64>, ndarray::Array2<bool>) {
    use ndarray::array;
    let kappa = array![
        [0.0, 0.0, 0.001, 0.0, 0.0, 0.0, 0.0, 0.009],
        [0.0, 0.0, 0.008, 0.010, 0.0029, 0.0, 0.0, 0.0],
        [0.0, 0.004, 0.003, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.005, 0.0, 0.0, 0.0, 0.0, 0.001, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.006, -0.001, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.007, 0.0035, 0.0, 0.002],
    ];
    let support = array![
        [false, false, false, false, false, false, false, false],
        [false, false, true, true, false, false, false, false],
        [false, false, false, false, false, false, false, false],
        [false, false, false, false, false, false, false, false],
        [false, false, false, false, false, true, true, false],
        [false, false, false, false, false, false, false, false],
    ];
    (kappa, support)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Axis};

    /// A hand-built 6 × 8 κ map and support, with the four steps worked by hand (κ below in
    /// units of 10⁻³; 0.5 × 0.006 is exactly the double 0.003, halving being exact):
    /// 1. support pixels with κ > 0: (x, y) = (2, 1) κ = 8, (3, 1) κ = 10, (5, 4) κ = 6;
    ///    (6, 4) is in the support but κ = −1, so not a seed. κ_min = 6e-3,
    ///    κ_lim = min(3e-3, 3e-3) = 3e-3.
    /// 2. pixels ≥ 3e-3 connected (8-conn) to the seeds: the left group grows through (1, 2)
    ///    = 4 and (2, 2) = 3 (equal to κ_lim: kept) to (0, 3) = 5 (diagonal); (4, 1) = 2.9 stops
    ///    it. The right seed grows to (5, 5) = 3.5 and (4, 5) = 7. (7, 0) = 9 is ≥ κ_lim but
    ///    not connected: masked.
    #[test]
    fn support_pipeline_reproduces_the_hand_worked_mask() {
        let (kappa, support) = hand_built_fixture();
        let expected_keep = array![
            [false, false, false, false, false, false, false, false],
            [false, false, true, true, false, false, false, false],
            [false, true, true, false, false, false, false, false],
            [true, false, false, false, false, false, false, false],
            [false, false, false, false, false, true, false, false],
            [false, false, false, false, true, true, false, false],
        ];
        let m = support_mask(
            kappa.view().insert_axis(Axis(0)),
            support.view().insert_axis(Axis(0)),
            0.003,
            None,
        )
        .unwrap()
        .expect("there are support pixels with κ > 0");
        assert_eq!(m.kappa_min, 0.006);
        assert_eq!(m.kappa_lim, 0.003);
        assert_eq!(m.keep.index_axis(Axis(0), 0), expected_keep);
        for ((y, x), &v) in m.masked.index_axis(Axis(0), 0).indexed_iter() {
            if expected_keep[[y, x]] {
                assert_eq!(v, kappa[[y, x]]);
            } else {
                assert!(v.is_nan());
            }
        }
    }

    #[test]
    fn four_connectivity_drops_the_diagonal_step() {
        let kappa = array![[0.0, 5.0, 0.0], [5.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let support = array![
            [false, true, false],
            [false, false, false],
            [false, false, false]
        ];
        let m = support_mask(
            kappa.view().insert_axis(Axis(0)),
            support.view().insert_axis(Axis(0)),
            3e-3,
            Some(4),
        )
        .unwrap()
        .unwrap();
        assert!(m.keep[[0, 0, 1]] && !m.keep[[0, 1, 0]]);
    }

    #[test]
    fn kappa_lim_is_the_floor_when_the_support_is_bright() {
        let kappa = array![[0.0, 0.05], [0.004, 0.0]];
        let support = array![[false, true], [false, false]];
        let m = support_mask(
            kappa.view().insert_axis(Axis(0)),
            support.view().insert_axis(Axis(0)),
            3e-3,
            None,
        )
        .unwrap()
        .unwrap();
        assert_eq!(m.kappa_lim, 3e-3);
        assert!(m.keep[[0, 1, 0]], "0.004 ≥ 0.003, diagonal neighbour");
    }

    #[test]
    fn the_floor_rule_ignores_faint_support_pixels() {
        // Support pixels at κ = 1e-4 (a coarse-band outskirt) and 0.05; under the paper's rule
        // κ_lim = 5e-5 and the 0.001 bridge joins (0, 2) to the mask; under the floor rule the
        // 1e-4 pixel is no seed, κ_lim = 3e-3, and only the bright pixel and its 0.004
        // neighbour are kept.
        let kappa = array![[0.05, 0.004, 0.001, 0.001], [0.0, 0.0, 0.0, 1e-4]];
        let support = array![[true, false, false, false], [false, false, false, true]];
        let run = |rule| {
            support_mask_with(
                kappa.view().insert_axis(Axis(0)),
                support.view().insert_axis(Axis(0)),
                3e-3,
                rule,
                None,
            )
            .unwrap()
            .unwrap()
        };
        let paper = run(KappaLim::Paper);
        assert_eq!(paper.kappa_lim, 5e-5);
        assert!(paper.keep[[0, 0, 2]] && paper.keep[[0, 1, 3]]);
        let floor = run(KappaLim::Floor);
        assert_eq!(floor.kappa_lim, 3e-3);
        assert_eq!(floor.kappa_min, 1e-4);
        let kept: Vec<_> = floor
            .keep
            .indexed_iter()
            .filter(|(_, &k)| k)
            .map(|(i, _)| i)
            .collect();
        assert_eq!(kept, vec![(0, 0, 0), (0, 0, 1)]);
        // Only faint support pixels: no seed under the floor rule.
        let faint = array![[1e-3, 0.0]];
        let fs = array![[true, false]];
        assert!(support_mask_with(
            faint.view().insert_axis(Axis(0)),
            fs.view().insert_axis(Axis(0)),
            3e-3,
            KappaLim::Floor,
            None
        )
        .unwrap()
        .is_none());
    }

    #[test]
    fn no_positive_support_pixel_means_no_mask() {
        let kappa = array![[-1.0, 0.5], [0.5, 0.5]];
        let support = array![[true, false], [false, false]];
        let m = support_mask(
            kappa.view().insert_axis(Axis(0)),
            support.view().insert_axis(Axis(0)),
            3e-3,
            None,
        )
        .unwrap();
        assert!(m.is_none());
    }

    #[test]
    fn mismatched_support_and_bad_floor_are_errors() {
        let kappa = Array3::<f64>::zeros((1, 4, 4));
        let support = Array3::from_elem((1, 4, 5), true);
        assert!(matches!(
            support_mask(kappa.view(), support.view(), 3e-3, None),
            Err(Error::Shape(_))
        ));
        let support = Array3::from_elem((1, 4, 4), true);
        assert!(matches!(
            support_mask(kappa.view(), support.view(), 0.0, None),
            Err(Error::InvalidParameter { name, .. }) if name == "kappa_floor"
        ));
    }
}
