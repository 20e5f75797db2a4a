//! Contour levels of ClumpFind (`docs/methods/clumpfind.md` §4).

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Largest number of contour levels accepted (`docs/methods/clumpfind.md` §3): beyond this the
/// spacing is almost certainly a unit mistake, and the level table alone would take 80 MB.
pub const MAX_LEVELS: usize = 10_000_000;

/// The contour levels ClumpFind descends through.
///
/// In TOML: `levels = { linear = { tlow = 1.0, delta = 1.0 } }` or
/// `levels = { explicit = [9.0, 5.0, 1.0] }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Levels {
    /// Evenly spaced levels `T_low, T_low + ΔT, T_low + ΔT + ΔT, …` up to the data maximum.
    Linear {
        /// Lowest level T_low (data units).
        tlow: f64,
        /// Spacing ΔT > 0 (data units).
        delta: f64,
    },
    /// An explicit list, in any order; it is sorted into descending order and duplicates are
    /// removed. The lowest entry is T_low.
    Explicit(Vec<f64>),
}

impl Levels {
    /// Checks the configuration: ΔT finite and > 0, T_low finite; explicit levels non-empty,
    /// finite and at most [`MAX_LEVELS`].
    pub fn validate(&self) -> Result<()> {
        match self {
            Levels::Linear { tlow, delta } => {
                if !tlow.is_finite() {
                    return Err(Error::param("levels.tlow", tlow, "must be finite"));
                }
                if !(delta.is_finite() && *delta > 0.0) {
                    return Err(Error::param(
                        "levels.delta",
                        delta,
                        "must be finite and > 0 (level spacing in data units)",
                    ));
                }
            }
            Levels::Explicit(list) => {
                if list.is_empty() {
                    return Err(Error::param(
                        "levels.explicit",
                        "[]",
                        "needs at least one level",
                    ));
                }
                if let Some(bad) = list.iter().find(|l| !l.is_finite()) {
                    return Err(Error::param(
                        "levels.explicit",
                        bad,
                        "every level must be finite",
                    ));
                }
                if list.len() > MAX_LEVELS {
                    return Err(Error::param(
                        "levels.explicit",
                        format!("{} levels", list.len()),
                        "at most 10^7 levels",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The lowest level T_low (`Linear`: `tlow`; `Explicit`: the smallest entry). Assumes
    /// [`Levels::validate`] passed.
    pub fn lowest(&self) -> f64 {
        match self {
            Levels::Linear { tlow, .. } => *tlow,
            Levels::Explicit(list) => list.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    /// The levels for data whose largest valid value is `vmax`, highest first:
    /// L\[0\] > L\[1\] > … > L\[K−1\] = T_low.
    ///
    /// `Linear`: K = ⌊(vmax − T_low)/ΔT⌋ + 1, built **by repeated addition** from T_low
    /// (L\[K−1\] = T_low, L\[k−1\] = L\[k\] + ΔT), as CUPID does; T_low + kΔT can differ by one
    /// ulp and flip pixels lying exactly on a level (`docs/methods/clumpfind.md` §4). Empty when
    /// vmax < T_low. Error if K would exceed [`MAX_LEVELS`].
    ///
    /// `Explicit`: sorted descending, duplicates removed (levels above `vmax` are kept; they
    /// select no pixel).
    pub fn descending(&self, vmax: f64) -> Result<Vec<f64>> {
        let mut asc = self.ascending(vmax)?;
        asc.reverse();
        Ok(asc)
    }

    /// As [`Levels::descending`] but lowest first (A\[0\] = T_low), the order in which linear
    /// levels are built.
    pub fn ascending(&self, vmax: f64) -> Result<Vec<f64>> {
        self.validate()?;
        match self {
            Levels::Linear { tlow, delta } => {
                if vmax.is_nan() || vmax < *tlow {
                    return Ok(Vec::new());
                }
                let kf = ((vmax - tlow) / delta).floor() + 1.0;
                if kf > MAX_LEVELS as f64 {
                    return Err(Error::param(
                        "levels.delta",
                        delta,
                        &format!(
                            "gives {kf:e} levels between T_low = {tlow} and the data maximum \
                             {vmax}; at most 10^7 are allowed"
                        ),
                    ));
                }
                let k = kf as usize;
                let mut asc = Vec::with_capacity(k);
                let mut level = *tlow;
                for _ in 0..k {
                    asc.push(level);
                    level += delta;
                }
                Ok(asc)
            }
            Levels::Explicit(list) => {
                let mut asc = list.clone();
                asc.sort_by(f64::total_cmp);
                asc.dedup();
                Ok(asc)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_level_count_is_floor_of_range_over_spacing_plus_one() {
        let l = Levels::Linear {
            tlow: 1.0,
            delta: 4.0,
        };
        // (10 − 1)/4 = 2.25 → K = 3: levels 9, 5, 1 (the spec's ΔT = 4 case).
        assert_eq!(l.descending(10.0).unwrap(), vec![9.0, 5.0, 1.0]);
        assert!(l.descending(0.5).unwrap().is_empty());
        assert_eq!(l.descending(1.0).unwrap(), vec![1.0]);
    }

    #[test]
    fn linear_levels_are_built_by_repeated_addition() {
        let l = Levels::Linear {
            tlow: 0.1,
            delta: 0.1,
        };
        let asc = l.ascending(3.0).unwrap();
        let mut acc = 0.1;
        for a in &asc {
            assert_eq!(a.to_bits(), f64::to_bits(acc));
            acc += 0.1;
        }
    }

    #[test]
    fn explicit_levels_are_sorted_descending_without_duplicates() {
        let l = Levels::Explicit(vec![1.0, 5.0, 9.0, 5.0]);
        assert_eq!(l.descending(3.0).unwrap(), vec![9.0, 5.0, 1.0]);
        assert_eq!(l.lowest(), 1.0);
    }

    #[test]
    fn invalid_levels_name_the_parameter() {
        for (levels, name) in [
            (
                Levels::Linear {
                    tlow: 0.0,
                    delta: 0.0,
                },
                "levels.delta",
            ),
            (
                Levels::Linear {
                    tlow: 0.0,
                    delta: -1.0,
                },
                "levels.delta",
            ),
            (
                Levels::Linear {
                    tlow: 0.0,
                    delta: f64::NAN,
                },
                "levels.delta",
            ),
            (
                Levels::Linear {
                    tlow: f64::INFINITY,
                    delta: 1.0,
                },
                "levels.tlow",
            ),
            (Levels::Explicit(vec![]), "levels.explicit"),
            (Levels::Explicit(vec![1.0, f64::NAN]), "levels.explicit"),
        ] {
            match levels.validate() {
                Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("expected an error naming {name}, got {other:?}"),
            }
        }
    }

    #[test]
    fn too_many_levels_is_an_error() {
        let l = Levels::Linear {
            tlow: 0.0,
            delta: 1e-9,
        };
        assert!(matches!(
            l.descending(1.0),
            Err(Error::InvalidParameter { name, .. }) if name == "levels.delta"
        ));
    }
}
