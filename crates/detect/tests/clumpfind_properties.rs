//! Properties 1–8 of `docs/methods/clumpfind.md` ("Tests this spec implies") and the bad-input
//! contract.

use ndarray::{Array2, Array3, Axis};
use proptest::prelude::*;
use wlmap_core::Error;
use wlmap_detect::{
    clumpfind_2d, clumpfind_3d, CentroidWeight, ClumpFindParams, ClumpResult, Levels, Variant,
};

fn gaussian(nx: usize, ny: usize, blobs: &[(f64, f64, f64, f64)]) -> Array2<f64> {
    Array2::from_shape_fn((ny, nx), |(y, x)| {
        blobs
            .iter()
            .map(|&(x0, y0, a, s)| {
                let r2 = (x as f64 - x0).powi(2) + (y as f64 - y0).powi(2);
                a * (-r2 / (2.0 * s * s)).exp()
            })
            .sum()
    })
}

fn linear(tlow: f64, delta: f64, min_pix: usize, variant: Variant) -> ClumpFindParams {
    let mut p = ClumpFindParams::new(Levels::Linear { tlow, delta }, min_pix);
    p.variant = variant;
    p
}

/// A map of quarter-integer values in [−4, 4] (exact in binary, so sums with small integers
/// are exact).
fn quantised_map(nx: usize, ny: usize) -> impl Strategy<Value = Array2<f64>> {
    proptest::collection::vec(-16i32..=16, nx * ny).prop_map(move |v| {
        Array2::from_shape_vec((ny, nx), v.into_iter().map(|q| q as f64 * 0.25).collect()).unwrap()
    })
}

/// Property 1 checks on one result.
fn assert_partition(map: &Array2<f64>, tlow: f64, r: &ClumpResult) {
    let labels = r.labels.index_axis(Axis(0), 0);
    let mut counts = vec![0usize; r.clumps.len() + 1];
    for ((y, x), &l) in labels.indexed_iter() {
        if l != 0 {
            assert!(
                map[[y, x]].is_finite() && map[[y, x]] >= tlow,
                "labelled pixel below T_low"
            );
            let c = &r.clumps[l as usize - 1];
            assert!(c.bbox_min[0] <= x && x <= c.bbox_max[0]);
            assert!(c.bbox_min[1] <= y && y <= c.bbox_max[1]);
        }
        counts[l as usize] += 1;
    }
    for (k, c) in r.clumps.iter().enumerate() {
        assert_eq!(c.id as usize, k + 1);
        assert_eq!(counts[k + 1], c.npix, "npix agrees with the label map");
        assert_eq!(
            labels[[c.peak_pos[1], c.peak_pos[0]]],
            c.id,
            "peak pixel carries its label"
        );
        assert_eq!(map[[c.peak_pos[1], c.peak_pos[0]]], c.peak_value);
        if k > 0 {
            assert!(
                r.clumps[k - 1].peak_value >= c.peak_value,
                "peaks non-increasing"
            );
        }
    }
}

