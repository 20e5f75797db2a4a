//! # wlmap-io
//!
//! Every file format of wlmap, and nothing else: the other crates exchange arrays and
//! `wlmap-core` types, and only this crate knows how they look on disk.
//!
//! - **Shear data** ([`write_shear_fits`], [`read_shear_fits`], [`ShearFile`]): what
//!   `wlmap simulate` writes and `wlmap reconstruct` reads — FITS image extensions `GAMMA1`,
//!   `GAMMA2`, `NOISE` (`[bin][y][x]`), an optional `COUNTS`, a binary table `BINS` with the
//!   tabulated true-z distribution of each bin, and the survey in header keywords. Layout:
//!   [`shear_file`].
//! - **Reconstructions** ([`write_reconstruction_fits`], [`read_reconstruction_fits`]): κ or δ in
//!   the primary HDU, optional `KAPPA_B` and `SUPPORT` (uint8, per scale or union), a `PLANES`
//!   table, parameters and diagnostics as header keywords. Layout: [`reconstruction_file`].
//! - **Generic arrays** ([`read_array`], [`write_array`]): `.npy` or FITS images, `[plane][y][x]`;
//!   the `.npy` format itself ([`read_npy`], [`write_npy`]).
//! - **Shear catalogues** ([`read_catalog`], [`bin_catalog`], [`CatalogConfig`]): FITS binary
//!   tables or CSV with configurable columns, units and explicit e1/e2 signs, gnomonic projection
//!   and weighted binning to per-pixel shear, counts and noise (+inf = masked), tomographic
//!   binning by photo-z, and the sky geometry ([`TanWcs`], [`wcs_cards`]) written into shear
//!   files and maps. See `docs/real-data.md`.
//! - **Header cards** ([`HeaderCard`], [`HeaderValue`], [`Provenance`], [`parameter_cards`]):
//!   typed FITS keywords, long names through `HIERARCH`, exact `f64` round trips.
//!
//! All files are standard FITS (astropy, cfitsio and ds9 read them): NAXIS1 = x, NAXIS2 = y,
//! NAXIS3 = bin or plane, float64 data, FITS pixel (1, 1) = wlmap pixel (0, 0), and every output
//! records `BUNIT`/`QUANTITY`, `SHEARCNV = 'g1=-gt*cos2phi'`, `CODEVER` and the caller's
//! provenance cards (`PIXARCM`, `METHOD`, `SEED`, `FIELD`, `REALIS`, `E1SIGN`, `E2SIGN`,
//! `CONFHASH`). Every writer is atomic ([`write_atomically`]): it writes a temporary file in the
//! destination directory and renames it into place only when complete, so no partial output is
//! ever left behind. Errors ([`IoError`]) name the file, the extension and the offending value.
//!
//! ```
//! use ndarray::Array3;
//! use wlmap_core::{Cosmology, Grid, NoiseSigma, RedshiftBin, ShearMaps, Survey};
//! use wlmap_io::{read_shear_fits, write_shear_fits, HeaderCard, ShearFile};
//!
//! let survey = Survey::new(
//!     Grid::new(8, 8, 1.0).unwrap(),
//!     vec![RedshiftBin::single_plane(1.0, 30.0)],
//!     0.25,
//!     Cosmology::paper(),
//! )
//! .unwrap();
//! let sigma = survey.pixel_noise_sigma(0);
//! let data = ShearMaps::new(
//!     Array3::zeros((1, 8, 8)),
//!     Array3::zeros((1, 8, 8)),
//!     NoiseSigma::PerBin(vec![sigma]),
//! )
//! .unwrap();
//! let file = ShearFile {
//!     survey,
//!     data,
//!     counts: None,
//!     header: vec![HeaderCard::new("SEED", 42i64, "master seed").unwrap()],
//! };
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("shear.fits");
//! write_shear_fits(&path, &file).unwrap();
//! let back = read_shear_fits(&path).unwrap();
//! assert_eq!(back.survey, file.survey);
//! assert_eq!(back.data, file.data);
//! ```

mod array_file;
mod atomic_write;
mod catalog;
mod catalog_binning;
mod catalog_config;
mod error;
mod fits_file;
mod header;
mod npy_file;
mod photo_z_bins;
pub mod reconstruction_file;
pub mod shear_file;
mod sky_crossmatch;
mod tan_wcs;
mod wcs;

pub use array_file::{read_array, write_array, ArrayElement, ArrayFormat};
pub use atomic_write::write_atomically;
pub use catalog::{
    catalog_column_names, read_catalog_table, read_numeric_rows, write_catalog_fits, CatalogTable,
};
pub use catalog_binning::{
    bin_catalog, catalog_from_table, read_catalog, BinnedCatalog, BinningReport, Catalog,
};
pub use catalog_config::{AngleUnit, CatalogConfig, NonFinitePolicy, OutsidePolicy};
pub use error::IoError;
pub use header::{
    diagnostic_from_value, diagnostic_value, find_card, parameter_cards, prefixed_values,
    HeaderCard, HeaderValue, Provenance,
};
pub use npy_file::{parse_npy_header, read_npy, write_npy, NpyDtype, NpyElement, NpyHeader};
pub use photo_z_bins::{equal_count_edges, estimate_nz, z_bin_index};
pub use reconstruction_file::{read_reconstruction_fits, write_reconstruction_fits};
pub use shear_file::{read_shear_fits, write_shear_fits, ShearFile};
pub use sky_crossmatch::{cross_match, map_value_at, SkyMatch};
pub use tan_wcs::{angular_separation_arcmin, wcs_cards, Orientation, TanProjection, TanWcs};
pub use wcs::linear_wcs_cards;
