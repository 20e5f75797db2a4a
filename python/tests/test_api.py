"""The package's API: listings, surveys, files, ClumpFind, detection and studies."""

import csv

import numpy as np
import pytest

import wlmap


def test_methods_list_the_registry_with_parameter_docs():
    m = wlmap.methods()
    assert list(m) == ["ks", "wiener", "mrlens", "glimpse"]
    assert m["glimpse"]["dimensionality"] == "3D" and m["ks"]["dimensionality"] == "2D"
    k = m["mrlens"]["parameters"]["k_sigma"]
    assert k["default"] == wlmap.Method("mrlens").parameters["k_sigma"]
    assert k["help"]
    d = wlmap.detectors()
    assert set(d) == {"support-clumps", "clumps", "snr-clumps"}
    assert "k" in d["snr-clumps"]["parameters"]


def test_method_parameters_include_defaults_and_given_values():
    m = wlmap.Method("ks", smoothing_arcmin=1.5)
    assert m.name == "ks" and m.dimensionality == "2D"
    assert m.parameters["smoothing_arcmin"] == 1.5
    assert m.parameters["nyquist"] == "complex"


def test_survey_constructors_and_projection():
    s = wlmap.Survey.paper()
    assert (s.nx, s.ny, s.pixel_arcmin, s.n_bins, s.sigma_e) == (64, 64, 1.0, 30, 0.25)
    # 1 galaxy/arcmin² per bin on 1′ pixels: σ = σ_e / √1 per bin, σ_e/√30 projected.
    assert np.allclose(s.pixel_noise_sigma, 0.25, rtol=1e-12)
    p = s.projected()
    assert p.n_bins == 1 and p.pixel_noise_sigma[0] == pytest.approx(0.25 / np.sqrt(30), rel=1e-12)
    b = s.bins[0]
    custom = wlmap.Survey(64, 64, 1.0, [{"z": b["z"], "pdf": b["pdf"], "n_gal_per_arcmin2": 1.0,
                                         "z_phot_lo": b["z_phot_lo"], "z_phot_hi": b["z_phot_hi"]}])
    assert custom.bins[0]["z_mean"] == b["z_mean"]
    assert s.cosmology == {"omega_m": 0.264, "omega_lambda": 0.736, "h": 0.71, "w": -1.0}
    assert wlmap.simulate(field=1, noiseless=True).survey == s


def test_default_noise_is_the_surveys_and_masks_take_infinite_sigma():
    sim = wlmap.simulate(field=53, realisation=0)
    plan = wlmap.Method("ks").plan(sim.survey)
    a = plan.reconstruct(sim.gamma1, sim.gamma2).map
    b = plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma).map
    assert np.array_equal(a, b)
    # The projected single bin is also accepted by a 2D plan of the tomographic survey.
    proj = wlmap.simulate(field=53, realisation=0, projected=True)
    c = plan.reconstruct(proj.gamma1, proj.gamma2, noise=proj.noise_sigma)
    assert c.map.shape == (1, 64, 64)
    sigma = np.full((1, 64, 64), proj.noise_sigma[0])
    sigma[0, :, :8] = np.inf  # a masked strip
    masked = wlmap.Method("wiener").plan(proj.survey).reconstruct(proj.gamma1, proj.gamma2, noise=sigma)
    assert np.isfinite(masked.map).all()


def test_reconstruction_attributes():
    sim = wlmap.simulate(field=53, realisation=0)
    rec = wlmap.Method("glimpse").plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
    n = rec.map.shape[0]
    assert rec.quantity == "delta" and n > 1
    assert rec.planes.shape == (n, 2) and (rec.planes[:, 1] > rec.planes[:, 0]).all()
    assert rec.support.shape == rec.map.shape and rec.support.dtype == np.bool_
    assert len(rec.noise_sigma) == n
    assert "rounds" in rec.diagnostics
    k = wlmap.Method("ks").plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
    assert k.quantity == "kappa" and k.map.shape == (1, 64, 64)
    assert k.noise_sigma[0] == wlmap.Method("ks").plan(sim.survey).map_noise_sigma[0]


def test_maps_round_trip_through_fits(tmp_path):
    sim = wlmap.simulate(field=53, realisation=0)
    rec = wlmap.Method("mrlens").plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
    wlmap.write_map(tmp_path / "k.fits", rec, header={"FIELD": 53})
    back = wlmap.read_map(tmp_path / "k.fits")
    assert np.array_equal(back.map, rec.map)
    assert np.array_equal(back.support_per_scale, rec.support_per_scale)
    assert back.diagnostics == rec.diagnostics and back.parameters == rec.parameters
    astropy_fits = pytest.importorskip("astropy.io.fits")
    with astropy_fits.open(tmp_path / "k.fits") as h:
        assert h[0].header["METHOD"] == "mrlens" and h[0].header["FIELD"] == 53


