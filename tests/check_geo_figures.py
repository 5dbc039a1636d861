#!/usr/bin/env python3
"""A geo result's figures are drawn in its user's terms: plans the Boulder example, runs
`uavplan plot` on the result and checks, from the figures' own artist trees (the sidecar
<figure>.figure.json that scripts/plots/_common.py writes from the drawn axes when it saves):

* the plan view is in degrees (longitude / latitude labels), holds S and T (from the scenario
  file), and is drawn north up with the aspect 1/cos(lat) (a metre east as long as a metre north);
* its colour bar is in metres and spans the relief: inside the range of the DEM's own cells
  under the plan view (read here from the ESRI ASCII grid with numpy, not through uavplan) and
  covering at least half of it -- not 0-6 km, not the paper's km;
* the profile is distance along the route against altitude in m AMSL, its y range the relief
  under the route plus the path (it neither starts at 0 nor reaches 6000 m);
* the terrain figure's 3-D surface has its z axis in metres over the relief's range;
* both fit the paper style (no text under 8 pt, none past the figure's edge);
* with no-fly cylinders and a DEM void added to the scenario the plan view marks both and the
  profile the cylinder under the route (and neither is marked for the plain Boulder example).

Usage: check_geo_figures.py UAVPLAN SCENARIO.json OUT_DIR
"""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        fail("%s exited %d: %s" % (" ".join(cmd), p.returncode, p.stderr[-2000:]))
    return p


def read_asc(path):
    """ESRI ASCII grid: header (ncols, nrows, xllcorner, yllcorner, cellsize, NODATA_value),
    then rows north to south. Returns cell-centre lon, lat and heights with no-data as NaN."""
    header = {}
    with open(path, encoding="ascii") as f:
        for _ in range(6):
            key, value = f.readline().split()
            header[key.lower()] = float(value)
        z = np.loadtxt(f)
    n_cols, n_rows, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    if z.shape != (n_rows, n_cols):
        fail("%s: %s cells, the header says %d x %d" % (path, z.shape, n_rows, n_cols))
    z[z == header.get("nodata_value", -9999.0)] = np.nan
    lon = header["xllcorner"] + cell * (np.arange(n_cols) + 0.5)
    lat = header["yllcorner"] + cell * (n_rows - np.arange(n_rows) - 0.5)
    return lon, lat, z


def find_axes(meta, name, predicate):
    found = [a for a in meta["axes"] if predicate(a)]
    if not found:
        labels = [(a["xlabel"], a["ylabel"], a.get("zlabel")) for a in meta["axes"]]
        fail("%s: no %s among the axes (labels %s)" % (meta["_name"], name, labels))
    return found[0]


def load_meta(path):
    if not os.path.exists(path):
        fail("missing " + path)
    meta = json.load(open(path, encoding="utf-8"))
    meta["_name"] = os.path.basename(path)
    if "axes" not in meta:
        fail("%s has no axes summary (scripts/plots/_common.py writes one)" % path)
    if meta["clipped_texts"]:
        fail("%s: text runs past the figure's edge: %s" % (path, meta["clipped_texts"]))
    if meta["min_font_pt"] is None or meta["min_font_pt"] < 8.0:
        fail("%s: text %r is %s pt, below 8 pt" % (path, meta["min_font_text"],
                                                  meta["min_font_pt"]))
    return meta


def check_plan_view(meta, scenario, dem):
    plan = find_axes(meta, "plan view in lon/lat",
                     lambda a: "longitude" in a["xlabel"] and "latitude" in a["ylabel"])
    if "\N{DEGREE SIGN}" not in plan["xlabel"] + plan["ylabel"]:
        fail("plan view labels %r / %r say no degrees" % (plan["xlabel"], plan["ylabel"]))
    (x0, x1), (y0, y1) = plan["xlim"], plan["ylim"]
    if not (x0 < x1 and y0 < y1):
        fail("plan view is not north up / east right: xlim %s ylim %s" % (plan["xlim"],
                                                                         plan["ylim"]))
    for key in ("start", "target"):
        lon, lat = scenario[key]["lon_deg"], scenario[key]["lat_deg"]
        if not (x0 <= lon <= x1 and y0 <= lat <= y1):
            fail("plan view %s x %s does not hold %s (%g, %g)" % (plan["xlim"], plan["ylim"], key,
                                                                 lon, lat))
    want = 1.0 / math.cos(math.radians(0.5 * (y0 + y1)))
    if not isinstance(plan["aspect"], float) or abs(plan["aspect"] / want - 1.0) > 0.01:
        fail("plan view aspect %r, expected 1/cos(lat) = %.4f" % (plan["aspect"], want))
    return map_relief(scenario, dem)


