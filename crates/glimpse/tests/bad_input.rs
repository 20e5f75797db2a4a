//! Configuration and data errors are typed errors naming what is wrong.

mod common;

use ndarray::Array3;
use wlmap_core::{NoiseSigma, Reconstructor, ShearMaps, Survey};
use wlmap_glimpse::{Glimpse, GlimpseParams};

fn plan_err(params: GlimpseParams, survey: &Survey) -> String {
    match Glimpse::new(params) {
        Err(e) => e.to_string(),
        Ok(g) => g.plan(survey).err().expect("plan must fail").to_string(),
    }
}

#[test]
fn invalid_parameters_and_surveys_are_rejected() {
    let s = common::paper_survey();
    let e = plan_err(
        GlimpseParams {
            k_sigma: 0.0,
            ..Default::default()
        },
        s,
    );
    assert!(e.contains("k_sigma"), "{e}");
    let e = plan_err(
        GlimpseParams {
            lens_planes: 0,
            ..Default::default()
        },
        s,
    );
    assert!(e.contains("lens_planes"), "{e}");
    let e = plan_err(
        GlimpseParams {
            z_min: 1.0,
            z_max: 1.0,
            ..Default::default()
        },
        s,
    );
    assert!(e.contains("z_max"), "{e}");
    // 2^(7−1) = 64 is not < 64.
    let e = plan_err(
        GlimpseParams {
            scales: 7,
            ..Default::default()
        },
        s,
    );
    assert!(e.contains("scales") && e.contains("64"), "{e}");
    // More planes than bins.
    let e = plan_err(
        GlimpseParams {
            lens_planes: 31,
            z_max: 2.0,
            ..Default::default()
        },
        s,
    );
    assert!(
        e.contains("lens_planes") && e.contains("30 source bins"),
        "{e}"
    );
    // Planes beyond the sources (true z ≤ 2): plane 20 = [2.0, 2.1) is blind.
    let e = plan_err(
        GlimpseParams {
            lens_planes: 25,
            z_max: 2.5,
            ..Default::default()
        },
        s,
    );
    assert!(
        e.contains("lens plane 20") && e.contains("seen by no source bin"),
        "{e}"
    );
    // One bin only.
    let one = s.projected();
    let e = plan_err(GlimpseParams::default(), &one);
    assert!(e.contains("GLIMPSE needs ≥ 2 tomographic bins"), "{e}");
    // A bin without n(z).
    let mut bad = s.clone();
    bad.bins[4].pdf.iter_mut().for_each(|p| *p = 0.0);
    let e = plan_err(GlimpseParams::default(), &bad);
    assert!(e.contains("bins[4]") && e.contains("n(z)"), "{e}");
}

#[test]
fn bad_data_are_rejected() {
    let s = common::paper_survey();
    let plan = Glimpse::new(GlimpseParams::default())
        .unwrap()
        .plan(s)
        .unwrap();
    // Wrong number of bins.
    let z = Array3::zeros((29, 64, 64));
    let d = ShearMaps {
        gamma1: z.clone(),
        gamma2: z,
        noise: NoiseSigma::PerBin(vec![0.25; 29]),
    };
    assert!(matches!(
        plan.reconstruct(&d),
        Err(wlmap_core::Error::Shape(_))
    ));
    // Wrong grid.
    let z = Array3::zeros((30, 32, 64));
    let d = ShearMaps {
        gamma1: z.clone(),
        gamma2: z,
        noise: NoiseSigma::PerBin(vec![0.25; 30]),
    };
    assert!(matches!(
        plan.reconstruct(&d),
        Err(wlmap_core::Error::Shape(_))
    ));
    // NaN shear (the struct is built directly, bypassing ShearMaps::new).
    let mut g1 = Array3::zeros((30, 64, 64));
    g1[[3, 10, 20]] = f64::NAN;
    let d = ShearMaps {
        gamma1: g1,
        gamma2: Array3::zeros((30, 64, 64)),
        noise: NoiseSigma::PerBin(vec![0.25; 30]),
    };
    let e = plan.reconstruct(&d).unwrap_err().to_string();
    assert!(e.contains("bin 3") && e.contains("x=20, y=10"), "{e}");
}
