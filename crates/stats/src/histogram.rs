//! Mergeable integer histograms.

use serde::{Deserialize, Serialize};

/// A histogram with `counts.len()` equal bins on [lo, hi); values outside go to
/// `underflow`/`overflow`. Counts are integers, so merging is exact and order-independent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Values below `lo`.
    pub underflow: u64,
    /// Values at or above `hi` (and NaN).
    pub overflow: u64,
}

impl Histogram {
    /// `n` bins on [lo, hi).
    pub fn new(lo: f64, hi: f64, n: usize) -> Self {
        Histogram {
            lo,
            hi,
            counts: vec![0; n],
            underflow: 0,
            overflow: 0,
        }
    }

    /// Bin width.
    pub fn width(&self) -> f64 {
        (self.hi - self.lo) / self.counts.len() as f64
    }

    /// Adds one value (NaN is counted as overflow).
    pub fn add(&mut self, v: f64) {
        let (lo, hi, n) = (self.lo, self.hi, self.counts.len());
        if v < lo {
            self.underflow += 1;
        } else if v >= hi || v.is_nan() {
            self.overflow += 1;
        } else {
            let i = (((v - lo) / (hi - lo)) * n as f64) as usize;
            self.counts[i.min(n - 1)] += 1;
        }
    }

    /// Adds another histogram with the same binning; `false` (and nothing added) otherwise.
    pub fn merge(&mut self, other: &Histogram) -> bool {
        if self.lo != other.lo || self.hi != other.hi || self.counts.len() != other.counts.len() {
            return false;
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.underflow += other.underflow;
        self.overflow += other.overflow;
        true
    }

    /// Total count including under- and overflow.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.underflow + self.overflow
    }

    /// Centre of bin `i`.
    pub fn centre(&self, i: usize) -> f64 {
        self.lo + (i as f64 + 0.5) * self.width()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_land_in_their_bins_and_merging_adds_counts() {
        let mut h = Histogram::new(0.0, 64.0, 64);
        for v in [0.0, 0.5, 31.99, 32.0, 63.999, 64.0, -0.1, f64::NAN] {
            h.add(v);
        }
        assert_eq!(h.counts[0], 2);
        assert_eq!(h.counts[31], 1);
        assert_eq!(h.counts[32], 1);
        assert_eq!(h.counts[63], 1);
        assert_eq!((h.underflow, h.overflow), (1, 2));
        let mut g = Histogram::new(0.0, 64.0, 64);
        assert!(g.merge(&h));
        assert!(g.merge(&h));
        assert_eq!(g.total(), 16);
        assert!(!g.merge(&Histogram::new(0.0, 32.0, 64)));
    }
}
