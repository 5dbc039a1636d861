"""Figure 1: the digital terrain (paper eq. 1-3, or any raster) as a surface, threat peaks marked.

usage: terrain.py TERRAIN_DATA.json OUT_BASE   (writes OUT_BASE.<format>, page width)
The data file is written by uavplan (terrain_grid_json): x, y (km), z[y][x] (km), peaks, S, T.
A geo-referenced scenario (a "geo" block) is drawn in metres over lon/lat instead: the source
DEM as a surface over the relief's own range and as a plan view with north up (_geo.py).
"""
import math

import matplotlib.pyplot as plt
import numpy as np

import _geo
from _common import PAGE_IN, args, draw_contours, draw_surface, load, mark_endpoints, save


def paper_figure(g):
    fig = plt.figure(figsize=(PAGE_IN, 3.0))
    ax = fig.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    z = draw_surface(ax, g, alpha=1.0)
    for p in g.get("peaks", []):
        ax.text(p["x0"], p["y0"], p["h"] + 0.5, "h=%g" % p["h"], color="darkred")
    mark_endpoints(ax, g, three_d=True)
    ax.set_zlim(0, max(6.0, z.max() + 0.5))
    ax.view_init(elev=35, azim=-120)
    ax.set_title("terrain surface")
    ax2 = fig.add_subplot(1, 2, 2)
    cs = draw_contours(ax2, g)
    mark_endpoints(ax2, g)
    fig.colorbar(cs, ax=ax2, label="terrain height z (km)")
    ax2.legend(loc="upper left")
    ax2.set_title("contours and threat peaks")
    return fig


def geo_figure(g):
    """The source DEM in metres: a 3-D surface in the scenario's local frame (km along and
    across the S-T line, true horizontal proportions, z over the relief's range) and the plan
    view in lon/lat, north up."""
    geo = g["geo"]
    xx, yy = np.meshgrid(np.asarray(g["x"], dtype=float), np.asarray(g["y"], dtype=float))
    z = np.ma.masked_array(np.asarray(geo["z_m"], dtype=float),
                           mask=np.asarray(geo["void"], dtype=bool))
    lo, hi = _geo.relief_range(geo)
    # Placed by hand: constrained layout gives up on a 3-D axes beside a fixed-aspect map
    # ("axes sizes collapsed to zero") and leaves the two overlapping.
    fig = plt.figure(figsize=(PAGE_IN, 3.2))
    fig.set_layout_engine("none")
    ax = fig.add_axes([-0.04, 0.02, 0.56, 0.93], projection="3d", computed_zorder=False)
    stride = max(1, int(math.ceil(xx.shape[1] / 100.0)))
    ax.plot_surface(xx, yy, z, cmap=_geo.LAND, vmin=lo, vmax=hi, linewidth=0, rstride=stride,
                    cstride=stride, rasterized=True)
    s, t = g["start"], g["target"]
    z_s, z_t = geo["start"][2], geo["target"][2]
    ax.scatter([s[0]], [s[1]], [z_s], color="lime", edgecolor="k", s=40, depthshade=False)
    ax.scatter([t[0]], [t[1]], [z_t], color="magenta", edgecolor="k", s=50, marker="*",
               depthshade=False)
    z_top = max(hi, z_s, z_t)
    ax.set_zlim(lo, z_top)
    # True horizontal proportions; the relief drawn a third of the longer side high, and the
    # exaggeration that takes stated in the title.
    wx, wy = float(xx.max() - xx.min()), float(yy.max() - yy.min())
    ax.set_box_aspect((wx, wy, 0.35 * max(wx, wy)), zoom=0.8)
    exaggeration = 0.35 * max(wx, wy) / max(1e-6, (z_top - lo) / 1e3)
    ax.xaxis.set_major_locator(plt.MaxNLocator(4))
    ax.yaxis.set_major_locator(plt.MaxNLocator(2))
    ax.zaxis.set_major_locator(plt.MaxNLocator(4))
    ax.set_xlabel("along S-T (km)", labelpad=0)
    ax.set_ylabel("across (km)", labelpad=0)
    ax.set_zlabel("ground (m AMSL)", labelpad=7)
    ax.tick_params(pad=0)
    ax.view_init(elev=38, azim=-62)
    ax.set_title("source DEM, %.0f-%.0f m (z x%.1f)" % (lo, hi, exaggeration), y=0.97)
    ax2 = fig.add_axes([0.655, 0.3, 0.24, 0.62])
    _geo.draw_plan_view(ax2, geo)
    ax2.legend(loc="upper center", bbox_to_anchor=(0.6, -0.3), ncol=3, frameon=False)
    ax2.set_title("plan view, north up")
    return fig


data_path, base = args(2, "terrain.py TERRAIN_DATA.json OUT_BASE")
g = load(data_path)
save(geo_figure(g) if "geo" in g else paper_figure(g), base)
