//! Detector configuration as written in a study file: `detector = { kind = "clumps", … }`.

use crate::{
    Clumps, ClumpsParams, Detector, SnrClumps, SnrClumpsParams, SupportClumps, SupportClumpsParams,
};
use serde::{Deserialize, Serialize};
use wlmap_core::Result;

/// A detector and its parameters, tagged by `kind` (the [`Detector::name`]). Unknown kinds and
/// unknown keys are deserialisation errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum DetectorSpec {
    /// [`SupportClumps`] (`"support-clumps"`).
    SupportClumps(SupportClumpsParams),
    /// [`Clumps`] (`"clumps"`).
    Clumps(ClumpsParams),
    /// [`SnrClumps`] (`"snr-clumps"`).
    SnrClumps(SnrClumpsParams),
}

impl DetectorSpec {
    /// The registry names, in a stable order.
    pub const KINDS: [&'static str; 3] = ["support-clumps", "clumps", "snr-clumps"];

    /// Validates the parameters and builds the detector.
    pub fn build(&self) -> Result<Box<dyn Detector>> {
        Ok(match self {
            DetectorSpec::SupportClumps(p) => Box::new(SupportClumps::new(p.clone())?),
            DetectorSpec::Clumps(p) => Box::new(Clumps::new(p.clone())?),
            DetectorSpec::SnrClumps(p) => Box::new(SnrClumps::new(p.clone())?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_deserialise_by_kind_with_defaults() {
        let s: DetectorSpec =
            serde_json::from_str(r#"{"kind": "clumps", "min_level": 1.5}"#).unwrap();
        assert_eq!(
            s,
            DetectorSpec::Clumps(ClumpsParams {
                min_level: 1.5,
                ..Default::default()
            })
        );
        let s: DetectorSpec = serde_json::from_str(r#"{"kind": "support-clumps"}"#).unwrap();
        assert_eq!(s.build().unwrap().name(), "support-clumps");
        let s: DetectorSpec = serde_json::from_str(r#"{"kind": "snr-clumps", "k": 4}"#).unwrap();
        let d = s.build().unwrap();
        assert_eq!(d.name(), "snr-clumps");
        assert!(d.parameters().contains(&("k".to_string(), "4".to_string())));
        for kind in DetectorSpec::KINDS {
            let s: DetectorSpec =
                serde_json::from_str(&format!(r#"{{"kind": "{kind}"}}"#)).unwrap();
            assert_eq!(s.build().unwrap().name(), kind);
        }
    }

    #[test]
    fn unknown_kinds_keys_and_bad_values_are_errors() {
        assert!(serde_json::from_str::<DetectorSpec>(r#"{"kind": "peaks"}"#).is_err());
        assert!(
            serde_json::from_str::<DetectorSpec>(r#"{"kind": "clumps", "minlevel": 1}"#).is_err()
        );
        let s: DetectorSpec = serde_json::from_str(r#"{"kind": "clumps", "delta": -1}"#).unwrap();
        assert!(s.build().is_err());
    }
}
