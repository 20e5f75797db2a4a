//! `--estimate`: time one realisation per method and project the wall time of a study.

use crate::{Study, StudyError};
use std::time::Instant;
use wlmap_core::Dimensionality;
use wlmap_sim::FieldSimulator;

/// Measured cost per realisation and the projected wall time.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// (method label, seconds per reconstruction + detection), median of the timed runs.
    pub per_method: Vec<(String, f64)>,
    /// Seconds to simulate one realisation (noise + projection).
    pub simulation: f64,
    /// Total single-thread seconds for the whole study.
    pub total_cpu_seconds: f64,
    /// Projected wall seconds with `threads` workers (ideal scaling).
    pub wall_seconds: f64,
    /// Threads assumed.
    pub threads: usize,
}

/// Times `repeats` realisations of the first field for every method (median per method) and
/// projects the cost of all tasks. Reconstructions shared by several entries are counted once.
pub fn estimate(study: &Study, repeats: usize, threads: usize) -> Result<Estimate, StudyError> {
    let sim = FieldSimulator::new(&study.sim_config, &study.fields[0])?;
    let repeats = repeats.max(1);
    let seed = study.config.study.seed;
    let median = |mut v: Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let sim_t = median(
        (0..repeats)
            .map(|r| {
                let t = Instant::now();
                let d = sim.realisation(seed, r as u64);
                let p = d.projected();
                std::hint::black_box((&d, &p));
                t.elapsed().as_secs_f64()
            })
            .collect(),
    );
    let data3 = sim.realisation(seed, 0);
    let data2 = data3.projected();
    let mut recon_t = vec![None; study.reconstructors.len()];
    let mut per_method = Vec::new();
    let mut per_real = sim_t;
    for m in &study.methods {
        let pr = &study.reconstructors[m.reconstruction];
        let data = match pr.method.dimensionality() {
            Dimensionality::TwoD => &data2,
            Dimensionality::ThreeD => &data3,
        };
        let mut times = Vec::new();
        let mut first_recon = recon_t[m.reconstruction].is_none();
        let mut rt = Vec::new();
        for _ in 0..repeats {
            let t = Instant::now();
            let rec = pr.plan.reconstruct(data).map_err(|e| StudyError::Method {
                label: m.label.clone(),
                source: e,
            })?;
            let tr = t.elapsed().as_secs_f64();
            m.detector.detect(&rec).map_err(|e| StudyError::Method {
                label: m.label.clone(),
                source: e,
            })?;
            times.push(t.elapsed().as_secs_f64());
            rt.push(tr);
        }
        let total = median(times);
        let recon = median(rt);
        if first_recon {
            recon_t[m.reconstruction] = Some(recon);
            per_real += total;
            first_recon = false;
        } else {
            per_real += total - recon;
        }
        let _ = first_recon;
        per_method.push((m.label.clone(), total));
    }
    let n = (study.fields.len() as u64 * study.config.study.realisations) as f64;
    let total_cpu_seconds = per_real * n;
    let threads = threads.max(1);
    Ok(Estimate {
        per_method,
        simulation: sim_t,
        total_cpu_seconds,
        wall_seconds: total_cpu_seconds / threads as f64,
        threads,
    })
}
