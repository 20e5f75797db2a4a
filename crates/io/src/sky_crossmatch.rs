//! Sky positions against a map with a TAN WCS: map values at catalogue positions, and
//! nearest-neighbour cross-matching of two position lists (e.g. mass-map peaks against X-ray
//! clusters).

use crate::tan_wcs::{angular_separation_arcmin, TanWcs};
use ndarray::ArrayView2;

/// The value of `map` (`[y][x]`) at the pixel holding (α, δ) (nearest pixel centre:
/// (⌊x + ½⌋, ⌊y + ½⌋) of [`TanWcs::world_to_pixel`]); `None` off the map.
pub fn map_value_at(map: ArrayView2<f64>, wcs: &TanWcs, ra_deg: f64, dec_deg: f64) -> Option<f64> {
    let (x, y) = wcs.world_to_pixel(ra_deg, dec_deg)?;
    let (i, j) = ((x + 0.5).floor(), (y + 0.5).floor());
    let (ny, nx) = map.dim();
    if i < 0.0 || j < 0.0 || i >= nx as f64 || j >= ny as f64 {
        return None;
    }
    Some(map[[j as usize, i as usize]])
}

/// One match of [`cross_match`]: indices into the two lists and their separation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyMatch {
    /// Index into the first list (e.g. X-ray clusters).
    pub a: usize,
    /// Index into the second list (e.g. peaks).
    pub b: usize,
    /// Separation in arcmin.
    pub separation_arcmin: f64,
}

/// Greedy one-to-one nearest-neighbour matching within `max_arcmin`: all pairs closer than
/// `max_arcmin` are taken in increasing separation (ties by index), each element of either list
/// used at most once. Positions are (α, δ) in degrees; O(N_a N_b) (fine for hundreds).
pub fn cross_match(a: &[(f64, f64)], b: &[(f64, f64)], max_arcmin: f64) -> Vec<SkyMatch> {
    let mut pairs = Vec::new();
    for (i, &(ra1, dec1)) in a.iter().enumerate() {
        for (j, &(ra2, dec2)) in b.iter().enumerate() {
            let d = angular_separation_arcmin(ra1, dec1, ra2, dec2);
            if d <= max_arcmin {
                pairs.push(SkyMatch {
                    a: i,
                    b: j,
                    separation_arcmin: d,
                });
            }
        }
    }
    pairs.sort_by(|p, q| {
        p.separation_arcmin
            .total_cmp(&q.separation_arcmin)
            .then(p.a.cmp(&q.a))
            .then(p.b.cmp(&q.b))
    });
    let (mut used_a, mut used_b) = (vec![false; a.len()], vec![false; b.len()]);
    let mut out = Vec::new();
    for p in pairs {
        if !used_a[p.a] && !used_b[p.b] {
            used_a[p.a] = true;
            used_b[p.b] = true;
            out.push(p);
        }
    }
    out.sort_by_key(|m| m.a);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Orientation, TanProjection};
    use wlmap_core::Grid;

    #[test]
    fn map_values_come_from_the_pixel_holding_the_position() {
        let grid = Grid::new(5, 4, 1.0).unwrap();
        let wcs = TanWcs::for_grid(
            TanProjection::new(150.0, 2.0).unwrap(),
            &grid,
            Orientation::RaDecreasing,
        );
        let map = ndarray::Array2::from_shape_fn((4, 5), |(y, x)| (10 * y + x) as f64);
        for (x, y) in [(0usize, 0usize), (4, 3), (2, 1)] {
            let (ra, dec) = wcs.pixel_to_world(x as f64 + 0.3, y as f64 - 0.4);
            assert_eq!(
                map_value_at(map.view(), &wcs, ra, dec),
                Some((10 * y + x) as f64)
            );
        }
        let (ra, dec) = wcs.pixel_to_world(-0.6, 0.0);
        assert_eq!(map_value_at(map.view(), &wcs, ra, dec), None);
    }

    #[test]
    fn matching_is_one_to_one_and_nearest_first() {
        let d = 1.0 / 60.0;
        let a = [(10.0, 0.0), (10.0, 3.0 * d)];
        // b0 is 0.5′ from a0; b1 is 1.2′ from a0 and 1.8′ from a1; b2 far away.
        let b = [(10.0, 0.5 * d), (10.0, 1.2 * d), (11.0, 0.0)];
        let m = cross_match(&a, &b, 2.0);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].a, m[0].b), (0, 0));
        assert_eq!((m[1].a, m[1].b), (1, 1));
        assert!((m[1].separation_arcmin - 1.8).abs() < 1e-6);
        assert!(cross_match(&a, &b, 0.1).is_empty());
    }
}
