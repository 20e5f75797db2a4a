//! The two generations of the starlet transform.

use serde::{Deserialize, Serialize};

/// Which starlet (`docs/methods/reconstruction-2d.md` §1.2–§1.3). Serialised as `"first"` /
/// `"second"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Generation {
    /// `c_{j+1} = H_j c_j`, `w_j = c_j − c_{j+1}`; exact inverse `c_J + Σ_j w_j`
    /// (MRLens, GLIMPSE).
    #[default]
    First,
    /// `c_{j+1} = H_j c_j`, `w_j = c_j − H_j c_{j+1}` (band filter `δ − h_j * h_j`); exact inverse
    /// by the recursion `c ← H_j c + w_j` (Starck, Fadili & Murtagh 2007).
    Second,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generation_names_deserialise_lowercase() {
        let g: Generation = serde_json::from_str("\"second\"").unwrap();
        assert_eq!(g, Generation::Second);
        assert_eq!(
            serde_json::to_string(&Generation::First).unwrap(),
            "\"first\""
        );
    }
}
