//! ClumpFind (CLFIND; Williams, de Geus & Blitz 1994, ApJ 428, 693) with the semantics of
//! Starlink CUPID (Berry 2015), as specified in `docs/methods/clumpfind.md`.
//!
//! The map is contoured at descending levels L\[0\] > … > L\[K−1\] = T_low. At each level the
//! connected groups of unassigned valid pixels ≥ L\[k\] are found in one raster pass; a group
//! touching no older clump becomes a new clump, otherwise its pixels are shared out among the
//! older clumps it touches (ApJ: layer-by-layer growth; IDL: nearest peak). Pixels are bucketed
//! by the highest level they reach (§13), so the total cost is O(N_pix · neighbours) whatever K.

use crate::clumpfind_params::connectivity_axes;
use crate::neighbourhood::Neighbourhood;
use crate::{CentroidWeight, Clump, ClumpFindParams, ClumpResult, TieBreak, Variant};
use ndarray::{Array3, ArrayView2, ArrayView3, Axis};
use wlmap_core::{Error, Result};

/// Label of a pixel queued in the current ApJ growth layer (≥ every set id, so it never counts
/// as an older clump).
const QUEUED: u32 = u32::MAX;

/// ClumpFind on a 2D map `[y][x]` (x = CUPID axis 0, the fastest in the scan).
///
/// `valid`: optional validity array of the same shape (`false` = masked); NaN and ±∞ pixels are
/// invalid too. Invalid pixels never join a clump and separate clumps. The map is treated as a
/// cube with one plane and no plane axis (no plane neighbours, no plane boundary). Labels come
/// back with shape `(1, ny, nx)`.
///
/// Errors: invalid parameters ([`ClumpFindParams::validate`]), a connectivity other than 4 or 8,
/// a `valid` of another shape, or a map without any finite valid value. A map with nothing
/// above T_low gives an empty result.
pub fn clumpfind_2d(
    map: ArrayView2<f64>,
    valid: Option<ArrayView2<bool>>,
    params: &ClumpFindParams,
) -> Result<ClumpResult> {
    if let Some(m) = &valid {
        if m.dim() != map.dim() {
            return Err(Error::Shape(format!(
                "ClumpFind validity mask is {:?}, the map is {:?}",
                m.dim(),
                map.dim()
            )));
        }
    }
    run(
        map.insert_axis(Axis(0)),
        valid.map(|m| m.insert_axis(Axis(0))),
        2,
        params,
    )
}

/// ClumpFind on a 3D cube `[plane][y][x]` (CUPID axes 0, 1, 2 = x, y, plane; scan index
/// i = x + N_x (y + N_y p)).
///
/// As [`clumpfind_2d`], with connectivity 6, 18 or 26 and the plane axis taking part in
/// neighbourhoods, boundaries and the thin test.
pub fn clumpfind_3d(
    cube: ArrayView3<f64>,
    valid: Option<ArrayView3<bool>>,
    params: &ClumpFindParams,
) -> Result<ClumpResult> {
    if let Some(m) = &valid {
        if m.dim() != cube.dim() {
            return Err(Error::Shape(format!(
                "ClumpFind validity mask is {:?}, the cube is {:?}",
                m.dim(),
                cube.dim()
            )));
        }
    }
    run(cube, valid, 3, params)
}

/// A candidate clump ("pixel set", `docs/methods/clumpfind.md` §5.1) during the level scan.
#[derive(Debug, Clone, Copy)]
struct PixelSet {
    /// Union-find parent among the sets of one level (merges); itself when live.
    parent: u32,
    /// Peak value and position (moved only by a strictly larger value).
    peak_v: f64,
    peak: [i32; 3],
    /// Survived its level as a clump.
    kept: bool,
}

