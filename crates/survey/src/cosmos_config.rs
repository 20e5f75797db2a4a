//! The configuration of the COSMOS analysis ([`crate::run_cosmos`]): where the data are,
//! where the outputs go, and the few analysis choices, with the defaults of
//! `docs/real-data.md` §2.

use crate::{Result, SurveyError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The shape catalogue inside [`CosmosConfig::data_dir`] (Schrabback et al. 2010, A&A 516, A63),
/// gzip-compressed as the repository ships it (`data/README.md`).
pub const COSMOS_CATALOGUE: &str = "cosmos_shapes.fits.gz";
/// The same catalogue uncompressed; used when [`COSMOS_CATALOGUE`] is not in the directory.
pub const COSMOS_CATALOGUE_UNCOMPRESSED: &str = "cosmos_shapes.fits";
/// The X-ray group table inside [`CosmosConfig::data_dir`] (Finoguenov et al. 2007).
pub const XRAY_TABLE: &str = "xray_clusters.txt";

/// What the COSMOS analysis reads, writes and chooses. Every field has a default
/// ([`CosmosConfig::default`]); [`CosmosConfig::validate`] checks the ranges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CosmosConfig {
    /// Directory holding `cosmos_shapes.fits.gz` (or `cosmos_shapes.fits`) and
    /// `xray_clusters.txt`. Default `data/cosmos` (relative to the current directory: the data
    /// folder of the repository, run from its root; `wlmap cosmos` also finds it from elsewhere,
    /// [`crate::find_example_data`]).
    pub data_dir: PathBuf,
    /// Output directory (created if missing). Default `results/cosmos`.
    pub out_dir: PathBuf,
    /// Rotated-noise realisations behind each S/N map (≥ 1). Default 100.
    pub realisations: u64,
    /// Master seed of the noise realisations (seed chain of `docs/conventions.md`, field 0,
    /// purpose 0). Default 2024.
    pub master_seed: u64,
    /// Pixel side (arcmin, > 0). Default 0.5: ~17 galaxies per pixel at COSMOS's ~70 arcmin⁻².
    pub pixel_arcmin: f64,
    /// KS Gaussian smoothing σ (arcmin, > 0). Default 1: about the r500 of the X-ray groups
    /// (0.6′–1.4′).
    pub ks_sigma_arcmin: f64,
    /// Wiener iterations (`mode = "iterative"`, linear-theory prior; ≥ 1). Default 50.
    pub wiener_iterations: u64,
    /// MRLens detection threshold k (in σ of each starlet band; > 0). Default 4.
    pub mrlens_k_sigma: f64,
    /// Peaks of the linear maps (KS, Wiener): clumps with S/N above this (> 0). Default 3.
    pub peak_snr: f64,
    /// Peaks of the linear maps: at least this many pixels (≥ 1). Default 4.
    pub peak_min_pixels: u64,
    /// Radius of the peak–X-ray-group cross-match (arcmin, > 0). Default 2.
    pub match_radius_arcmin: f64,
    /// "Massive" X-ray groups (the sign test): M500 above this (10¹³ M☉, finite). Default 2.
    pub massive_m500_1e13msun: f64,
    /// "Massive" X-ray groups: redshift below this (finite). Default 1.
    pub massive_z_max: f64,
}

impl Default for CosmosConfig {
    fn default() -> Self {
        CosmosConfig {
            data_dir: PathBuf::from(crate::COSMOS_DATA_DIR),
            out_dir: PathBuf::from("results/cosmos"),
            realisations: 100,
            master_seed: 2024,
            pixel_arcmin: 0.5,
            ks_sigma_arcmin: 1.0,
            wiener_iterations: 50,
            mrlens_k_sigma: 4.0,
            peak_snr: 3.0,
            peak_min_pixels: 4,
            match_radius_arcmin: 2.0,
            massive_m500_1e13msun: 2.0,
            massive_z_max: 1.0,
        }
    }
}

/// `value` must be finite and > 0.
fn positive(field: &'static str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SurveyError::config(
            field,
            value,
            &format!("must be a finite number > 0{unit}"),
        ))
    }
}

impl CosmosConfig {
    /// Checks every field's range (documented on the field); the error names the field and
    /// its value. Paths are checked when the analysis starts, not here.
    pub fn validate(&self) -> Result<()> {
        if self.realisations == 0 {
            return Err(SurveyError::config(
                "realisations",
                0,
                "must be >= 1 (the S/N is the map over the RMS of the noise maps)",
            ));
        }
        positive("pixel_arcmin", self.pixel_arcmin, " (arcmin)")?;
        positive("ks_sigma_arcmin", self.ks_sigma_arcmin, " (arcmin)")?;
        positive("mrlens_k_sigma", self.mrlens_k_sigma, "")?;
        positive("peak_snr", self.peak_snr, "")?;
        positive("match_radius_arcmin", self.match_radius_arcmin, " (arcmin)")?;
        if self.wiener_iterations == 0 {
            return Err(SurveyError::config("wiener_iterations", 0, "must be >= 1"));
        }
        if self.peak_min_pixels == 0 {
            return Err(SurveyError::config("peak_min_pixels", 0, "must be >= 1"));
        }
        for (field, v) in [
            ("massive_m500_1e13msun", self.massive_m500_1e13msun),
            ("massive_z_max", self.massive_z_max),
        ] {
            if !v.is_finite() {
                return Err(SurveyError::config(field, v, "must be finite"));
            }
        }
        Ok(())
    }