/// Highest value at which two pixels are connected through pixels ≥ that value (the discrete
/// saddle; 8-connectivity), by adding pixels in decreasing order to a union-find.
fn discrete_saddle(map: &Array2<f64>, a: (usize, usize), b: (usize, usize)) -> f64 {
    let (ny, nx) = map.dim();
    let mut order: Vec<usize> = (0..nx * ny).collect();
    order.sort_by(|&i, &j| map.as_slice().unwrap()[j].total_cmp(&map.as_slice().unwrap()[i]));
    let mut parent: Vec<usize> = (0..nx * ny).collect();
    let mut on = vec![false; nx * ny];
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let ia = a.1 * nx + a.0;
    let ib = b.1 * nx + b.0;
    for &i in &order {
        on[i] = true;
        let (x, y) = ((i % nx) as i64, (i / nx) as i64);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (qx, qy) = (x + dx, y + dy);
                if (dx, dy) != (0, 0) && qx >= 0 && qy >= 0 && qx < nx as i64 && qy < ny as i64 {
                    let q = qy as usize * nx + qx as usize;
                    if on[q] {
                        let (ra, rb) = (root(&mut parent, i), root(&mut parent, q));
                        parent[ra] = rb;
                    }
                }
            }
        }
        if on[ia] && on[ib] && root(&mut parent, ia) == root(&mut parent, ib) {
            return map.as_slice().unwrap()[i];
        }
    }
    f64::NEG_INFINITY
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Property 1 on random quantised maps, both variants and connectivities.
    #[test]
    fn labels_partition_the_pixels_above_tlow(
        map in quantised_map(13, 11),
        tq in -4i32..8,
        dq in 1i32..6,
        apj in any::<bool>(),
        four in any::<bool>(),
    ) {
        let tlow = tq as f64 * 0.25;
        let mut p = linear(tlow, dq as f64 * 0.25, 1, if apj { Variant::Apj } else { Variant::Idl });
        p.centroid_weight = CentroidWeight::BackgroundSubtracted;
        p.connectivity = Some(if four { 4 } else { 8 });
        let r = clumpfind_2d(map.view(), None, &p).unwrap();
        assert_partition(&map, tlow, &r);
        if !apj {
            // IDL with min_pix = 1: every valid pixel ≥ T_low is in some clump.
            let above = map.iter().filter(|&&v| v >= tlow).count();
            let labelled = r.labels.iter().filter(|&&l| l != 0).count();
            prop_assert_eq!(above, labelled);
        }
    }

    /// Adding a constant to the data and to the levels changes no label (exact arithmetic:
    /// quarter-integers plus small integers).
    #[test]
    fn labels_are_invariant_under_a_constant_offset(
        map in quantised_map(12, 10),
        tq in -4i32..8,
        dq in 1i32..6,
        c in -8i32..=8,
        apj in any::<bool>(),
    ) {
        let (tlow, delta, c) = (tq as f64 * 0.25, dq as f64 * 0.25, c as f64);
        let variant = if apj { Variant::Apj } else { Variant::Idl };
        let mut p = linear(tlow, delta, 2, variant);
        p.centroid_weight = CentroidWeight::BackgroundSubtracted;
        let mut q = linear(tlow + c, delta, 2, variant);
        q.centroid_weight = CentroidWeight::BackgroundSubtracted;
        let shifted = map.mapv(|v| v + c);
        let a = clumpfind_2d(map.view(), None, &p).unwrap();
        let b = clumpfind_2d(shifted.view(), None, &q).unwrap();
        prop_assert_eq!(a.labels, b.labels);
    }

    /// 2D and 3D code agree on a cube with one plane (edges allowed, no thin test).
    #[test]
    fn two_d_and_one_plane_three_d_agree(
        map in quantised_map(9, 14),
        apj in any::<bool>(),
        full in any::<bool>(),
    ) {
        let mut p = linear(0.5, 0.5, 1, if apj { Variant::Apj } else { Variant::Idl });
        p.connectivity = Some(if full { 8 } else { 4 });
        let mut p3 = p.clone();
        p3.connectivity = Some(if full { 26 } else { 6 });
        let a = clumpfind_2d(map.view(), None, &p).unwrap();
        let b = clumpfind_3d(map.view().insert_axis(Axis(0)), None, &p3).unwrap();
        prop_assert_eq!(&a.labels, &b.labels);
        prop_assert_eq!(a.clumps.len(), b.clumps.len());
        for (x, y) in a.clumps.iter().zip(&b.clumps) {
            prop_assert_eq!(x.centroid, y.centroid);
            prop_assert_eq!(x.sum, y.sum);
        }
    }

    /// Property 2: a single isolated Gaussian gives one clump holding exactly the pixels
    /// ≥ T_low, with its centroid on the centre.
    #[test]
    fn an_isolated_gaussian_is_one_clump_centred_on_its_centre(
        x0 in 14.0f64..18.0,
        y0 in 14.0f64..18.0,
        s in 2.0f64..3.0,
        apj in any::<bool>(),
    ) {
        let (a, tlow) = (10.0, 1e-3);
        let map = gaussian(32, 32, &[(x0, y0, a, s)]);
        // Levels every 1.0 from T_low = 1e-3 (a = 10 ≥ L[K−2], so ApJ keeps the blob too).
        let p = linear(tlow, 1.0, 1, if apj { Variant::Apj } else { Variant::Idl });
        let r = clumpfind_2d(map.view(), None, &p).unwrap();
        prop_assert_eq!(r.clumps.len(), 1);
        let c = &r.clumps[0];
        prop_assert_eq!(c.npix, map.iter().filter(|&&v| v >= tlow).count());
        // Tolerance: the sampled Gaussian's centroid is exact up to e^{−2π²s²} (Poisson
        // summation); the bias comes from truncation at v = 1e-4·A, where the ragged pixel
        // boundary carries ≲ 60 pixels × 1e-3 of weight against a total 2πs²A ≥ 250, each
        // displaced ≤ 1 px asymmetrically: ≲ 2.4e-4·(lever ≲ 10 px) ≈ 2e-3 < 1e-2.
        prop_assert!((c.centroid[0] - x0).abs() < 1e-2, "x {} vs {}", c.centroid[0], x0);
        prop_assert!((c.centroid[1] - y0).abs() < 1e-2, "y {} vs {}", c.centroid[1], y0);
        // Raw-weighted RMS extent of a Gaussian is s; truncation at e^{−u}, u = ln 1e4, removes
        // a fraction e^{−u}(1 + u) ≈ 1e-3 of ⟨r²⟩, i.e. ≈ 5e-4·s of size.
        prop_assert!((c.size[0] - s).abs() < 5e-3 && (c.size[1] - s).abs() < 5e-3);
    }

    /// Two blobs whose dip below the lower peak exceeds the level spacing are always split.
    #[test]
    fn blobs_separated_by_a_dip_larger_than_the_spacing_are_split(
        x1 in 8.0f64..14.0, y1 in 8.0f64..24.0, a1 in 4.0f64..10.0, s1 in 1.5f64..3.0,
        x2 in 18.0f64..26.0, y2 in 8.0f64..24.0, a2 in 4.0f64..10.0, s2 in 1.5f64..3.0,
        delta in 0.3f64..2.0,
        apj in any::<bool>(),
    ) {
        let tlow = 0.5;
        let map = gaussian(34, 32, &[(x1, y1, a1, s1), (x2, y2, a2, s2)]);
        // The discrete peaks: maxima of each half-plane around the blob centres.
        let argmax = |xlo: usize, xhi: usize| {
            let mut best = (0, 0);
            for y in 0..32 {
                for x in xlo..xhi {
                    if map[[y, x]] > map[[best.1, best.0]] || best.0 < xlo {
                        best = (x, y);
                    }
                }
            }
            best
        };
        let pa = argmax(0, 16);
        let pb = argmax(17, 34);
        let lower = map[[pa.1, pa.0]].min(map[[pb.1, pb.0]]);
        let saddle = discrete_saddle(&map, pa, pb);
        // Only configurations with two genuine local maxima and a dip > ΔT (+ rounding slack).
        prop_assume!(lower - saddle.max(tlow) > delta + 1e-9);
        let r = clumpfind_2d(
            map.view(), None, &linear(tlow, delta, 1, if apj { Variant::Apj } else { Variant::Idl }),
        ).unwrap();
        let la = r.labels[[0, pa.1, pa.0]];
        let lb = r.labels[[0, pb.1, pb.0]];
        prop_assert!(la != 0 && lb != 0 && la != lb, "labels {} and {}", la, lb);
    }

    /// Property 8: transposing a map preserves the clump count and the peak values.
    #[test]
    fn transposing_preserves_clump_count_and_peaks(
        map in quantised_map(11, 11),
        apj in any::<bool>(),
    ) {
        // min_pix = 1 and no thin test: counts could otherwise change through the size cut
        // (docs/methods/clumpfind.md §12.4). Which components of which level are new clumps depends
        // only on connectivity, which transposition preserves, so the peak values agree as
        // multisets (sorted by value they are equal vectors).
        let mut p = linear(0.25, 0.5, 1, if apj { Variant::Apj } else { Variant::Idl });
        p.centroid_weight = CentroidWeight::BackgroundSubtracted;
        let t = map.t().as_standard_layout().to_owned();
        let a = clumpfind_2d(map.view(), None, &p).unwrap();
        let b = clumpfind_2d(t.view(), None, &p).unwrap();
        prop_assert_eq!(a.clumps.len(), b.clumps.len());
        let pa: Vec<f64> = a.clumps.iter().map(|c| c.peak_value).collect();
        let pb: Vec<f64> = b.clumps.iter().map(|c| c.peak_value).collect();
        prop_assert_eq!(pa, pb);
    }
}

