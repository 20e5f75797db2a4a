//! A figure: its pixel size, the in-memory canvas it is drawn on, and the atomic PNG output.

use crate::error::{Failure, InvalidOption, PlotError};
use crate::font::ensure_font;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The size of a PNG figure in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FigureSize {
    /// Width in pixels, in [`FigureSize::MIN`, `FigureSize::MAX`]. Default 900.
    pub width: u32,
    /// Height in pixels, in [`FigureSize::MIN`, `FigureSize::MAX`]. Default 600.
    pub height: u32,
}

impl Default for FigureSize {
    fn default() -> Self {
        Self {
            width: 900,
            height: 600,
        }
    }
}

impl FigureSize {
    /// Smallest width or height accepted: below it, labels no longer fit.
    pub const MIN: u32 = 200;
    /// Largest width or height accepted (a 8192² RGB canvas is 200 MB).
    pub const MAX: u32 = 8192;

    /// A figure of `width × height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height }
    }

    /// Checks that both sides lie in [`FigureSize::MIN`, `FigureSize::MAX`].
    pub fn validate(&self) -> Result<(), InvalidOption> {
        for (name, v) in [("size.width", self.width), ("size.height", self.height)] {
            if !(Self::MIN..=Self::MAX).contains(&v) {
                return Err(InvalidOption {
                    name,
                    reason: format!("{v} px is outside [{}, {}]", Self::MIN, Self::MAX),
                });
            }
        }
        Ok(())
    }
}

/// The drawing surface handed to the figure-specific code: the whole figure, white, in
/// pixel coordinates with (0, 0) at the top-left.
pub(crate) type Canvas<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws a figure in memory with `draw` and writes it to `path` as a PNG.
///
/// The PNG is written to a temporary file in the destination directory (created if missing)
/// and renamed onto `path` only when complete, so an interrupted report never leaves a
/// truncated figure, and a reader sees either the old or the new file.
pub(crate) fn render_png(
    path: &Path,
    size: FigureSize,
    draw: impl FnOnce(&Canvas) -> Result<(), Failure>,
) -> Result<(), PlotError> {
    size.validate().map_err(|e| Failure::from(e).at(path))?;
    if !ensure_font() {
        return Err(PlotError::Font {
            path: path.to_path_buf(),
        });
    }
    let (w, h) = (size.width, size.height);
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| Failure::from(e).at(path))?;
        draw(&root).map_err(|f| f.at(path))?;
        root.present().map_err(|e| Failure::from(e).at(path))?;
    }
    write_png_atomically(path, w, h, &rgb)
}

fn write_png_atomically(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), PlotError> {
    let io = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(io)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".wlmap-plot-").suffix(".png.tmp");
    // A figure is an ordinary output file: readable by others (subject to the umask), not
    // the owner-only mode of a temporary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(&dir).map_err(io)?;
    {
        let encode = |e: png::EncodingError| PlotError::Encode {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(encode)?;
        writer.write_image_data(rgb).map_err(encode)?;
        writer.finish().map_err(encode)?;
        out.flush().map_err(io)?;
    }
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_size_rejects_out_of_range_sides() {
        assert!(FigureSize::default().validate().is_ok());
        let e = FigureSize::new(50, 600).validate().unwrap_err();
        assert_eq!(e.name, "size.width");
        let e = FigureSize::new(900, 100_000).validate().unwrap_err();
        assert_eq!(e.name, "size.height");
    }

    #[test]
    fn render_png_leaves_no_temporary_file_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("blank.png");
        render_png(&path, FigureSize::new(300, 200), |_| Ok(())).unwrap();
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names, vec!["blank.png".to_string()]);
    }

    #[test]
    fn a_failed_drawing_names_the_file_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("broken.png");
        let err = render_png(&path, FigureSize::default(), |_| {
            Err(Failure::Data("series `a`: x has 2 values, y has 3".into()))
        })
        .unwrap_err();
        assert!(err.to_string().contains("broken.png"), "{err}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
