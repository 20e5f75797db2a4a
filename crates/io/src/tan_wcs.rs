//! The gnomonic (TAN) projection and the `RA---TAN`/`DEC--TAN` WCS of maps made from real
//! catalogues.
//!
//! **Projection** (Calabretta & Greisen 2002, A&A 395, 1077, sect. 5.1.3; the "standard
//! coordinates" of astrometry): about the tangent point (α₀, δ₀),
//!
//! ```text
//! cos c = sin δ₀ sin δ + cos δ₀ cos δ cos(α − α₀)
//! ξ = cos δ sin(α − α₀) / cos c                       (towards east, increasing RA)
//! η = [cos δ₀ sin δ − sin δ₀ cos δ cos(α − α₀)] / cos c   (towards north)
//! ```
//!
//! in radians; points with cos c ≤ 0 (90° or more from the tangent point) have no projection.
//! The inverse is α = α₀ + atan2(ξ, cos δ₀ − η sin δ₀), δ = atan2(sin δ₀ + η cos δ₀,
//! sqrt(ξ² + (cos δ₀ − η sin δ₀)²)).
//!
//! **WCS** (FITS standard 4.0, sect. 8; Calabretta & Greisen 2002): the intermediate world
//! coordinates of FITS pixel (p₁, p₂) are x = CDELT1 (p₁ − CRPIX1), y = CDELT2 (p₂ − CRPIX2)
//! degrees, and for `TAN` with the native pole at the reference point they *are* (ξ, η) in
//! degrees. wlmap pixel (i, j) is FITS pixel (i + 1, j + 1). The default orientation
//! ([`Orientation::RaDecreasing`]) has CDELT1 = −θ_pix/60 < 0: +x points towards decreasing
//! RA (west), +y towards north (CDELT2 = +θ_pix/60), so the map looks like the sky (north up,
//! east left) and a catalogue's e1, e2 defined in that standard frame enter unchanged
//! (`docs/conventions.md`, "Shear sign convention"). [`Orientation::RaIncreasing`] (CDELT1 > 0) is
//! the plain (RA, Dec) histogram; with it, standard-frame catalogues need e2 → −e2.
//!
//! The grid frame equals the local (west, north) frame of the sky to within the meridian
//! convergence of the projection, ξ tan δ radians (5 × 10⁻⁴ rad at 1° from the tangent point
//! at δ = 2°): negligible against shape-measurement errors for fields of a few degrees.

use crate::header::{HeaderCard, HeaderValue};
use crate::IoError;
use serde::{Deserialize, Serialize};
use wlmap_core::Grid;

/// Direction of the grid's +x axis on the sky.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// +x towards decreasing RA (CDELT1 < 0), the sky as seen (north up, east left): e1, e2
    /// of standard-frame catalogues enter unchanged. `"ra_decreasing"` (default).
    #[default]
    RaDecreasing,
    /// +x towards increasing RA (CDELT1 > 0), a plain (RA, Dec) histogram: standard-frame
    /// catalogues need `e2_sign = -1`. `"ra_increasing"`.
    RaIncreasing,
}

impl Orientation {
    /// The keyword value recorded in headers (`ORIENT`).
    pub fn keyword(&self) -> &'static str {
        match self {
            Orientation::RaDecreasing => "RA_DECREASING",
            Orientation::RaIncreasing => "RA_INCREASING",
        }
    }

    /// Sign of CDELT1: −1 for `RaDecreasing`, +1 for `RaIncreasing`.
    pub fn x_sign(&self) -> f64 {
        match self {
            Orientation::RaDecreasing => -1.0,
            Orientation::RaIncreasing => 1.0,
        }
    }
}

/// The gnomonic projection about a tangent point (module documentation for the equations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TanProjection {
    ra0_deg: f64,
    dec0_deg: f64,
    sin_dec0: f64,
    cos_dec0: f64,
}

