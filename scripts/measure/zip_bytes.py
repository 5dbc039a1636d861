#!/usr/bin/env python3
"""One-byte damage of a zipped raster, through the CLI: every byte of the local file header, the
central directory and its end record set to 0xff in turn, each file planned with `plan --quiet`
in the geo layout (60 s timeout); prints how many exit with which code and the slowest run.

  scripts/measure/zip_bytes.py DIR      (UAVPLAN=build-test/uavplan by default)
"""
import collections
import json
import os
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
cli = os.path.realpath(os.environ.get("UAVPLAN", "build-test/uavplan"))
work = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/uavplan-zip-bytes")
work.mkdir(parents=True, exist_ok=True)
intact = (ROOT / "data/dem/N22W160v2.3a.hgt.zip").read_bytes()
damaged = work / "N22W160.hgt.zip"
scenario = json.loads((ROOT / "examples/boulder_geo.json").read_text())
scenario["terrain"] = {"kind": "geo_raster", "path": str(damaged)}
scenario["start"].update(lon_deg=-159.62, lat_deg=22.03)
scenario["target"].update(lon_deg=-159.58, lat_deg=22.06)
scenario["constraints"]["z_max_m"] = 2300
(work / "geo.json").write_text(json.dumps(scenario))
cd = intact.rfind(b"PK\x01\x02")
offsets = list(range(30)) + list(range(cd, len(intact)))
codes, slowest, changed = collections.Counter(), 0.0, 0
for at in offsets:
    data = bytearray(intact)
    data[at] = 0xFF
    if bytes(data) == intact:
        continue
    changed += 1
    damaged.write_bytes(data)
    t = time.monotonic()
    try:
        code = subprocess.run([cli, "plan", "--quiet", "--scenario", str(work / "geo.json")],
                              capture_output=True, timeout=60).returncode
    except subprocess.TimeoutExpired:
        code = "timeout"
    slowest = max(slowest, time.monotonic() - t)
    codes[code] += 1
print(f"{changed} damaged files: " + ", ".join(f"exit {c}: {n}" for c, n in sorted(codes.items(), key=str))
      + f"; slowest {slowest:.1f} s")
