"""Bad input from Python: a clear exception naming the key or position and the value, or a
documented conversion (float32, integer and non-contiguous arrays)."""

import numpy as np
import pytest

import wlmap


@pytest.fixture(scope="module")
def sim():
    return wlmap.simulate(field=51, realisation=0)


@pytest.fixture(scope="module")
def ks_plan(sim):
    return wlmap.Method("ks").plan(sim.survey)


@pytest.fixture(scope="module")
def glimpse_plan(sim):
    return wlmap.Method("glimpse").plan(sim.survey)


def test_wrong_grid_is_a_value_error_with_both_shapes(ks_plan, sim):
    with pytest.raises(ValueError, match=r"64 × 63 pixels .* 64 × 64"):
        ks_plan.reconstruct(sim.gamma1[:, :, :63], sim.gamma2[:, :, :63])


def test_gamma1_and_gamma2_of_different_shapes_are_refused(ks_plan, sim):
    with pytest.raises(ValueError, match=r"gamma1 has shape \[30, 64, 64\] but gamma2 has \[1, 64, 64\]"):
        ks_plan.reconstruct(sim.gamma1, sim.gamma2[:1])


def test_arrays_of_one_or_four_dimensions_are_refused(ks_plan, sim):
    with pytest.raises(ValueError, match="gamma1: expected a 2-D"):
        ks_plan.reconstruct(sim.gamma1.ravel(), sim.gamma2.ravel())
    with pytest.raises(ValueError, match="4-D"):
        ks_plan.reconstruct(sim.gamma1[None], sim.gamma2[None])


def test_nan_shear_names_bin_and_pixel(ks_plan, sim):
    g1 = sim.gamma1.copy()
    g1[4, 10, 7] = np.nan
    with pytest.raises(ValueError, match=r"non-finite shear \(NaN.*bin 4 at pixel \(x=7, y=10\)"):
        ks_plan.reconstruct(g1, sim.gamma2)


def test_nan_noise_names_the_bin(ks_plan, sim):
    noise = sim.noise_sigma.copy()
    noise[2] = np.nan
    with pytest.raises(ValueError, match="NOISE sigma of bin 2 is NaN"):
        ks_plan.reconstruct(sim.gamma1, sim.gamma2, noise=noise)


def test_unknown_parameter_names_the_key(sim):
    with pytest.raises(ValueError, match="unknown field `k_sigm`"):
        wlmap.Method("mrlens", k_sigm=3.0)
    rec = wlmap.Method("ks").plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
    with pytest.raises(ValueError, match=r"unknown detector `peaks`"):
        wlmap.detect(rec, "peaks")
    with pytest.raises(ValueError, match="unknown field `kk`"):
        wlmap.detect(rec, "snr-clumps", kk=3.0)


def test_unknown_method_lists_the_methods():
    with pytest.raises(ValueError, match=r"unknown method `kaiser`.*ks, wiener, mrlens, glimpse"):
        wlmap.Method("kaiser")


def test_negative_k_is_refused_naming_key_and_value(sim):
    with pytest.raises(ValueError, match=r"`k_sigma` = -1"):
        wlmap.Method("mrlens", k_sigma=-1.0)
    with pytest.raises(ValueError, match=r"`k_sigma` = -2"):
        wlmap.Method("glimpse", k_sigma=-2)
    rec = wlmap.Method("ks").plan(sim.survey).reconstruct(sim.gamma1, sim.gamma2)
    with pytest.raises(ValueError, match=r"`k` = -3"):
        wlmap.detect(rec, "snr-clumps", k=-3.0)


def test_a_wrongly_typed_value_names_the_key():
    with pytest.raises(ValueError, match="k_sigma"):
        wlmap.Method("mrlens", k_sigma="three")
    with pytest.raises(ValueError, match="`k_sigma` = None"):
        wlmap.Method("mrlens", k_sigma=None)


def test_bin_count_that_does_not_match_the_survey_is_refused(glimpse_plan, ks_plan, sim):
    with pytest.raises(ValueError, match=r"29 bin\(s\) but the survey has 30"):
        glimpse_plan.reconstruct(sim.gamma1[:29], sim.gamma2[:29])
    # A 2D method takes the 30 bins or their projection, nothing else.
    with pytest.raises(ValueError, match=r"2 bin\(s\) but the survey has 30 \(a 2D method"):
        ks_plan.reconstruct(sim.gamma1[:2], sim.gamma2[:2])
    with pytest.raises(ValueError, match=r"noise has 29 value\(s\) for 30 bin\(s\)"):
        glimpse_plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma[:29])


def test_float32_input_is_converted_to_float64(ks_plan, sim):
    g1, g2 = sim.gamma1.astype(np.float32), sim.gamma2.astype(np.float32)
    got = ks_plan.reconstruct(g1, g2).map
    # Widening float32 → float64 is exact, so the result is that of the widened arrays.
    want = ks_plan.reconstruct(g1.astype(np.float64), g2.astype(np.float64)).map
    assert got.dtype == np.float64
    assert np.array_equal(got, want)


