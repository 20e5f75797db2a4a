//! The synthesis atoms of the fit: one non-negative B-spline blob per significant starlet
//! coefficient.
//!
//! A significant coefficient of band j at θ says that the data hold structure of size ~2^j
//! pixels at θ. The gen-1 synthesis (sum of bands) would represent it by a single pixel
//! (its atoms are Diracs), which cannot carry the mass of an extended cluster: on the
//! noise-free 2×10¹⁴ h⁻¹M☉ field a Dirac-support fit recovers ~16 % of the mass. The atoms
//! here are those of the gen-2 synthesis of `docs/methods/reconstruction-2d.md` §1.4 (Sparse2D's
//! `rec_adjoint`): band j ↦ φ_j = H_0 H_1 ⋯ H_{j−1} δ_θ, the B3-spline scaling function of
//! level j (a Dirac for j = 0), periodic, separable, non-negative and of unit sum. With
//! non-negative amplitudes δ = Σ a_p φ_p ≥ 0 exactly, and δ = 0.0 exactly outside the
//! footprints of the atoms in use.

use crate::AtomLattice;

/// One synthesis atom: lens plane, starlet band j, and centre pixel (y, x).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Atom {
    /// Lens plane ℓ.
    pub plane: usize,
    /// Band j (0 finest), j < J.
    pub band: usize,
    /// Centre row.
    pub y: usize,
    /// Centre column.
    pub x: usize,
}

/// The 1D kernel u_j (periodic, length n) of the level-j B3-spline scaling function:
/// u_0 = e_0, u_{k+1} = h_k ⊛ u_k with h_k the dilated taps 3/8 at 0, 1/4 at ±2^k, 1/16 at
/// ±2^{k+1} (indices mod n, as the `Periodic` starlet border).
pub fn scaling_kernel_1d(n: usize, j: usize) -> Vec<f64> {
    let mut u = vec![0.0; n];
    u[0] = 1.0;
    for k in 0..j {
        let s = 1usize << k;
        let taps = [(0usize, 0.375), (s, 0.25), (2 * s, 0.0625)];
        let mut v = vec![0.0; n];
        for (i, vi) in v.iter_mut().enumerate() {
            let mut acc = 0.0;
            for &(t, w) in &taps {
                if t == 0 {
                    acc += w * u[i];
                } else {
                    acc += w * (u[(i + t) % n] + u[(i + n - t % n) % n]);
                }
            }
            *vi = acc;
        }
        u = v;
    }
    u
}

/// Atom kernels, footprints and cross-correlation tables for one grid and J wavelet bands.
#[derive(Debug, Clone)]
pub struct AtomDictionary {
    nx: usize,
    ny: usize,
    n_bands: usize,
    /// Non-zero taps (offset, value) of u_j along x and y.
    taps_x: Vec<Vec<(usize, f64)>>,
    taps_y: Vec<Vec<(usize, f64)>>,
    /// C_{jj'}(d) = Σ_t u_j(t) u_j'(t − d), `[j][j'][d]`, along x and y.
    corr_x: Vec<f64>,
    corr_y: Vec<f64>,
    spacing: Vec<usize>,
}

fn taps(u: &[f64]) -> Vec<(usize, f64)> {
    u.iter()
        .enumerate()
        .filter(|(_, v)| **v != 0.0)
        .map(|(i, v)| (i, *v))
        .collect()
}

fn correlations(kernels: &[Vec<f64>], n: usize) -> Vec<f64> {
    let nb = kernels.len();
    let mut c = vec![0.0; nb * nb * n];
    for j in 0..nb {
        for k in 0..nb {
            for d in 0..n {
                let mut s = 0.0;
                for t in 0..n {
                    s += kernels[j][t] * kernels[k][(t + n - d) % n];
                }
                c[(j * nb + k) * n + d] = s;
            }
        }
    }
    c
}

impl AtomDictionary {
    /// Atoms of J = `n_bands` wavelet bands on an `nx × ny` periodic grid, sampled on
    /// `lattice`.
    pub fn new(nx: usize, ny: usize, n_bands: usize, lattice: AtomLattice) -> Self {
        let kx: Vec<Vec<f64>> = (0..n_bands).map(|j| scaling_kernel_1d(nx, j)).collect();
        let ky: Vec<Vec<f64>> = (0..n_bands).map(|j| scaling_kernel_1d(ny, j)).collect();
        let spacing = (0..n_bands)
            .map(|j| match lattice {
                AtomLattice::Decimated => 1usize << j.max(1).saturating_sub(1),
                AtomLattice::Full => 1,
            })
            .collect();
        AtomDictionary {
            nx,
            ny,
            n_bands,
            taps_x: kx.iter().map(|u| taps(u)).collect(),
            taps_y: ky.iter().map(|u| taps(u)).collect(),
            corr_x: correlations(&kx, nx),
            corr_y: correlations(&ky, ny),
            spacing,
        }
    }

    /// Number of bands J.
    pub fn n_bands(&self) -> usize {
        self.n_bands
    }

    /// Lattice spacing of band j.
    pub fn spacing(&self, band: usize) -> usize {
        self.spacing[band]
    }

    /// The lattice atom that represents a significant coefficient of `band` at (y, x): the
    /// nearest lattice node (ties upwards), periodic.
    pub fn lattice_atom(&self, plane: usize, band: usize, y: usize, x: usize) -> Atom {
        let s = self.spacing[band];
        Atom {
            plane,
            band,
            y: ((y + s / 2) / s * s) % self.ny,
            x: ((x + s / 2) / s * s) % self.nx,
        }
    }

