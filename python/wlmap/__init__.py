"""wlmap: weak-lensing mass mapping and cluster detection on numpy arrays.

The methods of the Rust workspace wlmap — Kaiser-Squires + Gaussian (``"ks"``), Wiener
(``"wiener"``), MRLens (``"mrlens"``) and GLIMPSE (``"glimpse"``) — with ClumpFind and the
study's detectors, the simulator of Leonard, Lanusse & Starck (2015), shear-catalogue binning,
detection studies and the project's FITS formats. Arrays are ``[plane][y][x]`` (x fastest),
float64; the shear convention is γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ (``SHEAR_CONVENTION``).

>>> import wlmap
>>> sim = wlmap.simulate(field=51, realisation=0)
>>> plan = wlmap.Method("mrlens", k_sigma=3.5).plan(sim.survey)
>>> rec = plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma)
>>> catalogue = wlmap.detect(rec, "support-clumps")

Computations release the GIL, and a plan may be used from several threads at once.
"""

from ._wlmap import (
    SHEAR_CONVENTION,
    Method,
    Plan,
    Reconstruction,
    ShearData,
    Simulation,
    Survey,
    __version__,
    bin_catalogue,
    clumpfind,
    detect,
    detectors,
    merge,
    methods,
    read_map,
    read_results,
    read_shear,
    report,
    simulate,
    study,
    write_map,
    write_shear,
)

__all__ = [
    "SHEAR_CONVENTION",
    "Method",
    "Plan",
    "Reconstruction",
    "ShearData",
    "Simulation",
    "Survey",
    "__version__",
    "bin_catalogue",
    "clumpfind",
    "detect",
    "detectors",
    "merge",
    "methods",
    "read_map",
    "read_results",
    "read_shear",
    "report",
    "simulate",
    "study",
    "write_map",
    "write_shear",
]
