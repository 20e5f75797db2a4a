//! The paper's GLIMPSE detector (`docs/methods/study.md` §1.1, 3D): CLFIND directly on the map
//! above a fixed minimum level.

use crate::detector::{
    check_planes, clumpfind_parameters, clumpfind_planes, default_min_pix, detections_from_clumps,
};
use crate::{ClumpFindParams, Detection, Detector, Levels, Variant};
use serde::{Deserialize, Serialize};
use wlmap_core::{Documented, Error, ParamDoc, Reconstruction, Result};

/// Parameters of [`Clumps`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClumpsParams {
    /// Lowest level T_low in map units; default 1.0, the paper's δ_min (> 0: centroids are
    /// value-weighted).
    pub min_level: f64,
    /// Level spacing ΔT in map units; default 1.0, the starting point of
    /// `docs/methods/clumpfind.md` §11 (calibrate on noise-only and cluster fields).
    pub delta: f64,
    /// Minimum clump size; `None` (default) = 6 voxels in 3D (Williams' 3D IDL code rejects
    /// pop ≤ 5), 20 pixels in 2D (`docs/methods/clumpfind.md` §11).
    pub min_pix: Option<usize>,
    /// Split rule; default [`Variant::Idl`].
    pub variant: Variant,
    /// Connectivity; `None` = 8 in 2D, 26 in 3D.
    pub connectivity: Option<u32>,
}

impl Default for ClumpsParams {
    fn default() -> Self {
        ClumpsParams {
            min_level: 1.0,
            delta: 1.0,
            min_pix: None,
            variant: Variant::Idl,
            connectivity: None,
        }
    }
}

impl ClumpsParams {
    /// Checks the ranges: `min_level` finite > 0, `delta` finite > 0, `min_pix ≥ 1` when set,
    /// `connectivity ∈ {4, 8, 6, 18, 26}`.
    pub fn validate(&self) -> Result<()> {
        if !(self.min_level.is_finite() && self.min_level > 0.0) {
            return Err(Error::param(
                "min_level",
                self.min_level,
                "must be finite and > 0 (map units; centroids are value-weighted)",
            ));
        }
        if !(self.delta.is_finite() && self.delta > 0.0) {
            return Err(Error::param(
                "delta",
                self.delta,
                "must be finite and > 0 (map units)",
            ));
        }
        check_common(self.min_pix, self.connectivity)
    }
}

/// Shared checks of the optional `min_pix` and `connectivity` of the detectors.
pub(crate) fn check_common(min_pix: Option<usize>, connectivity: Option<u32>) -> Result<()> {
    if min_pix == Some(0) {
        return Err(Error::param("min_pix", 0, "must be at least 1"));
    }
    if let Some(c) = connectivity {
        if ![4, 8, 6, 18, 26].contains(&c) {
            return Err(Error::param(
                "connectivity",
                c,
                "must be 4 or 8 (2D maps) or 6, 18 or 26 (3D cubes)",
            ));
        }
    }
    Ok(())
}

impl Documented for ClumpsParams {
    fn parameter_docs() -> Vec<ParamDoc> {
        let d = ClumpsParams::default();
        vec![
            ParamDoc {
                name: "min_level",
                default: d.min_level.to_string(),
                unit: "",
                help: "lowest CLFIND level in map units, the paper's δ_min (> 0)",
            },
            ParamDoc {
                name: "delta",
                default: d.delta.to_string(),
                unit: "",
                help: "CLFIND level spacing in map units (> 0)",
            },
            ParamDoc {
                name: "min_pix",
                default: "auto".into(),
                unit: "pixels",
                help: "minimum clump size (≥ 1); auto = 20 in 2D, 6 in 3D",
            },
            ParamDoc {
                name: "variant",
                default: "idl".into(),
                unit: "",
                help: "CLFIND split rule: idl (nearest peak) or apj (friends of friends)",
            },
            ParamDoc {
                name: "connectivity",
                default: "auto".into(),
                unit: "",
                help: "4 or 8 (2D), 6, 18 or 26 (3D); auto = 8 / 26",
            },
        ]
    }
}

/// CLFIND on the reconstructed map with levels `min_level, min_level + delta, …`, registry name
/// `"clumps"` (GLIMPSE: δ_min = 1, `docs/methods/study.md` §1.1). Peak position = value-weighted
/// centroid; for cubes the plane coordinate gives the redshift.
#[derive(Debug, Clone, PartialEq)]
pub struct Clumps {
    params: ClumpsParams,
}

