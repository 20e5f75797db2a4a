//! Cross-matching mass-map peaks with X-ray groups, and the `matches.csv` table.
//!
//! Per method, the peaks and the X-ray groups inside the map are matched one-to-one, nearest
//! pairs first, within a radius ([`wlmap_io::cross_match`]), by the **peak pixel** of each
//! clump (its maximum), not its centroid: the clumps of a smooth map (Wiener) span hundreds of
//! pixels, and their value-weighted centroids drift by more than the match radius from
//! maxima that sit on the groups. The table has one row per group inside the map: its ID,
//! position, z and M500, and per method the matched peak's separation (arcmin) and height
//! (empty when unmatched) and the value of the method's map at the group's position, each
//! value column named with its unit (`snr` for the S/N maps of KS and Wiener, `kappa` for
//! MRLens): `ks_sep_arcmin, ks_peak_snr, ks_snr_at_xray, …, mrlens_peak_kappa,
//! mrlens_kappa_at_xray`.

use crate::{SkyPeak, XrayGroup};
use ndarray::ArrayView2;
use std::fmt::Write as _;
use wlmap_io::{cross_match, map_value_at, TanWcs};

/// One method's input to the match: its name, peaks, and the map read at the X-ray positions
/// (S/N for the linear methods, κ for MRLens).
#[derive(Debug, Clone, Copy)]
pub struct MethodPeaks<'a> {
    /// Method name (column prefix).
    pub name: &'a str,
    /// What the map's values are, in column names: `"snr"` or `"kappa"`.
    pub unit: &'a str,
    /// Its peaks, in the order of `peaks_<method>.csv`.
    pub peaks: &'a [SkyPeak],
    /// The map read at each group's position (`[y][x]`, the grid of `wcs`).
    pub value_map: ArrayView2<'a, f64>,
}

/// The result of [`match_xray_groups`].
#[derive(Debug, Clone, PartialEq)]
pub struct XrayMatches {
    /// The `matches.csv` text.
    pub csv: String,
    /// X-ray groups inside the map.
    pub groups_inside: usize,
    /// Massive groups inside the map.
    pub massive_inside: usize,
    /// Per method (input order): groups matched.
    pub matched: Vec<usize>,
    /// Per method: massive groups matched.
    pub matched_massive: Vec<usize>,
}

/// The X-ray groups whose position falls on a pixel of `footprint` (any map of the grid of
/// `wcs`; only its shape is used), in table order.
pub fn groups_inside<'g>(
    groups: &'g [XrayGroup],
    footprint: ArrayView2<f64>,
    wcs: &TanWcs,
) -> Vec<&'g XrayGroup> {
    groups
        .iter()
        .filter(|c| map_value_at(footprint, wcs, c.ra_deg, c.dec_deg).is_some())
        .collect()
}

