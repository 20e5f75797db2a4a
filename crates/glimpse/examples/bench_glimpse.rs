//! Median time per GLIMPSE reconstruction at the paper geometry (64 × 64, 30 bins, 20 lens
//! planes, 6 scales, k = 4), one thread, with a breakdown into the fixed costs
//! (`cargo run --release -p wlmap-glimpse --example bench_glimpse`).

#[path = "../tests/common/mod.rs"]
mod common;

use ndarray::{Array3, Axis};
use std::time::Instant;
use wlmap_core::{Plan, ShearMaps};
use wlmap_glimpse::{complex_shear, normal_apply_fast, Glimpse, GlimpseParams};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn time_ms(mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let survey = common::paper_survey();
    let t = Instant::now();
    let plan = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan_glimpse(survey)
        .unwrap();
    println!("plan: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let reps = 41;
    println!("case                          median_ms  min_ms  rounds atoms active fit_iter");
    let cases: Vec<(&str, Option<(f64, f64)>)> = vec![
        ("noise only", None),
        ("field 48 (2e14, z=0.35)+noise", Some((2e14, 0.35))),
        ("field 53 (7e14, z=0.35)+noise", Some((7e14, 0.35))),
        ("field 28 (7e14, z=0.15)+noise", Some((7e14, 0.15))),
    ];
    for (name, field) in cases {
        let signal = field.map(|(m, z)| common::cluster_shear(survey, m, z));
        let data: Vec<ShearMaps> = (0..reps)
            .map(|r| {
                let n = common::noise(survey, 5000 + r as u64);
                match &signal {
                    Some(s) => common::add(s, &n),
                    None => n,
                }
            })
            .collect();
        let mut times = Vec::new();
        let mut diag = (0.0, 0.0, 0.0, 0.0);
        for d in &data {
            let mut rec = None;
            times.push(time_ms(|| rec = Some(plan.reconstruct(d).unwrap())));
            let rec = rec.unwrap();
            let g = |k: &str| rec.diagnostic(k).unwrap();
            diag.0 += g("rounds");
            diag.1 += g("atoms");
            diag.2 += g("active_atoms");
            diag.3 += g("fit_iterations");
        }
        let n = reps as f64;
        let min = times.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "{name:<30} {:>8.2} {:>7.2}  {:>6.2} {:>5.0} {:>6.1} {:>8.1}",
            median(times),
            min,
            diag.0 / n,
            diag.1 / n,
            diag.2 / n,
            diag.3 / n
        );
    }

    // Fixed costs, per reconstruction.
    let data = common::noise(survey, 1);
    let gamma = complex_shear(&data);
    let op = plan.fft_operator();
    let mut ws = op.workspace();
    let mut b = Array3::<f64>::zeros((20, 64, 64));
    let t_b = median(
        (0..reps)
            .map(|_| {
                time_ms(|| {
                    op.adjoint(gamma.view(), b.view_mut(), true, &mut ws)
                        .unwrap()
                })
            })
            .collect(),
    );
    let st = wlmap_starlet::Starlet::new(
        64,
        64,
        6,
        wlmap_starlet::Border::Periodic,
        wlmap_starlet::Generation::First,
    )
    .unwrap();
    let mut sws = st.workspace();
    let mut coeffs = Array3::<f64>::zeros((6, 64, 64));
    let t_an = median(
        (0..reps)
            .map(|_| {
                time_ms(|| {
                    for l in 0..20 {
                        st.analysis_into(b.index_axis(Axis(0), l), coeffs.view_mut(), &mut sws)
                            .unwrap();
                    }
                })
            })
            .collect(),
    );
    let mut out = vec![0.0; 20 * 4096];
    let bs = b.as_slice().unwrap().to_vec();
    let t_m = median(
        (0..reps)
            .map(|_| time_ms(|| normal_apply_fast(plan.line_of_sight(), 4096, &bs, &mut out)))
            .collect(),
    );
    // Flop counts (5 N log2 N per complex FFT of N = 4096 points; real multiply–add = 2).
    let fft = 5.0 * 4096.0 * 12.0;
    let f_b = 30.0 * (2.0 * fft + 6.0 * 4096.0 + 2.0 * 4096.0) + 30.0 * 20.0 * 2.0 * 4096.0;
    let f_an = 20.0 * 5.0 * 19.0 * 4096.0;
    let f_m = 20.0 * 20.0 * 2.0 * 4096.0;
    println!("component                       median_ms  Mflop  Gflop/s");
    println!(
        "b = R†Wγ (30 KS + mixing)       {t_b:>8.3} {:>6.2} {:>7.2}",
        f_b / 1e6,
        f_b / t_b / 1e6
    );
    println!(
        "20 starlet analyses (one test)  {t_an:>8.3} {:>6.2} {:>7.2}",
        f_an / 1e6,
        f_an / t_an / 1e6
    );
    println!(
        "M(δ−δ̄), 20 dense planes         {t_m:>8.3} {:>6.2} {:>7.2}",
        f_m / 1e6,
        f_m / t_m / 1e6
    );
}
