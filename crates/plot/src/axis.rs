//! A linear or logarithmic axis: the value range, its padding, the mapping to pixels, tick
//! positions and tick labels. One concrete type serves both scales, so the plotting code
//! is not duplicated for every (linear | log) × (linear | log) combination.

use crate::error::InvalidOption;
use crate::tick_label::{axis_uses_powers, format_tick};
use plotters::coord::ranged1d::{
    KeyPointHint, KeyPointWeight, NoDefaultFormatting, Ranged, ValueFormatter,
};
use std::ops::Range;

/// Fraction of the data span added on each side of an automatic range.
const PAD_FRACTION: f64 = 0.05;
/// At most this many labelled ticks per axis, whatever plotters' hint allows.
const MAX_TICKS: usize = 10;

/// An axis over `[lo, hi]` (`lo < hi`, both finite; `lo > 0` when logarithmic).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    /// Ticks only at integers (label images).
    integer: bool,
}

impl Axis {
    /// An axis over `[lo, hi]`; an invalid range (reversed, degenerate, non-finite, or
    /// non-positive on a log axis) is replaced by a valid one around it, so that drawing
    /// never divides by zero.
    pub(crate) fn new(lo: f64, hi: f64, log: bool) -> Self {
        let ok = lo.is_finite() && hi.is_finite() && lo < hi && (!log || lo > 0.0);
        if ok && (hi - lo).is_finite() {
            return Self {
                lo,
                hi,
                log,
                integer: false,
            };
        }
        let values = [lo, hi];
        let (lo, hi) = auto_range(values.iter().copied(), log).unwrap_or(default_range(log));
        Self {
            lo,
            hi,
            log,
            integer: false,
        }
    }

    /// The same axis with ticks at integers only (on a linear axis).
    pub(crate) fn with_integer_ticks(mut self) -> Self {
        self.integer = !self.log;
        self
    }

    /// The axis for data `values` (non-finite ones, and non-positive ones on a log axis,
    /// ignored), or `fixed` when given; `None` when no value is usable and nothing is fixed
    /// (the caller then draws a "no data" figure on [`default_range`]).
    pub(crate) fn fit(
        fixed: Option<(f64, f64)>,
        values: impl Iterator<Item = f64>,
        log: bool,
    ) -> Option<Self> {
        match fixed {
            Some((lo, hi)) => Some(Self::new(lo, hi, log)),
            None => auto_range(values, log).map(|(lo, hi)| Self::new(lo, hi, log)),
        }
    }

    pub(crate) fn lo(&self) -> f64 {
        self.lo
    }

    pub(crate) fn hi(&self) -> f64 {
        self.hi
    }

    pub(crate) fn is_log(&self) -> bool {
        self.log
    }

    /// Whether `v` can be placed on this scale at all (finite, and positive on a log axis).
    pub(crate) fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// Whether `v` lies within the axis range (up to rounding).
    pub(crate) fn contains(&self, v: f64) -> bool {
        self.accepts(v) && (-1e-9..=1.0 + 1e-9).contains(&self.fraction(v))
    }

