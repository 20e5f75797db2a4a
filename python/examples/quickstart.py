"""Quickstart: simulate a cluster field, reconstruct it with the four methods, detect the
cluster, and plot the maps (if matplotlib is installed).

    python python/examples/quickstart.py [--out quickstart.png]
"""

import argparse

import numpy as np

import wlmap

# Each method with the detector the paper pairs it with (docs/methods/study.md §1.1).
METHODS = [
    ("ks", {"smoothing_arcmin": 2.0}, "snr-clumps", {"k": 3.0, "min_pix": 1}),
    ("wiener", {"spectrum": "theory"}, "snr-clumps", {"k": 3.0, "min_pix": 1}),
    ("mrlens", {"k_sigma": 3.0}, "support-clumps", {"min_pix": 2}),
    ("glimpse", {"k_sigma": 4.0}, "clumps", {}),
]


def main():
    ap = argparse.ArgumentParser(description="wlmap quickstart")
    ap.add_argument("--field", type=int, default=53, help="paper field id (1 … 96)")
    ap.add_argument("--realisation", type=int, default=0)
    ap.add_argument("--out", default="quickstart.png", help="figure file")
    args = ap.parse_args()

    # 30 tomographic bins of noisy shear, [bin][y][x]; the 2D methods project them.
    sim = wlmap.simulate(field=args.field, realisation=args.realisation)
    print(sim)
    print(f"cluster at pixel {sim.position}, M = {sim.mass_msun_h:.2e} h^-1 Msun, z = {sim.redshift}")

    results = []
    for name, params, kind, det_params in METHODS:
        plan = wlmap.Method(name, **params).plan(sim.survey)  # once per survey
        rec = plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma)
        cat = wlmap.detect(rec, kind, **det_params)
        dist = np.hypot(cat["x"] - sim.position[0], cat["y"] - sim.position[1])
        found = f"nearest {dist.min():.1f} px from the cluster" if len(dist) else "none"
        where = ""
        if "z" in cat and len(dist):
            where = f" at z = {cat['z'][dist.argmin()]:.2f}"
        print(f"{name:8s} {rec.quantity:5s} {rec.map.shape}: {len(dist)} detection(s), {found}{where}")
        results.append((name, rec, cat))

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, axes = plt.subplots(1, len(results), figsize=(4 * len(results), 4))
    for ax, (name, rec, cat) in zip(axes, results):
        if rec.quantity == "delta":
            # GLIMPSE: the lens plane holding the largest δ.
            plane = int(np.unravel_index(rec.map.argmax(), rec.map.shape)[0])
            image = rec.map[plane]
            z_lo, z_hi = rec.planes[plane]
            title = f"{name}: δ, {z_lo:.2f} < z < {z_hi:.2f}"
        else:
            image = rec.map[0]
            title = f"{name}: κ"
        ax.imshow(image, origin="lower", cmap="magma")
        ax.scatter(cat["x"], cat["y"], s=60, facecolors="none", edgecolors="cyan")
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
