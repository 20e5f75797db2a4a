//! The two ClumpFind modes offered to users (`wlmap clumpfind`, Python `wlmap.clumpfind`): the
//! project defaults or the CUPID-compatibility preset, each with overrides
//! (`docs/methods/clumpfind.md` §3, §9.1, §11).

use crate::{cupid_default_min_pix, ClumpFindParams, Levels, Variant};
use ndarray::ArrayView3;
use wlmap_core::{Error, Result};

/// What a user chooses; everything left `None` follows the mode.
///
/// - **project** (`cupid = false`): [`ClumpFindParams::new`] — nearest-peak (IDL) split, full
///   connectivity, edge clumps kept, no thin test, raw-value centroids (which need T_low > 0);
///   `min_pixels` defaults to Williams' IDL values, 20 in 2D and 6 in 3D.
/// - **cupid**: [`ClumpFindParams::cupid`] — friends-of-friends (ApJ) split, edge and thin clumps
///   rejected, MaxBad = 0.05, CUPID's checks and tie-breaks, background-subtracted centroids;
///   `min_pixels` defaults to CUPID's beam-based MinPix (FWHM 2 pixels on every axis).
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpFindOptions {
    /// Contour levels.
    pub levels: Levels,
    /// Minimum clump size in pixels.
    pub min_pixels: Option<usize>,
    /// Neighbour count (4 or 8 in 2D; 6, 18 or 26 in 3D); `None` = all.
    pub connectivity: Option<u32>,
    /// Split rule of groups touching several clumps.
    pub split: Option<Variant>,
    /// Keep clumps touching the array boundary.
    pub allow_edge: Option<bool>,
    /// Reject clumps one pixel thin on some axis.
    pub reject_thin: Option<bool>,
    /// The CUPID-compatibility preset instead of the project defaults.
    pub cupid: bool,
}

impl ClumpFindOptions {
    /// Options of the project mode with `levels` and nothing overridden.
    pub fn new(levels: Levels) -> Self {
        ClumpFindOptions {
            levels,
            min_pixels: None,
            connectivity: None,
            split: None,
            allow_edge: None,
            reject_thin: None,
            cupid: false,
        }
    }

    /// The validated parameters for `cube` (`[plane][y][x]`; one plane = a 2D map). Errors name
    /// the parameter (`levels.tlow`, `levels.delta`, `levels.explicit`, `min_pix`,
    /// `connectivity`) and its valid range.
    pub fn params(&self, cube: ArrayView3<f64>) -> Result<ClumpFindParams> {
        self.levels.validate()?;
        let ndim = if cube.dim().0 == 1 { 2 } else { 3 };
        crate::connectivity_axes(self.connectivity, ndim)?;
        let min_pix = match (self.min_pixels, self.cupid) {
            (Some(m), _) => m,
            // Williams' IDL defaults (docs/methods/clumpfind.md §11): 2D rejects pop < 20, 3D
            // pop ≤ 5.
            (None, false) => {
                if ndim == 2 {
                    20
                } else {
                    6
                }
            }
            (None, true) => cupid_min_pix(&self.levels, ndim, cube)?,
        };
        let mut p = if self.cupid {
            let mut p = ClumpFindParams::cupid(0.0, 1.0, min_pix, None);
            p.levels = self.levels.clone();
            p
        } else {
            let t_low = self.levels.lowest();
            if t_low <= 0.0 {
                return Err(Error::param(
                    "levels.tlow",
                    t_low,
                    "T_low must be > 0 (catalogue centroids are value-weighted); use the cupid \
                     mode for background-subtracted centroids",
                ));
            }
            ClumpFindParams::new(self.levels.clone(), min_pix)
        };
        if let Some(v) = self.split {
            p.variant = v;
        }
        p.connectivity = self.connectivity;
        if let Some(a) = self.allow_edge {
            p.allow_edge = a;
        }
        if let Some(r) = self.reject_thin {
            p.reject_thin = r;
        }
        p.validate()?;
        Ok(p)
    }
}

/// CUPID's beam-based MinPix for the levels this cube gets (`docs/methods/clumpfind.md` §9.1).
/// With fewer than 2 levels below the data maximum the formula does not apply, but CUPID's
/// configuration checks (part of the preset) reject such a run anyway, naming the level
/// parameter; 1 is returned as a placeholder so that those checks report it.
fn cupid_min_pix(levels: &Levels, ndim: usize, cube: ArrayView3<f64>) -> Result<usize> {
    let vmax = cube
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let descending = if vmax.is_finite() {
        levels.descending(vmax)?
    } else {
        Vec::new() // no finite value: ClumpFind itself reports it
    };
    if descending.len() < 2 {
        return Ok(1);
    }
    cupid_default_min_pix(&descending, ndim, [2.0; 3]).map_err(|e| match e {
        Error::InvalidParameter { value, .. } => Error::param(
            "levels.tlow",
            value,
            "the default min_pix of the cupid mode (CUPID's beam-based MinPix) needs T_low > 0; \
             give min_pix",
        ),
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array3;

    #[test]
    fn project_mode_defaults_follow_williams_idl_values() {
        let map = Array3::<f64>::zeros((1, 8, 8));
        let cube = Array3::<f64>::zeros((4, 8, 8));
        let o = ClumpFindOptions::new(Levels::Linear {
            tlow: 1.0,
            delta: 1.0,
        });
        assert_eq!(o.params(map.view()).unwrap().min_pix, 20);
        assert_eq!(o.params(cube.view()).unwrap().min_pix, 6);
        let p = o.params(map.view()).unwrap();
        assert_eq!(p, ClumpFindParams::new(o.levels.clone(), 20));
    }

    #[test]
    fn overrides_replace_the_mode_choices() {
        let cube = Array3::from_shape_fn((1, 8, 8), |(_, y, x)| (x + y) as f64);
        let o = ClumpFindOptions {
            min_pixels: Some(3),
            split: Some(Variant::Apj),
            connectivity: Some(4),
            allow_edge: Some(false),
            reject_thin: Some(true),
            ..ClumpFindOptions::new(Levels::Linear {
                tlow: 1.0,
                delta: 1.0,
            })
        };
        let p = o.params(cube.view()).unwrap();
        assert_eq!(
            (
                p.min_pix,
                p.variant,
                p.connectivity,
                p.allow_edge,
                p.reject_thin
            ),
            (3, Variant::Apj, Some(4), false, true)
        );
        let cupid = ClumpFindOptions {
            cupid: true,
            ..o.clone()
        };
        assert!(cupid.params(cube.view()).unwrap().cupid_checks.is_some());
    }

    #[test]
    fn bad_options_name_the_parameter() {
        let map = Array3::<f64>::zeros((1, 8, 8));
        let levels = |tlow| Levels::Linear { tlow, delta: 1.0 };
        let e = ClumpFindOptions::new(levels(-1.0))
            .params(map.view())
            .unwrap_err();
        assert!(e.to_string().contains("levels.tlow"), "{e}");
        let e = ClumpFindOptions {
            connectivity: Some(6),
            ..ClumpFindOptions::new(levels(1.0))
        }
        .params(map.view())
        .unwrap_err();
        assert!(e.to_string().contains("connectivity"), "{e}");
        let e = ClumpFindOptions {
            min_pixels: Some(0),
            ..ClumpFindOptions::new(levels(1.0))
        }
        .params(map.view())
        .unwrap_err();
        assert!(e.to_string().contains("min_pix"), "{e}");
    }
}
