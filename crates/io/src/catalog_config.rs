//! The configuration of catalogue binning (`wlmap catalog bin --config FILE --set key=value`).
//!
//! Every key is flat (so that `--set key=value` reaches it), except `source_smail` and
//! `cosmology` (TOML tables). Signs are never implied: `e1_sign` and `e2_sign` must be given.

use crate::tan_wcs::Orientation;
use serde::{Deserialize, Serialize};
use wlmap_core::{Cosmology, Error, Result};

/// Unit of the catalogue positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    /// Degrees (`"deg"`, default).
    #[default]
    Deg,
    /// Arcminutes (`"arcmin"`).
    Arcmin,
    /// Arcseconds (`"arcsec"`).
    Arcsec,
    /// Radians (`"rad"`).
    Rad,
}

impl AngleUnit {
    /// Degrees per unit.
    pub fn to_deg(&self) -> f64 {
        match self {
            AngleUnit::Deg => 1.0,
            AngleUnit::Arcmin => 1.0 / 60.0,
            AngleUnit::Arcsec => 1.0 / 3600.0,
            AngleUnit::Rad => 180.0 / std::f64::consts::PI,
        }
    }
}

/// What to do with a row that has a non-finite value in a column that is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonFinitePolicy {
    /// Drop the row and report the count (`"drop"`, default).
    #[default]
    Drop,
    /// Fail, naming the first such row and column (`"reject"`).
    Reject,
}

/// What to do with a galaxy outside the field (only possible when `nx`/`ny` are given).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsidePolicy {
    /// Drop it and report the count (`"drop"`, default).
    #[default]
    Drop,
    /// Fail, naming the first such galaxy (`"reject"`).
    Reject,
}

/// Configuration of [`crate::bin_catalog`]. Defaults: columns `ra`, `dec`, `e1`, `e2`,
/// positions in degrees, [`Orientation::RaDecreasing`], centre computed, 1′ pixels, field size
/// computed, non-finite rows dropped, galaxies outside the field dropped, one bin, n(z) tables
/// with Δz = 0.01, the paper cosmology.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CatalogConfig {
    /// FITS extension (`EXTNAME`) of the table; default the first table.
    pub hdu: Option<String>,
    /// Right-ascension column (default `"ra"`; names are matched case-insensitively).
    pub ra_column: String,
    /// Declination column (default `"dec"`).
    pub dec_column: String,
    /// First ellipticity component (default `"e1"`).
    pub e1_column: String,
    /// Second ellipticity component (default `"e2"`).
    pub e2_column: String,
    /// Weight column (inverse-variance-like, ≥ 0); default none (all weights 1).
    pub weight_column: Option<String>,
    /// Photometric-redshift column (needed for tomography; used for n(z) if no `z_true_column`).
    pub z_phot_column: Option<String>,
    /// Photo-z error column: n(z) is then the sum of the galaxies' Gaussians N(z_phot, σ_z).
    pub z_err_column: Option<String>,
    /// True-redshift column (simulated catalogues): n(z) is then the histogram of true z.
    pub z_true_column: Option<String>,
    /// Multiplicative calibration m per galaxy (e_obs = (1 + m) g + c); default none (m = 0).
    pub m_column: Option<String>,
    /// Additive calibration c1 per galaxy; default none.
    pub c1_column: Option<String>,
    /// Additive calibration c2 per galaxy; default none.
    pub c2_column: Option<String>,
    /// Unit of the position columns: `"deg"` (default), `"arcmin"`, `"arcsec"`, `"rad"`.
    pub position_unit: AngleUnit,
    /// Sign applied to the catalogue's e1 (+1 or −1). Required: no sign is implied.
    pub e1_sign: Option<i64>,
    /// Sign applied to the catalogue's e2 (+1 or −1). Required: no sign is implied.
    pub e2_sign: Option<i64>,
    /// Grid orientation: `"ra_decreasing"` (default; CDELT1 < 0) or `"ra_increasing"`.
    pub orientation: Orientation,
    /// Tangent point RA (degrees); default: computed (centre of the projected extent).
    pub centre_ra_deg: Option<f64>,
    /// Tangent point Dec (degrees); given together with `centre_ra_deg`.
    pub centre_dec_deg: Option<f64>,
    /// Pixel side θ_pix in arcmin (> 0; default 1).
    pub pixel_arcmin: f64,
    /// Pixels along x; default: just enough to hold every galaxy.
    pub nx: Option<usize>,
    /// Pixels along y; default: just enough to hold every galaxy.
    pub ny: Option<usize>,
    /// Rows with a non-finite used value: `"drop"` (default, counted) or `"reject"`.
    pub non_finite: NonFinitePolicy,
    /// Galaxies outside the field: `"drop"` (default, counted) or `"reject"`.
    pub outside: OutsidePolicy,
    /// Equal-count tomographic bins in photo-z (≥ 1); exclusive with `z_edges`.
    pub n_z_bins: Option<usize>,
    /// Photo-z bin edges (strictly increasing, ≥ 2 values); bins are [e_i, e_{i+1}), the last
    /// one closed. Galaxies outside [e_0, e_n] are dropped (counted).
    pub z_edges: Option<Vec<f64>>,
    /// Node spacing of the estimated n(z) tables (> 0; default 0.01).
    pub nz_dz: f64,
    /// Fixed per-component σ_e,eff for the pixel noise (> 0) instead of the estimate from the
    /// ellipticities (e.g. to bin noiseless shear with the noise of the noisy catalogue).
    pub sigma_e: Option<f64>,
    /// Catalogues without redshifts: all sources at this redshift (single plane).
    pub source_z: Option<f64>,
    /// Catalogues without redshifts: a Smail n(z) (`{ z0, alpha, beta, z_max }`).
    pub source_smail: Option<wlmap_cosmo::SmailNz>,
    /// Cosmology recorded with the survey (default: the paper's).
    pub cosmology: Cosmology,
}