    /// The shape catalogue: `data_dir/cosmos_shapes.fits.gz`, or `data_dir/cosmos_shapes.fits`
    /// if only that exists.
    pub fn catalogue_path(&self) -> PathBuf {
        let compressed = self.data_dir.join(COSMOS_CATALOGUE);
        let plain = self.data_dir.join(COSMOS_CATALOGUE_UNCOMPRESSED);
        if !compressed.exists() && plain.exists() {
            plain
        } else {
            compressed
        }
    }

    /// The X-ray group table: `data_dir/xray_clusters.txt`.
    pub fn xray_path(&self) -> PathBuf {
        self.data_dir.join(XRAY_TABLE)
    }

    /// Checks that the data directory and both input files exist.
    ///
    /// Errors: [`SurveyError::MissingDataDir`] naming the directory and the files it must hold;
    /// [`SurveyError::MissingFile`] naming the missing file.
    pub fn check_inputs(&self) -> Result<()> {
        if !self.data_dir.is_dir() {
            return Err(SurveyError::MissingDataDir {
                path: self.data_dir.clone(),
                expected: format!(
                    "{COSMOS_CATALOGUE} (or {COSMOS_CATALOGUE_UNCOMPRESSED}) and {XRAY_TABLE}"
                ),
            });
        }
        for (p, what) in [
            (self.catalogue_path(), "COSMOS shape catalogue"),
            (self.xray_path(), "X-ray group table"),
        ] {
            if !Path::new(&p).is_file() {
                return Err(SurveyError::MissingFile { path: p, what });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_as_documented() {
        let c = CosmosConfig::default();
        c.validate().unwrap();
        assert_eq!(c.realisations, 100);
        assert_eq!(c.pixel_arcmin, 0.5);
        assert_eq!(c.ks_sigma_arcmin, 1.0);
        assert_eq!(c.match_radius_arcmin, 2.0);
        assert_eq!(c.master_seed, 2024);
    }

    /// A field name, how to set it out of range, and the value as the message writes it.
    type Case = (&'static str, Box<dyn Fn(&mut CosmosConfig)>, &'static str);

    #[test]
    fn each_out_of_range_field_is_named_with_its_value() {
        let cases: Vec<Case> = vec![
            ("realisations", Box::new(|c| c.realisations = 0), "= 0"),
            (
                "pixel_arcmin",
                Box::new(|c| c.pixel_arcmin = -0.5),
                "= -0.5",
            ),
            (
                "ks_sigma_arcmin",
                Box::new(|c| c.ks_sigma_arcmin = f64::NAN),
                "= NaN",
            ),
            (
                "mrlens_k_sigma",
                Box::new(|c| c.mrlens_k_sigma = 0.0),
                "= 0",
            ),
            (
                "peak_snr",
                Box::new(|c| c.peak_snr = f64::INFINITY),
                "= inf",
            ),
            (
                "match_radius_arcmin",
                Box::new(|c| c.match_radius_arcmin = 0.0),
                "= 0",
            ),
            (
                "wiener_iterations",
                Box::new(|c| c.wiener_iterations = 0),
                "= 0",
            ),
            (
                "peak_min_pixels",
                Box::new(|c| c.peak_min_pixels = 0),
                "= 0",
            ),
            (
                "massive_z_max",
                Box::new(|c| c.massive_z_max = f64::NAN),
                "= NaN",
            ),
        ];
        for (field, set, value) in cases {
            let mut c = CosmosConfig::default();
            set(&mut c);
            let e = c.validate().unwrap_err();
            assert!(
                matches!(&e, SurveyError::Config { field: f, .. } if *f == field),
                "{field}: {e}"
            );
            let msg = e.to_string();
            assert!(msg.contains(&format!("`{field}` {value}")), "{msg}");
        }
    }

    #[test]
    fn unknown_keys_are_rejected_and_missing_keys_take_defaults() {
        let c: CosmosConfig = toml::from_str("realisations = 7").unwrap();
        assert_eq!(c.realisations, 7);
        assert_eq!(c.pixel_arcmin, 0.5);
        let e = toml::from_str::<CosmosConfig>("realisation = 7").unwrap_err();
        assert!(e.to_string().contains("realisation"), "{e}");
    }

    #[test]
    fn missing_data_dir_error_names_the_directory_and_the_expected_files() {
        let c = CosmosConfig {
            data_dir: PathBuf::from("/no/such/cosmos"),
            ..CosmosConfig::default()
        };
        let e = c.check_inputs().unwrap_err().to_string();
        assert_eq!(
            e,
            "data directory /no/such/cosmos does not exist (it must hold cosmos_shapes.fits.gz (or cosmos_shapes.fits) and xray_clusters.txt)"
        );
    }

    #[test]
    fn missing_input_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(COSMOS_CATALOGUE), b"").unwrap();
        let c = CosmosConfig {
            data_dir: dir.path().to_path_buf(),
            ..CosmosConfig::default()
        };
        let e = c.check_inputs().unwrap_err();
        assert!(matches!(e, SurveyError::MissingFile { .. }), "{e}");
        assert!(e.to_string().contains(XRAY_TABLE), "{e}");
    }
}
