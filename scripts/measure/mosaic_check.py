#!/usr/bin/env python3
"""A mosaic route planned, timed and its exported mission checked against the source tiles by a
reader of its own: `uavplan plan` runs under /usr/bin/time (wall, user, sys, peak memory of the
whole process), the result is exported as GeoJSON, and python3-gdal opens each tile named by the
scenario's terrain.path (a list of tiles, or a VRT whose sources are read) on its own (not the
mosaic, not uavplan's code), bilinear between cell centres; the mission is sampled every 1 m
along each leg (lon/lat interpolated, altitude linear). Prints one line: the run's figures, the
evaluator's own source-check minimum, the minimum height above the tiles, and whether it holds the
scenario's clearance.

  /usr/bin/python3 scripts/measure/mosaic_check.py OUTDIR ROUTE.json [PLAN OPTIONS ...]
      (after uavplan_make_mosaic DIR; PLAN OPTIONS e.g. --refine)
  UAVPLAN=build-test/uavplan by default; needs Debian's python3-gdal and python3-numpy.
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


coords = json.loads(mission.read_text())["features"][0]["geometry"]["coordinates"]
lowest, samples = math.inf, 0
for (lon0, lat0, z0), (lon1, lat1, z1) in zip(coords[:-1], coords[1:]):
    lat_mid = math.radians(0.5 * (lat0 + lat1))
    e = math.radians(lon1 - lon0) * 6378137.0 * math.cos(lat_mid)
    n = math.radians(lat1 - lat0) * 6378137.0
    m = max(1, math.ceil(math.hypot(e, n)))
    for k in range(m + 1):
        t = k / m
        lowest = min(lowest, z0 + (z1 - z0) * t - ground_m(lon0 + (lon1 - lon0) * t,
                                                           lat0 + (lat1 - lat0) * t))
        samples += 1
verdict = "holds" if lowest >= clearance_m - 1e-3 else "BROKEN"
source = r["evaluation"].get("source_check", {}).get("min_clearance_m", float("nan"))
print(f"{figures}, cost {r['cost']:.4f}, {len(coords)} waypoints; evaluator source min "
      f"{source:.2f} m; {samples} samples every 1 m over {len(tiles)} tiles: min {lowest:.2f} m "
      f"above the source tiles; clearance {clearance_m} m {verdict}")
sys.exit(0 if verdict == "holds" else 1)
