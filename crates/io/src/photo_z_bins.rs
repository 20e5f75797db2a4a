//! Tomographic bins of a catalogue by photometric redshift, and each bin's n(z) estimated from
//! its galaxies.
//!
//! - **Equal counts** ([`equal_count_edges`]): with the N photo-z sorted, z₍₀₎ ≤ … ≤ z₍N−1₎,
//!   the edges are e₀ = z₍₀₎, e_k = z₍⌊kN/n⌋₎ (k = 1 … n−1), e_n = z₍N−1₎; bin k is
//!   [e_k, e_{k+1}) and the last bin is closed. Without ties bin k holds the ranks
//!   ⌊kN/n⌋ … ⌊(k+1)N/n⌋ − 1, so counts differ by at most one.
//! - **n(z)** ([`estimate_nz`]) on nodes z_j = j Δz (j = 0 … J, past the largest redshift):
//!   - point redshifts (true z of a simulation, or photo-z without errors): cloud-in-cell —
//!     galaxy i at t = z_i/Δz gives weight w_i (1 − f) to node ⌊t⌋ and w_i f to ⌊t⌋ + 1
//!     (f = t − ⌊t⌋), so the piecewise-linear table has the galaxies' weighted mean redshift
//!     exactly;
//!   - photo-z with errors σ_i: the sum of the galaxies' Gaussians N(z_i, σ_i²) truncated to
//!     z ≥ 0 (each renormalised to unit mass there), evaluated at the nodes (within ±6σ_i);
//!     galaxies with σ_i < Δz fall back to cloud-in-cell;
//!   - then p_j = m_j / (Δz Σ_j m_j) and a final renormalisation so that the trapezoid
//!     integral of the table is 1. Redshifts below 0 count at z = 0.
//!
//! Weights are the galaxies' shear weights w_i (1 + m_i): the effective source distribution of
//! a weighted mean shear (Σ w g / Σ w (1 + m)) is the weighted one.

use wlmap_core::{Error, Result};

/// Equal-count edges of `n_bins` bins for the photo-z values `z` (module docs). Errors when
/// there are fewer galaxies than bins, or when ties make two edges equal.
pub fn equal_count_edges(z: &[f64], n_bins: usize) -> Result<Vec<f64>> {
    if n_bins == 0 {
        return Err(Error::param("n_z_bins", 0, "must be at least 1"));
    }
    if z.len() < n_bins {
        return Err(Error::InvalidData(format!(
            "{} galaxies cannot fill {n_bins} equal-count photo-z bins",
            z.len()
        )));
    }
    let mut s = z.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    let mut edges = Vec::with_capacity(n_bins + 1);
    edges.push(s[0]);
    for k in 1..n_bins {
        edges.push(s[k * n / n_bins]);
    }
    edges.push(s[n - 1]);
    if let Some(w) = edges.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::InvalidData(format!(
            "equal-count photo-z edges {} and {} coincide ({}): too many tied photo-z values for {n_bins} bins; give z_edges",
            w,
            w + 1,
            edges[w]
        )));
    }
    Ok(edges)
}

/// The bin of photo-z `z` for `edges`: k with e_k ≤ z < e_{k+1}, the last bin closed
/// (z = e_n belongs to it); `None` outside [e₀, e_n] or for NaN.
pub fn z_bin_index(edges: &[f64], z: f64) -> Option<usize> {
    let n = edges.len().checked_sub(1)?;
    if n == 0 || !(z >= edges[0] && z <= edges[n]) {
        return None;
    }
    // partition_point: first edge > z; bin = that index − 1, clamped for z = e_n.
    Some((edges.partition_point(|&e| e <= z) - 1).min(n - 1))
}

