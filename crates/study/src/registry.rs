//! The one registry of method names → constructors and detector kinds → constructors, used
//! by the study, the CLI and xtask alike. Adding a method = a crate + one entry here.

use serde::de::DeserializeOwned;
use wlmap_core::{Dimensionality, Documented, ParamDoc, Reconstructor};
use wlmap_detect::Detector;

/// A registered reconstruction method.
pub struct MethodInfo {
    /// Registry name (`name = "…"` in TOML, `--method` on the CLI).
    pub name: &'static str,
    /// One line for `wlmap methods`.
    pub summary: &'static str,
    /// 2D or 3D.
    pub dimensionality: Dimensionality,
    /// Parameter documentation.
    pub params: fn() -> Vec<ParamDoc>,
    /// Builds the method from its parameter table (without the `name` key).
    pub build: fn(&toml::Table) -> Result<Box<dyn Reconstructor>, String>,
}

/// A registered detector.
pub struct DetectorInfo {
    /// Registry kind (`kind = "…"`).
    pub kind: &'static str,
    /// One line for `wlmap methods`.
    pub summary: &'static str,
    /// Parameter documentation.
    pub params: fn() -> Vec<ParamDoc>,
    /// Builds the detector from its parameter table (without the `kind` key).
    pub build: fn(&toml::Table) -> Result<Box<dyn Detector>, String>,
}

/// Deserialises a parameter struct from a TOML table; unknown keys are errors (the structs
/// deny unknown fields), and the message names the key.
pub fn params_from_table<T: DeserializeOwned>(table: &toml::Table) -> Result<T, String> {
    toml::Value::Table(table.clone())
        .try_into::<T>()
        .map_err(|e| e.to_string().trim().replace('\n', " "))
}

macro_rules! method {
    ($name:expr, $summary:expr, $dim:expr, $ty:ty, $params:ty) => {
        MethodInfo {
            name: $name,
            summary: $summary,
            dimensionality: $dim,
            params: <$ty as Documented>::parameter_docs,
            build: |t| {
                let p: $params = params_from_table(t)?;
                <$ty>::new(p)
                    .map(|m| Box::new(m) as Box<dyn Reconstructor>)
                    .map_err(|e| e.to_string())
            },
        }
    };
}

macro_rules! detector {
    ($kind:expr, $summary:expr, $ty:ty, $params:ty) => {
        DetectorInfo {
            kind: $kind,
            summary: $summary,
            params: <$ty as Documented>::parameter_docs,
            build: |t| {
                let p: $params = params_from_table(t)?;
                <$ty>::new(p)
                    .map(|d| Box::new(d) as Box<dyn Detector>)
                    .map_err(|e| e.to_string())
            },
        }
    };
}

/// Every registered method, in the order `wlmap methods` lists them.
pub fn methods() -> Vec<MethodInfo> {
    vec![
        method!(
            "ks",
            "Kaiser–Squires inversion + Gaussian smoothing (2D)",
            Dimensionality::TwoD,
            wlmap_ks::KsGaussian,
            wlmap_ks::KsParams
        ),
        method!(
            "wiener",
            "Wiener filter, direct or iterative (2D)",
            Dimensionality::TwoD,
            wlmap_wiener::Wiener,
            wlmap_wiener::WienerParams
        ),
        method!(
            "mrlens",
            "MRLens: starlet multiscale-entropy filtering with a multiresolution support (2D)",
            Dimensionality::TwoD,
            wlmap_mrlens::MrLens,
            wlmap_mrlens::MrLensParams
        ),
        method!(
            "glimpse",
            "GLIMPSE: sparse 3D density reconstruction on lens planes (support, then fit)",
            Dimensionality::ThreeD,
            wlmap_glimpse::Glimpse,
            wlmap_glimpse::GlimpseParams
        ),
    ]
}