fn run(
    values: ArrayView3<f64>,
    mask: Option<ArrayView3<bool>>,
    ndim: usize,
    params: &ClumpFindParams,
) -> Result<ClumpResult> {
    params.validate()?;
    let axes = connectivity_axes(params.connectivity, ndim)?;
    let (np, ny, nx) = values.dim();
    let n = np * ny * nx;
    if n == 0 {
        return Err(Error::InvalidData("ClumpFind: the map is empty".into()));
    }
    if n >= (u32::MAX - 2) as usize {
        return Err(Error::InvalidData(format!(
            "ClumpFind: {n} pixels exceed the 2^32 − 3 supported"
        )));
    }
    let values = values.as_standard_layout();
    let v = values.as_slice().expect("standard layout is contiguous");
    let mask_std = mask.as_ref().map(|m| m.as_standard_layout());
    let mask = mask_std
        .as_ref()
        .map(|m| m.as_slice().expect("standard layout is contiguous"));
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, &x) in v.iter().enumerate() {
        if x.is_finite() && mask.is_none_or(|m| m[i]) {
            if x < vmin {
                vmin = x;
            }
            if x > vmax {
                vmax = x;
            }
        }
    }
    if vmin > vmax {
        return Err(Error::InvalidData(
            "ClumpFind: the map has no finite, unmasked value".into(),
        ));
    }
    let asc = params.levels.ascending(vmax)?;
    if let Some(checks) = params.cupid_checks {
        let tlow = params.levels.lowest();
        if tlow >= vmax {
            return Err(Error::param(
                "levels.tlow",
                tlow,
                &format!("CUPID requires T_low below the data maximum {vmax}"),
            ));
        }
        if tlow < vmin {
            return Err(Error::param(
                "levels.tlow",
                tlow,
                &format!("CUPID requires T_low at or above the data minimum {vmin}"),
            ));
        }
        if asc.len() < 2 {
            return Err(Error::param(
                "levels.delta",
                format!("{:?}", params.levels),
                "CUPID requires at least 2 contour levels",
            ));
        }
        if let Some(rms) = checks.rms {
            let amax = vmax.abs().max(vmin.abs());
            if !(rms > 0.0 && rms < amax) {
                return Err(Error::param(
                    "cupid_checks.rms",
                    rms,
                    &format!("CUPID requires 0 < RMS < max |data| = {amax}"),
                ));
            }
        }
    }
    let nb = Neighbourhood::new(nx, ny, np, ndim, axes);
    let mut labels = vec![0u32; n];
    let (sets, processed) = if asc.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        scan_levels(
            v,
            mask,
            &nb,
            &asc,
            params.variant,
            params.tie_break,
            &mut labels,
        )
    };
    let clumps = finish(v, mask, &nb, &sets, &processed, &mut labels, params);
    Ok(ClumpResult {
        ndim,
        labels: Array3::from_shape_vec((np, ny, nx), labels).expect("length is np·ny·nx"),
        clumps,
        n_levels: asc.len(),
    })
}

/// Pixel indices ordered by the level at which they are first processed (the smallest k with
/// L\[k\] ≤ v, highest level first), each level's pixels in scan order, and per non-empty level
/// `(k, start, end)` into that list (`docs/methods/clumpfind.md` §13). Only valid pixels ≥ T_low
/// appear.
fn bucket_by_level(
    v: &[f64],
    mask: Option<&[bool]>,
    asc: &[f64],
) -> (Vec<u32>, Vec<(usize, usize, usize)>) {
    let kk = asc.len();
    let lowest = asc[0];
    // (index, level) of every pixel that is ever processed, in scan order.
    let mut above: Vec<(u32, u32)> = Vec::new();
    for (i, &x) in v.iter().enumerate() {
        // NaN fails the comparison; ±∞ is excluded explicitly.
        if x >= lowest && x.is_finite() && mask.is_none_or(|m| m[i]) {
            // asc is non-decreasing and asc[0] ≤ x, so the partition point is ≥ 1.
            let j = asc.partition_point(|&a| a <= x) - 1;
            above.push((i as u32, (kk - 1 - j) as u32));
        }
    }
    let m = above.len();
    let mut order = vec![0u32; m];
    let mut groups = Vec::new();
    if kk <= 4 * m + 1024 {
        // Counting sort: stable, so each level keeps scan order.
        let mut count = vec![0u32; kk];
        for &(_, k) in &above {
            count[k as usize] += 1;
        }
        let mut cursor = vec![0u32; kk];
        let mut acc = 0u32;
        for k in 0..kk {
            cursor[k] = acc;
            if count[k] > 0 {
                groups.push((k, acc as usize, (acc + count[k]) as usize));
            }
            acc += count[k];
        }
        for &(i, k) in &above {
            let c = &mut cursor[k as usize];
            order[*c as usize] = i;
            *c += 1;
        }
    } else {
        // Far more levels than pixels: sort (level, index) keys instead.
        let mut keys: Vec<u64> = above
            .iter()
            .map(|&(i, k)| ((k as u64) << 32) | i as u64)
            .collect();
        keys.sort_unstable();
        let mut start = 0;
        for (j, key) in keys.iter().enumerate() {
            order[j] = *key as u32;
            let k = (key >> 32) as usize;
            if j + 1 == keys.len() || (keys[j + 1] >> 32) as usize != k {
                groups.push((k, start, j + 1));
                start = j + 1;
            }
        }
    }
    (order, groups)
}