/// Matches each method's peaks with the groups `inside` (from [`groups_inside`]) within
/// `radius_arcmin`, and writes the table (module documentation). `massive` tells which groups
/// count as massive. Separations to 3 decimals (arcmin), peak heights and map values to 4;
/// a group outside a map's footprint has the value `NaN`.
pub fn match_xray_groups(
    inside: &[&XrayGroup],
    methods: &[MethodPeaks],
    wcs: &TanWcs,
    radius_arcmin: f64,
    massive: impl Fn(&XrayGroup) -> bool,
) -> XrayMatches {
    let pos: Vec<(f64, f64)> = inside.iter().map(|c| (c.ra_deg, c.dec_deg)).collect();
    let mut csv = String::from("xray_id,ra_deg,dec_deg,z,m500_1e13msun");
    for m in methods {
        let _ = write!(
            csv,
            ",{0}_sep_arcmin,{0}_peak_{1},{0}_{1}_at_xray",
            m.name, m.unit
        );
    }
    csv.push('\n');
    let matches: Vec<Vec<wlmap_io::SkyMatch>> = methods
        .iter()
        .map(|m| {
            let pp: Vec<(f64, f64)> = m
                .peaks
                .iter()
                .map(|q| (q.peak_ra_deg, q.peak_dec_deg))
                .collect();
            cross_match(&pos, &pp, radius_arcmin)
        })
        .collect();
    let mut matched = vec![0usize; methods.len()];
    let mut matched_massive = vec![0usize; methods.len()];
    for (i, c) in inside.iter().enumerate() {
        let _ = write!(
            csv,
            "{},{:.5},{:.5},{:.2},{:.2}",
            c.id, c.ra_deg, c.dec_deg, c.z, c.m500_1e13msun
        );
        for (k, m) in methods.iter().enumerate() {
            let v = map_value_at(m.value_map, wcs, c.ra_deg, c.dec_deg).unwrap_or(f64::NAN);
            match matches[k].iter().find(|s| s.a == i) {
                Some(s) => {
                    matched[k] += 1;
                    if massive(c) {
                        matched_massive[k] += 1;
                    }
                    let _ = write!(
                        csv,
                        ",{:.3},{:.4},{v:.4}",
                        s.separation_arcmin, m.peaks[s.b].peak
                    );
                }
                None => {
                    let _ = write!(csv, ",,,{v:.4}");
                }
            }
        }
        csv.push('\n');
    }
    XrayMatches {
        csv,
        groups_inside: inside.len(),
        massive_inside: inside.iter().filter(|c| massive(c)).count(),
        matched,
        matched_massive,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use wlmap_core::Grid;
    use wlmap_io::{Orientation, TanProjection};

    fn group(id: i64, ra: f64, dec: f64, m500: f64) -> XrayGroup {
        XrayGroup {
            id,
            ra_deg: ra,
            dec_deg: dec,
            z: 0.3,
            m500_1e13msun: m500,
        }
    }

    /// A clump whose maximum lies at (ra, dec) and whose centroid lies 3′ south of it (a
    /// lopsided clump): only a match on the maximum finds it within 2′.
    fn peak(ra: f64, dec: f64, h: f64) -> SkyPeak {
        SkyPeak {
            x: 0.0,
            y: 0.0,
            ra_deg: ra,
            dec_deg: dec - 3.0 / 60.0,
            peak_x: 0,
            peak_y: 0,
            peak_ra_deg: ra,
            peak_dec_deg: dec,
            peak: h,
            npix: 5,
        }
    }

    #[test]
    fn nearest_peak_maximum_within_the_radius_is_matched_once_and_outside_groups_are_dropped() {
        // 21 × 21 pixels of 1′ about (150, 2): ±10′ in each direction.
        let grid = Grid::new(21, 21, 1.0).unwrap();
        let wcs = TanWcs::for_grid(
            TanProjection::new(150.0, 2.0).unwrap(),
            &grid,
            Orientation::RaDecreasing,
        );
        let map = Array2::<f64>::from_elem((21, 21), 1.5);
        let groups = [
            group(1, 150.0, 2.0, 5.0),              // centre, massive
            group(2, 150.0, 2.0 + 5.0 / 60.0, 1.0), // 5′ north
            group(3, 151.0, 2.0, 5.0),              // 1° away: outside the map
        ];
        let inside = groups_inside(&groups, map.view(), &wcs);
        assert_eq!(inside.iter().map(|g| g.id).collect::<Vec<_>>(), vec![1, 2]);
        // Two peaks near group 1 (the nearer one must win), none near group 2.
        let peaks = [
            peak(150.0, 2.0 + 1.5 / 60.0, 3.0),
            peak(150.0, 2.0 + 0.5 / 60.0, 4.0),
        ];
        let m = match_xray_groups(
            &inside,
            &[MethodPeaks {
                name: "ks",
                unit: "snr",
                peaks: &peaks,
                value_map: map.view(),
            }],
            &wcs,
            2.0,
            |g| g.m500_1e13msun > 2.0,
        );
        assert_eq!((m.groups_inside, m.massive_inside), (2, 1));
        assert_eq!((m.matched, m.matched_massive), (vec![1], vec![1]));
        let lines: Vec<&str> = m.csv.lines().collect();
        assert_eq!(
            lines[0],
            "xray_id,ra_deg,dec_deg,z,m500_1e13msun,ks_sep_arcmin,ks_peak_snr,ks_snr_at_xray"
        );
        assert_eq!(
            lines[1],
            "1,150.00000,2.00000,0.30,5.00,0.500,4.0000,1.5000"
        );
        assert_eq!(lines[2], "2,150.00000,2.08333,0.30,1.00,,,1.5000");
        assert_eq!(lines.len(), 3);
    }
}
