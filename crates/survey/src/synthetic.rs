//! Test fixtures: a small synthetic shear catalogue with one halo, in the COSMOS layout
//! (columns `ra`, `dec`, `e1`, `e2`, `weight`; an X-ray table beside it).

use crate::{build_method, cosmos_catalog_config};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use wlmap_core::Plan;
use wlmap_io::{bin_catalog, read_catalog, BinnedCatalog};

/// A synthetic field: galaxies uniform in a 40′ × 40′ square about `centre_deg`, intrinsic
/// ellipticities N(0, 0.25²) per component, and the shear of a singular isothermal sphere of
/// Einstein radius 1′ at the centre, γ_t = θ_E / (2θ) (capped at 0.4 inside 1.25′).
pub struct SyntheticField {
    pub path: PathBuf,
    pub centre_deg: (f64, f64),
    ra: Vec<f64>,
    dec: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
    weight: Vec<f64>,
}

impl SyntheticField {
    /// 20 galaxies/arcmin² (32,000 galaxies; 40 × 40 pixels of 1′, enough for MRLens's 6 scales),
    /// written to `dir/synthetic.fits`.
    pub fn small(dir: &Path) -> SyntheticField {
        let (ra0, dec0) = (150.1_f64, 2.2_f64);
        let n = 32_000;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(20_240_101);
        let normal = |rng: &mut rand_pcg::Pcg64| {
            // Box–Muller: one standard normal from two uniforms.
            let u1: f64 = rng.random_range(f64::EPSILON..1.0);
            let u2: f64 = rng.random_range(0.0..1.0);
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let mut f = SyntheticField {
            path: dir.join("synthetic.fits"),
            centre_deg: (ra0, dec0),
            ra: Vec::with_capacity(n),
            dec: Vec::with_capacity(n),
            e1: Vec::with_capacity(n),
            e2: Vec::with_capacity(n),
            weight: Vec::with_capacity(n),
        };
        for _ in 0..n {
            // Offsets (arcmin) in the grid frame: x towards decreasing RA (west), y north.
            let x: f64 = rng.random_range(-20.0..20.0);
            let y: f64 = rng.random_range(-20.0..20.0);
            let theta = x.hypot(y).max(1e-3);
            let gt = (1.0 / (2.0 * theta)).min(0.4);
            let phi = y.atan2(x);
            // g1 = −γ_t cos 2φ, g2 = −γ_t sin 2φ (docs/conventions.md).
            f.e1.push(-gt * (2.0 * phi).cos() + 0.25 * normal(&mut rng));
            f.e2.push(-gt * (2.0 * phi).sin() + 0.25 * normal(&mut rng));
            f.ra.push(ra0 - x / (60.0 * dec0.to_radians().cos()));
            f.dec.push(dec0 + y / 60.0);
            f.weight.push(rng.random_range(0.5..1.5));
        }
        f.write();
        f
    }

    /// The same galaxies with every ellipticity multiplied by `k`, written to
    /// `dir/synthetic_scaled.fits`.
    pub fn scaled(&self, dir: &Path, k: f64) -> SyntheticField {
        let f = SyntheticField {
            path: dir.join("synthetic_scaled.fits"),
            centre_deg: self.centre_deg,
            ra: self.ra.clone(),
            dec: self.dec.clone(),
            e1: self.e1.iter().map(|e| k * e).collect(),
            e2: self.e2.iter().map(|e| k * e).collect(),
            weight: self.weight.clone(),
        };
        f.write();
        f
    }

    fn write(&self) {
        wlmap_io::write_catalog_fits(
            &self.path,
            &[
                ("ra", &self.ra),
                ("dec", &self.dec),
                ("e1", &self.e1),
                ("e2", &self.e2),
                ("weight", &self.weight),
            ],
        )
        .unwrap();
    }

    /// A COSMOS-like data directory: this catalogue as `cosmos_shapes.fits` (uncompressed) and an
    /// X-ray table with a massive group on the halo (ID 1), a low-mass one 8′ north (ID 2) and a
    /// massive one 1° away, outside the field (ID 3).
    pub fn write_cosmos_data_dir(&self, data: &Path) {
        std::fs::create_dir_all(data).unwrap();
        std::fs::copy(&self.path, data.join(crate::COSMOS_CATALOGUE_UNCOMPRESSED)).unwrap();
        let (ra, dec) = self.centre_deg;
        let table = format!(
            "# ID RA Dec r500 flux err z M500\n\
             1 {ra} {dec} 1.0 1e-14 1e-15 0.30 5.0\n\
             2 {ra} {} 0.8 1e-14 1e-15 0.50 1.0\n\
             3 {} {dec} 1.0 1e-14 1e-15 0.40 6.0\n",
            dec + 8.0 / 60.0,
            ra + 1.0
        );
        std::fs::write(data.join(crate::XRAY_TABLE), table).unwrap();
    }
}

/// The field binned on 1′ pixels with the COSMOS configuration and signs `s1`, `s2`.
pub fn bin_synthetic(f: &SyntheticField, s1: i64, s2: i64) -> BinnedCatalog {
    let c = cosmos_catalog_config(1.0, s1, s2);
    bin_catalog(&read_catalog(&f.path, &c).unwrap(), &c).unwrap()
}

/// A KS + Gaussian (σ in arcmin) plan for the survey of `b`.
pub fn ks_plan(b: &BinnedCatalog, sigma_arcmin: f64) -> Box<dyn Plan> {
    build_method(
        "ks",
        &[("smoothing_arcmin", toml::Value::Float(sigma_arcmin))],
    )
    .unwrap()
    .plan(&b.shear.survey)
    .unwrap()
}