    /// The position of `v` along the axis as a fraction: 0 at `lo`, 1 at `hi`
    /// (`(v − lo)/(hi − lo)`, or the same in `ln v` on a log axis).
    pub(crate) fn fraction(&self, v: f64) -> f64 {
        if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The inverse of [`Axis::fraction`].
    pub(crate) fn value_at(&self, t: f64) -> f64 {
        if self.log {
            (self.lo.ln() + t * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + t * (self.hi - self.lo)
        }
    }

    /// `v` clamped into the axis range; values the scale cannot place go to `lo`.
    pub(crate) fn clamp(&self, v: f64) -> f64 {
        if self.accepts(v) {
            v.clamp(self.lo, self.hi)
        } else {
            self.lo
        }
    }

    /// Labelled tick positions, at most `max` of them (and at most 10).
    pub(crate) fn ticks(&self, max: usize) -> Vec<f64> {
        let max = max.clamp(2, MAX_TICKS);
        if self.log {
            return log_ticks(self.lo, self.hi, max);
        }
        let ticks = linear_ticks(self.lo, self.hi, max);
        if !self.integer || ticks.iter().all(|t| t.fract() == 0.0) {
            return ticks;
        }
        // A step below 1: every integer in range, thinned to at most `max`.
        let (a, b) = (self.lo.ceil(), self.hi.floor());
        let n = if b >= a { (b - a) as usize + 1 } else { 0 };
        (0..n)
            .step_by(n.div_ceil(max).max(1))
            .map(|i| a + i as f64)
            .collect()
    }

    /// The tick label of `v`, in the one style ([`axis_uses_powers`]) of this axis.
    pub(crate) fn label(&self, v: f64) -> String {
        format_tick(v, self.log, axis_uses_powers(self.lo, self.hi, self.log))
    }

    /// Unlabelled minor ticks: the 2…9 multiples of each decade on a log axis spanning less
    /// than six decades; none on a linear axis.
    fn minor_ticks(&self) -> Vec<f64> {
        if !self.log || (self.hi / self.lo).log10() > 6.0 {
            return Vec::new();
        }
        let (e0, e1) = (
            self.lo.log10().floor() as i32,
            self.hi.log10().ceil() as i32,
        );
        (e0..=e1)
            .flat_map(|e| (2..=9).map(move |m| m as f64 * 10f64.powi(e)))
            .filter(|v| *v >= self.lo && *v <= self.hi)
            .collect()
    }
}

/// The range used when there is nothing to fit: [0, 1], or [1, 10] on a log axis.
pub(crate) fn default_range(log: bool) -> (f64, f64) {
    if log {
        (1.0, 10.0)
    } else {
        (0.0, 1.0)
    }
}

/// The padded range of the usable `values`: extended by 5 % of the span on each side (in
/// log₁₀ on a log axis); a degenerate range (all values equal, v) is widened to v ± 0.1|v|
/// (± 1 for v = 0), or v/2 … 2v on a log axis. `None` when no value is usable.
pub(crate) fn auto_range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if log {
        let (l0, l1) = (lo.log10(), hi.log10());
        let pad = if l1 > l0 {
            PAD_FRACTION * (l1 - l0)
        } else {
            2f64.log10()
        };
        return Some((10f64.powf(l0 - pad), 10f64.powf(l1 + pad)));
    }
    // Halve before subtracting so that spans near f64::MAX do not overflow.
    let half_span = hi / 2.0 - lo / 2.0;
    let pad = if half_span > 0.0 {
        2.0 * PAD_FRACTION * half_span
    } else if lo != 0.0 {
        0.1 * lo.abs()
    } else {
        1.0
    };
    let (a, b) = (lo - pad, hi + pad);
    if a.is_finite() && b.is_finite() && (b / 2.0 - a / 2.0).is_finite() {
        Some((a, b))
    } else {
        Some((lo.max(-f64::MAX / 4.0), hi.min(f64::MAX / 4.0)))
    }
}

/// "Nice" ticks k·step inside [lo, hi] with step = {1, 2, 2.5, 5}·10ᵖ the smallest giving at
/// most `max` ticks. Each tick is computed as an integer times an exact power of ten so that
/// 0.3 is the double nearest 0.3, not 3 × 0.1.
fn linear_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let span = hi / 2.0 - lo / 2.0;
    let raw = 2.0 * span / max as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return vec![lo, hi];
    }
    let p = raw.log10().floor() as i32;
    for &m in &[10i64, 20, 25, 50, 100] {
        // step = m · 10^(p−1)
        let q = p - 1;
        let unit = 10f64.powi(q.abs());
        let step = if q < 0 {
            m as f64 / unit
        } else {
            m as f64 * unit
        };
        let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
        if !(k0.is_finite() && k1.is_finite()) || k1 - k0 + 1.0 > max as f64 {
            continue;
        }
        // k·m in floating point: exact while below 2⁵³, and it cannot overflow.
        let count = (k1 - k0 + 1.0).max(0.0) as usize;
        return (0..count)
            .map(|i| {
                let n = (k0 + i as f64) * m as f64;
                if q < 0 {
                    n / unit
                } else {
                    n * unit
                }
            })
            .map(|v| if v == 0.0 { 0.0 } else { v })
            .collect();
    }
    vec![lo, hi]
}

