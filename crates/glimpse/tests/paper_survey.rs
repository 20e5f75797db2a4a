//! Operator identities and line-of-sight reference values on the paper's survey
//! (64 × 64, 30 model-A bins, 20 lens planes, σ = 0.25).

mod common;

use ndarray::Array3;
use num_complex::Complex64;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use wlmap_core::{Plan, Reconstructor};
use wlmap_glimpse::{
    data_term_fast, gradient_fast, synthesise, Atom, FastGram, FftGram, Glimpse, GlimpseParams,
    GlimpsePlan, GramColumns, Operator,
};

fn plan() -> &'static GlimpsePlan {
    static P: std::sync::OnceLock<GlimpsePlan> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        Glimpse::new(GlimpseParams::default())
            .unwrap()
            .plan_glimpse(common::paper_survey())
            .unwrap()
    })
}

fn gauss(rng: &mut Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

#[test]
fn lambda_max_and_plane_norms_match_the_reference() {
    let los = plan().line_of_sight();
    // Reference: docs/methods/glimpse.md §3.4, 10 significant digits (rounding 2e-10 relative); Q
    // is accurate to ≲ 1e-8 relative (wlmap-cosmo), so λ_max agrees to ~1e-8.
    let lmax = los.lambda_max();
    eprintln!(
        "lambda_max = {lmax:.12}, rel. diff to reference {:.2e}",
        lmax / 0.2370138143 - 1.0
    );
    assert!((lmax / 0.2370138143 - 1.0).abs() < 1e-8, "λ_max = {lmax}");
    let reference = [
        0.0399246, 0.1056803, 0.1508513, 0.1774338, 0.1885482, 0.1876850, 0.1781952, 0.1630110,
        0.1445258, 0.1245844, 0.1045341, 0.0853070, 0.0675079, 0.0514993, 0.0374771, 0.0255389,
        0.0157448, 0.0081788, 0.0030084, 0.0004218,
    ];
    // Seven decimals: rounding ≤ 5e-8 absolute, plus the Q accuracy (≲ 1e-8 relative).
    for (l, (s, r)) in los.sqrt_diagonal().iter().zip(reference).enumerate() {
        assert!((s - r).abs() <= 5.1e-8, "plane {l}: {s} vs {r}");
    }
    // M is numerically singular (condition ~1e16): the smallest eigenvalue is at rounding
    // level of λ_max.
    let ev = los.eigenvalues();
    assert!(ev[0] < 1e-12 * lmax);
    // Second eigenvalue ≈ 0.080 λ_max (docs/methods/glimpse.md, tests §5).
    assert!((ev[ev.len() - 2] / lmax - 0.080).abs() < 0.001);
}

#[test]
fn power_iteration_equals_lambda_max() {
    // Stop rule 1e-9 on the Rayleigh quotient with λ2/λ1 = 0.08: the remaining error is
    // ~1e-9 · 0.0064, far below the 1e-8 required.
    let p = plan().power_iteration();
    let lmax = plan().line_of_sight().lambda_max();
    eprintln!(
        "power iteration: {} after {} iterations, rel. diff {:.2e}",
        p.lambda,
        p.iterations,
        p.lambda / lmax - 1.0
    );
    assert!(
        (p.lambda / lmax - 1.0).abs() < 1e-8,
        "{} vs {lmax}",
        p.lambda
    );
    assert!(p.iterations < 50);
    // The same on the FFT operator (the operator actually used when operator = "fft").
    let params = GlimpseParams {
        operator: Operator::Fft,
        ..Default::default()
    };
    let fft_plan = Glimpse::new(params)
        .unwrap()
        .plan_glimpse(common::paper_survey())
        .unwrap();
    let pf = fft_plan.power_iteration();
    eprintln!(
        "power iteration (FFT): {} after {} iterations, rel. diff {:.2e}",
        pf.lambda,
        pf.iterations,
        pf.lambda / lmax - 1.0
    );
    assert!(
        (pf.lambda / lmax - 1.0).abs() < 1e-8,
        "{} vs {lmax}",
        pf.lambda
    );
}

#[test]
fn efficiency_mixing_is_adjoint_to_its_transpose() {
    // ⟨Qδ, κ⟩ = ⟨δ, Qᵀκ⟩: sums of 1.2e5 products of O(1e-2 · 1) terms; rounding ~1e-15.
    let los = plan().line_of_sight();
    let npix = 4096;
    let mut rng = Pcg64::seed_from_u64(1);
    let d: Vec<f64> = (0..20 * npix).map(|_| gauss(&mut rng)).collect();
    let k: Vec<f64> = (0..30 * npix).map(|_| gauss(&mut rng)).collect();
    let mut qd = vec![0.0; 30 * npix];
    let mut qk = vec![0.0; 20 * npix];
    los.planes_to_bins(npix, &d, &mut qd);
    los.bins_to_planes(npix, &k, &mut qk);
    let lhs: f64 = qd.iter().zip(&k).map(|(a, b)| a * b).sum();
    let rhs: f64 = d.iter().zip(&qk).map(|(a, b)| a * b).sum();
    assert!((lhs - rhs).abs() <= 1e-12 * lhs.abs().max(rhs.abs()));
}

#[test]
fn forward_operator_is_adjoint_to_its_transpose_on_the_paper_geometry() {
    // ⟨Rδ, g⟩ = ⟨δ, R†g⟩ (real inner product): FFT rounding ~1e-15 relative.
    let op = plan().fft_operator();
    let mut ws = op.workspace();
    let mut rng = Pcg64::seed_from_u64(2);
    let d = Array3::from_shape_fn((20, 64, 64), |_| gauss(&mut rng));
    let g = Array3::from_shape_fn((30, 64, 64), |_| {
        Complex64::new(gauss(&mut rng), gauss(&mut rng))
    });
    let mut rd = Array3::zeros((30, 64, 64));
    let mut rg = Array3::zeros((20, 64, 64));
    op.forward(d.view(), rd.view_mut(), &mut ws).unwrap();
    op.adjoint(g.view(), rg.view_mut(), false, &mut ws).unwrap();
    let lhs: f64 = rd.iter().zip(&g).map(|(a, b)| (a * b.conj()).re).sum();
    let rhs: f64 = d.iter().zip(&rg).map(|(a, b)| a * b).sum();
    eprintln!("R adjoint rel. error {:.2e}", (lhs - rhs).abs() / lhs.abs());
    assert!(
        (lhs - rhs).abs() <= 1e-12 * lhs.abs().max(rhs.abs()),
        "{lhs} {rhs}"
    );
}

#[test]
fn dictionary_synthesis_is_adjoint_to_its_projection() {
    // S a = Σ a_p φ_p and Sᵀx = (⟨x, φ_p⟩)_p: ⟨Sa, x⟩ = ⟨a, Sᵀx⟩, sums of non-negative
    // B-spline weights times O(1) numbers, rounding ~1e-15.
    let dict = plan().atoms();
    let mut rng = Pcg64::seed_from_u64(3);
    let atoms: Vec<Atom> = (0..200)
        .map(|i| {
            let band = i % 5;
            dict.lattice_atom(i % 20, band, (i * 37) % 64, (i * 11) % 64)
        })
        .collect();
    let a: Vec<f64> = atoms.iter().map(|_| gauss(&mut rng)).collect();
    let x = Array3::from_shape_fn((20, 64, 64), |_| gauss(&mut rng));
    let mut sa = Array3::zeros((20, 64, 64));
    synthesise(dict, &atoms, &a, &mut sa);
    let lhs: f64 = sa.iter().zip(&x).map(|(u, v)| u * v).sum();
    let xs = x.as_slice().unwrap();
    let rhs: f64 = atoms
        .iter()
        .zip(&a)
        .map(|(at, ap)| ap * dict.project(at, &xs[at.plane * 4096..(at.plane + 1) * 4096]))
        .sum();
    assert!(
        (lhs - rhs).abs() <= 1e-12 * lhs.abs().max(rhs.abs()),
        "{lhs} {rhs}"
    );
}

#[test]
fn fast_path_equals_the_fft_operator_on_the_paper_geometry() {
    // docs/methods/glimpse.md §5 / tests §4: gradients and f on random δ (non-zero plane means) and
    // γ agree to 1e-12 relative (FFT rounding ~1e-15 on O(1) quantities).
    let p = plan();
    let op = p.fft_operator();
    let los = p.line_of_sight();
    let mut ws = op.workspace();
    let mut rng = Pcg64::seed_from_u64(4);
    let npix = 4096;
    let d = Array3::from_shape_fn((20, 64, 64), |(l, _, _)| gauss(&mut rng) + 0.1 * l as f64);
    let g = Array3::from_shape_fn((30, 64, 64), |_| {
        Complex64::new(0.25 * gauss(&mut rng), 0.25 * gauss(&mut rng))
    });
    let mut b = Array3::zeros((20, 64, 64));
    op.adjoint(g.view(), b.view_mut(), true, &mut ws).unwrap();
    let mut rd = Array3::zeros((30, 64, 64));
    op.forward(d.view(), rd.view_mut(), &mut ws).unwrap();
    let resid = &g - &rd;
    let mut g_ref = Array3::zeros((20, 64, 64));
    op.adjoint(resid.view(), g_ref.view_mut(), true, &mut ws)
        .unwrap();
    let mut g_fast = vec![0.0; 20 * npix];
    gradient_fast(
        los,
        npix,
        d.as_slice().unwrap(),
        b.as_slice().unwrap(),
        &mut g_fast,
    );
    let scale = g_ref.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let err = g_ref
        .iter()
        .zip(&g_fast)
        .map(|(a, b)| (a + b).abs())
        .fold(0.0, f64::max);
    eprintln!("fast vs FFT: gradient rel. error {:.2e}", err / scale);
    assert!(err <= 1e-12 * scale, "gradient: {err} vs {scale}");
    let f_ref = op.data_term(d.view(), g.view(), &mut ws).unwrap();
    let mut scratch = vec![0.0; 20 * npix];
    let f_fast = data_term_fast(
        los,
        npix,
        d.as_slice().unwrap(),
        b.as_slice().unwrap(),
        op.weighted_norm2(g.view()),
        &mut scratch,
    );
    eprintln!(
        "fast vs FFT: f rel. error {:.2e}",
        (f_ref - f_fast).abs() / f_ref.abs()
    );
    assert!(
        (f_ref - f_fast).abs() <= 1e-12 * f_ref.abs(),
        "f: {f_ref} vs {f_fast}"
    );
}

#[test]
fn fast_gram_columns_equal_the_fft_operator() {
    // H_pq = ⟨φ_p, R†WR φ_q⟩ closed form vs through 30 FFT pairs; the entries span ~1e-7 to
    // ~1e-1 (line of sight), compared against the column's largest entry: 1e-12.
    let p = plan();
    let dict = p.atoms();
    let atoms: Vec<Atom> = vec![
        dict.lattice_atom(3, 1, 32, 32),
        dict.lattice_atom(3, 2, 32, 32),
        dict.lattice_atom(5, 4, 10, 50),
        dict.lattice_atom(0, 0, 63, 0),
        dict.lattice_atom(19, 3, 20, 20),
        dict.lattice_atom(4, 1, 33, 31),
    ];
    let n = atoms.len();
    let mut fast = FastGram::new(p.line_of_sight(), dict, 4096);
    let mut slow = FftGram::new(p.fft_operator(), dict, p.line_of_sight(), (20, 64, 64));
    for q in 0..n {
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        fast.column(&atoms, q, 0..n, &mut a).unwrap();
        slow.column(&atoms, q, 0..n, &mut b).unwrap();
        let scale = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * scale, "column {q}: {x} vs {y}");
        }
    }
}

