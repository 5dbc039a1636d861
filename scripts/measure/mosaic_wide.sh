#!/bin/bash
# The 100 km mosaic route with a corridor of +-5 km instead of +-600 m, at the given planning
# steps (terrain.cell_m; "default" for the default step), each run through mosaic_check.py
# (timed, exported, checked every 1 m against the tiles by its own reader).
#   scripts/measure/mosaic_wide.sh MOSAIC OUTDIR CELL_M...    e.g. /tmp/mosaic3 /tmp/wide 7.5 5 2.5
# after build-test/bench/uavplan_make_mosaic MOSAIC [--third]; writes the scenarios
# route_100km_wide_<cell>.json beside the mosaic's route_100km.json.
set -eu
[ $# -ge 3 ] || { echo "usage: $0 MOSAIC OUTDIR CELL_M..." >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
mosaic=$1 out=$2
shift 2
for cell in "$@"; do
  scenario="$mosaic/route_100km_wide_$cell.json"
  /usr/bin/python3 - "$mosaic/route_100km.json" "$scenario" "$cell" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["name"] += "-wide"
s["frame"]["corridor_half_width_m"] = 5000
if sys.argv[3] != "default":
    s["terrain"]["cell_m"] = float(sys.argv[3])
json.dump(s, open(sys.argv[2], "w"), indent=2)
PY
  echo "== $scenario: load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%H:%M:%S) UTC"
  /usr/bin/python3 "$here/mosaic_check.py" "$out" "$scenario" \
    2> >(grep -v '^warning: the lattice caps' >&2) || true
done