/// Root of set `x` with path compression.
#[inline]
fn find(sets: &mut [PixelSet], x: u32) -> u32 {
    let mut r = x;
    while sets[r as usize].parent != r {
        r = sets[r as usize].parent;
    }
    let mut y = x;
    while sets[y as usize].parent != r {
        let next = sets[y as usize].parent;
        sets[y as usize].parent = r;
        y = next;
    }
    r
}

#[inline]
fn dist2(a: [i32; 3], b: [i32; 3]) -> i64 {
    let d = |k: usize| (a[k] - b[k]) as i64;
    d(0) * d(0) + d(1) * d(1) + d(2) * d(2)
}

/// One step of rule R_old (`docs/methods/clumpfind.md` §6) for an older neighbour labelled `l`; `r`
/// is the point distances are measured from (the neighbour for CUPID, the pixel for `Natural`).
/// `best` = 0 means no candidate yet; `d` < 0 means its distance is not computed yet.
#[inline]
fn r_old_step(sets: &[PixelSet], l: u32, r: [i32; 3], best: &mut u32, d: &mut i64) {
    if *best == 0 {
        *best = l;
        return;
    }
    if *d < 0 {
        *d = dist2(sets[*best as usize].peak, r);
    }
    let d2 = dist2(sets[l as usize].peak, r);
    if d2 < *d {
        *best = l;
        *d = d2;
    }
}

/// R_old(i, h): the older clump (label < h) that pixel `i` at `c` is next to, or 0.
#[inline]
fn r_old(
    labels: &[u32],
    sets: &[PixelSet],
    nb: &Neighbourhood,
    i: usize,
    c: [i32; 3],
    h: u32,
    natural: bool,
) -> u32 {
    let (mut best, mut d) = (0u32, -1i64);
    nb.for_each(i, c, |q, qc| {
        let l = labels[q];
        if l != 0 && l < h {
            r_old_step(sets, l, if natural { c } else { qc }, &mut best, &mut d);
        }
    });
    best
}