#[test]
fn fast_and_fft_paths_give_the_same_reconstruction() {
    // Same algorithm, two operators: every decision (significance, atom order) is taken on
    // quantities that agree to ~1e-13, so the outputs agree to rounding of the solve
    // (condition of the active block ≲ 1e8 → ≲ 1e-7 relative to max δ).
    let survey = common::paper_survey();
    let data = common::add(
        &common::cluster_shear(survey, 5e14, 0.35),
        &common::noise(survey, 77),
    );
    let fast = plan().reconstruct(&data).unwrap();
    let params = GlimpseParams {
        operator: Operator::Fft,
        ..Default::default()
    };
    let slow = Glimpse::new(params)
        .unwrap()
        .plan(survey)
        .unwrap()
        .reconstruct(&data)
        .unwrap();
    assert_eq!(fast.diagnostic("fast_path"), Some(1.0));
    assert_eq!(slow.diagnostic("fast_path"), Some(0.0));
    assert_eq!(fast.support, slow.support);
    let scale = fast.map.iter().cloned().fold(0.0, f64::max);
    let err = fast
        .map
        .iter()
        .zip(&slow.map)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "fast vs FFT reconstruction: max |Δδ| / max δ = {:.2e}",
        err / scale
    );
    assert!(err <= 1e-7 * scale, "{err} vs {scale}");
    let (fa, fb) = (
        fast.diagnostic("objective").unwrap(),
        slow.diagnostic("objective").unwrap(),
    );
    assert!((fa - fb).abs() <= 1e-10 * fa.abs(), "{fa} {fb}");
}

