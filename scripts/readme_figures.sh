#!/usr/bin/env bash
# Regenerates the README's figures: runs the scaling experiment with its defaults (DP, GA, DPGA
# and A* over both sweeps) and copies its figure into docs/figures, together with the Boulder
# example's `uavplan plot` figures (docs/view.md) and its view (a headless Chromium screenshot of
# `uavplan view`). The figures are drawn from data the run computes; only the scaling times
# depend on the machine.
# Usage: scripts/readme_figures.sh [BUILD_DIR]   (default build; needs chromium for the view)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
uavplan="$build/uavplan"
out="$(mktemp -d /tmp/uavplan-readme-XXXXXX)"
# UAVPLAN_KEEP_OUT=1 keeps the run (the scaling report with its times) and prints where.
if [ "${UAVPLAN_KEEP_OUT:-0}" = 1 ]; then echo "run kept in $out"; else trap 'rm -rf "$out"' EXIT; fi
"$uavplan" experiment scaling --out "$out/scaling"
cp "$out/scaling/figures/scaling_time.png" "$root/docs/figures/scaling_time.png"
"$uavplan" plan --scenario "$root/examples/boulder_geo.json" --out "$out/boulder.json" >/dev/null
"$uavplan" plot "$out/boulder.json" --out "$out/boulder_plot" >/dev/null
cp "$out/boulder_plot/boulder.png" "$root/docs/figures/plot_boulder.png"
cp "$out/boulder_plot/boulder_terrain.png" "$root/docs/figures/plot_boulder_terrain.png"
"$uavplan" view "$out/boulder.json" --out "$out/boulder.html"
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$out/profile" --use-angle=swiftshader --enable-unsafe-swiftshader \
  --hide-scrollbars --window-size=1000,540 --virtual-time-budget=8000 \
  --screenshot="$root/docs/figures/view_boulder.png" "file://$out/boulder.html" 2>/dev/null
echo "wrote docs/figures/scaling_time.png, plot_boulder.png, plot_boulder_terrain.png and" \
  "view_boulder.png"