#[test]
fn transposing_the_blob_map_preserves_clumps_and_peaks() {
    // Property 8 on the spec's 2D blobs, where no clump is near the size cut.
    let map = gaussian(
        64,
        64,
        &[
            (46.0, 16.0, 10.0, 2.5),
            (22.0, 38.0, 9.0, 3.0),
            (26.0, 46.0, 6.0, 3.0),
        ],
    );
    for variant in [Variant::Apj, Variant::Idl] {
        let p = linear(1.0, 1.0, 5, variant);
        let a = clumpfind_2d(map.view(), None, &p).unwrap();
        let t = map.t().as_standard_layout().to_owned();
        let b = clumpfind_2d(t.view(), None, &p).unwrap();
        assert_eq!(a.clumps.len(), 3);
        assert_eq!(a.clumps.len(), b.clumps.len());
        for (x, y) in a.clumps.iter().zip(&b.clumps) {
            assert_eq!(x.peak_value, y.peak_value);
            assert_eq!(x.peak_pos[0], y.peak_pos[1]);
            assert_eq!(x.peak_pos[1], y.peak_pos[0]);
        }
    }
}

#[test]
fn a_level_inside_the_dip_decides_whether_two_blobs_split() {
    // Property 3 with explicit levels on both sides of the saddle.
    let map = gaussian(40, 24, &[(12.0, 12.0, 10.0, 3.0), (26.0, 12.0, 7.0, 3.0)]);
    let (pa, pb) = ((12, 12), (26, 12));
    let lower = map[[12, 26]];
    let saddle = discrete_saddle(&map, pa, pb);
    assert!(saddle > 0.5 && saddle < lower, "the set-up has a real dip");
    let run = |levels: Vec<f64>| {
        let mut p = ClumpFindParams::new(Levels::Explicit(levels), 1);
        p.variant = Variant::Idl;
        let r = clumpfind_2d(map.view(), None, &p).unwrap();
        (r.labels[[0, pa.1, pa.0]], r.labels[[0, pb.1, pb.0]])
    };
    // A level in (s, P]: split, including a level exactly at the lower peak.
    for l in [0.5 * (saddle + lower), lower] {
        let (a, b) = run(vec![0.5, l]);
        assert!(a != 0 && b != 0 && a != b, "level {l} in (s, P] must split");
    }
    // No level in (s, P]: one clump (levels at the saddle itself, below it, or above P).
    for l in [saddle, 0.5 * (0.5 + saddle), 0.5 * (lower + 10.0)] {
        let (a, b) = run(vec![0.5, l]);
        assert!(a != 0 && a == b, "level {l} outside (s, P] must merge");
    }
}