/// Every registered detector.
pub fn detectors() -> Vec<DetectorInfo> {
    vec![
        detector!(
            "support-clumps",
            "MRLens pipeline: ClumpFind on the support-connected map (docs/methods/study.md §1.1)",
            wlmap_detect::SupportClumps,
            wlmap_detect::SupportClumpsParams
        ),
        detector!(
            "clumps",
            "ClumpFind above a fixed minimum level (the paper's 3D rule, δ_min = 1)",
            wlmap_detect::Clumps,
            wlmap_detect::ClumpsParams
        ),
        detector!(
            "snr-clumps",
            "ClumpFind above k × the map's noise σ (for linear filters)",
            wlmap_detect::SnrClumps,
            wlmap_detect::SnrClumpsParams
        ),
    ]
}

/// Splits `{ key = "name", … }` into the name and the remaining parameters.
fn split_name(table: &toml::Table, key: &str) -> Result<(String, toml::Table), String> {
    let mut rest = table.clone();
    let name = match rest.remove(key) {
        Some(toml::Value::String(s)) => s,
        Some(other) => return Err(format!("`{key}` must be a string, got {other}")),
        None => return Err(format!("missing `{key}`")),
    };
    Ok((name, rest))
}

/// Builds a reconstructor from `{ name = "…", parameters… }`.
pub fn build_reconstructor(table: &toml::Table) -> Result<Box<dyn Reconstructor>, String> {
    let (name, rest) = split_name(table, "name")?;
    let all = methods();
    let info = all.iter().find(|m| m.name == name).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|m| m.name).collect();
        format!("unknown method `{name}` (available: {})", names.join(", "))
    })?;
    (info.build)(&rest).map_err(|e| format!("method `{name}`: {e}"))
}

/// Builds a detector from `{ kind = "…", parameters… }`.
pub fn build_detector(table: &toml::Table) -> Result<Box<dyn Detector>, String> {
    let (kind, rest) = split_name(table, "kind")?;
    let all = detectors();
    let info = all.iter().find(|d| d.kind == kind).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|d| d.kind).collect();
        format!(
            "unknown detector `{kind}` (available: {})",
            names.join(", ")
        )
    })?;
    (info.build)(&rest).map_err(|e| format!("detector `{kind}`: {e}"))
}

/// Parses `key=value` assignments (CLI `--set`) into a TOML table: the value is read as a TOML
/// value (number, boolean, string, array), or taken as a plain string if it is not one.
pub fn table_from_assignments(assignments: &[String]) -> Result<toml::Table, String> {
    let mut t = toml::Table::new();
    for a in assignments {
        let (k, v) = a
            .split_once('=')
            .ok_or_else(|| format!("`--set {a}`: expected key=value"))?;
        let k = k.trim();
        if k.is_empty() {
            return Err(format!("`--set {a}`: empty key"));
        }
        let v = v.trim();
        let value = toml::from_str::<toml::Table>(&format!("v = {v}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(v.to_string()));
        t.insert(k.to_string(), value);
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_parse_as_toml_values() {
        let t =
            table_from_assignments(&["k_sigma=3.5".into(), "preset=clean".into(), "n=4".into()])
                .unwrap();
        assert_eq!(t["k_sigma"], toml::Value::Float(3.5));
        assert_eq!(t["preset"], toml::Value::String("clean".into()));
        assert_eq!(t["n"], toml::Value::Integer(4));
        assert!(table_from_assignments(&["oops".into()]).is_err());
    }

    #[test]
    fn unknown_methods_and_detectors_are_named() {
        let mut t = toml::Table::new();
        t.insert("name".into(), toml::Value::String("nosuch".into()));
        let e = build_reconstructor(&t).err().unwrap();
        assert!(
            e.contains("unknown method `nosuch`") && e.contains("ks"),
            "{e}"
        );
        let mut d = toml::Table::new();
        d.insert("kind".into(), toml::Value::String("peaks".into()));
        let e = build_detector(&d).err().unwrap();
        assert!(e.contains("unknown detector `peaks`"), "{e}");
    }
}