impl TanProjection {
    /// The projection about (α₀, δ₀) in degrees; errors unless both are finite and
    /// |δ₀| < 90°.
    pub fn new(ra0_deg: f64, dec0_deg: f64) -> Result<Self, wlmap_core::Error> {
        if !ra0_deg.is_finite() {
            return Err(wlmap_core::Error::param(
                "centre_ra_deg",
                ra0_deg,
                "must be finite (degrees)",
            ));
        }
        if !(dec0_deg.is_finite() && dec0_deg.abs() < 90.0) {
            return Err(wlmap_core::Error::param(
                "centre_dec_deg",
                dec0_deg,
                "must be finite and in (-90, 90) degrees",
            ));
        }
        let (s, c) = dec0_deg.to_radians().sin_cos();
        Ok(TanProjection {
            ra0_deg: ra0_deg.rem_euclid(360.0),
            dec0_deg,
            sin_dec0: s,
            cos_dec0: c,
        })
    }

    /// Tangent point (α₀ in [0, 360), δ₀), degrees.
    pub fn centre_deg(&self) -> (f64, f64) {
        (self.ra0_deg, self.dec0_deg)
    }

    /// Standard coordinates (ξ, η) in radians of (α, δ) in degrees; `None` when the point is
    /// 90° or more from the tangent point (cos c ≤ 0) or not finite.
    pub fn project(&self, ra_deg: f64, dec_deg: f64) -> Option<(f64, f64)> {
        let (sd, cd) = dec_deg.to_radians().sin_cos();
        let (sa, ca) = (ra_deg - self.ra0_deg).to_radians().sin_cos();
        let cos_c = self.sin_dec0 * sd + self.cos_dec0 * cd * ca;
        if cos_c.is_nan() || cos_c <= 0.0 {
            return None;
        }
        let xi = cd * sa / cos_c;
        let eta = (self.cos_dec0 * sd - self.sin_dec0 * cd * ca) / cos_c;
        Some((xi, eta))
    }

    /// (α in [0, 360), δ) in degrees of the standard coordinates (ξ, η) in radians.
    pub fn deproject(&self, xi: f64, eta: f64) -> (f64, f64) {
        let den = self.cos_dec0 - eta * self.sin_dec0;
        let ra = self.ra0_deg + xi.atan2(den).to_degrees();
        let dec = (self.sin_dec0 + eta * self.cos_dec0)
            .atan2(xi.hypot(den))
            .to_degrees();
        (ra.rem_euclid(360.0), dec)
    }
}

/// Angular separation of two points (degrees in, arcmin out), by the haversine formula
/// (accurate at small separations): hav θ = hav(δ₂ − δ₁) + cos δ₁ cos δ₂ hav(α₂ − α₁).
pub fn angular_separation_arcmin(ra1_deg: f64, dec1_deg: f64, ra2_deg: f64, dec2_deg: f64) -> f64 {
    let (d1, d2) = (dec1_deg.to_radians(), dec2_deg.to_radians());
    let hd = ((d2 - d1) * 0.5).sin();
    let ha = ((ra2_deg - ra1_deg).to_radians() * 0.5).sin();
    let h = hd * hd + d1.cos() * d2.cos() * ha * ha;
    (2.0 * h.sqrt().min(1.0).asin()).to_degrees() * 60.0
}

/// The world-coordinate cards of a header (`CTYPEi`, `CRPIXi`, `CRVALi`, `CDELTi`, `CUNITi`,
/// `CDi_j`, `PCi_j`, `RADESYS`, `EQUINOX`, `LONPOLE`, `LATPOLE`, `WCSAXES` of axes 1–2), in
/// header order: what a writer copies from a shear file into a map made from it, so that the
/// map carries the TAN WCS of its grid. Passing them in the header of
/// [`crate::write_reconstruction_fits`] puts them on every image HDU.
pub fn wcs_cards(header: &[HeaderCard]) -> Vec<HeaderCard> {
    header
        .iter()
        .filter(|c| crate::wcs::is_wcs_key(&c.key))
        .cloned()
        .collect()
}

/// A celestial TAN WCS of a grid: tangent point, its 1-based FITS pixel position and the pixel
/// increments in degrees (no rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TanWcs {
    /// The projection (tangent point = CRVAL1, CRVAL2).
    pub projection: TanProjection,
    /// CRPIX1, CRPIX2: 1-based FITS pixel of the tangent point.
    pub crpix: [f64; 2],
    /// CDELT1, CDELT2 in degrees (CDELT1 < 0 for [`Orientation::RaDecreasing`]).
    pub cdelt_deg: [f64; 2],
}

