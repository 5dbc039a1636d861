"""Geo-referenced results drawn in their user's terms (shared by trajectories.py and terrain.py):
metres AMSL over the relief's own range, a plan view in lon/lat with north up, and a profile of
the route with the ground, the clearance floor and the path, so that the height above ground
can be read off.

Every number comes from uavplan's "geo" block (src/experiment/plot.cpp: the source DEM sampled
through the library on a lon/lat grid, the corridor and no-fly outlines, S and T) and from each
trajectory's "geo_profile" (the source DEM under the path at the evaluator's sampling step).
"""
import math

import matplotlib
import numpy as np
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.patches import Polygon

# Land colours only: matplotlib's "terrain" without its lowest quarter (blues, read as water),
# so that the relief's whole range maps onto green-to-white.
LAND = LinearSegmentedColormap.from_list(
    "land", matplotlib.colormaps["terrain"](np.linspace(0.25, 1.0, 256)))


def relief_range(geo):
    """The relief's range (m AMSL) over the map, voids excluded; the colour scale of every
    panel."""
    return float(geo["z_min_m"]), float(geo["z_max_m"])


def draw_plan_view(ax, geo, trajectories=(), colorbar=True):
    """The source DEM in lon/lat (north up, aspect 1/cos(lat) so that a metre east is as long
    as a metre north), the corridor, no-fly cylinders, voids, S and T and each trajectory."""
    lon = np.asarray(geo["lon"], dtype=float)
    lat = np.asarray(geo["lat"], dtype=float)
    z = np.ma.masked_array(np.asarray(geo["z_m"], dtype=float),
                           mask=np.asarray(geo["void"], dtype=bool))
    lo, hi = relief_range(geo)
    mesh = ax.pcolormesh(lon, lat, z, cmap=LAND, vmin=lo, vmax=hi, shading="gouraud",
                         rasterized=True)
    ax.contour(lon, lat, z, levels=np.arange(math.ceil(lo / 100.0) * 100.0, hi, 100.0),
               colors="k", linewidths=0.3, alpha=0.35)
    if geo.get("void_samples", 0):
        voids = np.asarray(geo["void"], dtype=bool)
        ax.plot(lon[voids], lat[voids], "s", color="0.35", markersize=1.5, linestyle="none",
                label="DEM void")
    corridor = np.asarray(geo["corridor"], dtype=float)
    ax.plot(corridor[:, 0], corridor[:, 1], "--", color="k", linewidth=0.8, label="corridor")
    for i, c in enumerate(geo.get("no_fly", [])):
        ax.add_patch(Polygon(np.asarray(c["outline"], dtype=float), closed=True,
                             facecolor=(1.0, 0.0, 0.0, 0.3), edgecolor="darkred", linewidth=1.0,
                             label="no-fly cylinder" if i == 0 else None))
    for tr in trajectories:
        p = tr["geo_profile"]
        nodes = np.asarray(tr["nodes_lon_lat"], dtype=float)
        ax.plot(p["lon"], p["lat"], "-", color="red", linewidth=1.2, label="trajectory")
        ax.plot(nodes[:, 0], nodes[:, 1], "o", color="red", markersize=2)
    s, t = geo["start"], geo["target"]
    ax.plot(s[0], s[1], "o", color="lime", markeredgecolor="k", markersize=6, label="S")
    ax.plot(t[0], t[1], "*", color="magenta", markeredgecolor="k", markersize=9, label="T")
    ax.annotate("S", (s[0], s[1]), xytext=(5, -10), textcoords="offset points", weight="bold")
    ax.annotate("T", (t[0], t[1]), xytext=(5, 3), textcoords="offset points", weight="bold")
    ax.set_aspect(1.0 / math.cos(math.radians(float(geo["lat0_deg"]))))
    ax.set_xlim(float(lon.min()), float(lon.max()))
    ax.set_ylim(float(lat.min()), float(lat.max()))
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.xaxis.set_major_locator(_degree_locator(float(lon.max() - lon.min()), 5))
    # Slanted: five labels of seven characters do not fit side by side under a narrow map.
    ax.tick_params(axis="x", labelrotation=30)
    for label in ax.get_xticklabels():
        label.set_horizontalalignment("right")
    ax.yaxis.set_major_locator(_degree_locator(float(lat.max() - lat.min()), 4))
    ax.set_xlabel("longitude (\N{DEGREE SIGN}E)")
    ax.set_ylabel("latitude (\N{DEGREE SIGN}N)")
    # North is up: the axes are lon/lat; the arrow says so on the map.
    ax.annotate("N", xy=(0.07, 0.95), xytext=(0.07, 0.76), xycoords="axes fraction",
                ha="center", va="center", weight="bold",
                arrowprops=dict(arrowstyle="-|>", color="k", linewidth=0.8))
    if colorbar:
        # Beside the map's own box (inset axes follow it after the aspect is applied), not at
        # the edge of the layout's slot.
        cax = ax.inset_axes([1.04, 0.0, 0.05, 1.0])
        ax.figure.colorbar(mesh, cax=cax, label="ground (m AMSL)")
    return mesh


