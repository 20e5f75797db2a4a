//! Clipping of polylines to the axis box. Plotters clamps out-of-range coordinates to the
//! plotting area instead of clipping them, which would bend lines along the frame; we clip
//! each segment (Liang & Barsky 1984) in axis fractions, where both linear and log axes are
//! straight, before drawing.

use crate::axis::Axis;

/// Slack on the unit box, in axis fractions, so that points exactly on the frame survive
/// the rounding of `fraction`.
const EPS: f64 = 1e-9;

/// The drawable pieces of the polyline through `points` on axes `(x, y)`: the line is broken
/// at points the scales cannot place (non-finite, or non-positive on a log axis), and each
/// segment is clipped to the axis box. Pieces have at least two points.
pub(crate) fn clipped_polylines(
    points: impl Iterator<Item = (f64, f64)>,
    x: &Axis,
    y: &Axis,
) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let to_value = |(tx, ty): (f64, f64)| (x.value_at(tx), y.value_at(ty));
    for (px, py) in points {
        if !(x.accepts(px) && y.accepts(py)) {
            prev = None;
            continue;
        }
        let t = (x.fraction(px), y.fraction(py));
        if !(t.0.is_finite() && t.1.is_finite()) {
            // Overflow of (v − lo)/(hi − lo) for values far outside the axis.
            flush(&mut pieces, &mut current);
            prev = None;
            continue;
        }
        if let Some(p) = prev {
            match clip_segment(p, t) {
                Some((a, b)) => {
                    // An unclipped start means the previous point was inside: go on.
                    let continues = !current.is_empty() && a == p;
                    if !continues {
                        flush(&mut pieces, &mut current);
                        current.push(to_value(a));
                    }
                    current.push(to_value(b));
                    if b != t {
                        // The segment leaves the box: the piece ends here.
                        flush(&mut pieces, &mut current);
                    }
                }
                None => flush(&mut pieces, &mut current),
            }
        } else {
            flush(&mut pieces, &mut current);
        }
        prev = Some(t);
    }
    flush(&mut pieces, &mut current);
    pieces
}

fn flush(pieces: &mut Vec<Vec<(f64, f64)>>, current: &mut Vec<(f64, f64)>) {
    if current.len() >= 2 {
        pieces.push(std::mem::take(current));
    } else {
        current.clear();
    }
}

/// The part of the segment a → b inside the unit box, or `None`. Endpoints inside the box
/// are returned unchanged (bit for bit), so consecutive segments join exactly.
fn clip_segment(a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if !(dx.is_finite() && dy.is_finite()) {
        // Only values ~10³⁰⁸ axis spans apart get here; such a segment cannot be drawn.
        return None;
    }
    let (mut u0, mut u1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 + EPS),
        (dx, 1.0 + EPS - a.0),
        (-dy, a.1 + EPS),
        (dy, 1.0 + EPS - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                u0 = u0.max(r);
            } else {
                u1 = u1.min(r);
            }
        }
    }
    // `f64::max`/`min` ignore NaN, so u0 and u1 are never NaN here.
    if u0 > u1 {
        return None;
    }
    let at = |u: f64| (a.0 + u * dx, a.1 + u * dy);
    let start = if u0 == 0.0 { a } else { at(u0) };
    let end = if u1 == 1.0 { b } else { at(u1) };
    Some((start, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> (Axis, Axis) {
        (Axis::new(0.0, 1.0, false), Axis::new(0.0, 1.0, false))
    }

    #[test]
    fn inside_polyline_is_kept_whole() {
        let (x, y) = unit();
        let pts = [(0.0, 0.0), (0.5, 0.5), (1.0, 0.2)];
        assert_eq!(
            clipped_polylines(pts.into_iter(), &x, &y),
            vec![pts.to_vec()]
        );
    }

    #[test]
    fn nan_breaks_the_line() {
        let (x, y) = unit();
        let pts = [
            (0.1, 0.1),
            (0.2, 0.2),
            (f64::NAN, 0.3),
            (0.4, 0.4),
            (0.5, 0.5),
        ];
        let pieces = clipped_polylines(pts.into_iter(), &x, &y);
        assert_eq!(
            pieces,
            vec![vec![(0.1, 0.1), (0.2, 0.2)], vec![(0.4, 0.4), (0.5, 0.5)]]
        );
    }

    #[test]
    fn segments_leaving_the_box_end_on_the_frame() {
        let (x, y) = unit();
        // From (0.5, 0.5) to (0.5, 1.5): the box edge y = 1 (+ EPS) is crossed half-way.
        let pieces = clipped_polylines([(0.5, 0.5), (0.5, 1.5), (0.6, 0.5)].into_iter(), &x, &y);
        assert_eq!(pieces.len(), 2);
        assert!((pieces[0][1].1 - 1.0).abs() < 1e-6);
        assert!((pieces[1][0].1 - 1.0).abs() < 1e-6);
        assert_eq!(pieces[1][1], (0.6, 0.5));
        // A segment entirely outside is dropped.
        assert!(clipped_polylines([(2.0, 2.0), (3.0, 2.0)].into_iter(), &x, &y).is_empty());
    }

    #[test]
    fn non_positive_values_break_lines_on_log_axes() {
        let x = Axis::new(0.0, 10.0, false);
        let y = Axis::new(0.1, 10.0, true);
        let pts = [(1.0, 1.0), (2.0, 0.0), (3.0, 2.0), (4.0, 3.0)];
        let pieces = clipped_polylines(pts.into_iter(), &x, &y);
        assert_eq!(pieces.len(), 1);
        // Round trip through the axis fraction: a few ulps.
        assert!((pieces[0][0].0 - 3.0).abs() < 1e-12);
    }
}
