"""Shared helpers of the uavplan figure scripts: reading the tool's JSON, saving PNG + SVG.

The C++ side (src/experiment) writes every number; these scripts only draw.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only; no display is needed
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _save_atomic(fig, path, fmt, **kwargs):
    """Draws into a temporary beside path, then renames it into place, so that a failed or
    killed run never leaves a truncated figure or destroys the previous one."""
    directory, name = os.path.split(path)
    tmp = os.path.join(directory, ".%s.tmp-%d" % (name, os.getpid()))
    try:
        with open(tmp, "wb") as f:
            fig.savefig(f, format=fmt, **kwargs)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save(fig, base):
    """Writes base.png (150 dpi) and base.svg, each atomically."""
    _save_atomic(fig, base + ".png", "png", dpi=150, bbox_inches="tight")
    _save_atomic(fig, base + ".svg", "svg", bbox_inches="tight")
    plt.close(fig)


def args(n, usage):
    if len(sys.argv) != n + 1:
        sys.exit("usage: " + usage)
    return sys.argv[1:]


def draw_surface(ax, grid, alpha=0.85):
    """Terrain surface of a height grid on a 3-D axis, km on every axis."""
    import numpy as np

    x = np.asarray(grid["x"])
    y = np.asarray(grid["y"])
    z = np.asarray(grid["z"])
    xx, yy = np.meshgrid(x, y)
    stride = max(1, int(np.ceil(len(x) / 100.0)))  # 3-D rendering cost grows with the quads
    ax.plot_surface(xx, yy, z, cmap="terrain", linewidth=0, antialiased=True, alpha=alpha,
                    rstride=stride, cstride=stride, rasterized=True, vmin=z.min() - 0.2 * (z.max() - z.min() + 1e-9))
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_zlabel("z (km)")
    return z


def draw_contours(ax, grid, levels=14):
    import numpy as np

    x = np.asarray(grid["x"])
    y = np.asarray(grid["y"])
    z = np.asarray(grid["z"])
    cs = ax.contourf(x, y, z, levels=levels, cmap="terrain", alpha=0.9)
    for c in cs.collections:
        c.set_rasterized(True)  # keeps the SVG small; lines and labels stay vector
    ax.contour(x, y, z, levels=levels, colors="k", linewidths=0.3, alpha=0.4)
    for i, p in enumerate(grid.get("peaks", [])):
        ax.plot(p["x0"], p["y0"], marker="^", color="darkred", markersize=8,
                markeredgecolor="white", linestyle="none",
                label="threat peak" if i == 0 else None)
        ax.annotate("h=%g" % p["h"], (p["x0"], p["y0"]), textcoords="offset points",
                    xytext=(5, 5), fontsize=7, color="darkred")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_aspect("equal")
    return cs


def mark_endpoints(ax, grid, three_d=False):
    s, t = grid["start"], grid["target"]
    if three_d:
        ax.scatter([s[0]], [s[1]], [s[2]], color="lime", edgecolor="k", s=50, depthshade=False,
                   zorder=10)
        ax.scatter([t[0]], [t[1]], [t[2]], color="magenta", edgecolor="k", s=60, marker="*",
                   depthshade=False, zorder=10)
        ax.text(s[0], s[1], s[2] + 0.6, "S", fontsize=10, weight="bold")
        ax.text(t[0], t[1], t[2] + 0.6, "T", fontsize=10, weight="bold")
    else:
        ax.plot(s[0], s[1], "o", color="lime", markeredgecolor="k", markersize=8, label="S")
        ax.plot(t[0], t[1], "*", color="magenta", markeredgecolor="k", markersize=12, label="T")
        ax.annotate("S", (s[0], s[1]), xytext=(6, 4), textcoords="offset points", weight="bold")
        ax.annotate("T", (t[0], t[1]), xytext=(-14, -12), textcoords="offset points",
                    weight="bold")