    /// ⟨φ_p, φ_q⟩ (spatial overlap; the planes are ignored):
    /// C^y_{jp jq}(yq − yp) · C^x_{jp jq}(xq − xp).
    #[inline]
    pub fn overlap(&self, p: &Atom, q: &Atom) -> f64 {
        let nb = self.n_bands;
        let dy = (q.y + self.ny - p.y) % self.ny;
        let dx = (q.x + self.nx - p.x) % self.nx;
        let k = p.band * nb + q.band;
        self.corr_y[k * self.ny + dy] * self.corr_x[k * self.nx + dx]
    }

    /// ‖φ_j‖².
    pub fn norm2(&self, band: usize) -> f64 {
        let k = band * self.n_bands + band;
        self.corr_y[k * self.ny] * self.corr_x[k * self.nx]
    }

    /// plane += amp · φ_atom (`plane` is one `[y][x]` map, row-major).
    pub fn stamp(&self, atom: &Atom, amp: f64, plane: &mut [f64]) {
        for &(dy, vy) in &self.taps_y[atom.band] {
            let row = ((atom.y + dy) % self.ny) * self.nx;
            let a = amp * vy;
            for &(dx, vx) in &self.taps_x[atom.band] {
                plane[row + (atom.x + dx) % self.nx] += a * vx;
            }
        }
    }

    /// ⟨map, φ_atom⟩ for one `[y][x]` map.
    pub fn project(&self, atom: &Atom, map: &[f64]) -> f64 {
        let mut s = 0.0;
        for &(dy, vy) in &self.taps_y[atom.band] {
            let row = ((atom.y + dy) % self.ny) * self.nx;
            let mut r = 0.0;
            for &(dx, vx) in &self.taps_x[atom.band] {
                r += map[row + (atom.x + dx) % self.nx] * vx;
            }
            s += vy * r;
        }
        s
    }

    /// Marks the footprint of the atom (pixels where φ_atom > 0) in a `[y][x]` mask.
    pub fn mark_footprint(&self, atom: &Atom, mask: &mut [bool]) {
        for &(dy, _) in &self.taps_y[atom.band] {
            let row = ((atom.y + dy) % self.ny) * self.nx;
            for &(dx, _) in &self.taps_x[atom.band] {
                mask[row + (atom.x + dx) % self.nx] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, Array3};
    use wlmap_starlet::{Border, Generation, Starlet};

    #[test]
    fn atoms_are_the_gen2_synthesis_of_a_single_coefficient() {
        // Stamping φ_j must equal Starlet::synthesis_gen2 of a unit coefficient in band j
        // (coarse plane 0): both are sums of at most 61² non-negative products of dyadic
        // fractions, exact to ~1e-16.
        let (nx, ny) = (24, 20);
        let st = Starlet::new(nx, ny, 5, Border::Periodic, Generation::First).unwrap();
        let dict = AtomDictionary::new(nx, ny, 4, AtomLattice::Full);
        for band in 0..4 {
            let atom = Atom {
                plane: 0,
                band,
                y: 3,
                x: 21,
            };
            let mut c = Array3::<f64>::zeros((5, ny, nx));
            c[[band, 3, 21]] = 1.0;
            let reference = st.synthesis_gen2(c.view()).unwrap();
            let mut mine = vec![0.0; nx * ny];
            dict.stamp(&atom, 1.0, &mut mine);
            let err = reference
                .iter()
                .zip(&mine)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-15, "band {band}: {err}");
            assert!(mine.iter().all(|&v| v >= 0.0));
            assert!((mine.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let n2: f64 = mine.iter().map(|v| v * v).sum();
            assert!((dict.norm2(band) - n2).abs() < 1e-15);
        }
    }

    #[test]
    fn overlap_table_equals_direct_inner_products() {
        let (nx, ny) = (16, 12);
        let dict = AtomDictionary::new(nx, ny, 4, AtomLattice::Full);
        let atoms = [
            Atom {
                plane: 0,
                band: 0,
                y: 1,
                x: 2,
            },
            Atom {
                plane: 0,
                band: 2,
                y: 11,
                x: 15,
            },
            Atom {
                plane: 0,
                band: 3,
                y: 5,
                x: 0,
            },
            Atom {
                plane: 0,
                band: 1,
                y: 0,
                x: 9,
            },
        ];
        let maps: Vec<Vec<f64>> = atoms
            .iter()
            .map(|a| {
                let mut m = vec![0.0; nx * ny];
                dict.stamp(a, 1.0, &mut m);
                m
            })
            .collect();
        for (i, p) in atoms.iter().enumerate() {
            for (j, q) in atoms.iter().enumerate() {
                let direct: f64 = maps[i].iter().zip(&maps[j]).map(|(a, b)| a * b).sum();
                assert!((dict.overlap(p, q) - direct).abs() < 1e-15);
                assert!((dict.project(p, &maps[j]) - direct).abs() < 1e-15);
            }
        }
        let _ = Array2::<f64>::zeros((1, 1));
    }

    #[test]
    fn lattice_rounds_to_the_nearest_node() {
        let dict = AtomDictionary::new(64, 64, 5, AtomLattice::Decimated);
        assert_eq!(
            (0..5).map(|j| dict.spacing(j)).collect::<Vec<_>>(),
            vec![1, 1, 2, 4, 8]
        );
        let a = dict.lattice_atom(3, 4, 35, 60);
        assert_eq!((a.y, a.x), (32, 0)); // 35 → 32, 60 → 64 ≡ 0
        let b = dict.lattice_atom(3, 1, 35, 60);
        assert_eq!((b.y, b.x), (35, 60));
    }
}
