#!/usr/bin/env python3
"""A mosaic route planned, timed and its exported mission checked against the source tiles by a
reader of its own: `uavplan plan` runs under /usr/bin/time (wall, user, sys, peak memory of the
whole process), the result is exported as GeoJSON, and python3-gdal opens each tile named by the
scenario's terrain.path (a list of tiles, or a VRT whose sources are read) on its own (not the
mosaic, not uavplan's code), bilinear between cell centres. Without vehicle.flight the mission is
sampled every 1 m along each leg (lon/lat interpolated, altitude linear). With a fixed wing's
vehicle.flight (docs/real-terrain.md, "The path as flown") the path as flown is sampled every 1 m,
its geometry built here from the waypoints alone: each interior corner's turn phi (between the
legs' horizontal directions, local east/north metres), d = R tan(phi / 2) cut from both legs
(R = turn_radius_m, or v^2 / (g tan(bank_deg))), the circular arc of radius R tangent to both legs
at those points, and the straight legs between the tangent points; the altitude by the stated
rule: "linear" along each leg, and in a corner the lower of the two tangent points' altitudes;
"early" each leg at the lower of its end altitudes, a corner at the lowest of its three waypoints.
Prints one line: the run's figures, the evaluator's own source-check minimum, the minimum height
above the tiles (with a flight model: over the legs and over the arcs), and whether it holds the
scenario's clearance.

  /usr/bin/python3 scripts/measure/mosaic_check.py OUTDIR ROUTE.json [PLAN OPTIONS ...]
      (after uavplan_make_mosaic DIR [--flight linear|early]; PLAN OPTIONS e.g. --refine)
  UAVPLAN=build-test/uavplan by default; needs Debian's python3-gdal and python3-numpy.
  MOSAIC_FLY_AS='{"type": "fixed_wing", ...}' flies the planned mission with that vehicle section
  instead of the scenario's (a plan made without the model, or another radius: the reader must
  then be able to find the path below the clearance).
"""
import json
import math
import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

from osgeo import gdal

gdal.UseExceptions()
cli = os.path.realpath(os.environ.get("UAVPLAN", "build-test/uavplan"))
work = pathlib.Path(sys.argv[1]).resolve()
work.mkdir(parents=True, exist_ok=True)
route = pathlib.Path(sys.argv[2]).resolve()
options = sys.argv[3:]
scenario = json.loads(route.read_text())
clearance_m = scenario["constraints"]["clearance_m"]
tag = route.stem + "".join(o.replace("-", "_") for o in options)
result, mission = work / (tag + ".result.json"), work / (tag + ".geojson")
timing = work / (tag + ".time")
plan = subprocess.run(["/usr/bin/time", "-f", "%e %U %S %M", "-o", str(timing), cli, "plan",
                       "--quiet", "--scenario", str(route), "--out", str(result), *options],
                      cwd=route.parent)
wall, user, system, peak_kib = timing.read_text().split()[-4:]
r = json.loads(result.read_text())
figures = (f"{route.name} {' '.join(options) or '(default)'}: exit {plan.returncode}, "
           f"{r.get('status')}, wall {float(wall):.2f} s, cpu {float(user) + float(system):.2f} s, "
           f"peak {int(peak_kib) / 1024:.0f} MiB")
raster = r.get("geo", {}).get("raster", {})
if "source_cells_read" in raster:
    figures += (f", source cells read {raster['source_cells_read']} of their box's "
                f"{raster['source_box_cells']}")
if plan.returncode != 0:
    print(figures + f": {r.get('message', '')}")
    sys.exit(1)
subprocess.run([cli, "export", str(result), "--format", "geojson", "--out", str(mission)],
               check=True)

terrain = scenario["terrain"]["path"]
if isinstance(terrain, list):
    paths = [route.parent / p for p in terrain]
else:
    vrt = (route.parent / terrain).resolve()
    paths = []
    for src in ET.parse(vrt).getroot().iter("SourceFilename"):
        rel = src.get("relativeToVRT") == "1"
        paths.append((vrt.parent / src.text) if rel else pathlib.Path(src.text))
tiles = []
for path in paths:
    ds = gdal.Open(str(path))
    band = ds.GetRasterBand(1)
    z = band.ReadAsArray()  # float32 as stored; scale and offset applied per sample
    tiles.append((ds.GetGeoTransform(), z, band.GetScale() or 1.0, band.GetOffset() or 0.0))


