//! Galaxy catalogues on disk: FITS binary tables and CSV files, read column by column as
//! `f64`, with column names matched case-insensitively.
//!
//! - **FITS**: the first binary (or ASCII) table extension, or the one named by `hdu`
//!   (`EXTNAME`, case-insensitive); scalar numeric columns (any numeric `TFORM`, converted by
//!   cfitsio). Files ending in `.fits`, `.fit`, `.fts` (optionally `.gz`).
//! - **CSV** (`.csv`, `.txt`, `.dat`): the first line that is neither blank nor a `#` comment
//!   holds the column names; values are separated by commas, or by blanks when the header line
//!   has no comma; empty fields and `nan` read as NaN (`inf`, `-inf` as ±∞).
//!
//! Errors name the file and, for a missing column, list the columns the file has.

use crate::atomic_write::write_atomically;
use crate::fits_file::{FitsFile, HduKind};
use crate::IoError;
use std::path::{Path, PathBuf};

/// Columns read from a catalogue file, all as `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogTable {
    /// The file read.
    pub path: PathBuf,
    /// Number of rows.
    pub n_rows: usize,
    /// Every column name of the file, in file order.
    pub available: Vec<String>,
    columns: Vec<(String, Vec<f64>)>,
}

impl CatalogTable {
    /// A table of columns held in memory (e.g. numpy arrays); `label` stands for the file in
    /// messages. Every column must have the same length.
    pub fn from_columns(
        label: impl Into<PathBuf>,
        columns: Vec<(String, Vec<f64>)>,
    ) -> Result<CatalogTable, IoError> {
        let path = label.into();
        let n_rows = columns.first().map_or(0, |(_, v)| v.len());
        if let Some((name, v)) = columns.iter().find(|(_, v)| v.len() != n_rows) {
            return Err(IoError::shape(
                &path,
                format!(
                    "column {name} has {} rows but column {} has {n_rows}",
                    v.len(),
                    columns[0].0
                ),
            ));
        }
        Ok(CatalogTable {
            path,
            n_rows,
            available: columns.iter().map(|(n, _)| n.clone()).collect(),
            columns,
        })
    }

    /// The values of a column that was read (name as requested, case-insensitive).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_slice())
    }
}

/// File type of a catalogue, from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TableFormat {
    Fits,
    Csv,
}

fn table_format(path: &Path) -> Result<TableFormat, IoError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let name = name.strip_suffix(".gz").unwrap_or(&name);
    if [".fits", ".fit", ".fts"].iter().any(|s| name.ends_with(s)) {
        Ok(TableFormat::Fits)
    } else if [".csv", ".txt", ".dat"].iter().any(|s| name.ends_with(s)) {
        Ok(TableFormat::Csv)
    } else {
        Err(IoError::data(
            path,
            "unknown catalogue type (expected .fits, .fit, .fts, .csv, .txt or .dat)",
        ))
    }
}

fn missing(path: &Path, hdu: &str, name: &str, available: &[String]) -> IoError {
    IoError::column(
        path,
        hdu,
        name,
        format!("missing (available: {})", available.join(", ")),
    )
}

/// Reads the columns `wanted` (case-insensitive; each once) of the catalogue `path`.
///
/// Errors: unreadable file, unknown file type, no table (FITS) or no header line (CSV), a
/// missing column (the message lists the available ones), a vector or non-numeric column, a
/// malformed CSV row (line and column named).
pub fn read_catalog_table(
    path: &Path,
    hdu: Option<&str>,
    wanted: &[&str],
) -> Result<CatalogTable, IoError> {
    match table_format(path)? {
        TableFormat::Fits => read_fits_table(path, hdu, wanted),
        TableFormat::Csv => read_csv_table(path, wanted),
    }
}

/// Column names of a catalogue (the FITS table chosen as in [`read_catalog_table`], or the CSV
/// header).
pub fn catalog_column_names(path: &Path, hdu: Option<&str>) -> Result<Vec<String>, IoError> {
    Ok(read_catalog_table(path, hdu, &[])?.available)
}

/// Moves to the table and returns its label and column names.
fn open_table(ff: &mut FitsFile, path: &Path, hdu: Option<&str>) -> Result<String, IoError> {
    match hdu {
        Some(name) => match ff.move_to_name(name)? {
            Some(HduKind::Table) => Ok(format!("extension {name}")),
            Some(HduKind::Image) => Err(IoError::data(
                path,
                format!("extension {name} is an image; expected a table"),
            )),
            None => Err(IoError::missing_hdu(path, name)),
        },
        None => {
            let n = ff.n_hdus()?;
            for i in 1..n {
                if ff.move_to_index(i)? == HduKind::Table {
                    return Ok(ff.hdu_label().to_string());
                }
            }
            Err(IoError::data(path, "the file has no table extension"))
        }
    }
}

