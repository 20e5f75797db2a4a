//! Per-field GLIMPSE diagnostics that the study report does not tabulate (`docs/results.md` §9):
//! on noise realisations, the detection rate, true clumps per realisation, the mean and standard
//! deviation of the true detections' centroid redshifts, their lens planes, and two mass
//! estimates of the brightest true detection per realisation — the clump mass ρ̄ Σ δ dV over
//! the clump's voxels (against M_vir) and the mass in a 5′ cylinder about the clump's centroid
//! over the planes within ±2 of its centroid plane (against the true projected mass within
//! 5′); with `--noiseless`, the peak voxel, the mass within 5′ of (32, 32) over all planes and
//! the planes that hold any δ.
//!
//! Usage: `cargo run --release -p wlmap-study --example glimpse_fields -- [--fields 53,51,96]
//! [--n 200] [--glimpse "k_sigma=3.63;completion=\"same_plane\""] [--noiseless]
//! [--source-z-max 4]`. Fields are paper ids, ranges `10-14`, `noise` (10⁹ h⁻¹M☉ at z 0.5) or
//! `M@z` (e.g. `7e14@0.35`). Detection as in the study: ClumpFind from δ = 1 in steps of 1,
//! IDL split, 26-connectivity, 6 voxels; true = centroid in the 5 × 5 box about (32, 32).

use ndarray::Axis;
use rayon::prelude::*;
use wlmap_core::{Cosmology, Reconstruction};
use wlmap_cosmo::{Distances, RHO_CRIT0};
use wlmap_detect::{clumpfind_3d, plane_redshift, ClumpFindParams, Levels, Variant};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig, Sources, PAPER_SOURCE_Z_MAX};
use wlmap_study::registry::build_reconstructor;

/// What one realisation gave.
#[derive(Default)]
struct Outcome {
    n_true: usize,
    n_false: usize,
    z_true: Vec<f64>,
    plane_true: Vec<usize>,
    /// (clump mass, 5′ aperture mass) of the brightest true detection.
    mass: Option<(f64, f64)>,
}

/// ρ̄ (χ θ_pix)² Δχ per plane: the mass of one voxel of δ = 1 [h⁻¹M☉].
fn voxel_mass(rec: &Reconstruction, dist: &Distances, pix: f64) -> Vec<f64> {
    let rho = Cosmology::paper().omega_m * RHO_CRIT0;
    rec.planes
        .iter()
        .map(|p| {
            let chi = dist.comoving(p.z_mid());
            rho * (chi * pix).powi(2) * (dist.comoving(p.z_hi) - dist.comoving(p.z_lo))
        })
        .collect()
}

/// Σ over planes `planes` and pixels within `r` of (x, y) of δ × voxel mass.
fn cylinder_mass(
    rec: &Reconstruction,
    vm: &[f64],
    x: f64,
    y: f64,
    r: f64,
    planes: impl Iterator<Item = usize>,
) -> f64 {
    planes
        .map(|l| {
            let s: f64 = rec
                .map
                .index_axis(Axis(0), l)
                .indexed_iter()
                .filter(|((yy, xx), _)| {
                    (*xx as f64 - x).powi(2) + (*yy as f64 - y).powi(2) <= r * r
                })
                .map(|(_, v)| v)
                .sum();
            s * vm[l]
        })
        .sum()
}