/// The level scan of `docs/methods/clumpfind.md` §7. Leaves in `labels` the set id of every pixel
/// of a surviving set (0 elsewhere) and returns the sets (index = id; id 0 unused) and the pixels
/// processed (every pixel that can carry a label).
fn scan_levels(
    v: &[f64],
    mask: Option<&[bool]>,
    nb: &Neighbourhood,
    asc: &[f64],
    variant: Variant,
    tie: TieBreak,
    labels: &mut [u32],
) -> (Vec<PixelSet>, Vec<u32>) {
    let kk = asc.len();
    let natural = tie == TieBreak::Natural;
    let (order, groups) = bucket_by_level(v, mask, asc);
    let mut sets = Vec::with_capacity(64);
    sets.push(PixelSet {
        parent: 0,
        peak_v: f64::NEG_INFINITY,
        peak: [0; 3],
        kept: false,
    });
    // Scratch reused across levels.
    let mut layer: Vec<(u32, u32)> = Vec::new();
    let mut next: Vec<(u32, u32)> = Vec::new();
    let mut queued: Vec<u32> = Vec::new();
    let mut nebs: Vec<(u32, u32)> = Vec::new();
    let mut ranges: Vec<(u32, u32)> = Vec::new();

    for &(k, start, end) in &groups {
        let px = &order[start..end];
        let newok = variant == Variant::Idl || k + 1 < kk;
        let h = sets.len() as u32;
        layer.clear();
        nebs.clear();

        // (A) Connected groups of the pixels first reached at this level, in scan order. Every
        // pixel of `px` is unassigned: all pixels ≥ L[k−1] were assigned at earlier levels.
        for &iu in px {
            let i = iu as usize;
            let c = nb.coords(i);
            let val = v[i];
            let mut roots = [0u32; 26];
            let mut nr = 0usize;
            let (mut o, mut d) = (0u32, -1i64);
            nb.for_each(i, c, |q, qc| {
                let l = labels[q];
                if l == 0 {
                } else if l >= h {
                    roots[nr] = find(&mut sets, l);
                    nr += 1;
                } else {
                    r_old_step(&sets, l, if natural { c } else { qc }, &mut o, &mut d);
                }
            });
            let s = if nr == 0 {
                let id = sets.len() as u32;
                sets.push(PixelSet {
                    parent: id,
                    peak_v: val,
                    peak: c,
                    kept: false,
                });
                id
            } else {
                let roots = &roots[..nr];
                let s = *roots.iter().min().expect("nr > 0");
                let su = s as usize;
                if val > sets[su].peak_v {
                    sets[su].peak_v = val;
                    sets[su].peak = c;
                }
                for &r in roots {
                    let ru = r as usize;
                    if r != s && sets[ru].parent == r {
                        sets[ru].parent = s;
                        if sets[ru].peak_v > sets[su].peak_v {
                            sets[su].peak_v = sets[ru].peak_v;
                            sets[su].peak = sets[ru].peak;
                        }
                    }
                }
                s
            };
            labels[i] = s;
            if o != 0 {
                match variant {
                    Variant::Idl => nebs.push((s, o)),
                    // The first ErodePass hands exactly these pixels over, each to R_old(i, h)
                    // as computed here (older labels do not change during pass A).
                    Variant::Apj => layer.push((iu, o)),
                }
            }
        }
        for &iu in px {
            let i = iu as usize;
            labels[i] = find(&mut sets, labels[i]);
        }

        // (B) Resolve the new sets. They are disjoint and never touch, so resolving them all at
        // once is the same as one after another.
        match variant {
            Variant::Apj => {
                // Repeated ErodePass = synchronous multi-source growth from the older clumps;
                // pass t+1 can only move pixels next to those moved in pass t.
                while !layer.is_empty() {
                    for &(p, o) in &layer {
                        labels[p as usize] = o;
                    }
                    queued.clear();
                    for &(p, _) in &layer {
                        let p = p as usize;
                        nb.for_each(p, nb.coords(p), |q, _| {
                            let l = labels[q];
                            if l >= h && l != QUEUED {
                                labels[q] = QUEUED;
                                queued.push(q as u32);
                            }
                        });
                    }
                    next.clear();
                    for &q in &queued {
                        let qi = q as usize;
                        let o = r_old(labels, &sets, nb, qi, nb.coords(qi), h, natural);
                        debug_assert!(o != 0, "a queued pixel touches a moved pixel");
                        next.push((q, o));
                    }
                    std::mem::swap(&mut layer, &mut next);
                }
            }
            Variant::Idl => {
                for e in nebs.iter_mut() {
                    e.0 = find(&mut sets, e.0);
                }
                nebs.sort_unstable();
                nebs.dedup();
                ranges.clear();
                ranges.resize(sets.len() - h as usize, (0, 0));
                let mut a = 0;
                while a < nebs.len() {
                    let s = nebs[a].0;
                    let mut b = a + 1;
                    while b < nebs.len() && nebs[b].0 == s {
                        b += 1;
                    }
                    ranges[(s - h) as usize] = (a as u32, b as u32);
                    a = b;
                }
                for &iu in px {
                    let i = iu as usize;
                    let s = labels[i];
                    let (a, b) = ranges[(s - h) as usize];
                    if a == b {
                        continue;
                    }
                    // Nearest candidate peak; candidates are in ascending id order, so a strict
                    // comparison gives ties to the lowest id.
                    let c = nb.coords(i);
                    let cands = &nebs[a as usize..b as usize];
                    let mut best = cands[0].1;
                    let mut bd = dist2(sets[best as usize].peak, c);
                    for &(_, cand) in &cands[1..] {
                        let dd = dist2(sets[cand as usize].peak, c);
                        if dd < bd {
                            best = cand;
                            bd = dd;
                        }
                    }
                    labels[i] = best;
                }
            }
        }
        // Sets that touched no older clump: new clumps, or (ApJ, lowest level) discarded.
        for &iu in px {
            let i = iu as usize;
            let s = labels[i];
            if s >= h {
                if newok {
                    sets[s as usize].kept = true;
                } else {
                    labels[i] = 0;
                }
            }
        }
    }
    (sets, order)
}