#[test]
fn apj_drops_a_blob_peaking_below_the_second_lowest_level_and_idl_keeps_it() {
    // Property 4: levels 1, 3, 5, 7, 9; the small blob peaks at 2.5 ∈ [L[K−1], L[K−2]).
    let map = gaussian(40, 24, &[(10.0, 12.0, 10.0, 2.5), (30.0, 12.0, 2.5, 2.5)]);
    let apj = clumpfind_2d(map.view(), None, &linear(1.0, 2.0, 1, Variant::Apj)).unwrap();
    let idl = clumpfind_2d(map.view(), None, &linear(1.0, 2.0, 1, Variant::Idl)).unwrap();
    assert_eq!(apj.clumps.len(), 1);
    assert_eq!(apj.labels[[0, 12, 30]], 0);
    assert_eq!(idl.clumps.len(), 2);
    assert_eq!(idl.labels[[0, 12, 30]], 2);
}

#[test]
fn masked_and_nan_pixels_carry_no_label_and_a_mask_line_splits_a_blob() {
    // Property 5.
    let mut map = gaussian(31, 21, &[(15.0, 10.0, 10.0, 3.0)]);
    let mut valid = Array2::from_elem(map.dim(), true);
    valid.column_mut(15).fill(false);
    map[[10, 13]] = f64::NAN;
    let p = linear(1.0, 1.0, 3, Variant::Idl);
    let r = clumpfind_2d(map.view(), Some(valid.view()), &p).unwrap();
    assert_eq!(r.clumps.len(), 2, "the masked column cuts the blob in two");
    for ((y, x), &l) in r.labels.index_axis(Axis(0), 0).indexed_iter() {
        if !valid[[y, x]] || map[[y, x]].is_nan() {
            assert_eq!(l, 0);
        }
    }
    let left = r.labels[[0, 10, 12]];
    let right = r.labels[[0, 10, 18]];
    assert!(left != 0 && right != 0 && left != right);
}

