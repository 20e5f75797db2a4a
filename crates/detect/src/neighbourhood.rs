//! Pixel neighbourhoods in CUPID's order (`docs/methods/clumpfind.md` §5).
//!
//! Coordinates are (c0, c1, c2) = (x, y, plane); the linear index is
//! i = x + N_x (y + N_y p), the memory order of `[plane][y][x]` arrays.

/// The shape of an array and the ordered neighbour offsets of a connectivity.
#[derive(Debug, Clone)]
pub(crate) struct Neighbourhood {
    pub nx: usize,
    pub ny: usize,
    pub np: usize,
    /// 2 or 3; a 2D map is a cube with one plane and no plane axis.
    pub ndim: usize,
    /// (dx, dy, dp) in the order of `docs/methods/clumpfind.md` §5.
    offsets: Vec<[i32; 3]>,
    /// The same offsets as linear index steps.
    steps: Vec<isize>,
}

impl Neighbourhood {
    /// Neighbours that differ by ±1 on at most `axes` axes (1 ≤ axes ≤ ndim), in the order of
    /// `docs/methods/clumpfind.md` §5: faces (−1, +1 per axis), then the listed edge neighbours,
    /// then the corners.
    pub fn new(nx: usize, ny: usize, np: usize, ndim: usize, axes: usize) -> Self {
        let mut offsets: Vec<[i32; 3]> = Vec::with_capacity(26);
        for a in 0..ndim {
            for s in [-1, 1] {
                let mut o = [0; 3];
                o[a] = s;
                offsets.push(o);
            }
        }
        if axes >= 2 {
            offsets.extend([[1, -1, 0], [1, 1, 0], [-1, -1, 0], [-1, 1, 0]]);
            if ndim == 3 {
                offsets.extend([
                    [-1, 0, 1],
                    [1, 0, 1],
                    [0, -1, 1],
                    [0, 1, 1],
                    [-1, 0, -1],
                    [1, 0, -1],
                    [0, -1, -1],
                    [0, 1, -1],
                ]);
            }
        }
        if axes >= 3 && ndim == 3 {
            offsets.extend([
                [1, -1, 1],
                [1, 1, 1],
                [-1, -1, 1],
                [-1, 1, 1],
                [1, -1, -1],
                [1, 1, -1],
                [-1, -1, -1],
                [-1, 1, -1],
            ]);
        }
        let steps = offsets
            .iter()
            .map(|o| o[0] as isize + nx as isize * (o[1] as isize + ny as isize * o[2] as isize))
            .collect();
        Neighbourhood {
            nx,
            ny,
            np,
            ndim,
            offsets,
            steps,
        }
    }

    /// (x, y, p) of linear index `i`.
    #[inline]
    pub fn coords(&self, i: usize) -> [i32; 3] {
        let x = i % self.nx;
        let r = i / self.nx;
        [x as i32, (r % self.ny) as i32, (r / self.ny) as i32]
    }

    /// Whether (x, y, p) is a boundary pixel: index 0 or N−1 on an axis that exists (the plane
    /// axis only in 3D).
    #[inline]
    pub fn is_boundary(&self, c: [i32; 3]) -> bool {
        let b = |v: i32, n: usize| v == 0 || v as usize == n - 1;
        b(c[0], self.nx) || b(c[1], self.ny) || (self.ndim == 3 && b(c[2], self.np))
    }

    /// Calls `f(q, coords(q))` for every neighbour q of pixel `i` at `c`, in order, skipping
    /// those outside the array.
    #[inline]
    pub fn for_each(&self, i: usize, c: [i32; 3], mut f: impl FnMut(usize, [i32; 3])) {
        let interior = c[0] > 0
            && (c[0] as usize) + 1 < self.nx
            && c[1] > 0
            && (c[1] as usize) + 1 < self.ny
            && (self.ndim == 2 || (c[2] > 0 && (c[2] as usize) + 1 < self.np));
        if interior {
            for (o, &s) in self.offsets.iter().zip(&self.steps) {
                f(
                    (i as isize + s) as usize,
                    [c[0] + o[0], c[1] + o[1], c[2] + o[2]],
                );
            }
        } else {
            for (o, &s) in self.offsets.iter().zip(&self.steps) {
                let q = [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
                if q[0] < 0
                    || q[1] < 0
                    || q[2] < 0
                    || q[0] as usize >= self.nx
                    || q[1] as usize >= self.ny
                    || q[2] as usize >= self.np
                {
                    continue;
                }
                f((i as isize + s) as usize, q);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbour_counts_match_the_connectivity() {
        for (ndim, axes, count) in [(2, 1, 4), (2, 2, 8), (3, 1, 6), (3, 2, 18), (3, 3, 26)] {
            let nb = Neighbourhood::new(5, 5, 5, ndim, axes);
            let np = if ndim == 2 { 1 } else { 5 };
            let nb = Neighbourhood { np, ..nb };
            let centre = if ndim == 2 { 12 } else { 62 };
            let mut n = 0;
            nb.for_each(centre, nb.coords(centre), |q, c| {
                assert_eq!(nb.coords(q), c);
                n += 1;
            });
            assert_eq!(n, count, "ndim {ndim}, axes {axes}");
        }
    }

    #[test]
    fn neighbours_differ_on_at_most_the_allowed_axes_and_are_distinct() {
        let nb = Neighbourhood::new(4, 4, 4, 3, 2);
        let mut seen = std::collections::HashSet::new();
        for o in &nb.offsets {
            let moved = o.iter().filter(|&&d| d != 0).count();
            assert!((1..=2).contains(&moved));
            assert!(seen.insert(*o));
        }
    }

    #[test]
    fn corner_pixels_skip_outside_neighbours() {
        let nb = Neighbourhood::new(3, 3, 1, 2, 2);
        let mut got = Vec::new();
        nb.for_each(0, [0, 0, 0], |q, _| got.push(q));
        // In order: x+1 (1), y+1 (3), then (x+1, y+1) (4).
        assert_eq!(got, vec![1, 3, 4]);
        assert!(nb.is_boundary([0, 1, 0]));
        assert!(!nb.is_boundary([1, 1, 0]));
    }
}
