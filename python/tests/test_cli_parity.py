"""Same seed, same parameters: the package's arrays are bit-identical to the command line's
FITS output, for the simulator and every method (files read back with `wlmap.read_shear` /
`wlmap.read_map`, whose FITS round trips are exact, and cross-checked with astropy)."""

import csv

import numpy as np
import pytest

import wlmap

# One parameter choice per method that differs from the defaults where the method has an
# obvious knob, so that parameters are seen to travel the same way through both interfaces.
METHODS = {
    "ks": {"smoothing_arcmin": 1.5},
    "wiener": {"spectrum": "theory"},
    "mrlens": {"k_sigma": 3.5},
    "glimpse": {},
}


def assert_identical(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} vs {b.shape}"
    assert a.dtype == b.dtype, f"{what}: dtypes {a.dtype} vs {b.dtype}"
    # Bitwise: equal values and equal NaN positions (array_equal with equal_nan compares values;
    # the view as integers also separates 0.0 from -0.0).
    if a.dtype == np.float64:
        assert np.array_equal(a.view(np.int64), b.view(np.int64)), f"{what}: bits differ"
    else:
        assert np.array_equal(a, b), f"{what}: values differ"


@pytest.mark.parametrize(
    "kwargs, args",
    [
        (dict(field=51, realisation=3, seed=7), ["--field", 51, "--realisation", 3, "--seed", 7]),
        (dict(field=20, noiseless=True), ["--field", 20, "--noiseless"]),
        (
            dict(field=5, realisation=0, projected=True),
            ["--field", 5, "--realisation", 0, "--projected"],
        ),
        (
            dict(mass=2e14, redshift=0.6, field=1000, realisation=2, concentration=5.0),
            ["--mass", 2e14, "--redshift", 0.6, "--field", 1000, "--realisation", 2,
             "--concentration", 5.0],
        ),
    ],
)
def test_simulate_is_bit_identical_to_the_cli(cli, tmp_path, kwargs, args):
    path = tmp_path / "shear.fits"
    cli("simulate", *args, "--out", path)
    sim = wlmap.simulate(**kwargs)
    f = wlmap.read_shear(path)
    assert_identical(sim.gamma1, f.gamma1, "gamma1")
    assert_identical(sim.gamma2, f.gamma2, "gamma2")
    assert_identical(sim.noise_sigma, f.noise_sigma, "noise sigma")
    assert sim.survey == f.survey


def test_shear_files_read_the_same_with_astropy(cli, tmp_path):
    fits = pytest.importorskip("astropy.io.fits")
    path = tmp_path / "shear.fits"
    cli("simulate", "--field", 51, "--realisation", 0, "--out", path)
    sim = wlmap.simulate(field=51, realisation=0)
    with fits.open(path) as hdul:
        assert_identical(sim.gamma1, hdul["GAMMA1"].data.astype(np.float64), "GAMMA1")
        assert_identical(sim.gamma2, hdul["GAMMA2"].data.astype(np.float64), "GAMMA2")


@pytest.mark.parametrize("name", sorted(METHODS))
def test_every_method_is_bit_identical_to_the_cli(cli, tmp_path, name):
    params = METHODS[name]
    shear = tmp_path / "shear.fits"
    out = tmp_path / f"{name}.fits"
    cli("simulate", "--field", 53, "--realisation", 1, "--seed", 11, "--out", shear)
    sets = [a for k, v in params.items() for a in ("--set", f"{k}={v}")]
    cli("reconstruct", "--method", name, "--input", shear, *sets, "--out", out)

    sim = wlmap.simulate(field=53, realisation=1, seed=11)
    rec = wlmap.Method(name, **params).plan(sim.survey).reconstruct(
        sim.gamma1, sim.gamma2, noise=sim.noise_sigma
    )
    ref = wlmap.read_map(out)
    assert rec.method == ref.method == name
    assert_identical(rec.map, ref.map, "map")
    assert_identical(rec.planes, ref.planes, "planes")
    for attr in ("support", "support_per_scale", "kappa_b", "noise_sigma"):
        a, b = getattr(rec, attr), getattr(ref, attr)
        assert (a is None) == (b is None), attr
        if a is not None:
            assert_identical(a, b, attr)
    # Diagnostics travel through FITS header cards, which hold every f64 exactly. A name too
    # long to be kept in the card's comment comes back upper-cased (the keyword), so names are
    # compared without case.
    ref_diag = {k.lower(): v for k, v in ref.diagnostics.items()}
    assert list(rec.diagnostics) == list(ref_diag)
    for k, v in rec.diagnostics.items():
        assert_identical(np.float64(v), np.float64(ref_diag[k]), f"diagnostic {k}")
    assert rec.parameters == ref.parameters


