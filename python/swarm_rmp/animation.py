"""``RunResult.animate()``: a run as a matplotlib ``FuncAnimation`` (matplotlib is optional;
the viewer, ``viewer.html``, needs nothing).

Robots are coloured by index (matplotlib's tab10, then Dark2) up to a dozen and, beyond, along
a hue ramp by start angle about the swarm's centre, as the plot ramps a swarm (matplotlib's
hues, not the plot's exact palette). Trails show the last ``trail`` frames. 3-D runs
are drawn in their x-y projection.
"""

import numpy as np

NAMED = 12


def colours(x0):
    """One RGB colour per robot from its start position (``x0``: N × d)."""
    import matplotlib

    n = len(x0)
    if n <= NAMED:
        cycle = matplotlib.colormaps["tab10"].colors + matplotlib.colormaps["Dark2"].colors
        return np.array([cycle[i % len(cycle)] for i in range(n)])
    centre = x0[:, :2].mean(axis=0)
    angle = np.arctan2(x0[:, 1] - centre[1], x0[:, 0] - centre[0])
    return matplotlib.colormaps["hsv"]((angle + np.pi) / (2 * np.pi))[:, :3]


def animate(run, frames=200, interval=40, trail=20, ax=None):
    """The run's kept states as an animation of at most ``frames`` frames, ``interval`` ms
    apart, on ``ax`` (a new figure's axes by default)."""
    try:
        import matplotlib.pyplot as plt
        from matplotlib.animation import FuncAnimation
        from matplotlib.collections import LineCollection
    except ImportError as e:
        raise ImportError("RunResult.animate() needs matplotlib (pip install matplotlib); "
                          "viewer.html, from RunResult.save(), needs nothing") from e
    if frames < 1:
        raise ValueError(f"invalid frames: must be at least 1, got {frames}")
    t, xy = np.asarray(run.t), np.asarray(run.x)[..., :2]
    shown = np.unique(np.linspace(0, len(t) - 1, min(frames, len(t))).round().astype(int))
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    lo, hi = xy.min(axis=(0, 1)), xy.max(axis=(0, 1))
    pad = 0.05 * float((hi - lo).max()) + 0.1
    ax.set(xlim=(lo[0] - pad, hi[0] + pad), ylim=(lo[1] - pad, hi[1] + pad), xlabel="x (m)", ylabel="y (m)")
    ax.set_aspect("equal")
    rgb = colours(np.asarray(run.x)[0])
    size = 30 if len(rgb) <= 200 else max(2, 6000 / len(rgb))
    trails = LineCollection([], colors=rgb, linewidths=1, alpha=0.5)
    ax.add_collection(trails)
    dots = ax.scatter(xy[0, :, 0], xy[0, :, 1], c=rgb, s=size, zorder=3)
    scenario = run.summary.get("scenario", "")
    title = ax.set_title("")

    def draw(k):
        frame = shown[k]
        start = shown[max(0, k - trail)]
        trails.set_segments(list(np.swapaxes(xy[start:frame + 1], 0, 1)))
        dots.set_offsets(xy[frame])
        title.set_text(f"{scenario}  t = {t[frame]:.2f} s")
        return dots, trails, title

    draw(0)
    return FuncAnimation(ax.figure, draw, frames=len(shown), interval=interval, blit=False)
