//! Times ClumpFind on study-sized inputs: a 64 × 64 κ-like map and a 64 × 64 × 20 δ-like cube,
//! each a cluster-like blob on Gaussian noise, and a worst case where every voxel is above
//! T_low with 100 levels.
//!
//! Run with `cargo run --release -p wlmap-detect --example clumpfind_speed [FILTER]`; FILTER
//! (optional) keeps the cases whose label contains it, e.g. `2D` or `Apj`.

use ndarray::{Array2, Array3};
use std::time::Instant;
use wlmap_detect::{clumpfind_2d, clumpfind_3d, ClumpFindParams, Levels, Variant};

/// SplitMix64 → standard normal pairs by Box–Muller (deterministic, dependency-free noise for
/// timing only).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

fn time<F: FnMut() -> usize>(label: &str, reps: usize, mut f: F) {
    // An optional argument selects the cases whose label contains it.
    if let Some(filter) = std::env::args().nth(1) {
        if !label.contains(&filter) {
            return;
        }
    }
    let mut n = f(); // warm-up
    let t = Instant::now();
    for _ in 0..reps {
        n = f();
    }
    let per = t.elapsed().as_secs_f64() / reps as f64;
    println!("{label:<58} {:>9.1} µs/call ({n} clumps)", per * 1e6);
}

fn main() {
    let mut rng = Noise(20150101);
    let map = Array2::from_shape_fn((64, 64), |(y, x)| {
        let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2);
        5.0 * (-r2 / 8.0).exp() + rng.normal()
    });
    let cube = Array3::from_shape_fn((20, 64, 64), |(p, y, x)| {
        let r2 = (x as f64 - 32.0).powi(2) + (y as f64 - 32.0).powi(2) + (p as f64 - 6.0).powi(2);
        6.0 * (-r2 / 8.0).exp() + 0.5 * rng.normal()
    });

    for variant in [Variant::Idl, Variant::Apj] {
        let mut p2 = ClumpFindParams::new(
            Levels::Linear {
                tlow: 2.0,
                delta: 1.0,
            },
            5,
        );
        p2.variant = variant;
        time(
            &format!("2D 64x64, noise σ=1, T_low=2σ, ΔT=σ, {variant:?}"),
            2000,
            || clumpfind_2d(map.view(), None, &p2).unwrap().clumps.len(),
        );
        let mut p3 = ClumpFindParams::new(
            Levels::Linear {
                tlow: 1.0,
                delta: 1.0,
            },
            6,
        );
        p3.variant = variant;
        time(
            &format!("3D 64x64x20, noise σ=0.5, δ_min=1, ΔT=1, {variant:?}"),
            300,
            || clumpfind_3d(cube.view(), None, &p3).unwrap().clumps.len(),
        );
        // Worst case: every voxel processed, 100 levels.
        let lo = cube.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = cube.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut pw = ClumpFindParams::new(
            Levels::Linear {
                tlow: lo,
                delta: (hi - lo) / 99.0,
            },
            6,
        );
        pw.variant = variant;
        pw.centroid_weight = wlmap_detect::CentroidWeight::BackgroundSubtracted;
        time(
            &format!("3D 64x64x20, all voxels ≥ T_low, 100 levels, {variant:?}"),
            100,
            || clumpfind_3d(cube.view(), None, &pw).unwrap().clumps.len(),
        );
    }
}
