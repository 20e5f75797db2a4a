//! Parameter documentation shared by methods and detectors.

/// One parameter of a method or detector, as listed by `wlmap methods`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDoc {
    /// Key as written in `--set key=value` and TOML.
    pub name: &'static str,
    /// Default value, formatted.
    pub default: String,
    /// Unit (`""` for dimensionless).
    pub unit: &'static str,
    /// One-line description with the valid range.
    pub help: &'static str,
}