#[test]
fn edge_clumps_are_rejected_only_without_allow_edge() {
    // Property 6.
    let map = gaussian(30, 20, &[(0.0, 10.0, 10.0, 2.5), (18.0, 10.0, 8.0, 2.5)]);
    let mut p = linear(1.0, 1.0, 3, Variant::Idl);
    let kept = clumpfind_2d(map.view(), None, &p).unwrap();
    assert_eq!(kept.clumps.len(), 2);
    assert!(kept.clumps[0].touches_edge && !kept.clumps[1].touches_edge);
    p.allow_edge = false;
    let cut = clumpfind_2d(map.view(), None, &p).unwrap();
    assert_eq!(cut.clumps.len(), 1);
    assert_eq!(cut.clumps[0].peak_pos, [18, 10, 0]);
}

#[test]
fn a_pixel_equal_to_a_repeated_addition_level_joins_that_level() {
    // Property 7. With T_low = ΔT = 0.1, find a k where T_low + kΔT is one ulp above the
    // repeated sum a_k.
    let (tlow, delta) = (0.1f64, 0.1f64);
    let mut acc = vec![tlow];
    for _ in 0..40 {
        let next = acc.last().unwrap() + delta;
        acc.push(next);
    }
    let k = (2..40)
        .find(|&k| tlow + k as f64 * delta > acc[k])
        .expect("some level differs by an ulp");
    let ak = acc[k];
    // Plateau A (value a_k + ΔT/2, higher) and plateau B (exactly a_k) joined by a bridge at
    // a_k − ΔT/2. B reaches level a_k on its own, so it is a separate clump; if the level were
    // T_low + kΔT (one ulp higher) B would first appear with the bridge, attached to A.
    let mut map = Array2::from_elem((9, 21), 0.0);
    for y in 3..6 {
        for x in 2..6 {
            map[[y, x]] = ak + 0.5 * delta;
        }
        for x in 15..19 {
            map[[y, x]] = ak;
        }
    }
    for x in 6..15 {
        map[[4, x]] = ak - 0.5 * delta;
    }
    let p = linear(tlow, delta, 1, Variant::Idl);
    let ours = clumpfind_2d(map.view(), None, &p).unwrap();
    assert_eq!(
        ours.clumps.len(),
        2,
        "B joins level a_k and forms its own clump"
    );
    let mut naive = p.clone();
    let top = ours.n_levels;
    naive.levels = Levels::Explicit((0..top).map(|j| tlow + j as f64 * delta).collect());
    let other = clumpfind_2d(map.view(), None, &naive).unwrap();
    assert_eq!(
        other.clumps.len(),
        1,
        "levels T_low + kΔT miss the plateau by one ulp"
    );
}

