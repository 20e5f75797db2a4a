//! The shear-sign test on real data: the mean E- and B-mode S/N of a map at the positions of
//! known massive clusters.
//!
//! With the right signs the E-mode mean is clearly positive (clusters are overdensities) and
//! the B-mode mean is consistent with zero; flipping both ellipticity components negates E
//! (and B), and flipping only e2 (the mirror mistake of a +RA-along-+x grid) mixes E and B
//! (spin-2 mirror) and destroys the signal. For M unit-variance S/N values the standard
//! error of the mean is 1/√M (0.2 for the 25 massive COSMOS groups).

use crate::{Result, SignificanceMaps, SurveyError};
use wlmap_io::{map_value_at, TanWcs};

/// The three sign choices of the test: (e1 sign, e2 sign, label).
pub const SIGN_CASES: [(i64, i64, &str); 3] = [
    (1, 1, "e1, e2 as given (standard)"),
    (-1, -1, "e1 -> -e1, e2 -> -e2"),
    (1, -1, "e2 -> -e2 only"),
];

/// One row of the sign test.
#[derive(Debug, Clone, PartialEq)]
pub struct SignTestRow {
    /// What was done to the signs (from [`SIGN_CASES`]).
    pub label: String,
    /// Sign applied to e1.
    pub e1_sign: i64,
    /// Sign applied to e2.
    pub e2_sign: i64,
    /// Clusters inside the map with finite E and B S/N.
    pub clusters: usize,
    /// Mean E-mode S/N at those clusters (NaN if there is none).
    pub mean_snr_e: f64,
    /// Mean B-mode S/N at those clusters (NaN if there is none).
    pub mean_snr_b: f64,
}

/// Mean E and B S/N of `maps` at the sky positions `positions` (RA, Dec in degrees), read at
/// the pixel holding each position (nearest pixel, [`wlmap_io::map_value_at`]); positions
/// outside the map or at pixels of undefined S/N (NaN) are skipped. Returns
/// (mean E, mean B, number of positions used); the means are NaN when none is used.
///
/// Errors: the maps have no B mode ([`SurveyError::Core`]).
pub fn mean_snr_at(
    maps: &SignificanceMaps,
    wcs: &TanWcs,
    positions: &[(f64, f64)],
) -> Result<(f64, f64, usize)> {
    let b = maps.snr_b.as_ref().ok_or_else(|| {
        SurveyError::core("sign test")(wlmap_core::Error::InvalidData(
            "the method gives no B-mode map".into(),
        ))
    })?;
    let (mut se, mut sb, mut k) = (0.0, 0.0, 0usize);
    for &(ra, dec) in positions {
        if let (Some(e), Some(bb)) = (
            map_value_at(maps.snr_e.view(), wcs, ra, dec),
            map_value_at(b.view(), wcs, ra, dec),
        ) {
            if e.is_finite() && bb.is_finite() {
                se += e;
                sb += bb;
                k += 1;
            }
        }
    }
    Ok((se / k as f64, sb / k as f64, k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::significance_maps;
    use crate::synthetic::{bin_synthetic, ks_plan, SyntheticField};

    #[test]
    fn tangential_shear_gives_positive_e_and_the_sign_flips_behave() {
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let at = [f.centre_deg];
        let mut rows = Vec::new();
        for (s1, s2, _) in SIGN_CASES {
            let b = bin_synthetic(&f, s1, s2);
            let p = ks_plan(&b, 1.0);
            let m = significance_maps("ks", p.as_ref(), &b, 8, 5).unwrap();
            rows.push(mean_snr_at(&m, &b.wcs, &at).unwrap());
        }
        let (e, b, k) = rows[0];
        assert_eq!(k, 1);
        // The synthetic halo (θ_E = 1′, 20 galaxies/arcmin², σ_e = 0.25) gives κ ≈ 0.6 at its
        // centre under KS σ = 1′ against a noise σ_κ = σ_e/√(4πσ²n) ≈ 0.016 (reduced by the
        // 1′ pixels and the shear cap: S/N ≈ 26 measured); 5 is far outside unit-variance noise.
        assert!(e > 5.0, "E S/N {e}");
        // B of the same data is pure noise: |B| < 4 is a 4σ bound.
        assert!(b.abs() < 4.0, "B S/N {b}");
        // Both flipped: exactly negated (linear method, same rotation angles).
        assert_eq!(rows[1].0, -e);
        assert_eq!(rows[1].1, -b);
        // e2 flipped: γ → γ*, whose tangential component about the centre is γ_t cos 4φ; it
        // averages to zero around the centre (up to the 4-fold symmetry of the pixel lattice),
        // so the E signal at the centre is destroyed: far below the standard value.
        assert!(
            rows[2].0.abs() < 0.5 * e,
            "e2-flipped E S/N {} vs {e}",
            rows[2].0
        );
    }

    #[test]
    fn positions_outside_the_map_are_skipped_and_no_position_gives_nan() {
        let dir = tempfile::tempdir().unwrap();
        let f = SyntheticField::small(dir.path());
        let b = bin_synthetic(&f, 1, 1);
        let p = ks_plan(&b, 1.0);
        let m = significance_maps("ks", p.as_ref(), &b, 2, 5).unwrap();
        let (e, bb, k) = mean_snr_at(&m, &b.wcs, &[(f.centre_deg.0 + 10.0, 2.2)]).unwrap();
        assert_eq!(k, 0);
        assert!(e.is_nan() && bb.is_nan());
    }
}
