"""Shared helpers of the uavplan figure scripts: the style, reading the tool's JSON, saving
PNG / SVG / PDF with a sidecar of the figure's size and smallest text.

The C++ side (src/experiment) writes every number; these scripts only draw.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only; no display is needed
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.text import Text  # noqa: E402

# One style for every figure (paper.mplstyle); the widths a journal gives a figure.
plt.style.use(os.path.join(os.path.dirname(os.path.abspath(__file__)), "paper.mplstyle"))
COLUMN_IN = 3.5
PAGE_IN = 7.0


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


def formats():
    """The formats to write: $UAVPLAN_PLOT_FORMATS (uavplan sets it from --format), comma
    separated, default png and svg."""
    wanted = os.environ.get("UAVPLAN_PLOT_FORMATS", "png,svg")
    out = [f.strip() for f in wanted.split(",") if f.strip()]
    for f in out:
        if f not in ("png", "svg", "pdf"):
            sys.exit("UAVPLAN_PLOT_FORMATS: unknown format %r (png, svg or pdf)" % f)
    return out


def text_sizes(fig):
    """(size in points, text) of every text the figure draws (titles, labels, tick labels,
    legends, annotations), and the texts that run past the figure's edge; found in the artist
    tree after a draw, so that the numbers are what the file holds."""
    fig.canvas.draw()
    box = fig.bbox
    # Tick labels of ticks outside the axis range keep a stale position and are not drawn: only
    # the labels of the ticks an axis draws count.
    undrawn = set()
    for ax in fig.axes:
        for axis in [getattr(ax, n) for n in ("xaxis", "yaxis", "zaxis") if hasattr(ax, n)]:
            every = axis.get_major_ticks() + axis.get_minor_ticks()
            drawn = set(id(t) for t in axis._update_ticks())
            for tick in every:
                if id(tick) not in drawn or not ax.axison:
                    undrawn.update((id(tick.label1), id(tick.label2)))
    sizes, clipped = [], []
    for t in fig.findobj(Text):
        if not t.get_visible() or not t.get_text().strip() or id(t) in undrawn:
            continue
        try:
            ext = t.get_window_extent()
        except RuntimeError:
            continue
        if ext.x1 < box.x0 or ext.x0 > box.x1 or ext.y1 < box.y0 or ext.y0 > box.y1:
            continue  # a tick label outside the axis range is not drawn
        sizes.append((float(t.get_fontsize()), t.get_text()))
        if ext.x0 < box.x0 - 1 or ext.x1 > box.x1 + 1 or ext.y0 < box.y0 - 1 or ext.y1 > box.y1 + 1:
            clipped.append(t.get_text())
    return sizes, clipped


def axes_summary(fig):
    """Per axes of the figure its labels, limits and aspect as drawn (colour bars included, with
    the scale's range as their limits) and the labels of the artists it holds (what a legend
    would list): what tests check the units, ranges and marks of a figure by."""
    out = []
    every = []
    for ax in fig.axes:
        every += [ax] + list(ax.child_axes)  # inset axes (a colour bar beside a map) too
    for ax in every:
        item = {"title": " ".join(t.get_text() for t in (ax.title, ax._left_title, ax._right_title)
                                  if t.get_text()),
                "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                "xlim": [float(v) for v in ax.get_xlim()],
                "ylim": [float(v) for v in ax.get_ylim()],
                "aspect": ax.get_aspect() if isinstance(ax.get_aspect(), str)
                else float(ax.get_aspect()),
                "colorbar": getattr(ax, "_colorbar", None) is not None,
                "artist_labels": ax.get_legend_handles_labels()[1]}
        if hasattr(ax, "get_zlim"):
            item["zlabel"] = ax.get_zlabel()
            item["zlim"] = [float(v) for v in ax.get_zlim()]
        out.append(item)
    return out


def save(fig, base):
    """Writes base.<format> for every format asked for, each atomically, at the figure's own
    size (no tight bounding box, so the stated size is the size on paper), and base.figure.json
    with that size and the smallest text (read by tests/check_figures.py)."""
    sizes, clipped = text_sizes(fig)
    written = []
    for fmt in formats():
        _save_atomic(fig, base + "." + fmt, fmt)
        written.append(base + "." + fmt)
    w, h = fig.get_size_inches()
    smallest = min(sizes) if sizes else (None, "")
    titles = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    for ax in fig.axes:
        titles += [t.get_text() for t in (ax.title, ax._left_title, ax._right_title)
                   if t.get_text()]
    meta = {"titles": titles, "width_in": round(float(w), 3), "height_in": round(float(h), 3),
            "min_font_pt": smallest[0], "min_font_text": smallest[1], "texts": len(sizes), "clipped_texts": clipped,
            "axes": axes_summary(fig), "files": [os.path.basename(f) for f in written]}
    tmp = base + ".figure.json.tmp-%d" % os.getpid()
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(meta, f, indent=1)
    os.replace(tmp, base + ".figure.json")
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
    ax.set_xlabel("x (km)", labelpad=-2)
    ax.set_ylabel("y (km)", labelpad=-2)
    ax.set_zlabel("z (km)", labelpad=-3)
    ax.tick_params(pad=-1)
    # Zoomed out a little, so that the z label stays inside the panel.
    ax.set_box_aspect(None, zoom=0.82)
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
        ax.plot(p["x0"], p["y0"], marker="^", color="darkred", markersize=6,
                markeredgecolor="white", linestyle="none",
                label="threat peak" if i == 0 else None)
        ax.annotate("h=%g" % p["h"], (p["x0"], p["y0"]), textcoords="offset points",
                    xytext=(4, 4), color="darkred")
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
        ax.text(s[0], s[1], s[2] + 0.6, "S", fontsize=9, weight="bold")
        ax.text(t[0], t[1], t[2] + 0.6, "T", fontsize=9, weight="bold")
    else:
        ax.plot(s[0], s[1], "o", color="lime", markeredgecolor="k", markersize=6, label="S",
                clip_on=False)
        ax.plot(t[0], t[1], "*", color="magenta", markeredgecolor="k", markersize=9, label="T",
                clip_on=False)
        ax.annotate("S", (s[0], s[1]), xytext=(6, 4), textcoords="offset points", weight="bold")
        ax.annotate("T", (t[0], t[1]), xytext=(-14, -12), textcoords="offset points",
                    weight="bold")
