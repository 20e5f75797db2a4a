//! The pixel grid.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// A regular flat-sky grid of `nx × ny` square pixels of side `pixel_arcmin` arcmin.
///
/// Pixel `(i, j)` has its centre at `(x, y) = (i, j)` (0-based) and covers
/// `[i − ½, i + ½) × [j − ½, j + ½)`; angular position = index × `pixel_arcmin`.
/// Arrays on the grid are `[y][x]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Number of pixels along x (columns, FITS NAXIS1).
    pub nx: usize,
    /// Number of pixels along y (rows, FITS NAXIS2).
    pub ny: usize,
    /// Pixel side in arcmin.
    pub pixel_arcmin: f64,
}

impl Grid {
    /// A validated grid: `nx, ny ≥ 2`, `pixel_arcmin` finite and positive.
    pub fn new(nx: usize, ny: usize, pixel_arcmin: f64) -> Result<Self> {
        let g = Grid {
            nx,
            ny,
            pixel_arcmin,
        };
        g.validate()?;
        Ok(g)
    }

    /// The paper's grid: 64 × 64 pixels of 1′.
    pub fn paper() -> Self {
        Grid {
            nx: 64,
            ny: 64,
            pixel_arcmin: 1.0,
        }
    }

    /// Checks the invariants of [`Grid::new`].
    pub fn validate(&self) -> Result<()> {
        if self.nx < 2 {
            return Err(Error::param("grid.nx", self.nx, "must be at least 2"));
        }
        if self.ny < 2 {
            return Err(Error::param("grid.ny", self.ny, "must be at least 2"));
        }
        if !(self.pixel_arcmin.is_finite() && self.pixel_arcmin > 0.0) {
            return Err(Error::param(
                "grid.pixel_arcmin",
                self.pixel_arcmin,
                "must be finite and > 0 (arcmin)",
            ));
        }
        Ok(())
    }

    /// Number of pixels, `nx · ny`.
    pub fn npix(&self) -> usize {
        self.nx * self.ny
    }

    /// Pixel side in radians.
    pub fn pixel_rad(&self) -> f64 {
        (self.pixel_arcmin / 60.0).to_radians()
    }

    /// Pixel area in arcmin².
    pub fn pixel_area_arcmin2(&self) -> f64 {
        self.pixel_arcmin * self.pixel_arcmin
    }

    /// Shape of a 2D array on this grid, `(ny, nx)`.
    pub fn shape2(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }
}
