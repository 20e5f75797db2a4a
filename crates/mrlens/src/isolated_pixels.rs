//! Removal of isolated pixels from the multiresolution support (`docs/methods/reconstruction-2d.md`
//! §5.3).

use ndarray::{Array3, ArrayViewMut3, Axis};

/// Removes isolated support pixels in place. `support` is `[J][ny][nx]` (wavelet bands only).
///
/// A support pixel `(b, y, x)` is removed when none of its 4 neighbours in band `b` and not the
/// same pixel in band `b + 1` is in the support. Only interior pixels (`1 … N−2` on both axes)
/// and bands `0 … J−2` are tested (the last wavelet band has no band above it). Every decision
/// is taken on the support as it was detected (a copy made first), so the result does not
/// depend on the order in which bands or pixels are visited; within a band the order could not
/// matter anyway (an isolated pixel has no support neighbour whose status it could change).
/// `before` is scratch of the same shape (its contents are overwritten). Returns the number of
/// pixels removed.
pub fn remove_isolated_pixels(
    mut support: ArrayViewMut3<bool>,
    before: &mut Array3<bool>,
) -> usize {
    let (j_planes, ny, nx) = support.dim();
    if j_planes < 2 || ny < 3 || nx < 3 {
        return 0;
    }
    before.assign(&support);
    let mut removed = 0;
    for b in 0..j_planes - 1 {
        let here = before.index_axis(Axis(0), b);
        let above = before.index_axis(Axis(0), b + 1);
        let mut out = support.index_axis_mut(Axis(0), b);
        for y in 1..ny - 1 {
            for x in 1..nx - 1 {
                if here[[y, x]]
                    && !(here[[y - 1, x]]
                        || here[[y + 1, x]]
                        || here[[y, x - 1]]
                        || here[[y, x + 1]]
                        || above[[y, x]])
                {
                    out[[y, x]] = false;
                    removed += 1;
                }
            }
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isolated_pixel_is_removed_and_supported_ones_stay() {
        let mut s = Array3::from_elem((3, 6, 6), false);
        s[[0, 2, 2]] = true; // isolated → removed
        s[[0, 4, 1]] = true; // neighbour (4, 2) → kept
        s[[0, 4, 2]] = true;
        s[[1, 2, 4]] = true; // same pixel in band 2 → kept
        s[[2, 2, 4]] = true;
        s[[0, 0, 3]] = true; // edge pixel: never tested
        s[[2, 3, 3]] = true; // last band: never tested
        let mut scratch = Array3::from_elem((3, 6, 6), false);
        let before = s.clone();
        assert_eq!(remove_isolated_pixels(s.view_mut(), &mut scratch), 1);
        let mut expected = before;
        expected[[0, 2, 2]] = false;
        assert_eq!(s, expected);
    }

    #[test]
    fn diagonal_neighbours_do_not_count_and_band_below_does_not_count() {
        let mut s = Array3::from_elem((3, 5, 5), false);
        s[[1, 2, 2]] = true;
        s[[1, 1, 1]] = true; // diagonal only
        s[[0, 2, 2]] = true; // band below: irrelevant for band 1; isolated itself? band 1 has it
        let mut scratch = s.clone();
        remove_isolated_pixels(s.view_mut(), &mut scratch);
        assert!(!s[[1, 2, 2]] && !s[[1, 1, 1]]);
        // (0, 2, 2) had (1, 2, 2) above it in the detected support, so it stays.
        assert!(s[[0, 2, 2]]);
    }
}