fn read_fits_table(
    path: &Path,
    hdu: Option<&str>,
    wanted: &[&str],
) -> Result<CatalogTable, IoError> {
    let mut ff = FitsFile::open(path)?;
    let label = open_table(&mut ff, path, hdu)?;
    let cards = ff.read_cards()?;
    let nfields = cards
        .iter()
        .find(|c| c.key == "TFIELDS")
        .and_then(|c| c.value.as_i64())
        .unwrap_or(0)
        .max(0) as usize;
    let available: Vec<String> = (1..=nfields)
        .map(|i| {
            let key = format!("TTYPE{i}");
            cards
                .iter()
                .find(|c| c.key == key)
                .and_then(|c| c.value.as_str().map(|s| s.trim().to_string()))
                .unwrap_or_default()
        })
        .collect();
    let n_rows = ff.n_rows()?;
    let mut columns = Vec::with_capacity(wanted.len());
    for &name in wanted {
        let col = available
            .iter()
            .position(|a| a.eq_ignore_ascii_case(name))
            .ok_or_else(|| missing(path, &label, name, &available))?
            + 1;
        let repeat = ff.column_repeat(col)?;
        if repeat != 1 {
            return Err(IoError::column(
                path,
                &label,
                name,
                format!("has {repeat} elements per row; expected a scalar column"),
            ));
        }
        let values = ff.read_column::<f64>(col, 1, n_rows)?;
        columns.push((name.to_string(), values));
    }
    ff.close()?;
    Ok(CatalogTable {
        path: path.to_path_buf(),
        n_rows,
        available,
        columns,
    })
}

/// Parses one CSV value: a number, empty or `nan` (NaN), `inf`/`-inf`.
fn parse_value(field: &str) -> Option<f64> {
    let t = field.trim().trim_matches('"');
    if t.is_empty() || t.eq_ignore_ascii_case("nan") {
        return Some(f64::NAN);
    }
    t.parse::<f64>().ok()
}

fn split_fields(line: &str, comma: bool) -> Vec<&str> {
    if comma {
        line.split(',').collect()
    } else {
        line.split_whitespace().collect()
    }
}

fn read_csv_table(path: &Path, wanted: &[&str]) -> Result<CatalogTable, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::io(path, e))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| IoError::data(path, "no header line with column names"))?;
    let comma = header.contains(',');
    let available: Vec<String> = split_fields(header, comma)
        .iter()
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let index: Vec<usize> = wanted
        .iter()
        .map(|name| {
            available
                .iter()
                .position(|a| a.eq_ignore_ascii_case(name))
                .ok_or_else(|| missing(path, "CSV header", name, &available))
        })
        .collect::<Result<_, _>>()?;
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    let mut n_rows = 0;
    for (i, line) in lines {
        let fields = split_fields(line, comma);
        if fields.len() != available.len() {
            return Err(IoError::data(
                path,
                format!(
                    "line {}: {} fields but the header has {} columns",
                    i + 1,
                    fields.len(),
                    available.len()
                ),
            ));
        }
        for (c, &k) in index.iter().enumerate() {
            let v = parse_value(fields[k]).ok_or_else(|| {
                IoError::data(
                    path,
                    format!(
                        "line {}: column {} = {:?} is not a number",
                        i + 1,
                        available[k],
                        fields[k]
                    ),
                )
            })?;
            columns[c].push(v);
        }
        n_rows += 1;
    }
    Ok(CatalogTable {
        path: path.to_path_buf(),
        n_rows,
        available,
        columns: wanted.iter().map(|s| s.to_string()).zip(columns).collect(),
    })
}

