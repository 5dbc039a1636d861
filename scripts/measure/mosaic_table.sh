#!/bin/bash
# The mosaic benchmark's table (docs/performance.md, "Long routes over a tiled mosaic"): every
# route of the 1" and the 1/3" mosaic, the default planner and --refine (200 km: the default
# planner only), one run each through mosaic_check.py, one after another, with the load and the
# time before each run.
#   scripts/measure/mosaic_table.sh MOSAIC_1 MOSAIC_3 OUTDIR
# after build-test/bench/uavplan_make_mosaic MOSAIC_1 --routes 25,50,100,150,200 and
# build-test/bench/uavplan_make_mosaic MOSAIC_3 --third --routes 25,50,100,150,200.
set -eu
[ $# -eq 3 ] || { echo "usage: $0 MOSAIC_1 MOSAIC_3 OUTDIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
for m in "$1" "$2"; do
  for km in 25 50 100 150 200; do
    for o in "" --refine; do
      if [ "$km" = 200 ] && [ -n "$o" ]; then continue; fi
      echo "== $m ${km} km ${o:-(default)}: load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%H:%M:%S) UTC"
      /usr/bin/python3 "$here/mosaic_check.py" "$3/$(basename "$m")" "$m/route_${km}km.json" $o \
        2> >(grep -v '^warning: the lattice caps' >&2) || true
    done
  done
done