def ground_m(lon, lat):
    """Bilinear height of the first tile whose cell-centre grid holds the point (the generator's
    tiles overlap by their shared edge, which holds the same heights in both)."""
    for gt, z, scale, offset in tiles:
        fx = (lon - gt[0]) / gt[1] - 0.5
        fy = (lat - gt[3]) / gt[5] - 0.5
        c, r = math.floor(fx), math.floor(fy)
        if 0 <= c < z.shape[1] - 1 and 0 <= r < z.shape[0] - 1:
            tx, ty = fx - c, fy - r
            z00, z01 = float(z[r, c]), float(z[r, c + 1])
            z10, z11 = float(z[r + 1, c]), float(z[r + 1, c + 1])
            a = z00 + (z01 - z00) * tx
            b = z10 + (z11 - z10) * tx
            return (a + (b - a) * ty) * scale + offset
    raise SystemExit(f"({lon}, {lat}) lies in no tile's grid (between two tiles' centres)")


G = 9.80665  # m/s^2, as docs/real-terrain.md states for R = v^2 / (g tan(bank))


def east_north_m(a, b):
    """Horizontal vector a -> b in metres: the WGS84 ellipsoid's meridian and prime-vertical radii
    at the mean latitude (as tests/test_flight.cpp's independent check)."""
    ra, e2 = 6378137.0, 6.69437999014e-3
    phi = math.radians(0.5 * (a[1] + b[1]))
    s2 = math.sin(phi) ** 2
    m, nn = ra * (1 - e2) / (1 - e2 * s2) ** 1.5, ra / math.sqrt(1 - e2 * s2)
    return math.radians(b[0] - a[0]) * nn * math.cos(phi), math.radians(b[1] - a[1]) * m


def offset(o, e, n):
    """The point e, n metres east and north of o (the inverse of east_north_m at o's latitude)."""
    ra, e2 = 6378137.0, 6.69437999014e-3
    phi = math.radians(o[1])
    s2 = math.sin(phi) ** 2
    m, nn = ra * (1 - e2) / (1 - e2 * s2) ** 1.5, ra / math.sqrt(1 - e2 * s2)
    return o[0] + math.degrees(e / (nn * math.cos(phi))), o[1] + math.degrees(n / m)


def turn_radius_m(vehicle):
    """R of a fixed wing's vehicle.flight; None without a flight model."""
    flight = (vehicle or {}).get("flight")
    if flight is None:
        return None
    if vehicle.get("type") != "fixed_wing":
        raise SystemExit(f"vehicle.type {vehicle.get('type')}: this reader flies fixed wings only")
    if "turn_radius_m" in flight:
        return float(flight["turn_radius_m"])
    v = float(vehicle["cruise_speed_mps"])
    return v * v / (G * math.tan(math.radians(float(flight["bank_deg"]))))


class Lowest:
    """The lowest height above the tiles of the samples fed to it, and how many."""

    def __init__(self):
        self.m, self.samples = math.inf, 0

    def add(self, lon, lat, alt):
        self.m = min(self.m, alt - ground_m(lon, lat))
        self.samples += 1


def sample_polyline(coords, legs):
    """Straight legs through every waypoint, altitude linear along each, every 1 m."""
    for (lon0, lat0, z0), (lon1, lat1, z1) in zip(coords[:-1], coords[1:]):
        lat_mid = math.radians(0.5 * (lat0 + lat1))  # a sphere: the table's sample counts
        e = math.radians(lon1 - lon0) * 6378137.0 * math.cos(lat_mid)
        n = math.radians(lat1 - lat0) * 6378137.0
        m = max(1, math.ceil(math.hypot(e, n)))
        for k in range(m + 1):
            t = k / m
            legs.add(lon0 + (lon1 - lon0) * t, lat0 + (lat1 - lat0) * t, z0 + (z1 - z0) * t)