/// Reads a whitespace- (or comma-) separated numeric table without a header (lines starting
/// with `#` are comments), e.g. the X-ray cluster list of `data/cosmos/`: one `Vec` per row.
/// Errors name the line of a value that is not a number.
pub fn read_numeric_rows(path: &Path) -> Result<Vec<Vec<f64>>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::io(path, e))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let row = split_fields(t, t.contains(','))
            .iter()
            .map(|f| {
                parse_value(f).ok_or_else(|| {
                    IoError::data(path, format!("line {}: {f:?} is not a number", i + 1))
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok(rows)
}

/// Writes a catalogue as a FITS binary table `CATALOG` of float64 columns (atomically), e.g.
/// for tests and simulated catalogues. `columns` are `(name, values)` of equal lengths.
pub fn write_catalog_fits(path: &Path, columns: &[(&str, &[f64])]) -> Result<(), IoError> {
    let n = columns.first().map(|c| c.1.len()).unwrap_or(0);
    if let Some((name, v)) = columns.iter().find(|c| c.1.len() != n) {
        return Err(IoError::shape(
            path,
            format!("column {name} has {} rows but the first has {n}", v.len()),
        ));
    }
    let spec: Vec<(&str, String, &str)> = columns
        .iter()
        .map(|(name, _)| (*name, "1D".to_string(), ""))
        .collect();
    write_atomically(path, |tmp| {
        let mut ff = FitsFile::create(tmp, path)?;
        ff.write_image::<f64>(None, &[], &[], &[])?;
        ff.create_table("CATALOG", n, &spec)?;
        for (i, (_, v)) in columns.iter().enumerate() {
            ff.write_column(i + 1, 1, v)?;
        }
        ff.close()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_and_csv_tables_read_the_same_columns() {
        let d = tempfile::tempdir().unwrap();
        let ra = [150.0, 150.1, 150.2];
        let e1 = [0.1, -0.2, f64::NAN];
        let fits = d.path().join("cat.fits");
        write_catalog_fits(&fits, &[("RA", &ra), ("e1", &e1)]).unwrap();
        let t = read_catalog_table(&fits, None, &["ra", "E1"]).unwrap();
        assert_eq!(t.n_rows, 3);
        assert_eq!(t.available, vec!["RA".to_string(), "e1".to_string()]);
        assert_eq!(t.column("ra").unwrap(), &ra);
        assert!(t.column("e1").unwrap()[2].is_nan());
        let csv = d.path().join("cat.csv");
        std::fs::write(&csv, "# comment\nRA,e1\n150.0,0.1\n150.1,-0.2\n150.2,nan\n").unwrap();
        let c = read_catalog_table(&csv, None, &["ra", "e1"]).unwrap();
        assert_eq!(c.column("RA").unwrap(), &ra);
        assert_eq!(&c.column("e1").unwrap()[..2], &e1[..2]);
        let txt = d.path().join("cat.txt");
        std::fs::write(&txt, "ra e1\n150.0 0.1\n150.1 -0.2\n150.2 nan\n").unwrap();
        let c = read_catalog_table(&txt, None, &["ra"]).unwrap();
        assert_eq!(c.column("ra").unwrap(), &ra);
    }

    #[test]
    fn missing_columns_list_the_available_ones() {
        let d = tempfile::tempdir().unwrap();
        let fits = d.path().join("cat.fits");
        write_catalog_fits(&fits, &[("ra", &[1.0]), ("dec", &[2.0])]).unwrap();
        let e = read_catalog_table(&fits, None, &["ra", "e1"]).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("e1") && m.contains("available: ra, dec"), "{m}");
        let csv = d.path().join("cat.csv");
        std::fs::write(&csv, "ra,dec\n1,2\n").unwrap();
        let m = read_catalog_table(&csv, None, &["weight"])
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("weight") && m.contains("available: ra, dec"),
            "{m}"
        );
    }

    #[test]
    fn bad_files_give_errors_naming_them() {
        let d = tempfile::tempdir().unwrap();
        let nofile = d.path().join("none.fits");
        assert!(read_catalog_table(&nofile, None, &[])
            .unwrap_err()
            .to_string()
            .contains("none.fits"));
        let junk = d.path().join("junk.fits");
        std::fs::write(&junk, b"not a fits file at all").unwrap();
        assert!(read_catalog_table(&junk, None, &[]).is_err());
        let csv = d.path().join("bad.csv");
        std::fs::write(&csv, "ra,dec\n1,abc\n").unwrap();
        let m = read_catalog_table(&csv, None, &["dec"])
            .unwrap_err()
            .to_string();
        assert!(m.contains("line 2") && m.contains("dec"), "{m}");
        let short = d.path().join("short.csv");
        std::fs::write(&short, "ra,dec\n1\n").unwrap();
        assert!(read_catalog_table(&short, None, &["ra"]).is_err());
        let other = d.path().join("cat.xyz");
        std::fs::write(&other, "").unwrap();
        assert!(read_catalog_table(&other, None, &[])
            .unwrap_err()
            .to_string()
            .contains("unknown catalogue type"));
        // An image-only FITS file has no table.
        let img = d.path().join("img.fits");
        crate::write_array(&img, &ndarray::Array3::<f64>::zeros((1, 2, 2)), &[]).unwrap();
        assert!(read_catalog_table(&img, None, &[])
            .unwrap_err()
            .to_string()
            .contains("no table"));
    }

    #[test]
    fn numeric_rows_skip_comments() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.txt");
        std::fs::write(&p, "# ID RA\n3\t150.8 1.9\n\n9 150.7\t1.5\n").unwrap();
        let rows = read_numeric_rows(&p).unwrap();
        assert_eq!(rows, vec![vec![3.0, 150.8, 1.9], vec![9.0, 150.7, 1.5]]);
    }
}