def map_relief(scenario, dem):
    """The DEM's range over the map the scenario asks for: the rectangle along the S-T line
    (margin_m beyond S and T) and corridor_half_width_m + margin_m either side of it, in
    metres on a local equirectangular approximation (good to well under a cell here)."""
    lon, lat, z = dem
    s, t = scenario["start"], scenario["target"]
    lat0 = math.radians(0.5 * (s["lat_deg"] + t["lat_deg"]))
    m_per_deg = 111320.0
    east = lambda lo: (lo - s["lon_deg"]) * m_per_deg * math.cos(lat0)
    north = lambda la: (la - s["lat_deg"]) * m_per_deg
    tx, ty = east(t["lon_deg"]), north(t["lat_deg"])
    length = math.hypot(tx, ty)
    ux, uy = tx / length, ty / length
    ee, nn = np.meshgrid(east(lon), north(lat))
    along = ee * ux + nn * uy
    across = -ee * uy + nn * ux
    frame = scenario["frame"]
    margin = frame.get("margin_m", 0.0)
    half = frame["corridor_half_width_m"] + margin
    inside = (along >= -margin) & (along <= length + margin) & (np.abs(across) <= half)
    lo, hi = float(np.nanmin(z[inside])), float(np.nanmax(z[inside]))
    print("DEM cells of the map (%d cells): %.0f-%.0f m" % (int(inside.sum()), lo, hi))
    return lo, hi
    return lo, hi


def check_colour_bar(meta, dem_lo, dem_hi):
    bar = find_axes(meta, "colour bar", lambda a: a["colorbar"])
    label = bar["ylabel"] or bar["xlabel"]
    if "(m" not in label or "km" in label:
        fail("colour bar label %r is not in metres" % label)
    c_lo, c_hi = bar["ylim"] if bar["ylabel"] else bar["xlim"]
    print("colour bar %r: %.1f-%.1f" % (label, c_lo, c_hi))
    # Bilinear samples lie within the range of the cells around them; the map's edge cuts
    # cells, so allow a cell's worth of slope (3 arc-seconds, up to ~40 m here) either way.
    if c_lo < dem_lo - 40.0 or c_hi > dem_hi + 40.0:
        fail("colour bar %.1f-%.1f m runs outside the DEM's %.0f-%.0f m" % (c_lo, c_hi, dem_lo,
                                                                         dem_hi))
    if c_hi - c_lo < 0.85 * (dem_hi - dem_lo):
        fail("colour bar %.1f-%.1f m does not span the relief %.0f-%.0f m"
             % (c_lo, c_hi, dem_lo, dem_hi))


def check_profile(meta, scenario, dem_lo, dem_hi):
    prof = find_axes(meta, "profile in m AMSL", lambda a: "AMSL" in a["ylabel"]
                     and not a["colorbar"])
    if "distance" not in prof["xlabel"] or not ("(km)" in prof["xlabel"]
                                                or "(m)" in prof["xlabel"]):
        fail("profile x label %r is not a distance in m or km" % prof["xlabel"])
    if "(m" not in prof["ylabel"]:
        fail("profile y label %r is not in metres" % prof["ylabel"])
    p_lo, p_hi = prof["ylim"]
    z_max = scenario["constraints"]["z_max_m"]
    print("profile %r: %.1f-%.1f" % (prof["ylabel"], p_lo, p_hi))
    if not (dem_lo - 0.2 * (dem_hi - dem_lo) <= p_lo <= dem_hi):
        fail("profile starts at %.1f m, not at the relief under the route (DEM %.0f-%.0f m)"
             % (p_lo, dem_lo, dem_hi))
    if not (dem_lo < p_hi <= z_max + 0.2 * (dem_hi - dem_lo)):
        fail("profile ends at %.1f m, above the scenario's z_max %g m" % (p_hi, z_max))


def check_terrain_figure(meta, dem_lo, dem_hi):
    surf = find_axes(meta, "3-D surface", lambda a: "zlabel" in a)
    if "(m" not in surf["zlabel"]:
        fail("terrain surface z label %r is not in metres" % surf["zlabel"])
    z_lo, z_hi = surf["zlim"]
    print("terrain surface %r: %.1f-%.1f" % (surf["zlabel"], z_lo, z_hi))
    if z_lo < dem_lo - 1.0 or z_lo > dem_hi or z_hi > dem_hi + 0.5 * (dem_hi - dem_lo):
        fail("terrain surface z %.1f-%.1f m is not the relief %.0f-%.0f m" % (z_lo, z_hi, dem_lo,
                                                                           dem_hi))