impl Default for CatalogConfig {
    fn default() -> Self {
        CatalogConfig {
            hdu: None,
            ra_column: "ra".into(),
            dec_column: "dec".into(),
            e1_column: "e1".into(),
            e2_column: "e2".into(),
            weight_column: None,
            z_phot_column: None,
            z_err_column: None,
            z_true_column: None,
            m_column: None,
            c1_column: None,
            c2_column: None,
            position_unit: AngleUnit::Deg,
            e1_sign: None,
            e2_sign: None,
            orientation: Orientation::RaDecreasing,
            centre_ra_deg: None,
            centre_dec_deg: None,
            pixel_arcmin: 1.0,
            nx: None,
            ny: None,
            non_finite: NonFinitePolicy::Drop,
            outside: OutsidePolicy::Drop,
            n_z_bins: None,
            z_edges: None,
            nz_dz: 0.01,
            sigma_e: None,
            source_z: None,
            source_smail: None,
            cosmology: Cosmology::paper(),
        }
    }
}

/// A validated ±1 sign.
fn sign(name: &str, v: Option<i64>) -> Result<f64> {
    match v {
        Some(1) => Ok(1.0),
        Some(-1) => Ok(-1.0),
        Some(other) => Err(Error::param(name, other, "must be +1 or -1")),
        None => Err(Error::param(
            name,
            "none",
            "must be given explicitly (+1 or -1): no shear sign is implied",
        )),
    }
}

impl CatalogConfig {
    /// `(e1_sign, e2_sign)` as ±1.0 (validated).
    pub fn signs(&self) -> Result<(f64, f64)> {
        Ok((
            sign("e1_sign", self.e1_sign)?,
            sign("e2_sign", self.e2_sign)?,
        ))
    }

    /// Whether tomographic binning is requested.
    pub fn is_tomographic(&self) -> bool {
        self.n_z_bins.is_some() || self.z_edges.is_some()
    }