#[test]
fn nothing_above_tlow_is_an_empty_result_not_an_error() {
    let map = gaussian(16, 16, &[(8.0, 8.0, 0.5, 2.0)]);
    let r = clumpfind_2d(map.view(), None, &linear(1.0, 1.0, 1, Variant::Idl)).unwrap();
    assert!(r.clumps.is_empty());
    assert_eq!(r.n_levels, 0);
    assert!(r.labels.iter().all(|&l| l == 0));
}

#[test]
fn a_map_without_a_finite_value_is_an_error() {
    let map = Array2::from_elem((8, 8), f64::NAN);
    let e = clumpfind_2d(map.view(), None, &linear(1.0, 1.0, 1, Variant::Idl));
    assert!(matches!(e, Err(Error::InvalidData(_))), "{e:?}");
    let map = Array2::from_elem((8, 8), 1.0);
    let mask = Array2::from_elem((8, 8), false);
    let e = clumpfind_2d(
        map.view(),
        Some(mask.view()),
        &linear(1.0, 1.0, 1, Variant::Idl),
    );
    assert!(matches!(e, Err(Error::InvalidData(_))), "{e:?}");
}

#[test]
fn bad_configuration_is_an_error_naming_the_parameter() {
    let map = gaussian(16, 16, &[(8.0, 8.0, 5.0, 2.0)]);
    let name_of = |p: &ClumpFindParams| match clumpfind_2d(map.view(), None, p) {
        Err(Error::InvalidParameter { name, .. }) => name,
        other => panic!("expected a parameter error, got {other:?}"),
    };
    assert_eq!(name_of(&linear(1.0, 0.0, 1, Variant::Idl)), "levels.delta");
    assert_eq!(name_of(&linear(1.0, -0.5, 1, Variant::Idl)), "levels.delta");
    let mut p = linear(1.0, 1.0, 1, Variant::Idl);
    p.connectivity = Some(26);
    assert_eq!(name_of(&p), "connectivity");
    p.connectivity = Some(5);
    assert_eq!(name_of(&p), "connectivity");
    let p = linear(1.0, 1.0, 0, Variant::Idl);
    assert_eq!(name_of(&p), "min_pix");
    let p = linear(-1.0, 1.0, 1, Variant::Idl);
    assert_eq!(name_of(&p), "levels.tlow");
    // 3D with a 2D connectivity.
    let mut p = linear(1.0, 1.0, 1, Variant::Idl);
    p.connectivity = Some(8);
    let cube = Array3::from_elem((2, 4, 4), 2.0);
    assert!(matches!(
        clumpfind_3d(cube.view(), None, &p),
        Err(Error::InvalidParameter { name, .. }) if name == "connectivity"
    ));
}

#[test]
fn a_mask_of_another_shape_is_a_shape_error() {
    let map = Array2::from_elem((8, 8), 2.0);
    let mask = Array2::from_elem((8, 7), true);
    let e = clumpfind_2d(
        map.view(),
        Some(mask.view()),
        &linear(1.0, 1.0, 1, Variant::Idl),
    );
    assert!(matches!(e, Err(Error::Shape(_))), "{e:?}");
}