impl TanWcs {
    /// The WCS of `grid` with the tangent point at the grid centre, 0-based pixel
    /// ((nx − 1)/2, (ny − 1)/2) (CRPIX = ((nx + 1)/2, (ny + 1)/2)), CDELT1 = ∓θ_pix/60 by
    /// `orientation`, CDELT2 = +θ_pix/60.
    pub fn for_grid(projection: TanProjection, grid: &Grid, orientation: Orientation) -> Self {
        let d = grid.pixel_arcmin / 60.0;
        TanWcs {
            projection,
            crpix: [(grid.nx as f64 + 1.0) / 2.0, (grid.ny as f64 + 1.0) / 2.0],
            cdelt_deg: [orientation.x_sign() * d, d],
        }
    }

    /// The orientation given by the sign of CDELT1.
    pub fn orientation(&self) -> Orientation {
        if self.cdelt_deg[0] < 0.0 {
            Orientation::RaDecreasing
        } else {
            Orientation::RaIncreasing
        }
    }

    /// Continuous 0-based pixel coordinates (x, y) of standard coordinates (ξ, η) in radians:
    /// x = CRPIX1 − 1 + ξ°/CDELT1, y = CRPIX2 − 1 + η°/CDELT2.
    pub fn standard_to_pixel(&self, xi: f64, eta: f64) -> (f64, f64) {
        (
            self.crpix[0] - 1.0 + xi.to_degrees() / self.cdelt_deg[0],
            self.crpix[1] - 1.0 + eta.to_degrees() / self.cdelt_deg[1],
        )
    }

    /// Continuous 0-based pixel coordinates of (α, δ) in degrees; `None` where the projection
    /// is undefined.
    pub fn world_to_pixel(&self, ra_deg: f64, dec_deg: f64) -> Option<(f64, f64)> {
        let (xi, eta) = self.projection.project(ra_deg, dec_deg)?;
        Some(self.standard_to_pixel(xi, eta))
    }

    /// (α, δ) in degrees of the 0-based pixel coordinates (x, y) (pixel centres at integers).
    pub fn pixel_to_world(&self, x: f64, y: f64) -> (f64, f64) {
        let xi = (self.cdelt_deg[0] * (x + 1.0 - self.crpix[0])).to_radians();
        let eta = (self.cdelt_deg[1] * (y + 1.0 - self.crpix[1])).to_radians();
        self.projection.deproject(xi, eta)
    }

    /// The header cards: `WCSAXES = 2`, `CTYPE1 = 'RA---TAN'`, `CTYPE2 = 'DEC--TAN'`,
    /// `CUNITi = 'deg'`, `CRPIXi`, `CRVALi`, `CDELTi`, `RADESYS = 'ICRS'`, `LONPOLE = 180`
    /// (the default for a zenithal projection, written for readers that want it).
    pub fn cards(&self) -> Result<Vec<HeaderCard>, IoError> {
        let (ra0, dec0) = self.projection.centre_deg();
        Ok(vec![
            HeaderCard::new("WCSAXES", 2i64, "celestial axes")?,
            HeaderCard::new("CTYPE1", "RA---TAN", "gnomonic projection, RA")?,
            HeaderCard::new("CTYPE2", "DEC--TAN", "gnomonic projection, Dec")?,
            HeaderCard::new("CUNIT1", "deg", "")?,
            HeaderCard::new("CUNIT2", "deg", "")?,
            HeaderCard::new("CRPIX1", self.crpix[0], "tangent point, FITS pixel")?,
            HeaderCard::new("CRPIX2", self.crpix[1], "tangent point, FITS pixel")?,
            HeaderCard::new("CRVAL1", ra0, "tangent point RA (deg)")?,
            HeaderCard::new("CRVAL2", dec0, "tangent point Dec (deg)")?,
            HeaderCard::new("CDELT1", self.cdelt_deg[0], "deg per pixel along x")?,
            HeaderCard::new("CDELT2", self.cdelt_deg[1], "deg per pixel along y")?,
            HeaderCard::new("RADESYS", "ICRS", "")?,
            HeaderCard::new("LONPOLE", 180.0, "native longitude of the pole")?,
        ])
    }

