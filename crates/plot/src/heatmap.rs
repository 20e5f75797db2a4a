//! Heat maps of 2D arrays with a colour bar: convergence and density maps, supports, label
//! images, mean maps on a logarithmic colour scale, slices of a cube.

use crate::axis::{validate_range, Axis};
use crate::colormap::{coolwarm, label_color, viridis, Colormap};
use crate::error::{Failure, InvalidOption, PlotError};
use crate::figure::{render_png, Canvas, FigureSize};
use crate::frame::TICKS;
use crate::panel_layout::{title_and_grid, PanelLayout};
use crate::style::{bold, draw_note, rgb, text, Marker, MarkerShape, TextSizes};
use ndarray::{Array2, ArrayView2};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Options of [`heatmap`] (and of each panel of [`heatmap_panels`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeatmapOptions {
    /// Figure size ([`heatmap`] only; panels take it from their [`PanelLayout`]).
    pub size: FigureSize,
    /// Logarithmic colour scale; values ≤ 0 get the lowest colour.
    pub log: bool,
    /// Colour range symmetric about zero, [−max|v|, max|v|] (pair with
    /// [`Colormap::CoolWarm`] for signed maps such as κ). Ignored when `range` is given.
    pub symmetric: bool,
    /// The colour map. Default viridis.
    pub colormap: Colormap,
    /// Fixed colour range (low, high); values outside get the end colours. `None` spans the
    /// finite values (positive ones on a log scale).
    pub range: Option<(f64, f64)>,
    /// Colour-bar label, with units (e.g. `"κ"`, `"δ"`, `"label"`).
    pub colorbar_label: String,
    /// x-axis label. Default `"x [pixel]"`.
    pub x_label: String,
    /// y-axis label. Default `"y [pixel]"`.
    pub y_label: String,
    /// Markers `(x, y, label)` in pixel coordinates, drawn as a white-on-black "×" with the
    /// label beside it (e.g. X-ray cluster positions). Points off the map are not drawn.
    pub overlay_points: Vec<(f64, f64, String)>,
}

impl Default for HeatmapOptions {
    fn default() -> Self {
        Self {
            size: FigureSize::default(),
            log: false,
            symmetric: false,
            colormap: Colormap::Viridis,
            range: None,
            colorbar_label: String::new(),
            x_label: "x [pixel]".to_string(),
            y_label: "y [pixel]".to_string(),
            overlay_points: Vec::new(),
        }
    }
}

impl HeatmapOptions {
    /// Checks the size, the fixed range (finite, increasing, positive on a log scale), and
    /// that `log` is combined neither with `symmetric` nor with the label colour map.
    pub fn validate(&self) -> Result<(), InvalidOption> {
        self.size.validate()?;
        validate_range("range", self.range, self.log)?;
        if self.log && self.symmetric {
            return Err(InvalidOption {
                name: "symmetric",
                reason: "a range symmetric about zero cannot be logarithmic".into(),
            });
        }
        if self.log && self.colormap == Colormap::Labels {
            return Err(InvalidOption {
                name: "log",
                reason: "label images have no logarithmic colour scale".into(),
            });
        }
        Ok(())
    }
}

/// How values become colours, and the colour bar's axis.
struct ColorScale {
    colormap: Colormap,
    axis: Axis,
    note: Option<&'static str>,
}

impl ColorScale {
    fn new(map: &ArrayView2<f64>, o: &HeatmapOptions) -> Self {
        let finite = || map.iter().copied().filter(|v| v.is_finite());
        let extent = |it: &mut dyn Iterator<Item = f64>| {
            it.fold(None, |acc: Option<(f64, f64)>, v| match acc {
                None => Some((v, v)),
                Some((l, h)) => Some((l.min(v), h.max(v))),
            })
        };
        let any_finite = finite().next().is_some();
        let (axis, note) = if o.colormap == Colormap::Labels {
            let r = extent(&mut finite().map(|v| v.round()));
            let (lo, hi) = r.unwrap_or((0.0, 0.0));
            (
                Axis::new(lo - 0.5, hi + 0.5, false).with_integer_ticks(),
                None,
            )
        } else if let Some((lo, hi)) = o.range {
            (Axis::new(lo, hi, o.log), None)
        } else if o.symmetric {
            let m = finite().map(f64::abs).fold(0.0, f64::max);
            let m = if m > 0.0 { m } else { 1.0 };
            (Axis::new(-m, m, false), None)
        } else if o.log {
            match extent(&mut finite().filter(|v| *v > 0.0)) {
                Some((lo, hi)) => (Axis::new(lo, hi, true), None),
                None => (
                    Axis::new(1.0, 10.0, true),
                    any_finite.then_some("no positive values"),
                ),
            }
        } else {
            let (lo, hi) = extent(&mut finite()).unwrap_or((0.0, 1.0));
            (Axis::new(lo, hi, false), None)
        };
        let note = if any_finite {
            note
        } else {
            Some("no finite values")
        };
        Self {
            colormap: o.colormap,
            axis,
            note,
        }
    }

    /// The colour of a value; `None` (not drawn) for non-finite values.
    fn color(&self, v: f64) -> Option<RGBColor> {
        if !v.is_finite() {
            return None;
        }
        let c = match self.colormap {
            Colormap::Labels => label_color(v.round() as i64),
            cm => {
                let t = if self.axis.accepts(v) {
                    self.axis.fraction(v).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                if cm == Colormap::CoolWarm {
                    coolwarm(t)
                } else {
                    viridis(t)
                }
            }
        };
        Some(rgb(c))
    }
}

fn max_label_width(area: &Canvas, axis: &Axis, n: usize, t: &TextSizes) -> i32 {
    axis.ticks(n)
        .iter()
        .map(|v| {
            area.estimate_text_size(&axis.label(*v), &text(t.tick))
                .map(|(w, _)| w)
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0) as i32
}

/// Draws one map with its colour bar into `area`, keeping pixels square.
fn draw_heatmap_panel(
    area: &Canvas,
    caption: &str,
    map: &ArrayView2<f64>,
    o: &HeatmapOptions,
    t: &TextSizes,
) -> Result<(), Failure> {
    let area = if caption.is_empty() {
        area.clone()
    } else {
        area.titled(caption, bold(t.title))?
    };
    let (ny, nx) = map.dim();
    if nx == 0 || ny == 0 {
        return draw_note(&area, "no data", t.label);
    }
    let scale = ColorScale::new(map, o);
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    // Pixel centres at integer coordinates: pixel (i, j) covers [i − ½, i + ½] × [j − ½, j + ½].
    let xa = Axis::new(-0.5, nx as f64 - 0.5, false).with_integer_ticks();
    let ya = Axis::new(-0.5, ny as f64 - 0.5, false).with_integer_ticks();

    let y_lab_w = max_label_width(&area, &ya, TICKS, t) + (t.label * 1.3) as i32 + t.px(14.0);
    let x_lab_h = (t.tick * 1.3 + t.label * 1.3) as i32 + t.px(12.0);
    let cb_ticks = 6;
    let cb_tick_w = max_label_width(&area, &scale.axis, cb_ticks, t) + t.px(17.0);
    let cb_label_w = if o.colorbar_label.is_empty() {
        0
    } else {
        (t.label * 1.5) as i32
    };
    let (gap, bar_w, margin) = (t.px(16.0), t.px(20.0), t.px(8.0));
    let right = gap + bar_w + cb_tick_w + cb_label_w;
    let aw = w - 2 * margin - y_lab_w - right;
    let ah = h - 2 * margin - x_lab_h;
    if aw < 8 || ah < 8 {
        return Err(Failure::Draw(format!(
            "a {w}×{h} px panel is too small for a heat map"
        )));
    }
    let s = (aw as f64 / nx as f64).min(ah as f64 / ny as f64);
    let pw = ((s * nx as f64).floor() as i32).max(1);
    let ph = ((s * ny as f64).floor() as i32).max(1);
    let x0 = (w - (y_lab_w + pw + right)) / 2;
    let y0 = margin + (ah - ph) / 2;

    let map_area = area.clone().shrink((x0, y0), (y_lab_w + pw, ph + x_lab_h));
    let mut chart = ChartBuilder::on(&map_area)
        .set_label_area_size(LabelAreaPosition::Left, y_lab_w)
        .set_label_area_size(LabelAreaPosition::Bottom, x_lab_h)
        .build_cartesian_2d(xa.clone(), ya.clone())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_desc(o.x_label.as_str())
        .y_desc(o.y_label.as_str())
        .label_style(text(t.tick))
        .axis_desc_style(text(t.label))
        .axis_style(BLACK.mix(0.8))
        .draw()?;
    // Row j of the array is y = j: the first row is drawn at the bottom.
    let pixels = map.indexed_iter().filter_map(|((j, i), &v)| {
        let (x, y) = (i as f64, j as f64);
        scale
            .color(v)
            .map(|c| Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], c.filled()))
    });
    chart.draw_series(pixels)?;
    let frame = Rectangle::new([(xa.lo(), ya.lo()), (xa.hi(), ya.hi())], BLACK.mix(0.8));
    chart.plotting_area().draw(&frame)?;
    let r = t.px(7.0);
    for (px, py, label) in &o.overlay_points {
        if !(xa.contains(*px) && ya.contains(*py)) {
            continue;
        }
        let plot = chart.plotting_area();
        plot.draw(&Marker::new(
            (*px, *py),
            MarkerShape::Cross,
            r,
            BLACK.stroke_width(t.px(4.0).max(2) as u32),
        ))?;
        plot.draw(&Marker::new(
            (*px, *py),
            MarkerShape::Cross,
            r,
            WHITE.stroke_width(t.px(2.0).max(1) as u32),
        ))?;
        if !label.is_empty() {
            let off = (r + t.px(4.0), -r - t.px(12.0));
            plot.draw(
                &(EmptyElement::at((*px, *py))
                    + Text::new(
                        label.clone(),
                        (off.0 + 1, off.1 + 1),
                        text(t.tick).color(&BLACK),
                    )),
            )?;
            plot.draw(
                &(EmptyElement::at((*px, *py))
                    + Text::new(label.clone(), off, text(t.tick).color(&WHITE))),
            )?;
        }
    }
    if let Some(note) = scale.note {
        draw_note(&chart.plotting_area().strip_coord_spec(), note, t.label)?;
    }

    draw_colorbar(
        &area,
        &scale,
        o,
        (x0 + y_lab_w + pw + gap, y0),
        (bar_w, ph),
        cb_ticks,
        t,
    )
}

/// The colour bar: a bar of `dim` pixels at `at` (in `area`), sampled once per pixel row,
/// ticks and labels on its right, and the rotated colour-bar label beyond them.
fn draw_colorbar(
    area: &Canvas,
    scale: &ColorScale,
    o: &HeatmapOptions,
    (bx, top): (i32, i32),
    (bar_w, ph): (i32, i32),
    n_ticks: usize,
    t: &TextSizes,
) -> Result<(), Failure> {
    let va = &scale.axis;
    let bottom = top + ph;
    for i in 0..ph {
        let v = va.value_at((i as f64 + 0.5) / ph as f64);
        if let Some(c) = scale.color(v) {
            area.draw(&Rectangle::new(
                [(bx, bottom - 1 - i), (bx + bar_w, bottom - i)],
                c.filled(),
            ))?;
        }
    }
    area.draw(&Rectangle::new(
        [(bx, top), (bx + bar_w, bottom)],
        BLACK.mix(0.8),
    ))?;
    let tick_len = t.px(5.0);
    let style = text(t.tick).pos(Pos::new(HPos::Left, VPos::Center));
    let mut label_right = bx + bar_w + tick_len;
    for v in va.ticks(n_ticks) {
        let y = (bottom as f64 - va.fraction(v) * ph as f64).round() as i32;
        let y = y.clamp(top, bottom);
        area.draw(&PathElement::new(
            vec![(bx + bar_w, y), (bx + bar_w + tick_len, y)],
            BLACK.mix(0.8),
        ))?;
        let label = va.label(v);
        let x = bx + bar_w + tick_len + t.px(4.0);
        area.draw_text(&label, &style, (x, y))?;
        let w = area
            .estimate_text_size(&label, &text(t.tick))
            .map(|(w, _)| w as i32)
            .unwrap_or(0);
        label_right = label_right.max(x + w);
    }
    if !o.colorbar_label.is_empty() {
        // Reads top to bottom, like plotters' right-hand axis descriptions.
        let style = text(t.label)
            .transform(FontTransform::Rotate90)
            .pos(Pos::new(HPos::Center, VPos::Top));
        area.draw_text(
            &o.colorbar_label,
            &style,
            (
                label_right + t.px(8.0) + (t.label * 1.1) as i32,
                top + ph / 2,
            ),
        )?;
    }
    Ok(())
}

/// Draws `map` (indexed `[y][x]`) as an image with a colour bar into the PNG `path`.
///
/// Conventions: pixel centres are at integer coordinates and pixel (0, 0) — `map[[0, 0]]` —
/// is at the bottom left, x to the right, y up (the orientation of a sky map in wlmap's
/// `[y][x]` arrays); pixels are square. The colour of v is colormap((v − lo)/(hi − lo)), or
/// the same in ln v on a log scale, where values ≤ 0 get the lowest colour; non-finite
/// pixels are left blank (white), so a caller can mask pixels with NaN. A map with no
/// finite value (or no positive value on a log scale) is drawn with a note.
///
/// # Errors
/// Invalid options ([`HeatmapOptions::validate`]), I/O and drawing errors; all name `path`.
pub fn heatmap(
    path: &Path,
    title: &str,
    map: ArrayView2<f64>,
    opts: &HeatmapOptions,
) -> Result<(), PlotError> {
    opts.validate().map_err(|e| Failure::from(e).at(path))?;
    render_png(path, opts.size, |root| {
        let t = TextSizes::for_panel(opts.size.width, opts.size.height);
        draw_heatmap_panel(root, title, &map, opts, &t)
    })
}

/// Draws several maps side by side (e.g. κ, support, masked κ and CLFIND labels; or slices
/// of a cube), each with its own title, options and colour bar, under a figure `title`,
/// into the PNG `path`. The panels fill `layout`'s grid row by row; each panel's
/// `opts.size` is ignored. Conventions as in [`heatmap`].
///
/// # Errors
/// As [`heatmap`]; an invalid panel option names the panel in the option's reason, and a
/// grid too dense for the figure size is a [`PlotError::Draw`].
pub fn heatmap_panels(
    path: &Path,
    title: &str,
    panels: &[(String, Array2<f64>, HeatmapOptions)],
    layout: &PanelLayout,
) -> Result<(), PlotError> {
    layout.validate().map_err(|e| Failure::from(e).at(path))?;
    for (name, _, o) in panels {
        let o = HeatmapOptions {
            size: layout.size,
            ..o.clone()
        };
        o.validate().map_err(|e| {
            let e = InvalidOption {
                name: e.name,
                reason: format!("panel `{name}`: {}", e.reason),
            };
            Failure::from(e).at(path)
        })?;
    }
    render_png(path, layout.size, |root| {
        let (body, (rows, cols), t) = title_and_grid(root, title, layout, panels.len())?;
        if panels.is_empty() {
            return draw_note(&body, "no data", t.label);
        }
        for (area, (name, map, o)) in body.split_evenly((rows, cols)).iter().zip(panels) {
            draw_heatmap_panel(area, name, &map.view(), o, &t)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::png_check::{assert_figure, decode_rgb};
    use ndarray::Array2;

    /// A decoded figure, to look up pixel colours.
    struct Image {
        w: usize,
        h: usize,
        rgb: Vec<u8>,
    }

    impl Image {
        fn read(path: &Path) -> Self {
            let (w, h, rgb) = decode_rgb(path);
            Self {
                w: w as usize,
                h: h as usize,
                rgb,
            }
        }
        fn at(&self, x: usize, y: usize) -> [u8; 3] {
            let i = 3 * (y * self.w + x);
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        }
        /// The box (x0, y0, x1, y1), inclusive, image rows counted from the top, of the
        /// pixels with a colour in `colors` inside the first run of columns (from the left)
        /// that contains any: the map, which the colour bar follows after a blank gap.
        fn map_box(&self, colors: &[[u8; 3]]) -> (usize, usize, usize, usize) {
            let has = |x: usize| (0..self.h).any(|y| colors.contains(&self.at(x, y)));
            let x0 = (0..self.w)
                .find(|&x| has(x))
                .expect("map colours not found");
            let x1 = (x0..self.w).take_while(|&x| has(x)).last().unwrap();
            let rows: Vec<usize> = (0..self.h)
                .filter(|&y| (x0..=x1).any(|x| colors.contains(&self.at(x, y))))
                .collect();
            (x0, rows[0], x1, *rows.last().unwrap())
        }
    }

    #[test]
    fn pixel_zero_zero_is_drawn_at_the_bottom_left() {
        let dir = tempfile::tempdir().unwrap();
        let (lo, hi) = (viridis(0.0), viridis(1.0));
        // (array index [y][x], expected corner: (right?, top?))
        for ((j, i), (right, top)) in [
            ((0, 0), (false, false)),
            ((0, 7), (true, false)),
            ((5, 0), (false, true)),
        ] {
            let mut map = Array2::<f64>::zeros((6, 8));
            map[[j, i]] = 1.0;
            let path = dir.path().join(format!("corner_{j}_{i}.png"));
            let opts = HeatmapOptions {
                size: FigureSize::new(600, 400),
                ..Default::default()
            };
            heatmap(&path, "corner", map.view(), &opts).unwrap();
            assert_figure(&path, 600, 400);
            let img = Image::read(&path);
            let (x0, y0, x1, y1) = img.map_box(&[lo, hi]);
            // Square pixels: the map box is 8 : 6 up to the one-pixel frame on each side.
            let (bw, bh) = ((x1 - x0 + 1) as f64, (y1 - y0 + 1) as f64);
            assert!((bw / bh - 8.0 / 6.0).abs() < 0.05, "aspect {bw}/{bh}");
            // The bright pixel's box must sit in the expected corner of the map.
            let (bx0, by0, bx1, by1) = {
                let pts: Vec<(usize, usize)> = (y0..=y1)
                    .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
                    .filter(|&(x, y)| img.at(x, y) == hi)
                    .collect();
                let xs = pts.iter().map(|p| p.0);
                let ys = pts.iter().map(|p| p.1);
                (
                    xs.clone().min().unwrap(),
                    ys.clone().min().unwrap(),
                    xs.max().unwrap(),
                    ys.max().unwrap(),
                )
            };
            let cell = bw / 8.0;
            // One map pixel is `cell` image pixels wide; allow 2 px for the frame and rounding.
            assert!(
                ((bx1 - bx0 + 1) as f64 - cell).abs() <= 2.0,
                "bright box {bx0}..{bx1}, cell {cell}"
            );
            if right {
                assert!(x1 - bx1 <= 2, "expected at the right edge: {bx1} vs {x1}");
            } else {
                assert!(bx0 - x0 <= 2, "expected at the left edge: {bx0} vs {x0}");
            }
            if top {
                assert!(by0 - y0 <= 2, "expected at the top edge: {by0} vs {y0}");
            } else {
                assert!(y1 - by1 <= 2, "expected at the bottom edge: {by1} vs {y1}");
            }
        }
    }

    #[test]
    fn log_scale_shows_non_positive_values_in_the_lowest_colour_and_nan_blank() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.png");
        // [y][x]: the bottom row (y = 0) is −1, 0, 0.01; the top row (y = 1) is 1, NaN, 0.1.
        let map = ndarray::arr2(&[[-1.0, 0.0, 0.01], [1.0, f64::NAN, 0.1]]);
        let opts = HeatmapOptions {
            log: true,
            size: FigureSize::new(600, 400),
            ..Default::default()
        };
        heatmap(&path, "log", map.view(), &opts).unwrap();
        assert_figure(&path, 600, 400);
        let img = Image::read(&path);
        let (lo, hi) = (viridis(0.0), viridis(1.0));
        // The positive values span [0.01, 1]: 0.01 is the lowest colour, 1 the highest.
        let (x0, y0, x1, y1) = img.map_box(&[lo, hi]);
        let cell = |i: usize, j: usize| {
            let fx = (i as f64 + 0.5) / 3.0;
            let fy = 1.0 - (j as f64 + 0.5) / 2.0;
            img.at(
                x0 + ((x1 - x0) as f64 * fx) as usize,
                y0 + ((y1 - y0) as f64 * fy) as usize,
            )
        };
        assert_eq!(cell(0, 0), lo, "x = 0, y = 0 holds −1");
        assert_eq!(cell(1, 0), lo, "x = 1, y = 0 holds 0");
        assert_eq!(
            cell(2, 0),
            lo,
            "x = 2, y = 0 holds the smallest positive value"
        );
        assert_eq!(cell(0, 1), hi, "x = 0, y = 1 holds the largest value");
        assert_eq!(
            cell(1, 1),
            [255, 255, 255],
            "x = 1, y = 1 (NaN) is left blank"
        );
        // 0.1 is half-way in log between 0.01 and 1; t = 0.5 up to the rounding of the
        // logarithms, which can flip an 8-bit channel that falls on a half-integer by 1.
        let (got, want) = (cell(2, 1), viridis(0.5));
        assert!(
            got.iter()
                .zip(want)
                .all(|(g, w)| (*g as i32 - w as i32).abs() <= 1),
            "{got:?} vs {want:?}"
        );
    }

    #[test]
    fn degenerate_and_empty_maps_are_drawn_with_a_note() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("odd.png");
        for map in [
            Array2::<f64>::zeros((0, 0)),
            Array2::<f64>::from_elem((4, 4), f64::NAN),
            Array2::<f64>::from_elem((4, 4), 2.5),
            Array2::<f64>::from_elem((3, 5), -1.0),
        ] {
            for log in [false, true] {
                let opts = HeatmapOptions {
                    log,
                    ..Default::default()
                };
                heatmap(&path, "odd", map.view(), &opts).unwrap();
                assert_figure(&path, 900, 600);
            }
        }
    }

    #[test]
    fn heatmap_panels_with_labels_overlays_and_symmetric_scales() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pipeline.png");
        let kappa = Array2::from_shape_fn((32, 32), |(j, i)| {
            let r2 = (i as f64 - 16.0).powi(2) + (j as f64 - 16.0).powi(2);
            (-r2 / 18.0).exp() - 0.1
        });
        let labels = kappa.mapv(|v| {
            if v > 0.5 {
                1.0
            } else if v > 0.2 {
                2.0
            } else {
                0.0
            }
        });
        let overlay = vec![
            (16.0, 16.0, "X-ray".to_string()),
            (100.0, 3.0, "off the map".to_string()),
        ];
        let panels = vec![
            (
                "κ".to_string(),
                kappa.clone(),
                HeatmapOptions {
                    symmetric: true,
                    colormap: Colormap::CoolWarm,
                    colorbar_label: "κ".into(),
                    overlay_points: overlay,
                    ..Default::default()
                },
            ),
            (
                "labels".to_string(),
                labels,
                HeatmapOptions {
                    colormap: Colormap::Labels,
                    colorbar_label: "label".into(),
                    ..Default::default()
                },
            ),
            (
                "fixed range".to_string(),
                kappa,
                HeatmapOptions {
                    range: Some((0.0, 0.5)),
                    ..Default::default()
                },
            ),
        ];
        heatmap_panels(&path, "Pipeline", &panels, &PanelLayout::new(3, 1200, 450)).unwrap();
        assert_figure(&path, 1200, 450);
        heatmap_panels(&path, "none", &[], &PanelLayout::default()).unwrap();
        assert_figure(&path, 1200, 800);
    }

    #[test]
    fn invalid_heatmap_options_name_the_panel_and_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad_map.png");
        let bad = HeatmapOptions {
            log: true,
            symmetric: true,
            ..Default::default()
        };
        let e = heatmap(&path, "t", Array2::<f64>::zeros((2, 2)).view(), &bad).unwrap_err();
        assert!(
            matches!(e, PlotError::Option { .. }) && e.to_string().contains("bad_map.png"),
            "{e}"
        );
        let bad = HeatmapOptions {
            log: true,
            range: Some((0.0, 1.0)),
            ..Default::default()
        };
        let panels = vec![("mean δ".to_string(), Array2::<f64>::zeros((2, 2)), bad)];
        let e = heatmap_panels(&path, "t", &panels, &PanelLayout::default()).unwrap_err();
        assert!(e.to_string().contains("mean δ"), "{e}");
        assert!(!path.exists());
    }
}