def _degree_locator(span_deg, most):
    """Ticks every 1, 2 or 5 x 10^k degrees, at most `most` of them over the span (tick labels
    of six digits need the room)."""
    from matplotlib.ticker import MultipleLocator

    step = 10.0 ** math.floor(math.log10(max(span_deg, 1e-9) / most))
    for factor in (1.0, 2.0, 5.0, 10.0):
        if span_deg / (step * factor) <= most:
            return MultipleLocator(step * factor)
    return MultipleLocator(step * 10.0)


def profile_range(geo, trajectories):
    """The altitude range the profiles share (m AMSL): the relief under the paths and the paths,
    with a margin; never from 0, so that a 60 m clearance over 2500 m of ground shows."""
    lows, highs = [], []
    for tr in trajectories:
        p = tr["geo_profile"]
        lows.append(min(p["ground_m"]))
        highs.append(max(max(p["alt_m"]), max(p["ground_m"]) + geo["clearance_m"]))
    lo, hi = (min(lows), max(highs)) if lows else relief_range(geo)
    pad = 0.06 * (hi - lo + 1.0)
    return lo - pad, hi + pad


def draw_profile(ax, geo, tr, z_range, x_range_km):
    """Distance along the route (km) against altitude (m AMSL): the source DEM under the path,
    the clearance floor (ground + clearance) and the path; voids under the path hatched, the
    columns of no-fly cylinders the route passes through (its horizontal track) shaded."""
    p = tr["geo_profile"]
    d_km = np.asarray(p["distance_m"], dtype=float) / 1e3
    ground = np.asarray(p["ground_m"], dtype=float)
    alt = np.asarray(p["alt_m"], dtype=float)
    clearance = float(geo["clearance_m"])
    ax.fill_between(d_km, z_range[0], ground, color="tan", alpha=0.85,
                    label="ground under the path (source DEM)")
    ax.plot(d_km, ground + clearance, "--", color="saddlebrown", linewidth=0.8,
            label="clearance floor (ground + %g m)" % clearance)
    ax.plot(d_km, alt, "-", color="red", linewidth=1.2, label="trajectory")
    voids = np.asarray(p["void"], dtype=bool)
    if voids.any():
        ax.fill_between(d_km, z_range[0], z_range[1], where=voids, facecolor="none",
                        edgecolor="0.3", hatch="///", linewidth=0, label="DEM void under path")
    inside = np.asarray(p.get("no_fly", [-1] * len(d_km)), dtype=int)
    for i, c in enumerate(geo.get("no_fly", [])):
        where = inside == i
        if where.any():
            bottom = z_range[0] if c["floor_m"] is None else c["floor_m"]
            top = z_range[1] if c["ceiling_m"] is None else c["ceiling_m"]
            ax.fill_between(d_km, bottom, top, where=where, color="red", alpha=0.25, linewidth=0,
                            label="no-fly cylinder" if not ax.get_legend_handles_labels()[1]
                            .count("no-fly cylinder") else None)
    nodes_d = _node_distances(tr)
    ax.plot(nodes_d, np.asarray(tr["nodes"], dtype=float)[:, 2] * 1e3, "o", color="red",
            markersize=2)
    ax.plot(d_km[0], alt[0], "o", color="lime", markeredgecolor="k", markersize=5,
            clip_on=False, label="S")
    ax.plot(d_km[-1], alt[-1], "*", color="magenta", markeredgecolor="k", markersize=8,
            clip_on=False, label="T")
    agl = alt - ground
    k = int(np.argmin(agl))
    ax.plot([d_km[k], d_km[k]], [ground[k], alt[k]], "-", color="k", linewidth=1.6,
            label="least height above ground (%.0f m)" % agl[k])
    ax.set_xlim(*x_range_km)
    ax.set_ylim(*z_range)
    ax.set_xlabel("distance along the route (km)")
    ax.set_ylabel("altitude (m AMSL)")
    ax.grid(alpha=0.3)
    return float(agl.min()), float(agl.max())


def _node_distances(tr):
    """Horizontal distance (km) of each node along the path, from the nodes' local km frame
    (the frame is conformal and metric, so its distances are the ground's)."""
    nodes = np.asarray(tr["nodes"], dtype=float)
    steps = np.hypot(np.diff(nodes[:, 0]), np.diff(nodes[:, 1]))
    return np.concatenate([[0.0], np.cumsum(steps)])