def main():
    if len(sys.argv) != 4:
        fail(__doc__)
    uavplan, scenario_path, out = sys.argv[1:]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    scenario = json.load(open(scenario_path, encoding="utf-8"))
    dem_path = os.path.join(os.path.dirname(os.path.abspath(scenario_path)),
                            scenario["terrain"]["path"])
    dem = read_asc(dem_path)
    result = os.path.join(out, "boulder.json")
    run([uavplan, "plan", "--scenario", scenario_path, "--out", result])
    run([uavplan, "plot", result, "--out", os.path.join(out, "figs")])
    meta = load_meta(os.path.join(out, "figs", "boulder.figure.json"))
    dem_lo, dem_hi = check_plan_view(meta, scenario, dem)
    check_colour_bar(meta, dem_lo, dem_hi)
    check_profile(meta, scenario, dem_lo, dem_hi)
    terrain = load_meta(os.path.join(out, "figs", "boulder_terrain.figure.json"))
    check_plan_view(terrain, scenario, dem)
    check_colour_bar(terrain, dem_lo, dem_hi)
    check_terrain_figure(terrain, dem_lo, dem_hi)
    for meta in (meta, terrain):
        marks = plan_marks(meta)
        if "no-fly cylinder" in marks or "DEM void" in marks:
            fail("%s marks what the scenario does not have: %s" % (meta["_name"], marks))
    check_marks(uavplan, scenario_path, scenario, out)
    print("PASS")


def plan_marks(meta):
    plan = find_axes(meta, "plan view in lon/lat", lambda a: "longitude" in a["xlabel"])
    return plan["artist_labels"]


def check_marks(uavplan, scenario_path, scenario, out):
    """The same scenario with two no-fly cylinders and a void in the DEM (a copy with 3 x 3
    cells set to its no-data value, 700 m off the S-T line at its middle): the plan view marks
    both, the profile the cylinder the route flies over."""
    src = os.path.join(os.path.dirname(os.path.abspath(scenario_path)), scenario["terrain"]["path"])
    with open(src, encoding="ascii") as f:
        head = [f.readline() for _ in range(6)]
        rows = [line.split() for line in f]
    header = {line.split()[0].lower(): float(line.split()[1]) for line in head}
    s, t = scenario["start"], scenario["target"]
    mid_lon, mid_lat = 0.5 * (s["lon_deg"] + t["lon_deg"]), 0.5 * (s["lat_deg"] + t["lat_deg"])
    lat0 = math.radians(mid_lat)
    dx = (t["lon_deg"] - s["lon_deg"]) * math.cos(lat0)
    dy = t["lat_deg"] - s["lat_deg"]
    norm = math.hypot(dx, dy)
    off_deg = 700.0 / 111320.0  # 700 m to the left of the S-T line
    void_lon = mid_lon - dy / norm * off_deg / math.cos(lat0)
    void_lat = mid_lat + dx / norm * off_deg
    col = int((void_lon - header["xllcorner"]) / header["cellsize"])
    row = int(header["nrows"]) - 1 - int((void_lat - header["yllcorner"]) / header["cellsize"])
    nodata = "%g" % header["nodata_value"]
    for r in range(row - 1, row + 2):
        for c in range(col - 1, col + 2):
            rows[r][c] = nodata
    dem = os.path.join(out, "dem_with_void.asc")
    with open(dem, "w", encoding="ascii") as f:
        f.write("".join(head))
        f.write("".join(" ".join(r) + "\n" for r in rows))
    marked = json.loads(json.dumps(scenario))
    marked["terrain"] = {"kind": "geo_raster", "path": dem, "nodata": "unknown"}
    # One cylinder the route must go round, and one it flies over: centred on the middle of the
    # plain plan's route, 60 m wide, its ceiling 10 m over the ground there (the route keeps at
    # least 60 m above the ground), so that its column shows in the profile.
    plain = json.load(open(os.path.join(out, "figs", "boulder_data.json"), encoding="utf-8"))
    prof = plain["trajectories"][0]["geo_profile"]
    mid = len(prof["lon"]) // 2
    marked["threats"]["no_fly_cylinders"] = [
        {"lon_deg": s["lon_deg"] + 0.3 * (t["lon_deg"] - s["lon_deg"]),
         "lat_deg": s["lat_deg"] + 0.3 * (t["lat_deg"] - s["lat_deg"]), "radius_m": 150.0},
        {"lon_deg": prof["lon"][mid], "lat_deg": prof["lat"][mid], "radius_m": 60.0,
         "ceiling_m": prof["ground_m"][mid] + 10.0}]
    path = os.path.join(out, "marked.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(marked, f)
    result = os.path.join(out, "marked_result.json")
    run([uavplan, "plan", "--scenario", path, "--out", result])
    run([uavplan, "plot", result, "--out", os.path.join(out, "marked_figs")])
    for name in ("marked_result", "marked_result_terrain"):
        meta = load_meta(os.path.join(out, "marked_figs", name + ".figure.json"))
        marks = plan_marks(meta)
        print("%s plan view marks: %s" % (name, marks))
        for want in ("no-fly cylinder", "DEM void", "corridor", "S", "T"):
            if want not in marks:
                fail("%s: the plan view does not mark the %s (marks %s)" % (name, want, marks))
        if name == "marked_result":
            prof_axes = find_axes(meta, "profile", lambda a: "AMSL" in a["ylabel"]
                                  and not a["colorbar"])
            print("profile marks: %s" % prof_axes["artist_labels"])
            if "no-fly cylinder" not in prof_axes["artist_labels"]:
                fail("the profile does not show the no-fly cylinder the route flies over")


if __name__ == "__main__":
    main()