/// The n(z) table `(z nodes, pdf)` of galaxies with redshifts `z`, optional Gaussian errors
/// `sigma` and weights `w` (module docs). Errors if the total weight is not positive.
pub fn estimate_nz(
    z: &[f64],
    sigma: Option<&[f64]>,
    w: &[f64],
    dz: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let total: f64 = w.iter().sum();
    if total.is_nan() || total <= 0.0 || z.is_empty() {
        return Err(Error::InvalidData(
            "cannot estimate n(z) of a bin without weighted galaxies".into(),
        ));
    }
    let top = z
        .iter()
        .enumerate()
        .map(|(i, &zi)| zi.max(0.0) + sigma.map_or(0.0, |s| 6.0 * s[i].max(0.0)))
        .fold(0.0f64, f64::max);
    // Two empty nodes past the top keep the last node's mass at zero.
    let n_nodes = (top / dz).floor() as usize + 3;
    let mut mass = vec![0.0; n_nodes];
    let inv_sqrt_2pi = 1.0 / (2.0 * std::f64::consts::PI).sqrt();
    for (i, (&zi, &wi)) in z.iter().zip(w).enumerate() {
        let zi = zi.max(0.0);
        let si = sigma.map_or(0.0, |s| s[i]);
        if si < dz {
            let t = zi / dz;
            let k = t.floor() as usize;
            let f = t - k as f64;
            mass[k] += wi * (1.0 - f);
            mass[k + 1] += wi * f;
            continue;
        }
        // Truncated Gaussian: mass above z = 0 is ½ erfc(−z_i/(σ_i √2)).
        let above = 0.5 * libm::erfc(-zi / (si * std::f64::consts::SQRT_2));
        let lo = ((zi - 6.0 * si) / dz).floor().max(0.0) as usize;
        let hi = (((zi + 6.0 * si) / dz).ceil() as usize).min(n_nodes - 1);
        let norm = wi * dz * inv_sqrt_2pi / (si * above);
        for (j, m) in mass.iter_mut().enumerate().take(hi + 1).skip(lo) {
            let u = (j as f64 * dz - zi) / si;
            *m += norm * (-0.5 * u * u).exp();
        }
    }
    let z_nodes: Vec<f64> = (0..n_nodes).map(|j| j as f64 * dz).collect();
    let sum: f64 = mass.iter().sum();
    let mut pdf: Vec<f64> = mass.iter().map(|m| m / (dz * sum)).collect();
    let trapz: f64 = pdf.windows(2).map(|p| 0.5 * dz * (p[0] + p[1])).sum();
    for p in &mut pdf {
        *p /= trapz;
    }
    Ok((z_nodes, pdf))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_count_bins_hold_equal_counts() {
        // 1000 distinct values, 3 bins: 333/333/334 by the rank rule.
        let z: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 1000) as f64 * 0.003)
            .collect();
        let e = equal_count_edges(&z, 3).unwrap();
        let mut counts = [0; 3];
        for &v in &z {
            counts[z_bin_index(&e, v).unwrap()] += 1;
        }
        assert_eq!(counts, [333, 333, 334]);
        let tied = vec![1.0; 10];
        assert!(equal_count_edges(&tied, 2).is_err());
        assert!(equal_count_edges(&[0.1], 2).is_err());
    }

    #[test]
    fn bin_index_follows_half_open_bins_with_a_closed_last_bin() {
        let e = [0.0, 0.5, 1.0];
        assert_eq!(z_bin_index(&e, 0.0), Some(0));
        assert_eq!(z_bin_index(&e, 0.5), Some(1));
        assert_eq!(z_bin_index(&e, 1.0), Some(1));
        assert_eq!(z_bin_index(&e, 1.0001), None);
        assert_eq!(z_bin_index(&e, -0.1), None);
        assert_eq!(z_bin_index(&e, f64::NAN), None);
    }

    #[test]
    fn cloud_in_cell_nz_keeps_the_weighted_mean_redshift() {
        // The trapezoid mean of a piecewise-linear CIC table equals the weighted mean of the
        // points exactly (linear assignment conserves the first moment); rounding only.
        let z = [0.312, 0.777, 1.2345, 0.9];
        let w = [1.0, 2.0, 0.5, 1.5];
        let (nodes, pdf) = estimate_nz(&z, None, &w, 0.01).unwrap();
        let bin = wlmap_core::RedshiftBin {
            z_phot_lo: 0.0,
            z_phot_hi: 2.0,
            z: nodes,
            pdf,
            n_gal_per_arcmin2: 1.0,
        };
        bin.validate(0).unwrap();
        let want: f64 = z.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / w.iter().sum::<f64>();
        assert!(
            (bin.mean_z() - want).abs() < 1e-12,
            "{} vs {want}",
            bin.mean_z()
        );
    }

    #[test]
    fn gaussian_nz_of_one_galaxy_is_its_gaussian() {
        // One galaxy at z = 1 with σ = 0.1: the table is the Gaussian (its mass below 0 is
        // 1e-23); mean 1 to the trapezoid-rule error of a smooth function, O(Δz²) ~ 1e-4 × σ².
        let (nodes, pdf) = estimate_nz(&[1.0], Some(&[0.1]), &[1.0], 0.01).unwrap();
        let peak = pdf.iter().cloned().fold(0.0, f64::max);
        let want = 1.0 / (0.1 * (2.0 * std::f64::consts::PI).sqrt());
        assert!((peak / want - 1.0).abs() < 1e-3, "{peak} vs {want}");
        let bin = wlmap_core::RedshiftBin {
            z_phot_lo: 0.0,
            z_phot_hi: 2.0,
            z: nodes,
            pdf,
            n_gal_per_arcmin2: 1.0,
        };
        assert!((bin.mean_z() - 1.0).abs() < 1e-6);
        assert!(estimate_nz(&[1.0], None, &[0.0], 0.01).is_err());
    }
}