fn outcome(rec: &Reconstruction, vm: &[f64]) -> Outcome {
    let mut p = ClumpFindParams::new(
        Levels::Linear {
            tlow: 1.0,
            delta: 1.0,
        },
        6,
    );
    p.variant = Variant::Idl;
    let res = clumpfind_3d(rec.map.view(), None, &p).expect("ClumpFind on a finite cube");
    let mut clump_mass = vec![0.0; res.clumps.len()];
    for ((l, y, x), &lab) in res.labels.indexed_iter() {
        if lab > 0 {
            clump_mass[lab as usize - 1] += rec.map[[l, y, x]] * vm[l];
        }
    }
    let mut o = Outcome::default();
    let n_lp = rec.n_planes();
    for (c, &m) in res.clumps.iter().zip(&clump_mass) {
        let (x, y, pp) = (c.centroid[0], c.centroid[1], c.centroid[2]);
        let inbox = (30.0..=34.0).contains(&x) && (30.0..=34.0).contains(&y);
        let edge = !(4.0..=59.0).contains(&x) || !(4.0..=59.0).contains(&y);
        if inbox {
            o.n_true += 1;
            o.z_true
                .push(plane_redshift(&rec.planes, pp).expect("planes"));
            let lc = pp.round() as usize;
            o.plane_true.push(lc);
            // Clumps come by decreasing peak: the first true one is the brightest.
            if o.mass.is_none() {
                let planes = lc.saturating_sub(2)..(lc + 3).min(n_lp);
                o.mass = Some((m, cylinder_mass(rec, vm, x, y, 5.0, planes)));
            }
        } else if !edge {
            o.n_false += 1;
        }
    }
    o
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |k: &str, d: &str| -> String {
        args.iter()
            .position(|a| a == k)
            .and_then(|i| args.get(i + 1).cloned())
            .unwrap_or_else(|| d.to_string())
    };
    let fields: Vec<String> = get("--fields", "53,51,96")
        .split(',')
        .flat_map(|t| match t.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u32, u32) =
                    (a.parse().expect("field id"), b.parse().expect("field id"));
                (a..=b).map(|i| i.to_string()).collect::<Vec<_>>()
            }
            None => vec![t.to_string()],
        })
        .collect();
    let n_real: u64 = get("--n", "200").parse().expect("--n");
    let extra = get("--glimpse", "");
    let noiseless = args.iter().any(|a| a == "--noiseless");
    let z_src: f64 = get("--source-z-max", &PAPER_SOURCE_Z_MAX.to_string())
        .parse()
        .expect("--source-z-max");
    let table: toml::Table =
        toml::from_str(&format!("name = \"glimpse\"\n{}", extra.replace(';', "\n")))
            .expect("--glimpse: TOML keys");
    let method = build_reconstructor(&table).expect("GLIMPSE parameters");
    let mut cfg = SimConfig::paper();
    if let Sources::Tomographic { nz, .. } = &mut cfg.sources {
        nz.z_max = z_src;
    }
    let dist = Distances::new(&Cosmology::paper()).expect("cosmology");
    let seed = 20150101;
    println!(
        "GLIMPSE {extra:?}, sources to z = {z_src}, {} realisations, seed {seed}",
        if noiseless { 0 } else { n_real }
    );
    if !noiseless {
        println!("field  M  z | rate  true/real  false/map | <z_true> sd(z) | median M_clump/M_vir  M_5'(±2 planes)/M_2D(<5') | true detections per plane");
    }
    for f in &fields {
        let spec = match (f.as_str(), f.split_once('@')) {
            ("noise", _) => FieldSpec::new(1000, 1e9, 0.5, (32.0, 32.0)),
            (_, Some((m, z))) => FieldSpec::new(
                2000,
                m.parse().expect("mass"),
                z.parse().expect("z"),
                (32.0, 32.0),
            ),
            _ => FieldSpec::paper(f.parse().expect("field id")),
        }
        .expect("field");
        let sim = FieldSimulator::new(&cfg, &spec).expect("simulator");
        let survey = sim.survey().clone();
        let plan = method.plan(&survey).expect("plan");
        let pix = survey.grid.pixel_rad();
        let h = sim.halo();
        let m2d = h.mass_2d_within(h.d_l * 5.0 * pix);
        if noiseless {
            let rec = plan.reconstruct(sim.noiseless()).expect("reconstruction");
            let vm = voxel_mass(&rec, &dist, pix);
            let (mut best, mut at) = (f64::NEG_INFINITY, (0, 0, 0));
            for ((l, y, x), &v) in rec.map.indexed_iter() {
                if v > best {
                    best = v;
                    at = (l, y, x);
                }
            }
            let m5 = cylinder_mass(&rec, &vm, 32.0, 32.0, 5.0, 0..rec.n_planes());
            let planes: Vec<usize> = (0..rec.n_planes())
                .filter(|&l| rec.map.index_axis(Axis(0), l).iter().any(|&v| v != 0.0))
                .collect();
            println!(
                "noiseless {f}: M {:.0e}, z {} (plane {}): peak δ {best:.2} at (plane {}, y {}, x {}); M(<5′)/M_vir {:.3}, M(<5′)/M_2D(<5′) {:.3}; planes with δ ≠ 0 {planes:?}",
                spec.mass_msun_h,
                spec.z,
                (spec.z / 0.1).floor(),
                at.0,
                at.1,
                at.2,
                m5 / spec.mass_msun_h,
                m5 / m2d
            );
            continue;
        }
        let outs: Vec<Outcome> = (0..n_real)
            .into_par_iter()
            .map(|r| {
                let rec = plan
                    .reconstruct(&sim.realisation(seed, r))
                    .expect("reconstruction");
                outcome(&rec, &voxel_mass(&rec, &dist, pix))
            })
            .collect();
        let n = outs.len() as f64;
        let rate = outs.iter().filter(|o| o.n_true > 0).count() as f64 / n;
        let true_per = outs.iter().map(|o| o.n_true).sum::<usize>() as f64 / n;
        let false_per = outs.iter().map(|o| o.n_false).sum::<usize>() as f64 / n;
        let z: Vec<f64> = outs.iter().flat_map(|o| o.z_true.iter().copied()).collect();
        let zm = z.iter().sum::<f64>() / z.len().max(1) as f64;
        let zsd = (z.iter().map(|v| (v - zm).powi(2)).sum::<f64>() / z.len().max(1) as f64).sqrt();
        let mc = median(outs.iter().filter_map(|o| o.mass.map(|m| m.0)).collect());
        let ma = median(outs.iter().filter_map(|o| o.mass.map(|m| m.1)).collect());
        let mut per_plane = vec![0usize; 20];
        for o in &outs {
            for &l in &o.plane_true {
                if let Some(c) = per_plane.get_mut(l) {
                    *c += 1;
                }
            }
        }
        println!(
            "{f:>5} {:.1e} {:.2} | {rate:.3} {true_per:.3} {false_per:.3} | {zm:.3} {zsd:.3} | {:.2} {:.2} | {per_plane:?}",
            spec.mass_msun_h,
            spec.z,
            mc / spec.mass_msun_h,
            ma / m2d
        );
    }
}
