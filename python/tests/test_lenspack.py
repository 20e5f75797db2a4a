"""Kaiser–Squires without smoothing against lenspack's `ks93`.

Conventions (docs/conventions.md): wlmap arrays are [y][x] with FFT frequency k1 along x and
k2 along y, and γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ. lenspack's `ks93(g1, g2)` builds
`k1, k2 = meshgrid(fftfreq(nx), fftfreq(ny))`, i.e. k1 along axis 1 (x) and k2 along axis 0 (y),
and applies κ̂_E = (P1 γ̂1 + P2 γ̂2), κ̂_B = −(P2 γ̂1 − P1 γ̂2) with P1 = (k1² − k2²)/k², P2 =
2 k1 k2/k² and κ̂(0) = 0. So the mapping is the identity: lenspack's (g1, g2) are wlmap's
(gamma1[0], gamma2[0]), its kE is `map[0]` and its kB is `kappa_b[0]`, with no sign flip or
transpose. On grids with an even side, lenspack's separate real FFTs of γ1 and γ2 zero P2 on
the Nyquist row and column; wlmap's default (`nyquist = "complex"`, unitary) keeps it, and
`nyquist = "zero_p2"` reproduces lenspack (docs/methods/reconstruction-2d.md §3). On odd grids
there is no Nyquist line and both policies are the same.

Tolerance: both sides are double-precision FFTs of 64-ish points per axis; each output value
is a sum of ~N² terms with rounding ~log2(N²)·ε·max|κ̂|, so the maps agree to ~1e-14 of the
map's amplitude. The issue's bound, 1e-12 relative to max|κ|, is used as it is.
"""

import numpy as np
import pytest

import wlmap

lenspack_inversion = pytest.importorskip("lenspack.image.inversion")

REL = 1e-12


def shear(ny, nx, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 0.05, (2, ny, nx))


def check(ny, nx, seed, **params):
    g1, g2 = shear(ny, nx, seed)
    survey = wlmap.Survey.single_plane(nx, ny, 1.0, z_source=1.0, n_gal_per_arcmin2=30.0)
    rec = wlmap.Method("ks", smoothing_arcmin=0, **params).plan(survey).reconstruct(g1, g2)
    kE, kB = lenspack_inversion.ks93(g1, g2)
    scale = np.abs(kE).max()
    assert np.abs(rec.map[0] - kE).max() <= REL * scale
    assert np.abs(rec.kappa_b[0] - kB).max() <= REL * np.abs(kB).max()


@pytest.mark.parametrize("shape", [(63, 65), (65, 65), (33, 47)])
def test_ks_without_smoothing_equals_lenspack_ks93_on_odd_grids(shape):
    check(*shape, seed=sum(shape))


@pytest.mark.parametrize("shape", [(64, 64), (64, 48), (63, 64)])
def test_ks_zero_p2_equals_lenspack_ks93_on_even_grids(shape):
    check(*shape, seed=sum(shape), nyquist="zero_p2")


def test_ks_equals_lenspack_on_a_simulated_cluster():
    sim = wlmap.simulate(field=53, realisation=0, projected=True)
    rec = wlmap.Method("ks", smoothing_arcmin=0, nyquist="zero_p2").plan(sim.survey).reconstruct(
        sim.gamma1, sim.gamma2, noise=sim.noise_sigma
    )
    kE, _ = lenspack_inversion.ks93(sim.gamma1[0], sim.gamma2[0])
    assert np.abs(rec.map[0] - kE).max() <= REL * np.abs(kE).max()
    # The cluster at pixel (32, 32) is a positive convergence peak in both.
    assert kE[32, 32] > 0 and rec.map[0, 32, 32] > 0
