#!/usr/bin/env python3
"""The picture of a crowd's crush (issue "Dense crowds get through"): a 2-D run's density of
robots at its last state, and a window of it at one time, each robot a disc of the safety
distance coloured by its speed with an arrow towards its goal.

    swarm-rmp show random-goals --robots 10000 > rg.toml
    swarm-rmp run rg.toml --duration 60 --every 100 --out out/rg10000
    python3 scripts/crush.py rg.toml out/rg10000/trajectory.npz crush.png [T X Y HALF]

`T` (default 40 s) is the window's time, `(X, Y)` its centre and `HALF` its half-width
(default 24, 27 and 3 m: the middle of `random-goals` 10,000). Needs numpy and matplotlib
(`pip install ./python[plot]`) and Python 3.11's `tomllib`."""

import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402


def main(scenario, trajectory, out, at=40.0, cx=24.0, cy=27.0, half=3.0):
    with open(scenario, "rb") as f:
        table = tomllib.load(f)
    goals = np.array([g["target"] for g in table["goal"]])
    safety = table["collision"][0]["safety_distance"]
    run = np.load(trajectory)
    t, x, v = run["t"], run["x"], run["v"]
    lo, hi = x[0].min(0), x[0].max(0)
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.2))

    last = len(t) - 1
    cell = 2.5
    bins = [int(np.ceil((hi[d] - lo[d]) / cell)) for d in range(2)]
    extent = [[lo[d], lo[d] + bins[d] * cell] for d in range(2)]
    density, _, _ = np.histogram2d(x[last][:, 0], x[last][:, 1], bins=bins, range=extent)
    start = len(goals) / ((hi[0] - lo[0]) * (hi[1] - lo[1]))
    image = axes[0].imshow(
        (density / cell**2).T, origin="lower", extent=[*extent[0], *extent[1]], cmap="magma", vmin=0, vmax=25
    )
    fig.colorbar(image, ax=axes[0], label=f"robots per m² ({cell} m cells)", shrink=0.85)
    axes[0].set_title(f"{len(goals):,} robots: density at {t[last]:.0f} s\n({start:.1f} per m² at the start)")
    axes[0].set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    axes[0].add_patch(plt.Rectangle((cx - half, cy - half), 2 * half, 2 * half, fill=False, ec="c", lw=1.5))

    k = int(np.searchsorted(t, at))
    p, speed = x[k], np.linalg.norm(v[k], axis=1)
    inside = np.all(np.abs(p - [cx, cy]) < half + safety, axis=1)
    discs = EllipseCollection(
        safety, safety, 0, units="xy", offsets=p[inside], offset_transform=axes[1].transData,
        array=speed[inside], cmap="viridis", clim=(0, 1), edgecolors="k", linewidths=0.3,
    )
    axes[1].add_collection(discs)
    fig.colorbar(discs, ax=axes[1], label="speed (m/s)", shrink=0.85)
    towards = goals[inside] - p[inside]
    towards /= np.maximum(np.linalg.norm(towards, axis=1, keepdims=True), 1e-9)
    axes[1].quiver(
        p[inside, 0], p[inside, 1], towards[:, 0], towards[:, 1], color="crimson",
        angles="xy", scale_units="xy", scale=1 / 0.13, width=0.003,
    )
    axes[1].set_xlim(cx - half, cx + half)
    axes[1].set_ylim(cy - half, cy + half)
    axes[1].set_aspect("equal")
    axes[1].set_title(f"the window at {t[k]:.0f} s: discs of d_S ({safety} m) coloured by speed,\narrows towards each robot's goal")
    axes[1].set_xlabel("x (m)")
    fig.tight_layout()
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(*sys.argv[1:4], *map(float, sys.argv[4:8]))
