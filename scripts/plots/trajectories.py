"""Figure 7 layout: per trajectory a row of three panels -- 3-D view over the terrain surface,
x-y projection over terrain contours with the threat peaks, x-z profile over the terrain under
the path.

usage: trajectories.py TRAJ_DATA.json OUT_BASE   (writes OUT_BASE.png and OUT_BASE.svg)
The data file is written by uavplan (trajectory_plot_json).
"""
import matplotlib.pyplot as plt
import numpy as np

from _common import args, draw_contours, draw_surface, load, mark_endpoints, save

data_path, base = args(2, "trajectories.py TRAJ_DATA.json OUT_BASE")
g = load(data_path)
trs = g["trajectories"]
rows = max(1, len(trs))
fig = plt.figure(figsize=(17, 4.8 * rows))
zmax_t = float(np.max(np.asarray(g["z"])))
for r, tr in enumerate(trs):
    nodes = np.asarray(tr["nodes"])
    cost = tr.get("cost")
    title = tr["label"] + ("" if cost is None else "  (cost %.4f)" % cost)
    letter = "abcdefghijklmnopqrstuvwxyz"
    # 3-D view
    ax = fig.add_subplot(rows, 3, 3 * r + 1, projection="3d", computed_zorder=False)
    draw_surface(ax, g, alpha=0.55)
    ax.plot(nodes[:, 0], nodes[:, 1], nodes[:, 2], "-o", color="red", linewidth=2.2,
            markersize=3, zorder=20, label="trajectory")
    mark_endpoints(ax, g, three_d=True)
    ax.set_zlim(0, max(6.0, zmax_t + 0.5))
    ax.view_init(elev=30, azim=-125)
    ax.set_title("(%s) %s: 3-D view" % (letter[3 * r], title), fontsize=10)
    # x-y projection
    ax = fig.add_subplot(rows, 3, 3 * r + 2)
    cs = draw_contours(ax, g)
    ax.plot(nodes[:, 0], nodes[:, 1], "-o", color="red", linewidth=2, markersize=3,
            label="trajectory")
    mark_endpoints(ax, g)
    fig.colorbar(cs, ax=ax, label="terrain height (km)", shrink=0.85)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title("(%s) x-y projection" % letter[3 * r + 1], fontsize=10)
    # x-z profile
    ax = fig.add_subplot(rows, 3, 3 * r + 3)
    p = tr["profile"]
    x = np.asarray(p["x"])
    zt = np.asarray(p["z_terrain"])
    zp = np.asarray(p["z_path"])
    ax.fill_between(x, 0, zt, color="tan", alpha=0.8, label="terrain under the path")
    ax.plot(x, zt + g.get("clearance_km", 0.0), "--", color="saddlebrown", linewidth=0.8,
            label="terrain + clearance")
    ax.plot(x, zp, "-", color="red", linewidth=2, label="trajectory")
    ax.plot(nodes[:, 0], nodes[:, 2], "o", color="red", markersize=3)
    s, t = g["start"], g["target"]
    ax.plot(s[0], s[2], "o", color="lime", markeredgecolor="k", markersize=8)
    ax.plot(t[0], t[2], "*", color="magenta", markeredgecolor="k", markersize=12)
    ax.annotate("S", (s[0], s[2]), xytext=(4, 6), textcoords="offset points", weight="bold")
    ax.annotate("T", (t[0], t[2]), xytext=(-12, 6), textcoords="offset points", weight="bold")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("z (km)")
    ax.set_ylim(0, max(zp.max(), zt.max()) * 1.25 + 0.2)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("(%s) x-z profile (min clearance %.3f km)"
                 % (letter[3 * r + 2], float(np.min(zp - zt))), fontsize=10)
fig.tight_layout()
save(fig, base)