    /// The used columns `(role, name)` in a fixed order: ra, dec, e1, e2, then the optional
    /// ones that are set.
    pub fn used_columns(&self) -> Vec<(&'static str, &str)> {
        let mut v = vec![
            ("ra", self.ra_column.as_str()),
            ("dec", self.dec_column.as_str()),
            ("e1", self.e1_column.as_str()),
            ("e2", self.e2_column.as_str()),
        ];
        for (role, c) in [
            ("weight", &self.weight_column),
            ("z_phot", &self.z_phot_column),
            ("z_err", &self.z_err_column),
            ("z_true", &self.z_true_column),
            ("m", &self.m_column),
            ("c1", &self.c1_column),
            ("c2", &self.c2_column),
        ] {
            if let Some(name) = c {
                v.push((role, name.as_str()));
            }
        }
        v
    }

    /// Checks every key: signs given and ±1, θ_pix > 0, both centre coordinates or none,
    /// nx, ny ≥ 2, tomography consistent (a z column, `n_z_bins` ≥ 1 or increasing finite
    /// edges, not both), Δz > 0, at most one of `source_z`/`source_smail`, cosmology valid,
    /// column names non-empty and distinct.
    pub fn validate(&self) -> Result<()> {
        self.signs()?;
        if !(self.pixel_arcmin.is_finite() && self.pixel_arcmin > 0.0) {
            return Err(Error::param(
                "pixel_arcmin",
                self.pixel_arcmin,
                "must be finite and > 0 (arcmin)",
            ));
        }
        if self.centre_ra_deg.is_some() != self.centre_dec_deg.is_some() {
            return Err(Error::param(
                "centre_dec_deg",
                format!("{:?}", self.centre_dec_deg),
                "give centre_ra_deg and centre_dec_deg together (or neither)",
            ));
        }
        if let (Some(ra), Some(dec)) = (self.centre_ra_deg, self.centre_dec_deg) {
            crate::tan_wcs::TanProjection::new(ra, dec)?;
        }
        for (name, n) in [("nx", self.nx), ("ny", self.ny)] {
            if let Some(n) = n {
                if n < 2 {
                    return Err(Error::param(name, n, "must be at least 2"));
                }
            }
        }
        if self.n_z_bins.is_some() && self.z_edges.is_some() {
            return Err(Error::param(
                "z_edges",
                "given",
                "give either n_z_bins (equal counts) or z_edges, not both",
            ));
        }
        if let Some(n) = self.n_z_bins {
            if n == 0 {
                return Err(Error::param("n_z_bins", n, "must be at least 1"));
            }
        }
        if let Some(e) = &self.z_edges {
            if e.len() < 2 || e.iter().any(|v| !v.is_finite()) || e.windows(2).any(|w| w[1] <= w[0])
            {
                return Err(Error::param(
                    "z_edges",
                    format!("{e:?}"),
                    "must be at least 2 finite, strictly increasing values",
                ));
            }
        }
        if self.is_tomographic() && self.z_phot_column.is_none() {
            return Err(Error::param(
                "z_phot_column",
                "none",
                "tomographic binning (n_z_bins or z_edges) needs a photo-z column",
            ));
        }
        if !(self.nz_dz.is_finite() && self.nz_dz > 0.0) {
            return Err(Error::param("nz_dz", self.nz_dz, "must be finite and > 0"));
        }
        if let Some(s) = self.sigma_e {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::param("sigma_e", s, "must be finite and > 0"));
            }
        }
        if self.source_z.is_some() && self.source_smail.is_some() {
            return Err(Error::param(
                "source_smail",
                "given",
                "give either source_z or source_smail, not both",
            ));
        }
        if let Some(z) = self.source_z {
            if !(z.is_finite() && z > 0.0) {
                return Err(Error::param("source_z", z, "must be finite and > 0"));
            }
        }
        if let Some(s) = &self.source_smail {
            s.validate()?;
        }
        self.cosmology.validate()?;
        let cols = self.used_columns();
        for (i, (role, name)) in cols.iter().enumerate() {
            if name.trim().is_empty() {
                return Err(Error::param(
                    &format!("{role}_column"),
                    "''",
                    "must not be empty",
                ));
            }
            if let Some((other, _)) = cols[..i].iter().find(|(_, n)| n.eq_ignore_ascii_case(name)) {
                return Err(Error::param(
                    &format!("{role}_column"),
                    name,
                    &format!("is also the {other} column"),
                ));
            }
        }
        Ok(())
    }

    /// The configuration as `(key, value)` text pairs, for the output header (`CATCFG` cards).
    pub fn to_pairs(&self) -> Vec<(String, String)> {
        let mut v: Vec<(String, String)> = Vec::new();
        let mut push = |k: &str, s: String| v.push((k.to_string(), s));
        for (role, name) in self.used_columns() {
            push(&format!("{role}_column"), name.to_string());
        }
        push(
            "position_unit",
            format!("{:?}", self.position_unit).to_ascii_lowercase(),
        );
        push("e1_sign", format!("{}", self.e1_sign.unwrap_or(0)));
        push("e2_sign", format!("{}", self.e2_sign.unwrap_or(0)));
        push(
            "orientation",
            self.orientation.keyword().to_ascii_lowercase(),
        );
        push("pixel_arcmin", format!("{}", self.pixel_arcmin));
        push(
            "non_finite",
            format!("{:?}", self.non_finite).to_ascii_lowercase(),
        );
        push(
            "outside",
            format!("{:?}", self.outside).to_ascii_lowercase(),
        );
        if let Some(n) = self.n_z_bins {
            push("n_z_bins", n.to_string());
        }
        if let Some(z) = self.source_z {
            push("source_z", format!("{z}"));
        }
        if let Some(s) = self.sigma_e {
            push("sigma_e", format!("{s}"));
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed() -> CatalogConfig {
        CatalogConfig {
            e1_sign: Some(1),
            e2_sign: Some(1),
            ..CatalogConfig::default()
        }
    }

    #[test]
    fn signs_must_be_explicit_and_unit() {
        let e = CatalogConfig::default().validate().unwrap_err();
        assert!(e.to_string().contains("e1_sign"), "{e}");
        let e = CatalogConfig {
            e2_sign: Some(2),
            ..signed()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("e2_sign"), "{e}");
        assert_eq!(
            CatalogConfig {
                e2_sign: Some(-1),
                ..signed()
            }
            .signs()
            .unwrap(),
            (1.0, -1.0)
        );
    }

    #[test]
    fn inconsistent_keys_are_named() {
        for (c, key) in [
            (
                CatalogConfig {
                    pixel_arcmin: 0.0,
                    ..signed()
                },
                "pixel_arcmin",
            ),
            (
                CatalogConfig {
                    centre_ra_deg: Some(1.0),
                    ..signed()
                },
                "centre_dec_deg",
            ),
            (
                CatalogConfig {
                    n_z_bins: Some(3),
                    ..signed()
                },
                "z_phot_column",
            ),
            (
                CatalogConfig {
                    z_phot_column: Some("zp".into()),
                    z_edges: Some(vec![0.5, 0.2]),
                    ..signed()
                },
                "z_edges",
            ),
            (
                CatalogConfig {
                    weight_column: Some("E1".into()),
                    ..signed()
                },
                "weight_column",
            ),
            (
                CatalogConfig {
                    nx: Some(1),
                    ..signed()
                },
                "nx",
            ),
        ] {
            let e = c.validate().unwrap_err();
            assert!(e.to_string().contains(key), "{key}: {e}");
        }
        assert!(signed().validate().is_ok());
    }

    #[test]
    fn toml_with_unknown_keys_is_rejected() {
        let ok: CatalogConfig =
            toml::from_str("e1_sign = 1\ne2_sign = -1\npixel_arcmin = 0.5\norientation = \"ra_increasing\"\nposition_unit = \"arcmin\"").unwrap();
        assert_eq!(ok.orientation, Orientation::RaIncreasing);
        assert_eq!(ok.position_unit, AngleUnit::Arcmin);
        assert!(toml::from_str::<CatalogConfig>("e1sign = 1").is_err());
    }
}
