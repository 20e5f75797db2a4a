//! Building methods and detectors through the study registry (the one place that maps names
//! to constructors, `wlmap_study::registry`), with typed parameter values.

use crate::{Result, SurveyError};
use wlmap_core::Reconstructor;
use wlmap_detect::Detector;
use wlmap_study::registry;

/// A parameter table `{ key = value, … }` plus `key0 = name0` (`"name"` for methods, `"kind"`
/// for detectors).
fn table(key0: &str, name0: &str, params: &[(&str, toml::Value)]) -> toml::Table {
    let mut t = toml::Table::new();
    for (k, v) in params {
        t.insert(k.to_string(), v.clone());
    }
    t.insert(key0.into(), toml::Value::String(name0.into()));
    t
}

/// The reconstructor `name` with `params` (validated by the method).
///
/// Errors: unknown method or parameter, value out of range ([`SurveyError::Registry`]).
pub fn build_method(name: &str, params: &[(&str, toml::Value)]) -> Result<Box<dyn Reconstructor>> {
    registry::build_reconstructor(&table("name", name, params)).map_err(|reason| {
        SurveyError::Registry {
            what: format!("method {name}"),
            reason,
        }
    })
}

/// The detector `kind` with `params` (validated by the detector).
///
/// Errors: unknown detector or parameter, value out of range ([`SurveyError::Registry`]).
pub fn build_detector(kind: &str, params: &[(&str, toml::Value)]) -> Result<Box<dyn Detector>> {
    registry::build_detector(&table("kind", kind, params)).map_err(|reason| SurveyError::Registry {
        what: format!("detector {kind}"),
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_parameter_is_a_registry_error_naming_the_method() {
        let e = build_method("ks", &[("smoothing", toml::Value::Float(1.0))])
            .err()
            .unwrap();
        let msg = e.to_string();
        assert!(matches!(e, SurveyError::Registry { .. }));
        assert!(
            msg.starts_with("method ks: ") && msg.contains("smoothing"),
            "{msg}"
        );
    }

    #[test]
    fn known_method_and_detector_build() {
        let m = build_method("ks", &[("smoothing_arcmin", toml::Value::Float(1.0))]).unwrap();
        assert_eq!(m.name(), "ks");
        let d = build_detector("snr-clumps", &[("k", toml::Value::Float(3.0))]).unwrap();
        assert_eq!(d.name(), "snr-clumps");
    }
}
