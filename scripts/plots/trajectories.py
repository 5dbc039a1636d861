"""Figure 7 layout: per trajectory a row of three panels -- 3-D view over the terrain surface,
x-y projection over terrain contours with the threat peaks, x-z profile over the terrain under
the path -- a page wide. Rows compare: every 3-D panel has the same z range, every profile the
same x and z ranges, and one legend below the rows serves them all.

usage: trajectories.py TRAJ_DATA.json OUT_BASE   (writes OUT_BASE.<format>, page width)
The data file is written by uavplan (trajectory_plot_json). A geo-referenced result (the data
has a "geo" block) is drawn in its user's terms instead (_geo.py): per trajectory a plan view in
lon/lat with north up and a profile in metres AMSL over the route's own relief.
"""
import matplotlib.pyplot as plt
import numpy as np

import _geo
from _common import PAGE_IN, args, draw_contours, draw_surface, load, mark_endpoints, save



def paper_figure(g):
    """The paper's frame (km): 3-D view, x-y projection, x-z profile per trajectory."""
    trs = g["trajectories"]
    rows = max(1, len(trs))
    clearance = g.get("clearance_km", 0.0)
    zt_max = float(np.max(np.asarray(g["z"])))
    # The ranges the rows share.
    z_top = max([zt_max] + [float(np.max(np.asarray(t["profile"]["z_path"]))) for t in trs]) * 1.1
    x_lo = min([float(np.min(t["profile"]["x"])) for t in trs] + [g["start"][0]])
    x_hi = max([float(np.max(t["profile"]["x"])) for t in trs] + [g["target"][0]])
    pad = 0.02 * (x_hi - x_lo)

    fig = plt.figure(figsize=(PAGE_IN, 2.1 * rows + 0.4))
    grid = fig.add_gridspec(rows + 1, 3, height_ratios=[1.0] * rows + [0.16],
                            width_ratios=[1.25, 1.0, 1.25])
    letter = "abcdefghijklmnopqrstuvwxyz"
    for r, tr in enumerate(trs):
        nodes = np.asarray(tr["nodes"])
        cost = tr.get("cost")
        prof = tr["profile"]
        clear = float(np.min(np.asarray(prof["z_path"]) - np.asarray(prof["z_terrain"])))
        name = tr["label"] + ("" if cost is None else ", f = %.2f" % cost)
        name += "\nmin clearance %.3f km" % clear
        # 3-D view
        ax = fig.add_subplot(grid[r, 0], projection="3d", computed_zorder=False)
        draw_surface(ax, g, alpha=0.55)
        ax.plot(nodes[:, 0], nodes[:, 1], nodes[:, 2], "-o", color="red", linewidth=1.4,
                markersize=2, zorder=20)
        mark_endpoints(ax, g, three_d=True)
        ax.set_zlim(0, z_top)
        ax.view_init(elev=30, azim=-125)
        ax.set_title("(%s) %s" % (letter[3 * r], name), loc="left")
        # x-y projection
        ax = fig.add_subplot(grid[r, 1])
        draw_contours(ax, g)  # the colours of Figure 1, whose colour bar gives the heights
        ax.plot(nodes[:, 0], nodes[:, 1], "-o", color="red", linewidth=1.2, markersize=2,
                label="trajectory")
        mark_endpoints(ax, g)
        ax.set_title("(%s) x-y projection" % letter[3 * r + 1], loc="left")
        # x-z profile
        ax = fig.add_subplot(grid[r, 2])
        p = tr["profile"]
        x = np.asarray(p["x"])
        zt = np.asarray(p["z_terrain"])
        zp = np.asarray(p["z_path"])
        ax.fill_between(x, 0, zt, color="tan", alpha=0.8, label="terrain under the path")
        ax.plot(x, zt + clearance, "--", color="saddlebrown", linewidth=0.8,
                label="terrain + clearance")
        ax.plot(x, zp, "-", color="red", linewidth=1.2, label="trajectory")
        ax.plot(nodes[:, 0], nodes[:, 2], "o", color="red", markersize=2)
        s, t = g["start"], g["target"]
        ax.plot(s[0], s[2], "o", color="lime", markeredgecolor="k", markersize=5, clip_on=False,
                label="S")
        ax.plot(t[0], t[2], "*", color="magenta", markeredgecolor="k", markersize=8, clip_on=False,
                label="T")
        ax.set_xlim(x_lo - pad, x_hi + pad)
        ax.set_ylim(0, z_top)
        ax.set_xlabel("x (km)")
        ax.set_ylabel("z (km)")
        ax.grid(alpha=0.3)
        ax.set_title("(%s) x-z profile" % letter[3 * r + 2], loc="left")
        if r == 0:
            handles, labels = ax.get_legend_handles_labels()
    legend_ax = fig.add_subplot(grid[rows, :])
    legend_ax.axis("off")
    if trs:
        legend_ax.legend(handles, labels, loc="center", ncol=len(labels), frameon=False)
    return fig


def geo_figure(g):
    """A geo result: plan view (lon/lat, the source DEM in m) and profile (m AMSL) per
    trajectory; every plan view has the relief's colour range, every profile the same axes."""
    geo = g["geo"]
    trs = g["trajectories"]
    rows = max(1, len(trs))
    z_range = _geo.profile_range(geo, trs)
    d_hi = max([max(t["geo_profile"]["distance_m"]) / 1e3 for t in trs] + [0.1])
    x_range = (-0.02 * d_hi, 1.02 * d_hi)
    fig = plt.figure(figsize=(PAGE_IN, 2.7 * rows + 0.45))
    grid = fig.add_gridspec(rows + 1, 2, height_ratios=[1.0] * rows + [0.17],
                            width_ratios=[1.0, 1.1])
    letter = "abcdefghijklmnopqrstuvwxyz"
    for r, tr in enumerate(trs):
        cost = tr.get("cost")
        ax = fig.add_subplot(grid[r, 0])
        _geo.draw_plan_view(ax, geo, [tr])
        ax.set_title("(%s) %s%s" % (letter[2 * r], tr["label"],
                                     "" if cost is None else ", f = %.2f" % cost), loc="left")
        ax = fig.add_subplot(grid[r, 1])
        agl_lo, agl_hi = _geo.draw_profile(ax, geo, tr, z_range, x_range)
        ax.set_title("(%s) profile: %.0f-%.0f m above ground" % (letter[2 * r + 1], agl_lo, agl_hi),
                     loc="left")
        if r == 0:
            handles, labels = ax.get_legend_handles_labels()
            for h, lab in zip(*fig.axes[0].get_legend_handles_labels()):
                if lab not in labels and lab != "trajectory":
                    handles.append(h)
                    labels.append(lab)
    legend_ax = fig.add_subplot(grid[rows, :])
    legend_ax.axis("off")
    if trs:
        legend_ax.legend(handles, labels, loc="center", ncol=4, frameon=False)
    return fig


data_path, base = args(2, "trajectories.py TRAJ_DATA.json OUT_BASE")
g = load(data_path)
save(geo_figure(g) if "geo" in g else paper_figure(g), base)