def test_non_contiguous_and_fortran_arrays_are_copied_to_row_major(ks_plan, sim):
    want = ks_plan.reconstruct(sim.gamma1, sim.gamma2).map
    # A strided view (every bin twice, then every other one) and a Fortran-ordered copy.
    g1 = np.repeat(sim.gamma1, 2, axis=0)[::2]
    g2 = np.repeat(sim.gamma2, 2, axis=0)[::2]
    assert not g1.flags.c_contiguous
    assert np.array_equal(ks_plan.reconstruct(g1, g2).map, want)
    f1, f2 = np.asfortranarray(sim.gamma1), np.asfortranarray(sim.gamma2)
    assert np.array_equal(ks_plan.reconstruct(f1, f2).map, want)
    # A reversed view is a different field, reconstructed as such (not silently re-reversed).
    rev = ks_plan.reconstruct(sim.gamma1[:, ::-1], sim.gamma2[:, ::-1]).map
    assert np.array_equal(rev, ks_plan.reconstruct(sim.gamma1[:, ::-1].copy(), sim.gamma2[:, ::-1].copy()).map)


def test_complex_or_string_arrays_are_type_errors(ks_plan, sim):
    with pytest.raises(TypeError, match="gamma1: expected an array of real numbers, got dtype complex128"):
        ks_plan.reconstruct(sim.gamma1.astype(complex), sim.gamma2)
    with pytest.raises(TypeError, match="gamma2"):
        ks_plan.reconstruct(sim.gamma1, "shear")


def test_survey_values_are_checked():
    with pytest.raises(ValueError, match=r"`grid.nx` = 1"):
        wlmap.Survey.single_plane(1, 64, 1.0, 1.0, 30.0)
    with pytest.raises(ValueError, match=r"`sigma_e` = -0.25"):
        wlmap.Survey.single_plane(64, 64, 1.0, 1.0, 30.0, sigma_e=-0.25)
    with pytest.raises(ValueError, match="omega_k"):
        wlmap.Survey.single_plane(64, 64, 1.0, 1.0, 30.0, cosmology={"omega_k": 0.1})
    with pytest.raises(ValueError, match=r"bins\[0\]: missing key `pdf`"):
        wlmap.Survey(64, 64, 1.0, [{"z": [0.5, 1.0], "n_gal_per_arcmin2": 10.0}])


def test_simulate_checks_its_arguments():
    with pytest.raises(ValueError, match="mass needs redshift"):
        wlmap.simulate(mass=1e14)
    with pytest.raises(ValueError, match=r"`redshift` = 3"):
        wlmap.simulate(mass=1e14, redshift=3.0)
    with pytest.raises(ValueError, match="97"):
        wlmap.simulate(field=97)
    with pytest.raises(OverflowError):
        wlmap.simulate(field=1, realisation=-1)


def test_missing_files_are_file_not_found_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.fits"):
        wlmap.read_shear(tmp_path / "nothing.fits")
    with pytest.raises(OSError):
        (tmp_path / "junk.fits").write_bytes(b"not a FITS file")
        wlmap.read_shear(tmp_path / "junk.fits")


def test_clumpfind_options_are_checked():
    blob = np.exp(-((np.arange(20)[:, None] - 9) ** 2 + (np.arange(24) - 12) ** 2) / 8.0)
    with pytest.raises(ValueError, match=r"`levels.tlow` = -1"):
        wlmap.clumpfind(blob, tlow=-1, delta=0.1)
    with pytest.raises(ValueError, match=r"`connectivity` = 6"):
        wlmap.clumpfind(blob, tlow=0.1, delta=0.1, connectivity=6)
    with pytest.raises(ValueError, match="watershed"):
        wlmap.clumpfind(blob, tlow=0.1, delta=0.1, split="watershed")
    with pytest.raises(TypeError, match="give tlow and delta, or levels"):
        wlmap.clumpfind(blob, tlow=0.1)


def test_catalogue_signs_must_be_given_and_be_plus_or_minus_one():
    ra = dec = e = np.zeros(10)
    with pytest.raises(TypeError, match="e1_sign"):
        wlmap.bin_catalogue(ra, dec, e, e)
    with pytest.raises(ValueError, match=r"`e1_sign` = 2"):
        wlmap.bin_catalogue(ra, dec, e, e, e1_sign=2, e2_sign=1)
    with pytest.raises(ValueError, match="pixel_arcmin"):
        wlmap.bin_catalogue(ra, dec, e, e, e1_sign=1, e2_sign=1, pixel_arcmin=-1.0)
    with pytest.raises(ValueError, match="has 9 rows but column ra has 10"):
        wlmap.bin_catalogue(ra, dec[:9], e, e, e1_sign=1, e2_sign=1)


def test_study_configuration_errors_name_the_key(tmp_path):
    with pytest.raises(ValueError, match="realisatons"):
        wlmap.study({"study": {"realisatons": 4}}, tmp_path / "out")
    with pytest.raises(ValueError, match="shard"):
        wlmap.study(preset="quick", out=tmp_path / "o", shard="3/2")
    with pytest.raises(ValueError, match="unknown preset|nosuch"):
        wlmap.study(preset="nosuch", out=tmp_path / "o")


def test_a_panic_in_the_library_is_a_runtime_error_not_an_abort():
    from wlmap import _wlmap

    with pytest.raises(RuntimeError, match="internal error in wlmap.*deliberate panic"):
        _wlmap._panic_inside_guard()
    # The interpreter and the package still work afterwards.
    assert wlmap.simulate(field=1, noiseless=True).gamma1.shape == (30, 64, 64)
