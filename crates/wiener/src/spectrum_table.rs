//! A tabulated 1D power spectrum: reading the two-column file and interpolating it.

use std::path::Path;

use wlmap_core::{Error, Result};

use crate::wiener_params::{Interpolation, SpectrumUnits};

/// A 1D spectrum table (x strictly increasing, values finite and ≥ 0), in the units it was read
/// in (ℓ and C_ℓ, or k in cycles/pixel and P(k)).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumTable {
    x: Vec<f64>,
    p: Vec<f64>,
}

impl SpectrumTable {
    /// A validated table: ≥ 1 node, x finite, ≥ 0 and strictly increasing, p finite and ≥ 0.
    pub fn new(x: Vec<f64>, p: Vec<f64>) -> Result<Self> {
        if x.len() != p.len() || x.is_empty() {
            return Err(Error::InvalidData(format!(
                "spectrum table needs ≥ 1 node and equal columns (got {} and {})",
                x.len(),
                p.len()
            )));
        }
        if x.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || x.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidData(
                "spectrum table: the first column must be finite, ≥ 0 and strictly increasing"
                    .into(),
            ));
        }
        if p.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(Error::InvalidData(
                "spectrum table: the power column must be finite and ≥ 0".into(),
            ));
        }
        Ok(SpectrumTable { x, p })
    }

    /// Reads a two-column text file: one node per line, the two numbers separated by
    /// whitespace and/or a comma; blank lines and everything after `#` are ignored; extra
    /// columns are an error. Errors name the key `spectrum_file`, the path and the line.
    pub fn read(path: &Path) -> Result<Self> {
        let bad = |why: String| Error::param("spectrum_file", path.display(), &why);
        let text =
            std::fs::read_to_string(path).map_err(|e| bad(format!("cannot be read: {e}")))?;
        let (mut x, mut p) = (Vec::new(), Vec::new());
        for (i, line) in text.lines().enumerate() {
            let content = line.split('#').next().unwrap_or("");
            let fields: Vec<&str> = content
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|s| !s.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            if fields.len() != 2 {
                return Err(bad(format!(
                    "line {}: expected two numbers (x, P), found {} fields",
                    i + 1,
                    fields.len()
                )));
            }
            let num = |s: &str| {
                s.parse::<f64>()
                    .map_err(|_| bad(format!("line {}: `{s}` is not a number", i + 1)))
            };
            x.push(num(fields[0])?);
            p.push(num(fields[1])?);
        }
        if x.is_empty() {
            return Err(bad("contains no data lines".into()));
        }
        SpectrumTable::new(x, p).map_err(|e| bad(e.to_string()))
    }

    /// Converts to pixel units (k in cycles per pixel, P(k) = E|F|²/N_pix) for pixels of
    /// `pixel_rad` radians (`docs/methods/reconstruction-2d.md` §0): from (ℓ, C_ℓ), k = ℓ θ/(2π)
    /// and P = C_ℓ/θ²; a [`SpectrumUnits::Pixel`] table is returned unchanged.
    pub fn to_pixel_units(&self, units: SpectrumUnits, pixel_rad: f64) -> SpectrumTable {
        match units {
            SpectrumUnits::Pixel => self.clone(),
            SpectrumUnits::Ell => SpectrumTable {
                x: self
                    .x
                    .iter()
                    .map(|l| l * pixel_rad / (2.0 * std::f64::consts::PI))
                    .collect(),
                p: self.p.iter().map(|c| c / (pixel_rad * pixel_rad)).collect(),
            },
        }
    }

    /// The nodes.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The values.
    pub fn values(&self) -> &[f64] {
        &self.p
    }

    /// P at `x`: `Linear` interpolates between the bracketing nodes; `Nearest` takes the node
    /// at or below `x` (the annulus-index rule of pycs when nodes sit at i/N). Beyond the ends
    /// the end values are held constant (below the first node both rules give p[0]).
    pub fn eval(&self, x: f64, interp: Interpolation) -> f64 {
        let n = self.x.len();
        // First node > x.
        let j = self.x.partition_point(|&v| v <= x);
        if j == 0 {
            return self.p[0];
        }
        if j == n {
            return self.p[n - 1];
        }
        match interp {
            Interpolation::Nearest => self.p[j - 1],
            Interpolation::Linear => {
                let t = (x - self.x[j - 1]) / (self.x[j] - self.x[j - 1]);
                self.p[j - 1] + t * (self.p[j] - self.p[j - 1])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn linear_interpolation_is_exact_on_linear_data_and_holds_the_ends() {
        let t = SpectrumTable::new(vec![1.0, 2.0, 4.0], vec![1.0, 3.0, 7.0]).unwrap();
        assert_eq!(t.eval(1.5, Interpolation::Linear), 2.0);
        assert_eq!(t.eval(3.0, Interpolation::Linear), 5.0);
        assert_eq!(t.eval(0.5, Interpolation::Linear), 1.0);
        assert_eq!(t.eval(9.0, Interpolation::Linear), 7.0);
        assert_eq!(t.eval(3.9, Interpolation::Nearest), 3.0);
        assert_eq!(t.eval(4.0, Interpolation::Nearest), 7.0);
        assert_eq!(t.eval(2.0, Interpolation::Linear), 3.0);
    }

    #[test]
    fn ell_tables_convert_with_the_pixel_size() {
        // θ = 1′: ℓ = 2π/θ ↔ k = 1 cycle/pixel; P = C/θ².
        let th = (1.0f64 / 60.0).to_radians();
        let t = SpectrumTable::new(vec![2.0 * std::f64::consts::PI / th], vec![th * th]).unwrap();
        let p = t.to_pixel_units(SpectrumUnits::Ell, th);
        assert!((p.x()[0] - 1.0).abs() < 1e-12);
        assert!((p.values()[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn files_with_comments_and_commas_are_read() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(
            f,
            "# ell  C_ell\n10 1e-9\n\n20, 2e-9  # comment\n  40\t3e-9"
        )
        .unwrap();
        let t = SpectrumTable::read(f.path()).unwrap();
        assert_eq!(t.x(), &[10.0, 20.0, 40.0]);
        assert_eq!(t.values(), &[1e-9, 2e-9, 3e-9]);
    }

    #[test]
    fn bad_files_name_the_key_and_the_line() {
        let e = SpectrumTable::read(Path::new("/nonexistent/spectrum.txt")).unwrap_err();
        assert!(e.to_string().contains("`spectrum_file`"), "{e}");
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(f, "1 2\n3 x").unwrap();
        let e = SpectrumTable::read(f.path()).unwrap_err().to_string();
        assert!(e.contains("`spectrum_file`") && e.contains("line 2"), "{e}");
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(f, "2 1\n1 1").unwrap();
        let e = SpectrumTable::read(f.path()).unwrap_err().to_string();
        assert!(e.contains("increasing"), "{e}");
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(f, "1 -1").unwrap();
        assert!(SpectrumTable::read(f.path()).is_err());
    }
}