/// Accumulated statistics of one kept set.
#[derive(Debug, Clone, Copy)]
struct Moments {
    npix: usize,
    sum: f64,
    vmin: f64,
    bbox_min: [usize; 3],
    bbox_max: [usize; 3],
    edge: bool,
    bad: usize,
}

/// Rejection, ordering, MaxBad, final labels and the clump table (`docs/methods/clumpfind.md` §9,
/// §10). `processed` lists every pixel that may carry a label, so the cost is O(processed).
fn finish(
    v: &[f64],
    mask: Option<&[bool]>,
    nb: &Neighbourhood,
    sets: &[PixelSet],
    processed: &[u32],
    labels: &mut [u32],
    params: &ClumpFindParams,
) -> Vec<Clump> {
    let nx = nb.nx;
    let mut compact = vec![u32::MAX; sets.len()];
    let mut kept: Vec<usize> = Vec::new();
    for (id, s) in sets.iter().enumerate() {
        if s.kept {
            compact[id] = kept.len() as u32;
            kept.push(id);
        }
    }
    if kept.is_empty() {
        for &i in processed {
            labels[i as usize] = 0;
        }
        return Vec::new();
    }
    let mut mom = vec![
        Moments {
            npix: 0,
            sum: 0.0,
            vmin: f64::INFINITY,
            bbox_min: [usize::MAX; 3],
            bbox_max: [0; 3],
            edge: false,
            bad: 0,
        };
        kept.len()
    ];
    let count_bad = params.max_bad.is_some() && mask.is_some();
    for &iu in processed {
        let i = iu as usize;
        let l = labels[i];
        if l == 0 {
            continue;
        }
        let m = &mut mom[compact[l as usize] as usize];
        let val = v[i];
        let c = nb.coords(i);
        let r = c.map(|k| k as usize);
        m.npix += 1;
        m.sum += val;
        for (a, &ra) in r.iter().enumerate() {
            m.bbox_min[a] = m.bbox_min[a].min(ra);
            m.bbox_max[a] = m.bbox_max[a].max(ra);
        }
        m.vmin = m.vmin.min(val);
        m.edge |= nb.is_boundary(c);
        let x = r[0];
        if count_bad && x > 0 && x + 1 < nx {
            let mk = mask.expect("count_bad implies a mask");
            if !mk[i - 1] || !mk[i + 1] {
                m.bad += 1;
            }
        }
    }
    // Reject: too small; else on the edge; else one pixel thin on an existing axis.
    let mut survivors: Vec<usize> = (0..kept.len())
        .filter(|&c| {
            let m = &mom[c];
            if m.npix < params.min_pix {
                return false;
            }
            if m.edge && !params.allow_edge {
                return false;
            }
            let thin = (0..nb.ndim).any(|a| m.bbox_min[a] == m.bbox_max[a]);
            !(params.reject_thin && thin)
        })
        .collect();
    // Decreasing peak, stable (older first on ties: `kept` is in id order).
    survivors.sort_by(|&a, &b| sets[kept[b]].peak_v.total_cmp(&sets[kept[a]].peak_v));
    if let (Some(max_bad), true) = (params.max_bad, count_bad) {
        survivors.retain(|&c| (mom[c].bad as f64) <= max_bad * mom[c].npix as f64);
    }
    let mut final_label = vec![0u32; kept.len()];
    for (rank, &c) in survivors.iter().enumerate() {
        final_label[c] = rank as u32 + 1;
    }
    // Second pass: final labels, centroids and second moments. Moments are taken about the
    // bounding-box centre r0 (within the clump's extent of either centroid, so no harmful
    // cancellation, and finite whatever the signs of the values):
    // Σw(r−c)² = Σw(r−r0)² − (Σw(r−r0))²/Σw.
    let ns = survivors.len();
    let box_centre: Vec<[f64; 3]> = survivors
        .iter()
        .map(|&c| {
            let m = &mom[c];
            [0, 1, 2].map(|a| 0.5 * (m.bbox_min[a] + m.bbox_max[a]) as f64)
        })
        .collect();
    let vmin_of: Vec<f64> = survivors.iter().map(|&c| mom[c].vmin).collect();
    let bs = params.centroid_weight == CentroidWeight::BackgroundSubtracted;
    // Per survivor: Σ(v−m), Σ(v−m)(r−r0), Σ(r−r0), Σ(r−r0)², Σw, Σw(r−r0), Σw(r−r0)².
    let mut s_bg = vec![0.0f64; ns];
    let mut s_bg_r = vec![[0.0f64; 3]; ns];
    let mut s_r = vec![[0.0f64; 3]; ns];
    let mut s_r2 = vec![[0.0f64; 3]; ns];
    let mut s_w = vec![0.0f64; ns];
    let mut s_wr = vec![[0.0f64; 3]; ns];
    let mut s_wr2 = vec![[0.0f64; 3]; ns];
    for &iu in processed {
        let i = iu as usize;
        let l = labels[i];
        if l == 0 {
            continue;
        }
        let f = final_label[compact[l as usize] as usize];
        labels[i] = f;
        if f == 0 {
            continue;
        }
        let j = (f - 1) as usize;
        let val = v[i];
        let wb = val - vmin_of[j];
        let w = if bs { wb } else { val };
        s_bg[j] += wb;
        s_w[j] += w;
        let r = nb.coords(i);
        for a in 0..3 {
            let dr = r[a] as f64 - box_centre[j][a];
            s_bg_r[j][a] += wb * dr;
            s_r[j][a] += dr;
            s_r2[j][a] += dr * dr;
            s_wr[j][a] += w * dr;
            s_wr2[j][a] += w * dr * dr;
        }
    }
    survivors
        .iter()
        .enumerate()
        .map(|(j, &c)| {
            let m = &mom[c];
            let set = &sets[kept[c]];
            let r0 = box_centre[j];
            let bg_centroid = if s_bg[j] > 0.0 {
                [0, 1, 2].map(|a| r0[a] + s_bg_r[j][a] / s_bg[j])
            } else {
                [0, 1, 2].map(|a| r0[a] + s_r[j][a] / m.npix as f64)
            };
            // Uniform weights when background-subtracted weights vanish (a flat clump).
            let (w, wr, wr2) = if bs && s_w[j] <= 0.0 {
                (m.npix as f64, s_r[j], s_r2[j])
            } else {
                (s_w[j], s_wr[j], s_wr2[j])
            };
            let mut centroid = [0.0; 3];
            let mut size = [0.0; 3];
            for a in 0..3 {
                let mean = wr[a] / w;
                centroid[a] = r0[a] + mean;
                size[a] = (wr2[a] / w - mean * mean).max(0.0).sqrt();
            }
            Clump {
                id: j as u32 + 1,
                npix: m.npix,
                peak_value: set.peak_v,
                peak_pos: [0, 1, 2].map(|a| set.peak[a] as usize),
                centroid,
                centroid_background_subtracted: bg_centroid,
                sum: m.sum,
                bbox_min: m.bbox_min,
                bbox_max: m.bbox_max,
                touches_edge: m.edge,
                size,
            }
        })
        .collect()
}