    /// Reads a TAN WCS back from header cards, checking the standard keywords: `CTYPE1` =
    /// `'RA---TAN'`, `CTYPE2` = `'DEC--TAN'`, `CUNITi` absent or `'deg'`, numeric `CRPIXi`,
    /// `CRVALi`, `CDELTi` (or a diagonal `CDi_j` matrix), no rotation (`CROTA2`, `PCi_j`
    /// off-diagonal, `CD1_2`, `CD2_1` zero if present). Errors name the keyword.
    pub fn from_cards(cards: &[HeaderCard]) -> Result<Self, IoError> {
        let bad = |key: &str, reason: String| IoError::InvalidCard {
            key: key.to_string(),
            reason,
        };
        let get = |key: &str| cards.iter().find(|c| c.key == key).map(|c| &c.value);
        let num = |key: &str| -> Result<Option<f64>, IoError> {
            match get(key) {
                None => Ok(None),
                Some(v) => v
                    .as_f64()
                    .map(Some)
                    .ok_or_else(|| bad(key, format!("is {v:?}; expected a number"))),
            }
        };
        for (key, want) in [("CTYPE1", "RA---TAN"), ("CTYPE2", "DEC--TAN")] {
            match get(key) {
                Some(HeaderValue::Str(s)) if s.trim() == want => {}
                Some(v) => return Err(bad(key, format!("is {v:?}; expected '{want}'"))),
                None => return Err(bad(key, "missing: no celestial TAN WCS".into())),
            }
        }
        for key in ["CUNIT1", "CUNIT2"] {
            if let Some(v) = get(key) {
                if v.as_str().map(str::trim) != Some("deg") {
                    return Err(bad(key, format!("is {v:?}; expected 'deg'")));
                }
            }
        }
        for key in ["CROTA2", "PC1_2", "PC2_1", "CD1_2", "CD2_1"] {
            if let Some(v) = num(key)? {
                if v != 0.0 {
                    return Err(bad(key, format!("is {v}; rotated WCS are not supported")));
                }
            }
        }
        let require = |key: &str| -> Result<f64, IoError> {
            num(key)?.ok_or_else(|| bad(key, "missing".into()))
        };
        let cdelt = |i: usize| -> Result<f64, IoError> {
            let pc = num(&format!("PC{i}_{i}"))?.unwrap_or(1.0);
            match num(&format!("CDELT{i}"))? {
                Some(d) => Ok(d * pc),
                None => require(&format!("CD{i}_{i}")),
            }
        };
        let projection = TanProjection::new(require("CRVAL1")?, require("CRVAL2")?)
            .map_err(|e| bad("CRVAL2", e.to_string()))?;
        let wcs = TanWcs {
            projection,
            crpix: [require("CRPIX1")?, require("CRPIX2")?],
            cdelt_deg: [cdelt(1)?, cdelt(2)?],
        };
        for (i, d) in wcs.cdelt_deg.iter().enumerate() {
            if !(d.is_finite() && *d != 0.0) {
                return Err(bad(
                    &format!("CDELT{}", i + 1),
                    format!("is {d}; must be finite and non-zero"),
                ));
            }
        }
        Ok(wcs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_round_trips_and_is_identity_at_the_tangent_point() {
        // Round trip through the exact inverse: the error is rounding of a few trigonometric
        // evaluations (≲ 1e-15 rad ≈ 6e-14 deg); 1e-11 deg leaves a wide margin.
        for &(ra0, dec0) in &[(150.1, 2.2), (0.5, -30.0), (359.9, 75.0), (10.0, 0.0)] {
            let p = TanProjection::new(ra0, dec0).unwrap();
            let (xi, eta) = p.project(ra0, dec0).unwrap();
            assert!(xi.abs() < 1e-15 && eta.abs() < 1e-15);
            for &(dra, ddec) in &[(0.3, 0.2), (-1.0, 0.7), (2.0, -1.5), (-0.01, -0.02)] {
                let (ra, dec) = ((ra0 + dra) % 360.0, dec0 + ddec);
                let (xi, eta) = p.project(ra, dec).unwrap();
                let (r2, d2) = p.deproject(xi, eta);
                let dra = ((r2 - ra + 540.0).rem_euclid(360.0) - 180.0).abs();
                assert!(dra < 1e-11 && (d2 - dec).abs() < 1e-11, "{ra} {dec}");
            }
        }
        // The far hemisphere has no gnomonic image.
        let p = TanProjection::new(0.0, 0.0).unwrap();
        assert!(p.project(180.0, 0.0).is_none());
        assert!(TanProjection::new(0.0, 90.0).is_err());
    }

    #[test]
    fn xi_points_east_and_eta_north() {
        // Small offsets: ξ ≈ Δα cos δ₀, η ≈ Δδ to first order; 1e-9 relative covers the
        // second-order terms (Δ ~ 1e-4 rad).
        let p = TanProjection::new(150.0, 2.0).unwrap();
        let (xi, eta) = p.project(150.0 + 0.005, 2.0).unwrap();
        let want = 0.005f64.to_radians() * 2f64.to_radians().cos();
        assert!(xi > 0.0 && ((xi - want) / want).abs() < 1e-6 && eta.abs() < 1e-8);
        let (xi, eta) = p.project(150.0, 2.005).unwrap();
        assert!(eta > 0.0 && ((eta - 0.005f64.to_radians()) / eta).abs() < 1e-6 && xi == 0.0);
    }

    #[test]
    fn default_orientation_puts_decreasing_ra_along_x() {
        let grid = Grid::new(10, 8, 0.5).unwrap();
        let w = TanWcs::for_grid(
            TanProjection::new(150.0, 2.0).unwrap(),
            &grid,
            Orientation::default(),
        );
        assert!(w.cdelt_deg[0] < 0.0 && w.cdelt_deg[1] > 0.0);
        let (ra_a, dec_a) = w.pixel_to_world(0.0, 0.0);
        let (ra_b, dec_b) = w.pixel_to_world(9.0, 7.0);
        assert!(ra_a > ra_b && dec_b > dec_a);
        // The grid centre is the tangent point.
        let (ra_c, dec_c) = w.pixel_to_world(4.5, 3.5);
        assert!((ra_c - 150.0).abs() < 1e-12 && (dec_c - 2.0).abs() < 1e-12);
        // world → pixel inverts pixel → world (rounding only).
        let (x, y) = w.world_to_pixel(ra_a, dec_a).unwrap();
        assert!(x.abs() < 1e-9 && y.abs() < 1e-9);
    }

    #[test]
    fn cards_read_back_to_the_same_wcs() {
        let grid = Grid::new(33, 20, 0.75).unwrap();
        let w = TanWcs::for_grid(
            TanProjection::new(150.1, 2.2).unwrap(),
            &grid,
            Orientation::RaIncreasing,
        );
        let back = TanWcs::from_cards(&w.cards().unwrap()).unwrap();
        assert_eq!(back, w);
        let mut cards = w.cards().unwrap();
        cards.retain(|c| c.key != "CTYPE2");
        let e = TanWcs::from_cards(&cards).unwrap_err();
        assert!(e.to_string().contains("CTYPE2"), "{e}");
    }

    #[test]
    fn separation_matches_small_angle_geometry() {
        // 1′ along Dec is 1′; along RA at δ it is cos δ arcmin (to 1e-9 relative at this size).
        assert!((angular_separation_arcmin(10.0, 1.0, 10.0, 1.0 + 1.0 / 60.0) - 1.0).abs() < 1e-9);
        let d = angular_separation_arcmin(10.0, 60.0, 10.0 + 1.0 / 60.0, 60.0);
        assert!((d - 0.5).abs() < 1e-6, "{d}");
        assert_eq!(angular_separation_arcmin(5.0, 5.0, 5.0, 5.0), 0.0);
    }
}
