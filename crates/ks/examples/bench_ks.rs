//! Median time per KS + Gaussian reconstruction on the paper geometry (64 × 64, one thread).
//!
//! `cargo run --release -p wlmap-ks --example bench_ks`

use std::time::Instant;

use wlmap_core::{Reconstructor, ShearMaps};
use wlmap_ks::{KsGaussian, KsParams, NyquistPolicy, SmoothBorder};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

/// Median wall time in µs of `n` calls of `f` after `n / 10` warm-up calls.
fn median_us(n: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..n / 10 {
        f();
    }
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[n / 2]
}

fn main() -> wlmap_core::Result<()> {
    let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(51)?)?;
    let tomographic: ShearMaps = sim.realisation(1, 0);
    let projected = tomographic.projected();
    for (label, params) in [
        ("default (complex, periodic, σ = 2′)", KsParams::default()),
        (
            "zero_p2 + symmetric",
            KsParams {
                nyquist: NyquistPolicy::ZeroP2,
                border: SmoothBorder::Symmetric,
                ..KsParams::default()
            },
        ),
    ] {
        let plan = KsGaussian::new(params)?.plan(sim.survey())?;
        let t2d = median_us(5000, || {
            std::hint::black_box(plan.reconstruct(&projected).unwrap());
        });
        let t3d = median_us(1000, || {
            std::hint::black_box(plan.reconstruct(&tomographic).unwrap());
        });
        println!(
            "ks {label}: median {t2d:.1} µs per reconstruction (2D input); \
             {t3d:.1} µs from 30-bin input (projection included)"
        );
    }
    Ok(())
}
