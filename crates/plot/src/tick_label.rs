//! Tick-label text: plain decimals for ordinary magnitudes, `m×10ᵉ` otherwise.

/// Magnitudes in [`PLAIN_MIN`, `PLAIN_MAX`) are written as plain decimals.
const PLAIN_MIN: f64 = 1e-3;
const PLAIN_MAX: f64 = 1e5;

/// Whether the labels of an axis over [lo, hi] are all written as `m×10ᵉ`: on a log axis
/// when the range leaves [10⁻³, 10⁵), on a linear axis when its largest magnitude does.
/// One style per axis keeps `0.1, 0.01, 10⁻³` from mixing.
pub(crate) fn axis_uses_powers(lo: f64, hi: f64, log: bool) -> bool {
    if log {
        lo < PLAIN_MIN || hi >= PLAIN_MAX
    } else {
        let m = lo.abs().max(hi.abs());
        !(PLAIN_MIN..PLAIN_MAX).contains(&m)
    }
}

/// Formats a tick value for an axis label.
///
/// Zero is `0`; unless `powers` is set, magnitudes in [10⁻³, 10⁵) are plain decimals with
/// trailing zeros removed (`0.25`, `3`, `1500`); others are `m×10ᵉ` with up to four
/// mantissa decimals, and with `bare_decades` an exact power of ten is written `10ᵉ` (the
/// convention on log axes). Non-finite values are written as Rust prints them (`NaN`).
pub(crate) fn format_tick(v: f64, bare_decades: bool, powers: bool) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if !powers && (PLAIN_MIN..PLAIN_MAX).contains(&a) {
        // Ten decimals hide the last-bit noise of tick arithmetic (k·step) at these
        // magnitudes while keeping every digit a 1-2-5 tick can have.
        return trim_decimal(format!("{v:.10}"));
    }
    let mut e = a.log10().floor() as i32;
    let mut m = trim_decimal(format!("{:.4}", v / 10f64.powi(e)));
    // Rounding may carry the mantissa to ±10 (e.g. 9.99996 → 10).
    if m == "10" || m == "-10" {
        e += 1;
        m = if v < 0.0 { "-1".into() } else { "1".into() };
    }
    let exp = superscript(e);
    match (bare_decades, m.as_str()) {
        (true, "1") => format!("10{exp}"),
        (true, "-1") => format!("-10{exp}"),
        _ => format!("{m}×10{exp}"),
    }
}

fn trim_decimal(s: String) -> String {
    if !s.contains('.') {
        return s;
    }
    let t = s.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".to_string()
    } else {
        t.to_string()
    }
}

/// An integer in Unicode superscript digits (`-13` → `⁻¹³`).
pub(crate) fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A number with `sig` significant digits for annotations (legend entries such as a fitted
/// μ and σ), in the same plain / `m×10ᵉ` style as the ticks.
pub(crate) fn format_significant(v: f64, sig: usize) -> String {
    if !v.is_finite() || v == 0.0 {
        return format_tick(v, false, false);
    }
    let e = v.abs().log10().floor() as i32;
    let decimals = (sig as i32 - 1 - e).max(0) as usize;
    let a = v.abs();
    if (PLAIN_MIN..PLAIN_MAX).contains(&a) {
        trim_decimal(format!("{v:.decimals$}"))
    } else {
        let m = trim_decimal(format!("{:.*}", sig.saturating_sub(1), v / 10f64.powi(e)));
        format!("{m}×10{}", superscript(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_ticks_hide_arithmetic_noise() {
        assert_eq!(format_tick(3.0 * 0.1, false, false), "0.3");
        assert_eq!(format_tick(0.25, false, false), "0.25");
        assert_eq!(format_tick(-0.0, false, false), "0");
        assert_eq!(format_tick(1500.0, false, false), "1500");
        assert_eq!(format_tick(-2.5, false, false), "-2.5");
    }

    #[test]
    fn one_label_style_per_axis() {
        assert!(axis_uses_powers(1e-6, 0.5, true));
        assert!(!axis_uses_powers(0.02, 2.0, true));
        assert!(axis_uses_powers(0.0, 2e14, false));
        assert!(!axis_uses_powers(-0.05, 1.05, false));
        assert_eq!(format_tick(0.1, true, true), "10⁻¹");
        assert_eq!(format_tick(0.0, true, true), "0");
    }

    #[test]
    fn large_and_small_ticks_use_powers_of_ten() {
        assert_eq!(format_tick(3e13, true, false), "3×10¹³");
        assert_eq!(format_tick(1e14, true, false), "10¹⁴");
        assert_eq!(format_tick(1e14, false, false), "1×10¹⁴");
        assert_eq!(format_tick(2.5e-4, false, false), "2.5×10⁻⁴");
        assert_eq!(format_tick(9.999_999_9e13, true, false), "10¹⁴");
        assert_eq!(format_tick(f64::NAN, false, false), "NaN");
    }

    #[test]
    fn significant_digits_round_as_requested() {
        assert_eq!(format_significant(0.78123, 3), "0.781");
        assert_eq!(format_significant(2.1, 3), "2.1");
        assert_eq!(format_significant(123456.0, 3), "1.23×10⁵");
    }
}
