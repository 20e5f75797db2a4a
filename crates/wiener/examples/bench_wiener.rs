//! Median time per Wiener reconstruction on the paper geometry (64 × 64, one thread).
//!
//! `cargo run --release -p wlmap-wiener --example bench_wiener`

use std::time::Instant;

use ndarray::Array3;
use wlmap_core::{NoiseSigma, Reconstructor, ShearMaps};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};
use wlmap_wiener::{SpectrumSource, Wiener, WienerMode, WienerParams};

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
    let data = sim.realisation(1, 0).projected();
    let sigma = data
        .homogeneous_sigma()
        .expect("expected counts: homogeneous noise")[0];
    // The same data with a masked 8 × 8 block (per-pixel noise → iterative solver).
    let sig = Array3::from_shape_fn((1, 64, 64), |(_, y, x)| {
        if (10..18).contains(&y) && (40..48).contains(&x) {
            f64::INFINITY
        } else {
            sigma
        }
    });
    let masked = ShearMaps::new(
        data.gamma1.clone(),
        data.gamma2.clone(),
        NoiseSigma::PerPixel(sig),
    )?;
    let flat = WienerParams {
        spectrum: SpectrumSource::Flat,
        flat_amplitude: Some(sigma * sigma),
        ..WienerParams::default()
    };
    let theory = WienerParams {
        spectrum: SpectrumSource::Theory,
        ..WienerParams::default()
    };
    for (label, params, input) in [
        (
            "direct, estimated spectrum (default)",
            WienerParams::default(),
            &data,
        ),
        ("direct, flat spectrum", flat.clone(), &data),
        ("direct, theory spectrum", theory.clone(), &data),
        (
            "iterative (12 it.), flat, masked",
            WienerParams {
                mode: WienerMode::Iterative,
                ..flat
            },
            &masked,
        ),
        (
            "iterative (12 it.), estimated, masked",
            WienerParams::default(),
            &masked,
        ),
    ] {
        let t_plan = Instant::now();
        let plan = Wiener::new(params)?.plan(sim.survey())?;
        let plan_ms = t_plan.elapsed().as_secs_f64() * 1e3;
        let t = median_us(3000, || {
            std::hint::black_box(plan.reconstruct(input).unwrap());
        });
        println!("wiener {label}: median {t:.1} µs per reconstruction (plan {plan_ms:.1} ms)");
    }
    Ok(())
}