/// Ticks on a log axis: the decades inside [lo, hi] (every n-th one if there are more than
/// `max`); for a short range, the 1-2-5 (then 1…9) multiples of each decade; for a range
/// shorter than that, linear ticks.
fn log_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |mults: &[f64]| -> Vec<f64> {
        (e0..=e1)
            .flat_map(|e| mults.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| *v >= lo * (1.0 - 1e-12) && *v <= hi * (1.0 + 1e-12))
            .collect()
    };
    let decades = inside(&[1.0]);
    if decades.len() >= 3 {
        let stride = decades.len().div_ceil(max);
        return decades.into_iter().step_by(stride).collect();
    }
    for mults in [
        &[1.0, 2.0, 5.0][..],
        &[1.0, 2.0, 3.0, 5.0][..],
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0][..],
    ] {
        let t = inside(mults);
        if t.len() >= 3 && t.len() <= max {
            return t;
        }
        if t.len() > max {
            // Too many at this density: the previous, sparser set is the best there is.
            break;
        }
    }
    let t = inside(&[1.0, 2.0, 5.0]);
    if t.len() >= 2 && t.len() <= max {
        t
    } else {
        linear_ticks(lo, hi, max)
    }
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = self.fraction(*value);
        let p = limit.0 as f64 + t * (limit.1 - limit.0) as f64;
        // Callers clip to the range before drawing; this only guards against casts of
        // NaN (→ 0) or huge values (saturating) producing nonsense far outside.
        if p.is_nan() {
            limit.0
        } else {
            p.clamp(-1e7, 1e7).round() as i32
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match hint.weight() {
            KeyPointWeight::Bold => self.ticks(hint.max_num_points()),
            KeyPointWeight::Any => self.minor_ticks(),
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Axis {
    fn format_ext(&self, value: &f64) -> String {
        self.label(*value)
    }
}

/// Checks an optional fixed range option: finite, increasing, and positive on a log axis.
pub(crate) fn validate_range(
    name: &'static str,
    range: Option<(f64, f64)>,
    log: bool,
) -> Result<(), InvalidOption> {
    let Some((lo, hi)) = range else { return Ok(()) };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(InvalidOption {
            name,
            reason: format!("({lo}, {hi}) must be finite with low < high"),
        });
    }
    if log && lo <= 0.0 {
        return Err(InvalidOption {
            name,
            reason: format!("({lo}, {hi}) must be positive on a logarithmic axis"),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_range_pads_and_skips_unusable_values() {
        let (lo, hi) = auto_range([0.0, f64::NAN, 1.0, f64::INFINITY].into_iter(), false).unwrap();
        assert_eq!((lo, hi), (-0.05, 1.05));
        // On a log axis, non-positive values cannot be placed and are ignored.
        let (lo, hi) = auto_range([-1.0, 0.0, 10.0, 1000.0].into_iter(), true).unwrap();
        // 5 % of two decades is 0.1 decade on each side.
        assert!((lo.log10() - 0.9).abs() < 1e-12 && (hi.log10() - 3.1).abs() < 1e-12);
        assert_eq!(auto_range([f64::NAN, -2.0].into_iter(), true), None);
        assert_eq!(auto_range(std::iter::empty(), false), None);
    }

    #[test]
    fn degenerate_ranges_are_widened() {
        assert_eq!(auto_range([2.0, 2.0].into_iter(), false), Some((1.8, 2.2)));
        assert_eq!(auto_range([0.0].into_iter(), false), Some((-1.0, 1.0)));
        let (lo, hi) = auto_range([5.0].into_iter(), true).unwrap();
        assert!((lo - 2.5).abs() < 1e-12 && (hi - 10.0).abs() < 1e-12);
        let a = Axis::new(3.0, 3.0, false);
        assert!(a.lo() < 3.0 && a.hi() > 3.0);
        let a = Axis::new(-1.0, 0.0, true);
        assert!(a.lo() > 0.0 && a.lo() < a.hi());
    }

    #[test]
    fn extreme_values_give_a_finite_range() {
        let (lo, hi) = auto_range([-f64::MAX, f64::MAX].into_iter(), false).unwrap();
        assert!(lo.is_finite() && hi.is_finite() && lo < hi);
        let a = Axis::new(lo, hi, false);
        assert!(a.ticks(8).iter().all(|t| t.is_finite()));
    }

    #[test]
    fn linear_ticks_are_nice_and_inside() {
        let a = Axis::new(-0.05, 1.05, false);
        assert_eq!(a.ticks(6), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        let a = Axis::new(-0.5, 63.5, false);
        assert_eq!(a.ticks(8), vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
        let t = Axis::new(0.0, 1.0, false).ticks(5);
        assert_eq!(t, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn integer_axes_tick_only_integers() {
        let a = Axis::new(-0.5, 3.5, false).with_integer_ticks();
        assert_eq!(a.ticks(8), vec![0.0, 1.0, 2.0, 3.0]);
        let a = Axis::new(-0.5, 40.5, false).with_integer_ticks();
        assert!(a.ticks(6).iter().all(|t| t.fract() == 0.0));
    }

    #[test]
    fn log_ticks_use_decades_or_their_multiples() {
        let a = Axis::new(1e-3, 1e3, true);
        assert_eq!(a.ticks(10).len(), 7);
        // The paper's mass range: 3×10¹³ … 10¹⁵ spans 1.5 decades.
        let t = Axis::new(2.5e13, 1.2e15, true).ticks(10);
        assert!(t.len() >= 3 && t.len() <= 10, "{t:?}");
        assert!(t.contains(&1e14) && t.contains(&1e15));
        assert!(t.iter().all(|v| (2.5e13..=1.2e15).contains(v)));
        // A range narrower than a factor 2 falls back to linear ticks.
        let t = Axis::new(0.5, 0.6, true).ticks(6);
        assert!(
            t.len() >= 2 && t.iter().all(|v| (0.5..=0.6).contains(v)),
            "{t:?}"
        );
    }

    #[test]
    fn fraction_and_value_at_are_inverse() {
        for a in [Axis::new(-2.0, 3.0, false), Axis::new(1e-2, 1e4, true)] {
            for t in [0.0, 0.25, 0.5, 1.0] {
                // Round trip through exp/ln: relative error a few ulps of ln(hi/lo).
                assert!((a.fraction(a.value_at(t)) - t).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn map_never_panics_on_unplaceable_values() {
        let a = Axis::new(1.0, 10.0, true);
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e300] {
            let _ = a.map(&v, (0, 100));
        }
        assert_eq!(a.map(&1.0, (0, 100)), 0);
        assert_eq!(a.map(&10.0, (0, 100)), 100);
    }
}