impl Clumps {
    /// A detector with validated parameters.
    pub fn new(params: ClumpsParams) -> Result<Self> {
        params.validate()?;
        Ok(Clumps { params })
    }

    /// The parameters in force.
    pub fn params(&self) -> &ClumpsParams {
        &self.params
    }
}

impl Documented for Clumps {
    fn parameter_docs() -> Vec<ParamDoc> {
        ClumpsParams::parameter_docs()
    }
}

impl Detector for Clumps {
    fn name(&self) -> &str {
        "clumps"
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let p = &self.params;
        [
            ("min_level".into(), p.min_level.to_string()),
            ("delta".into(), p.delta.to_string()),
        ]
        .into_iter()
        .chain(clumpfind_parameters(p.min_pix, p.variant, p.connectivity))
        .collect()
    }

    fn detect(&self, rec: &Reconstruction) -> Result<Vec<Detection>> {
        check_planes(rec)?;
        let p = &self.params;
        let mut params = ClumpFindParams::new(
            Levels::Linear {
                tlow: p.min_level,
                delta: p.delta,
            },
            p.min_pix.unwrap_or(default_min_pix(rec.n_planes())),
        );
        params.variant = p.variant;
        params.connectivity = p.connectivity;
        let result = clumpfind_planes(&rec.map, None, &params)?;
        Ok(detections_from_clumps(&result, rec))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array3;
    use wlmap_core::{Plane, Quantity};

    /// A δ cube of 20 planes of width 0.1 from z = 0 with one blob at (x, y, p) = (12, 20, 7).
    fn delta_cube() -> Reconstruction {
        let map = Array3::from_shape_fn((20, 32, 32), |(p, y, x)| {
            let r2 =
                (x as f64 - 12.0).powi(2) + (y as f64 - 20.0).powi(2) + (p as f64 - 7.0).powi(2);
            5.0 * (-r2 / (2.0 * 1.5 * 1.5)).exp()
        });
        let planes = (0..20)
            .map(|i| Plane {
                z_lo: 0.1 * i as f64,
                z_hi: 0.1 * (i + 1) as f64,
            })
            .collect();
        Reconstruction::new(Quantity::DensityContrast, planes, map)
    }

    #[test]
    fn a_delta_blob_is_found_at_its_position_and_redshift() {
        let d = Clumps::new(ClumpsParams::default()).unwrap();
        let found = d.detect(&delta_cube()).unwrap();
        assert_eq!(found.len(), 1);
        let f = &found[0];
        // Symmetric blob on integer coordinates: centroid exact to rounding.
        assert!((f.x - 12.0).abs() < 1e-12 && (f.y - 20.0).abs() < 1e-12);
        assert!((f.plane.unwrap() - 7.0).abs() < 1e-12);
        // z = z_lo(0) + (p + ½)Δz = 0.75.
        assert!((f.z.unwrap() - 0.75).abs() < 1e-12);
        assert_eq!(f.peak, 5.0);
        assert!(f.npix >= 6 && f.sum > 5.0);
    }

    #[test]
    fn a_cube_below_the_minimum_level_gives_nothing() {
        let mut rec = delta_cube();
        rec.map.mapv_inplace(|v| 0.1 * v);
        let d = Clumps::new(ClumpsParams::default()).unwrap();
        assert!(d.detect(&rec).unwrap().is_empty());
    }

    #[test]
    fn inconsistent_planes_are_a_shape_error() {
        let mut rec = delta_cube();
        rec.planes.pop();
        let d = Clumps::new(ClumpsParams::default()).unwrap();
        assert!(matches!(d.detect(&rec), Err(Error::Shape(_))));
    }

    #[test]
    fn invalid_parameters_are_rejected_by_name() {
        for (p, name) in [
            (
                ClumpsParams {
                    min_level: 0.0,
                    ..Default::default()
                },
                "min_level",
            ),
            (
                ClumpsParams {
                    delta: 0.0,
                    ..Default::default()
                },
                "delta",
            ),
            (
                ClumpsParams {
                    min_pix: Some(0),
                    ..Default::default()
                },
                "min_pix",
            ),
        ] {
            assert!(matches!(
                Clumps::new(p),
                Err(Error::InvalidParameter { name: n, .. }) if n == name
            ));
        }
    }
}
