"""Cost of the Python layer, and KS+Gaussian against lenspack + scipy.

For each method, at the paper geometry (64 × 64 pixels of 1′, 30 photo-z bins; field 53 with
noise), one plan is timed two ways in the same process and build:

- **Rust**: `Plan::reconstruct` on data prepared once, timed inside Rust
  (`wlmap._wlmap.rust_reconstruct_seconds`) — what a Rust caller pays;
- **Python**: `plan.reconstruct(gamma1, gamma2, noise=…)` timed with `time.perf_counter` —
  conversion and validation of the numpy input, the GIL release, the reconstruction, and the
  result handed back to numpy.

The two are measured in alternating blocks (so that a change of machine load hits both) and
the medians compared. Then Kaiser–Squires + Gaussian smoothing (σ = 2′ = 2 pixels, periodic)
from Python is timed against lenspack's `ks93` followed by `scipy.ndimage.gaussian_filter`
(σ = 2 pixels, `mode="wrap"`, the same periodic border) on the same projected shear.

Run it on a release build (`pip install ./python`), one thread:

    RAYON_NUM_THREADS=1 python python/bench/overhead.py [--json out.json]
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

import wlmap
from wlmap import _wlmap


def python_seconds(plan, g1, g2, noise, n):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        plan.reconstruct(g1, g2, noise=noise)
        out.append(time.perf_counter() - t)
    return out


def callable_seconds(f, n):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return out


def compare(name, plan, g1, g2, noise, calls, blocks):
    # Warm-up (caches, first-call allocations).
    _wlmap.rust_reconstruct_seconds(plan, g1, g2, max(calls // 10, 2), noise)
    python_seconds(plan, g1, g2, noise, max(calls // 10, 2))
    rust, py = [], []
    for _ in range(blocks):
        rust += _wlmap.rust_reconstruct_seconds(plan, g1, g2, calls, noise)
        py += python_seconds(plan, g1, g2, noise, calls)
    r, p = statistics.median(rust), statistics.median(py)
    return {
        "method": name,
        "bins_in": int(np.asarray(g1).shape[0]),
        "calls": len(rust),
        "rust_median_us": r * 1e6,
        "python_median_us": p * 1e6,
        "overhead_us": (p - r) * 1e6,
        "overhead_percent": 100.0 * (p - r) / r,
        "rust_min_us": min(rust) * 1e6,
        "python_min_us": min(py) * 1e6,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the numbers to this file")
    ap.add_argument("--scale", type=float, default=1.0, help="multiply the call counts")
    args = ap.parse_args()

    tomo = wlmap.simulate(field=53, realisation=0)
    proj = wlmap.simulate(field=53, realisation=0, projected=True)
    survey = tomo.survey
    s = args.scale
    cases = [
        # (label, method, data, calls per block, blocks)
        ("ks", wlmap.Method("ks"), proj, int(400 * s), 10),
        ("ks (30-bin input)", wlmap.Method("ks"), tomo, int(200 * s), 10),
        ("wiener", wlmap.Method("wiener"), proj, int(400 * s), 10),
        ("mrlens", wlmap.Method("mrlens"), proj, int(20 * s), 10),
        ("glimpse", wlmap.Method("glimpse"), tomo, int(20 * s), 10),
    ]
    rows = []
    for label, method, data, calls, blocks in cases:
        plan = method.plan(survey)
        row = compare(label, plan, data.gamma1, data.gamma2, data.noise_sigma, calls, blocks)
        rows.append(row)
        print(
            f"{label:<20} Rust {row['rust_median_us']:10.1f} µs   Python {row['python_median_us']:10.1f} µs"
            f"   overhead {row['overhead_us']:8.1f} µs ({row['overhead_percent']:+.2f} %)",
            flush=True,
        )

    result = {"overhead": rows}
    try:
        from lenspack.image.inversion import ks93
        from scipy.ndimage import gaussian_filter
    except ImportError as e:  # the comparison needs both
        print(f"lenspack comparison skipped: {e}", file=sys.stderr)
    else:
        g1, g2 = proj.gamma1[0], proj.gamma2[0]
        plan = wlmap.Method("ks", smoothing_arcmin=2.0).plan(survey)

        def ours():
            return plan.reconstruct(proj.gamma1, proj.gamma2, noise=proj.noise_sigma)

        def theirs():
            kE, _ = ks93(g1, g2)
            return gaussian_filter(kE, sigma=2.0, mode="wrap")

        n = int(2000 * s)
        ours(), theirs()
        t_ours, t_theirs = [], []
        for _ in range(10):
            t_ours += callable_seconds(ours, n // 10)
            t_theirs += callable_seconds(theirs, n // 10)
        a, b = statistics.median(t_ours), statistics.median(t_theirs)
        # Same operation up to scipy's kernel truncation at 4σ and the Nyquist treatment.
        diff = np.abs(ours().map[0] - theirs()).max() / np.abs(theirs()).max()
        lp = {
            "wlmap_ks_gaussian_us": a * 1e6,
            "lenspack_ks93_scipy_gaussian_us": b * 1e6,
            "speedup": b / a,
            "max_relative_difference": float(diff),
        }
        result["lenspack"] = lp
        print(
            f"KS + Gaussian σ = 2′: wlmap from Python {a * 1e6:.1f} µs, lenspack ks93 + scipy "
            f"gaussian_filter {b * 1e6:.1f} µs: {b / a:.1f}× faster "
            f"(maps agree to {diff:.1e} of their maximum)"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