def test_shear_round_trips_through_fits(tmp_path):
    sim = wlmap.simulate(field=20, realisation=4)
    wlmap.write_shear(tmp_path / "s.fits", sim.gamma1, sim.gamma2, sim.survey, noise=sim.noise_sigma)
    back = wlmap.read_shear(tmp_path / "s.fits")
    assert np.array_equal(back.gamma1, sim.gamma1) and np.array_equal(back.gamma2, sim.gamma2)
    assert np.array_equal(back.noise_sigma, sim.noise_sigma) and back.survey == sim.survey


def test_clumpfind_finds_a_blob_in_2d_and_3d():
    y, x = np.mgrid[0:20, 0:24]
    blob = 10.0 * np.exp(-((x - 12) ** 2 + (y - 9) ** 2) / 8.0)
    labels, cat = wlmap.clumpfind(blob, tlow=1.0, delta=1.0, min_pixels=5)
    assert labels.shape == blob.shape and labels.dtype == np.int32
    assert list(cat["id"]) == [1]
    assert (cat["peak_x"][0], cat["peak_y"][0]) == (12, 9)
    assert abs(cat["centroid_x"][0] - 12) < 1e-12 and abs(cat["centroid_y"][0] - 9) < 1e-12
    assert cat["npix"][0] == (labels == 1).sum()
    cube = np.stack([blob * f for f in (0.2, 1.0, 0.2)])
    labels3, cat3 = wlmap.clumpfind(cube, tlow=1.0, delta=1.0)
    assert labels3.shape == cube.shape and cat3["peak_plane"][0] == 1
    # A mask that invalidates the peak moves it.
    valid = np.ones_like(blob, dtype=bool)
    valid[9, 12] = False
    _, masked = wlmap.clumpfind(blob, tlow=1.0, delta=1.0, min_pixels=5, valid=valid)
    assert (masked["peak_x"][0], masked["peak_y"][0]) != (12, 9)


def test_detect_on_a_strong_cluster_finds_it_in_every_method():
    sim = wlmap.simulate(field=53, realisation=0)
    for name, kind in [("ks", "snr-clumps"), ("wiener", "snr-clumps"),
                       ("mrlens", "support-clumps"), ("glimpse", "clumps")]:
        rec = wlmap.Method(name).plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
        cat = wlmap.detect(rec, kind)
        d = np.hypot(cat["x"] - 32, cat["y"] - 32)
        assert d.min() < 3, f"{name}: nearest detection {d.min():.1f} px from the cluster"
        if name == "glimpse":
            assert {"plane", "z", "peak_plane", "peak_z"} <= set(cat)


def test_a_study_runs_merges_reports_and_reads_back(tmp_path):
    config = {
        "study": {"name": "py", "seed": 5, "realisations": 4, "block": 2, "fields": [53]},
        "method": [
            {"label": "KS 3σ", "reconstructor": {"name": "ks"},
             "detector": {"kind": "snr-clumps", "k": 3.0, "min_pix": 1}},
        ],
    }
    out = tmp_path / "study"
    first = wlmap.study(config, out, threads=1, shard="0/2")
    assert first["computed"] == first["shard_tasks"] == 1 and first["total_tasks"] == 2
    rest = wlmap.study(config, out, threads=1)
    assert rest["computed"] == 1 and rest["skipped"] == 1
    assert str(wlmap.merge(out)).endswith("results.json")
    written = [str(p) for p in wlmap.report(out)]
    assert any(p.endswith("report.md") for p in written)
    t = wlmap.read_results(out)
    rates = t["detection_rates"]
    assert list(rates["field"]) == [53] and list(rates["method"]) == ["KS 3σ"]
    assert rates["realisations"][0] == 4
    with open(out / "detection_rates.csv") as f:
        row = next(csv.DictReader(f))
    # The CSV rounds to 4 decimals.
    assert abs(float(row["rate"]) - rates["rate"][0]) <= 5e-5
    assert int(row["detected"]) == rates["detected"][0]
    assert np.isnan(rates["false_rate_zcut"][0])  # a 2D method has no z cut
    f = t["false_detections"]
    assert list(f["method"]) == ["KS 3σ"] and f["fields"][0] == 1
