//! Median time per MRLens reconstruction on the paper geometry (64×64, 1′ pixels, 30
//! galaxies/arcmin², σ_e = 0.25), one thread, `scales = 6`, k-sigma at k = 3, for the paper
//! (default), clean and compat presets (and compat with the clean MEM solver).
//!
//! `cargo run --release -p wlmap-mrlens --example bench_mrlens [repeats] [paper|clean|compat|…]`

use std::time::Instant;
use wlmap_core::{Reconstructor, ShearMaps};
use wlmap_mrlens::{MrLens, MrLensParams, Preset};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    // The paper's simulated field: 5×10¹⁴ h⁻¹M☉ at z = 0.35, 30 tomographic bins, shape noise;
    // each reconstruction includes the projection of the 30 bins to 2D.
    let field = FieldSpec::new(0, 5e14, 0.35, (32.0, 32.0)).expect("field");
    let sim = FieldSimulator::new(&SimConfig::paper(), &field).expect("simulator");
    let survey = sim.survey();
    let data: Vec<ShearMaps> = (0..repeats as u64)
        .map(|r| sim.realisation(20150101, r))
        .collect();
    let configs = [
        ("paper", MrLensParams::paper_ksigma(3.0)),
        (
            "clean",
            MrLensParams {
                preset: Preset::Clean,
                ..MrLensParams::paper_ksigma(3.0)
            },
        ),
        (
            "compat",
            MrLensParams {
                preset: Preset::Compat,
                ..MrLensParams::paper_ksigma(3.0)
            },
        ),
        (
            "compat+root_finder",
            MrLensParams {
                preset: Preset::Compat,
                mem_solver: Some(wlmap_mrlens::MemSolver::RootFinder),
                ..MrLensParams::paper_ksigma(3.0)
            },
        ),
    ];
    let only = std::env::args().nth(2);
    for (label, params) in configs {
        if only.as_deref().is_some_and(|o| o != label) {
            continue;
        }
        let plan = MrLens::new(params)
            .expect("params")
            .plan(survey)
            .expect("plan");
        // Warm-up.
        let _ = plan.reconstruct(&data[0]).expect("reconstruct");
        let mut times = Vec::with_capacity(repeats);
        let mut steps = 0.0;
        for d in &data {
            let t = Instant::now();
            let rec = plan.reconstruct(d).expect("reconstruct");
            times.push(t.elapsed().as_secs_f64());
            steps += rec.diagnostic("alpha_steps").unwrap_or(f64::NAN);
        }
        let min = times.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "mrlens {label} 64x64 scales=6 k=3: median {:.3} ms (min {:.3} ms) over {repeats} reconstructions (mean α-search passes {:.1})",
            1e3 * median(times),
            1e3 * min,
            steps / repeats as f64
        );
    }
}
