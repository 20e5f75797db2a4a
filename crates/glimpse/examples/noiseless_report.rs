//! Reconstructs noise-free paper fields and prints, per field, the peak voxel, the recovered
//! mass within 5′ and its ratio to M_vir and to the true projected mass within 5′
//! (`cargo run --release -p wlmap-glimpse --example noiseless_report`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;
use wlmap_core::Reconstructor;
use wlmap_glimpse::{Glimpse, GlimpseParams};

fn main() {
    let survey = common::paper_survey();
    let plan = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan(survey)
        .unwrap();
    println!("mass      z_cl  plane(true) peak(plane,y,x)  delta_max  M5/Mvir  M5/M2D(<5')  rounds atoms active  ms");
    for &mass in &[2e14, 7e14] {
        for &z in &[0.15, 0.35, 0.55, 0.75] {
            let data = common::cluster_shear(survey, mass, z);
            let t = Instant::now();
            let rec = plan.reconstruct(&data).unwrap();
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let (l, y, x, v) = common::peak(&rec);
            let m: f64 = common::mass_within(&rec, survey.grid.pixel_rad(), 5.0)
                .iter()
                .sum();
            let h = common::halo(mass, z);
            let m2d = h.mass_2d_within(h.d_l * 5.0 * survey.grid.pixel_rad());
            let d = |k: &str| rec.diagnostic(k).unwrap();
            println!(
                "{mass:.0e}  {z:.2}  {:>5}       ({l:>2},{y:>2},{x:>2})     {v:>8.3}  {:>7.3}  {:>9.3}  {:>6} {:>5} {:>6}  {ms:.1}",
                (z / 0.1) as usize,
                m / mass,
                m / m2d,
                d("rounds"),
                d("atoms"),
                d("active_atoms"),
            );
        }
    }
}
