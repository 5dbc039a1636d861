#!/usr/bin/env python3
"""The exported mission of a mosaic route, checked against the source tiles by a reader of its
own: python3-gdal opens each tile of the VRT on its own (not the VRT, not uavplan's code),
bilinear between cell centres, and the GeoJSON mission is sampled every 1 m along each leg
(lon/lat interpolated, altitude linear). Prints samples, the minimum height above the tiles,
and whether it holds the scenario's clearance.

  python3 scripts/measure/mosaic_check.py DIR ROUTE.json    (after uavplan_make_mosaic DIR)
  UAVPLAN=build-test/uavplan by default; needs Debian's python3-gdal and python3-numpy.
"""
import json
import math
import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
from osgeo import gdal

gdal.UseExceptions()
cli = os.path.realpath(os.environ.get("UAVPLAN", "build-test/uavplan"))
work = pathlib.Path(sys.argv[1]).resolve()
route = pathlib.Path(sys.argv[2]).resolve()
scenario = json.loads(route.read_text())
clearance_m = scenario["constraints"]["clearance_m"]
result, mission = work / (route.stem + ".result.json"), work / (route.stem + ".geojson")
subprocess.run([cli, "plan", "--quiet", "--scenario", str(route), "--out", str(result)],
               check=True, cwd=route.parent)
subprocess.run([cli, "export", str(result), "--format", "geojson", "--out", str(mission)],
               check=True)
vrt = (route.parent / scenario["terrain"]["path"]).resolve()
tiles = []
for src in ET.parse(vrt).getroot().iter("SourceFilename"):
    path = (vrt.parent / src.text) if src.get("relativeToVRT") == "1" else pathlib.Path(src.text)
    ds = gdal.Open(str(path))
    gt = ds.GetGeoTransform()
    band = ds.GetRasterBand(1)
    z = band.ReadAsArray().astype(np.float64) * (band.GetScale() or 1.0) + (band.GetOffset() or 0.0)
    tiles.append((gt, z))


def ground_m(lon, lat):
    """Bilinear height of the one tile whose cell-centre grid holds the point (tiles overlap by
    at most their shared edge; every DEM cell of the support is read from that tile)."""
    for gt, z in tiles:
        fx = (lon - gt[0]) / gt[1] - 0.5
        fy = (lat - gt[3]) / gt[5] - 0.5
        c, r = math.floor(fx), math.floor(fy)
        if 0 <= c < z.shape[1] - 1 and 0 <= r < z.shape[0] - 1:
            tx, ty = fx - c, fy - r
            a = z[r, c] + (z[r, c + 1] - z[r, c]) * tx
            b = z[r + 1, c] + (z[r + 1, c + 1] - z[r + 1, c]) * tx
            return a + (b - a) * ty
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
print(f"{route.name}: {len(coords)} waypoints, {samples} samples every 1 m over {len(tiles)} "
      f"tiles: min {lowest:.2f} m above the source tiles; clearance {clearance_m} m {verdict}")
sys.exit(0 if verdict == "holds" else 1)
