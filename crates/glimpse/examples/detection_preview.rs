//! A rough preview of detection behaviour (not the study's detector): 26-connected
//! components of δ ≥ 1, density-weighted centroids, "true" if the centroid lies in
//! 30 ≤ x, y ≤ 34, false ones within 4 pixels of an edge discarded (`docs/methods/study.md` §1.2).
//! `cargo run --release -p wlmap-glimpse --example detection_preview [realisations]`

#[path = "../tests/common/mod.rs"]
mod common;

use wlmap_core::{Reconstruction, Reconstructor};
use wlmap_glimpse::{Glimpse, GlimpseParams};

/// (true detections, false detections, redshift planes of the true ones).
fn detect(rec: &Reconstruction) -> (usize, usize, Vec<f64>) {
    let (nl, ny, nx) = rec.map.dim();
    let mut label = vec![usize::MAX; nl * ny * nx];
    let idx = |l: usize, y: usize, x: usize| (l * ny + y) * nx + x;
    let (mut t, mut f, mut zs) = (0, 0, Vec::new());
    for l0 in 0..nl {
        for y0 in 0..ny {
            for x0 in 0..nx {
                if rec.map[[l0, y0, x0]] < 1.0 || label[idx(l0, y0, x0)] != usize::MAX {
                    continue;
                }
                let mut stack = vec![(l0, y0, x0)];
                label[idx(l0, y0, x0)] = 0;
                let (mut w, mut sx, mut sy, mut sz) = (0.0, 0.0, 0.0, 0.0);
                while let Some((l, y, x)) = stack.pop() {
                    let v = rec.map[[l, y, x]];
                    w += v;
                    sx += v * x as f64;
                    sy += v * y as f64;
                    sz += v * rec.planes[l].z_mid();
                    for dl in -1i64..=1 {
                        for dy in -1i64..=1 {
                            for dx in -1i64..=1 {
                                let (ll, yy, xx) = (l as i64 + dl, y as i64 + dy, x as i64 + dx);
                                if ll < 0
                                    || yy < 0
                                    || xx < 0
                                    || ll >= nl as i64
                                    || yy >= ny as i64
                                    || xx >= nx as i64
                                {
                                    continue;
                                }
                                let (ll, yy, xx) = (ll as usize, yy as usize, xx as usize);
                                if rec.map[[ll, yy, xx]] >= 1.0
                                    && label[idx(ll, yy, xx)] == usize::MAX
                                {
                                    label[idx(ll, yy, xx)] = 0;
                                    stack.push((ll, yy, xx));
                                }
                            }
                        }
                    }
                }
                let (cx, cy) = (sx / w, sy / w);
                if (30.0..=34.0).contains(&cx) && (30.0..=34.0).contains(&cy) {
                    t += 1;
                    zs.push(sz / w);
                } else if (4.0..=59.0).contains(&cx) && (4.0..=59.0).contains(&cy) {
                    f += 1;
                }
            }
        }
    }
    (t, f, zs)
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let survey = common::paper_survey();
    let plan = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan(survey)
        .unwrap();
    println!("field (M, z)          rate  paper  false/rec  mean z_true_det");
    let fields: [(u64, f64, f64, f64); 6] = [
        (0, 0.0, 0.35, 0.0),
        (48, 2e14, 0.35, 0.887),
        (59, 2e14, 0.45, 0.710),
        (79, 3e14, 0.65, 0.634),
        (88, 2e14, 0.75, 0.178),
        (53, 7e14, 0.35, 1.0),
    ];
    let mut all_false = 0usize;
    for (id, m, z, paper) in fields {
        // The noise-only "field" 0 reuses the loop with pure-noise data.
        let s = common::cluster_shear(survey, m.max(1e13), z);
        let (mut det, mut fals, mut zsum, mut zn) = (0, 0, 0.0, 0);
        for r in 0..n {
            let data = if m > 0.0 {
                common::add(&s, &common::noise(survey, 10_000 * id + r))
            } else {
                common::noise(survey, 999_000 + r)
            };
            let rec = plan.reconstruct(&data).unwrap();
            let (t, f, zs) = detect(&rec);
            det += (t > 0) as usize;
            fals += f;
            zsum += zs.iter().sum::<f64>();
            zn += zs.len();
        }
        all_false += fals;
        println!(
            "{id:>3} ({m:.0e}, {z:.2})   {:.3}  {paper:.3}  {:.2}       {:.2}",
            det as f64 / n as f64,
            fals as f64 / n as f64,
            zsum / zn.max(1) as f64
        );
    }
    println!(
        "mean false detections per reconstruction over these fields: {:.2} (paper ≈ 0.78)",
        all_false as f64 / (6 * n) as f64
    );
}