def test_detections_match_the_cli_catalogue(cli, tmp_path):
    shear, kappa, peaks = tmp_path / "s.fits", tmp_path / "k.fits", tmp_path / "p.csv"
    cli("simulate", "--field", 53, "--realisation", 0, "--out", shear)
    cli("reconstruct", "--method", "mrlens", "--input", shear, "--out", kappa)
    cli("detect", "--input", kappa, "--detector", "support-clumps", "--out", peaks)
    with open(peaks) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    table = {k: np.array([float(r[k]) for r in rows]) for k in ("x", "y", "peak", "npix", "peak_x")}
    cat = wlmap.detect(wlmap.read_map(kappa), "support-clumps")
    assert len(cat["x"]) == len(rows) > 0
    # The CSV holds 6 decimals (x, y) and 7 significant digits (peak): half a unit of the last.
    np.testing.assert_allclose(cat["x"], table["x"], rtol=0, atol=5e-7)
    np.testing.assert_allclose(cat["y"], table["y"], rtol=0, atol=5e-7)
    np.testing.assert_allclose(cat["peak"], table["peak"], rtol=5e-7, atol=0)
    np.testing.assert_array_equal(cat["npix"], table["npix"])
    np.testing.assert_array_equal(cat["peak_x"], table["peak_x"])


def test_binned_catalogues_are_bit_identical_to_the_cli(cli, tmp_path):
    rng = np.random.default_rng(3)
    n = 2000
    ra = 150.0 + rng.uniform(-0.2, 0.2, n)
    dec = 2.0 + rng.uniform(-0.2, 0.2, n)
    e1, e2 = rng.normal(0, 0.25, (2, n))
    w = rng.uniform(0.5, 2.0, n)
    z = rng.uniform(0.3, 1.5, n)
    csv = tmp_path / "cat.csv"
    np.savetxt(csv, np.column_stack([ra, dec, e1, e2, w, z]), delimiter=",",
               header="ra,dec,e1,e2,w,zp", comments="", fmt="%.17g")
    out = tmp_path / "shear.fits"
    cli("catalog", "bin", "--catalog", csv, "--set", "e1_sign=1", "--set", "e2_sign=-1",
        "--set", "weight_column=w", "--set", "z_phot_column=zp", "--set", "n_z_bins=3",
        "--set", "pixel_arcmin=2", "--out", out)
    ref = wlmap.read_shear(out)
    # The CSV holds every value exactly (17 significant digits), so the inputs are the same.
    got = wlmap.bin_catalogue(ra, dec, e1, e2, weight=w, z=z, e1_sign=1, e2_sign=-1,
                              n_z_bins=3, pixel_arcmin=2)
    for attr in ("gamma1", "gamma2", "noise_sigma", "counts"):
        assert_identical(getattr(got, attr), getattr(ref, attr), attr)
    assert got.survey == ref.survey
    # A table with named columns gives the same.
    table = {"RA": ra, "DEC": dec, "E1": e1, "E2": e2, "w": w, "zp": z}
    via_table = wlmap.bin_catalogue(table, e1_sign=1, e2_sign=-1, ra_column="RA",
                                    dec_column="DEC", e1_column="E1", e2_column="E2",
                                    weight_column="w", z_phot_column="zp", n_z_bins=3,
                                    pixel_arcmin=2)
    assert_identical(via_table.gamma1, ref.gamma1, "gamma1 from a table")