def sample_flown(coords, radius_m, rule, legs, arcs):
    """The fixed wing's flown path every 1 m: the arcs tangent to both legs of each interior corner,
    then the legs between the tangent points. Returns the number of corners with a turn."""
    n = len(coords)
    d = [0.0] * n  # the corner distance cut from both legs at each waypoint (0 at S and T)
    corners = 0
    for i in range(1, n - 1):
        w = coords[i]
        e1, n1 = east_north_m(coords[i - 1], w)
        e2, n2 = east_north_m(w, coords[i + 1])
        l1, l2 = math.hypot(e1, n1), math.hypot(e2, n2)
        ux, uy, vx, vy = e1 / l1, n1 / l1, e2 / l2, n2 / l2
        cross, dot = ux * vy - uy * vx, ux * vx + uy * vy
        turn = math.atan2(abs(cross), dot)
        d[i] = radius_m * math.tan(0.5 * turn)
        if turn < 1e-9:
            continue
        corners += 1
        if rule == "linear":  # the lower of the tangent points, each on its leg's straight line
            alt = min(w[2] + (coords[i - 1][2] - w[2]) * d[i] / l1,
                      w[2] + (coords[i + 1][2] - w[2]) * d[i] / l2)
        else:
            alt = min(coords[i - 1][2], w[2], coords[i + 1][2])
        # Tangent point on the incoming leg and the centre R from it on the inside of the turn,
        # in metres from the corner waypoint.
        pin_e, pin_n = -ux * d[i], -uy * d[i]
        side = 1.0 if cross > 0 else -1.0  # a left turn: the centre left of the leg
        ce, cn = pin_e - side * uy * radius_m, pin_n + side * ux * radius_m
        a0 = math.atan2(pin_n - cn, pin_e - ce)
        steps = max(1, math.ceil(radius_m * turn))
        for k in range(steps + 1):
            a = a0 + side * turn * k / steps
            arcs.add(*offset(w, ce + radius_m * math.cos(a), cn + radius_m * math.sin(a)), alt)
        # The arc must end where it joins the outgoing leg, d along it (a centre on the wrong side
        # or a wrong sweep would not).
        a = a0 + side * turn
        miss = math.hypot(ce + radius_m * math.cos(a) - vx * d[i],
                          cn + radius_m * math.sin(a) - vy * d[i])
        if miss > 1e-6:
            raise SystemExit(f"corner {i}: the arc ends {miss:.3f} m off its outgoing tangent point")
    for i in range(n - 1):
        (lon0, lat0, z0), (lon1, lat1, z1) = coords[i], coords[i + 1]
        e, nn = east_north_m(coords[i], coords[i + 1])
        length = math.hypot(e, nn)
        if d[i] + d[i + 1] > length + 1e-6:
            raise SystemExit(f"leg {i}: corners of {d[i]:.2f} and {d[i + 1]:.2f} m overlap on "
                             f"{length:.2f} m: the radius cannot fly these turns")
        m = max(1, math.ceil(length - d[i] - d[i + 1]))
        for k in range(m + 1):
            t = (d[i] + (length - d[i] - d[i + 1]) * k / m) / length
            alt = z0 + (z1 - z0) * t if rule == "linear" else min(z0, z1)
            legs.add(lon0 + (lon1 - lon0) * t, lat0 + (lat1 - lat0) * t, alt)
    return corners


coords = json.loads(mission.read_text())["features"][0]["geometry"]["coordinates"]
fly_as = os.environ.get("MOSAIC_FLY_AS")
vehicle = json.loads(fly_as) if fly_as else scenario.get("vehicle")
radius_m = turn_radius_m(vehicle)
legs, arcs = Lowest(), Lowest()
if radius_m is None:
    sample_polyline(coords, legs)
    path = "the straight legs"
else:
    rule = vehicle["flight"]["altitude"]
    corners = sample_flown(coords, radius_m, rule, legs, arcs)
    path = (f"the path as flown{' (MOSAIC_FLY_AS)' if fly_as else ''}, R {radius_m:.2f} m, "
            f"{rule}: legs min {legs.m:.2f} m, {corners} arcs min {arcs.m:.2f} m")
lowest, samples = min(legs.m, arcs.m), legs.samples + arcs.samples
verdict = "holds" if lowest >= clearance_m - 1e-3 else "BROKEN"
source = r["evaluation"].get("source_check", {}).get("min_clearance_m", float("nan"))
print(f"{figures}, cost {r['cost']:.4f}, {len(coords)} waypoints; evaluator source min "
      f"{source:.2f} m; {path}; {samples} samples every 1 m over {len(tiles)} tiles: min "
      f"{lowest:.2f} m above the source tiles; clearance {clearance_m} m {verdict}")
sys.exit(0 if verdict == "holds" else 1)