#[test]
fn analytic_thresholds_match_the_spec_example() {
    // docs/methods/glimpse.md §7.1: plane 3, μ = 1/λ_max: σ_j = 0.66687, 0.15022, 0.06401, 0.03086,
    // 0.01587 (five decimals: rounding ≤ 5e-6 absolute); coarse ν_J,eff = 0.0052107841 (μ
    // sqrt(M_33) ν_J,eff = 0.00390).
    let t = plan().analytic_thresholds();
    let reference = [0.66687, 0.15022, 0.06401, 0.03086, 0.01587];
    for (j, r) in reference.iter().enumerate() {
        assert!(
            (t[[3, j]] - r).abs() <= 5.1e-6,
            "band {j}: {} vs {r}",
            t[[3, j]]
        );
    }
    let (nu, nu_c) = plan().band_norms();
    assert!((nu[4] - 0.0212014356).abs() < 1e-10);
    assert!((nu_c - 0.0052107841).abs() < 1e-10);
    let coarse = plan().step() * plan().line_of_sight().sqrt_diagonal()[3] * nu_c;
    assert!((coarse - 0.00390).abs() <= 5.1e-6);
    // The noise σ reported with every reconstruction is μ sqrt(M_ℓℓ).
    let s = plan().map_noise_sigma().unwrap();
    assert_eq!(s, plan().gradient_step_noise());
    assert!((s[3] - plan().step() * 0.1774338).abs() < 1e-6);
}
