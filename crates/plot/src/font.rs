//! The embedded font. The bitmap backend renders text with `ab_glyph` from fonts registered
//! at run time, so figures need no system fonts or fontconfig: DejaVu Sans (regular and bold,
//! which cover Greek letters, `×`, `☉` and superscript digits) is compiled into the binary and
//! registered once under the family name `"sans-serif"` before the first figure is drawn.

use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers DejaVu Sans as `"sans-serif"` (normal and bold) exactly once per process;
/// returns whether the registration succeeded. Thread-safe: concurrent callers wait for the
/// first registration.
pub(crate) fn ensure_font() -> bool {
    *REGISTERED.get_or_init(|| {
        register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold()).is_ok()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_font_registers_and_is_idempotent() {
        assert!(ensure_font());
        assert!(ensure_font());
    }
}
