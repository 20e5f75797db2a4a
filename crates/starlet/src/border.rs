//! Border rules: how a filter tap that falls outside the grid is mapped back onto it.

use serde::{Deserialize, Serialize};

/// How the à trous filter reads pixels outside `[0, N)` (`docs/methods/reconstruction-2d.md` §1.5).
///
/// | border | index rule for `i < 0` / `i ≥ N` | equivalent |
/// |---|---|---|
/// | `Cont` | clamp to `0` / `N − 1` | numpy `edge`, scipy `nearest` |
/// | `Mirror` | `−i` / `2(N − 1) − i`, then clamp if still outside (reflect once) | scipy `mirror` while offsets < N |
/// | `Periodic` | `i mod N` | numpy/scipy `wrap` |
/// | `Zero` | the value is 0 | scipy `constant` |
/// | `Symmetric` | half-sample reflection, `−1 ↦ 0`, `N ↦ N − 1`, repeated with period 2N | scipy `reflect` |
///
/// Serialised names are lowercase (`"cont"`, `"mirror"`, `"periodic"`, `"zero"`, `"symmetric"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Border {
    /// Clamp to the nearest edge pixel (Sparse2D default, lenspack `starlet2d`; MRLens `Compat`).
    Cont,
    /// Whole-sample reflection about the edge pixel, applied once, then clamped.
    Mirror,
    /// Periodic wrap (MRLens `Clean`, GLIMPSE): exact, uniform noise norms.
    #[default]
    Periodic,
    /// Zero outside the grid.
    Zero,
    /// Half-sample reflection (the edge pixel is repeated), periodic with period 2N.
    Symmetric,
}

impl Border {
    /// The grid index that supplies the value at (possibly outside) index `i` on an axis of
    /// length `n ≥ 1`, or `None` when the value is zero (`Zero` border outside the grid).
    pub fn index(self, i: isize, n: usize) -> Option<usize> {
        let n = n as isize;
        let inside = (0..n).contains(&i);
        let mapped = match self {
            Border::Cont => i.clamp(0, n - 1),
            Border::Mirror => {
                let r = if i < 0 {
                    -i
                } else if i >= n {
                    2 * (n - 1) - i
                } else {
                    i
                };
                r.clamp(0, n - 1)
            }
            Border::Periodic => i.rem_euclid(n),
            Border::Zero => {
                if !inside {
                    return None;
                }
                i
            }
            Border::Symmetric => {
                let m = i.rem_euclid(2 * n);
                if m < n {
                    m
                } else {
                    2 * n - 1 - m
                }
            }
        };
        Some(mapped as usize)
    }

    /// All five borders, for tests and documentation.
    pub const ALL: [Border; 5] = [
        Border::Cont,
        Border::Mirror,
        Border::Periodic,
        Border::Zero,
        Border::Symmetric,
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn border_index_rules_match_the_spec_table() {
        let n = 5;
        // i = -2, -1, 5, 6
        assert_eq!(Border::Cont.index(-2, n), Some(0));
        assert_eq!(Border::Cont.index(6, n), Some(4));
        assert_eq!(Border::Mirror.index(-1, n), Some(1));
        assert_eq!(Border::Mirror.index(-2, n), Some(2));
        assert_eq!(Border::Mirror.index(5, n), Some(3));
        assert_eq!(Border::Mirror.index(6, n), Some(2));
        // reflect once, then clamp
        assert_eq!(Border::Mirror.index(-7, n), Some(4));
        assert_eq!(Border::Mirror.index(12, n), Some(0));
        assert_eq!(Border::Periodic.index(-1, n), Some(4));
        assert_eq!(Border::Periodic.index(7, n), Some(2));
        assert_eq!(Border::Zero.index(-1, n), None);
        assert_eq!(Border::Zero.index(5, n), None);
        assert_eq!(Border::Zero.index(3, n), Some(3));
        assert_eq!(Border::Symmetric.index(-1, n), Some(0));
        assert_eq!(Border::Symmetric.index(-2, n), Some(1));
        assert_eq!(Border::Symmetric.index(5, n), Some(4));
        assert_eq!(Border::Symmetric.index(6, n), Some(3));
        for b in Border::ALL {
            for i in 0..5 {
                assert_eq!(b.index(i, n), Some(i as usize));
            }
        }
    }

    #[test]
    fn border_names_deserialise_lowercase() {
        let b: Border = serde_json::from_str("\"symmetric\"").unwrap();
        assert_eq!(b, Border::Symmetric);
        let b: Border = serde_json::from_str("\"cont\"").unwrap();
        assert_eq!(b, Border::Cont);
        assert!(serde_json::from_str::<Border>("\"wrap\"").is_err());
    }
}
