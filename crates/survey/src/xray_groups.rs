//! The X-ray group catalogue of the COSMOS field (Finoguenov et al. 2007, ApJS 172, 182): one
//! whitespace-separated row per group, without a header, columns
//! ID, RA (deg), Dec (deg), r500, flux, flux error, z, M500 (10¹³ M☉), … (further columns
//! are ignored).

use crate::{Result, SurveyError};
use std::path::Path;

/// Columns a row needs: ID, RA, Dec, r500, flux, error, z, M500.
const MIN_COLUMNS: usize = 8;

/// One X-ray group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XrayGroup {
    /// Catalogue ID.
    pub id: i64,
    /// Right ascension (deg, J2000).
    pub ra_deg: f64,
    /// Declination (deg, J2000).
    pub dec_deg: f64,
    /// Redshift.
    pub z: f64,
    /// M500 (10¹³ M☉).
    pub m500_1e13msun: f64,
}

impl XrayGroup {
    /// Whether the group passes the "massive" cut M500 > `m500_min` (10¹³ M☉) and z < `z_max`
    /// (the clusters of the sign test).
    pub fn is_massive(&self, m500_min: f64, z_max: f64) -> bool {
        self.m500_1e13msun > m500_min && self.z < z_max
    }
}

/// Reads the X-ray group table `path`: one whitespace-separated row per group, columns ID,
/// RA (deg), Dec (deg), r500, flux, flux error, z, M500 (10¹³ M☉), … (Finoguenov et al. 2007).
///
/// Errors: an unreadable file or a value that is not a number ([`wlmap_io::IoError`], naming
/// the line); a data row with fewer than 8 columns, or an ID that is not an integer
/// ([`SurveyError::Table`], naming the data row, counted from 1 without comment lines).
pub fn read_xray_groups(path: &Path) -> Result<Vec<XrayGroup>> {
    let rows = wlmap_io::read_numeric_rows(path)?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            if r.len() < MIN_COLUMNS {
                return Err(SurveyError::Table {
                    path: path.to_path_buf(),
                    reason: format!(
                        "data row {} has {} columns; {MIN_COLUMNS} are needed (ID, RA, Dec, r500, flux, error, z, M500)",
                        i + 1,
                        r.len()
                    ),
                });
            }
            if !(r[0].is_finite() && r[0].fract() == 0.0) {
                return Err(SurveyError::Table {
                    path: path.to_path_buf(),
                    reason: format!("data row {}: ID {} is not an integer", i + 1, r[0]),
                });
            }
            Ok(XrayGroup {
                id: r[0] as i64,
                ra_deg: r[1],
                dec_deg: r[2],
                z: r[6],
                m500_1e13msun: r[7],
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_map_to_id_position_redshift_and_mass() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("xray.txt");
        std::fs::write(
            &p,
            "# ID RA Dec r500 flux err z M500\n11 150.1 2.2 0.9 1e-14 2e-15 0.35 3.1 7\n",
        )
        .unwrap();
        let g = read_xray_groups(&p).unwrap();
        assert_eq!(
            g,
            vec![XrayGroup {
                id: 11,
                ra_deg: 150.1,
                dec_deg: 2.2,
                z: 0.35,
                m500_1e13msun: 3.1
            }]
        );
        assert!(g[0].is_massive(2.0, 1.0));
        assert!(!g[0].is_massive(3.5, 1.0));
        assert!(!g[0].is_massive(2.0, 0.3));
    }

    #[test]
    fn short_row_is_an_error_naming_the_file_and_row() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("xray.txt");
        std::fs::write(&p, "1 150 2 1 1 1 0.2 3\n2 150 2 1\n").unwrap();
        let e = read_xray_groups(&p).unwrap_err().to_string();
        assert!(
            e.contains("xray.txt") && e.contains("data row 2") && e.contains("4 columns"),
            "{e}"
        );
    }

    #[test]
    fn fractional_id_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("xray.txt");
        std::fs::write(&p, "1.5 150 2 1 1 1 0.2 3\n").unwrap();
        let e = read_xray_groups(&p).unwrap_err().to_string();
        assert!(e.contains("ID 1.5"), "{e}");
    }

    #[test]
    fn missing_file_is_an_error_naming_it() {
        let e = read_xray_groups(Path::new("/no/such/xray_clusters.txt"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/no/such/xray_clusters.txt"), "{e}");
    }
}