#[test]
fn cupid_checks_reject_what_cupid_rejects() {
    let map = gaussian(16, 16, &[(8.0, 8.0, 5.0, 2.0)]);
    let check = |p: ClumpFindParams, name: &str| match clumpfind_2d(map.view(), None, &p) {
        Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
        other => panic!("expected an error naming {name}, got {other:?}"),
    };
    // T_low ≥ max.
    check(ClumpFindParams::cupid(6.0, 1.0, 5, None), "levels.tlow");
    // T_low < min(data) (the map's minimum is > 0).
    let mut p = ClumpFindParams::cupid(-1.0, 1.0, 5, None);
    p.levels = Levels::Linear {
        tlow: -1.0,
        delta: 1.0,
    };
    check(p, "levels.tlow");
    // K < 2.
    check(ClumpFindParams::cupid(1.0, 10.0, 5, None), "levels.delta");
    // RMS outside (0, max|data|).
    check(
        ClumpFindParams::cupid(1.0, 1.0, 5, Some(50.0)),
        "cupid_checks.rms",
    );
    // The project defaults accept the same K < 2 configuration.
    assert!(clumpfind_2d(map.view(), None, &linear(1.0, 10.0, 5, Variant::Idl)).is_ok());
}

#[test]
fn max_bad_drops_a_clump_along_a_masked_column() {
    // A blob cut by a masked column: each half has a whole column of pixels next to the mask,
    // far more than 5% of its pixels, so MaxBad = 0.05 drops both; without MaxBad both stay.
    let map = gaussian(31, 21, &[(15.0, 10.0, 10.0, 3.0)]);
    let mut valid = Array2::from_elem(map.dim(), true);
    valid.column_mut(15).fill(false);
    let mut p = linear(1.0, 1.0, 3, Variant::Idl);
    assert_eq!(
        clumpfind_2d(map.view(), Some(valid.view()), &p)
            .unwrap()
            .clumps
            .len(),
        2
    );
    p.max_bad = Some(0.05);
    assert_eq!(
        clumpfind_2d(map.view(), Some(valid.view()), &p)
            .unwrap()
            .clumps
            .len(),
        0
    );
    // NaN pixels are not "masked" for MaxBad (docs/methods/clumpfind.md §9.4).
    let mut nan_map = map.clone();
    nan_map.column_mut(15).fill(f64::NAN);
    assert_eq!(
        clumpfind_2d(nan_map.view(), None, &p).unwrap().clumps.len(),
        2
    );
}

#[test]
fn background_subtracted_centroid_moves_towards_the_peak() {
    // Two overlapping blobs forming one clump: subtracting the clump minimum down-weights the
    // faint wing, so the background-subtracted centroid lies nearer the brighter peak.
    let map = gaussian(40, 20, &[(15.0, 10.0, 10.0, 3.0), (21.0, 10.0, 4.0, 3.0)]);
    let mut p = linear(1.0, 100.0, 1, Variant::Idl);
    p.centroid_weight = CentroidWeight::Raw;
    let r = clumpfind_2d(map.view(), None, &p).unwrap();
    assert_eq!(r.clumps.len(), 1);
    let c = &r.clumps[0];
    assert!(c.centroid_background_subtracted[0] < c.centroid[0]);
    assert!(c.centroid[0] > 15.0);
}

#[test]
fn background_subtracted_centroids_are_finite_for_negative_data() {
    // T_low ≤ 0 is allowed with background-subtracted weights; a symmetric blob on a negative
    // pedestal (Σv ≈ 0 over the clump) still has its centroid on its centre, to rounding.
    let map = gaussian(21, 21, &[(10.0, 10.0, 4.0, 2.5)]).mapv(|v| v - 2.0);
    let mut p = linear(-1.9, 0.5, 1, Variant::Idl);
    p.centroid_weight = CentroidWeight::BackgroundSubtracted;
    let r = clumpfind_2d(map.view(), None, &p).unwrap();
    assert_eq!(r.clumps.len(), 1);
    let c = &r.clumps[0];
    for a in 0..2 {
        assert!((c.centroid[a] - 10.0).abs() < 1e-12, "{:?}", c.centroid);
        assert!(c.size[a].is_finite() && c.size[a] > 0.0);
    }
    assert_eq!(c.centroid, c.centroid_background_subtracted);
}
