#!/usr/bin/env bash
# Oversized inputs under a 4 GiB address-space limit (`ulimit -v 4194304`): each case is run once
# with /usr/bin/time; prints the exit code, wall seconds, peak RSS and the first words of the
# message. Every case must be refused (exit 2) quickly and small, never built and then killed.
#   scripts/measure/oversized.sh DIR      (UAVPLAN=build-test/uavplan by default)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
U=$(realpath "${UAVPLAN:-build-test/uavplan}")
dir=$(realpath -m "${1:-/tmp/uavplan-oversized}")
mkdir -p "$dir"
cd "$dir"
# A 100,000 x 100,000 ESRI ASCII grid header over a body of four cells, as itself, zipped and
# gzipped; the km and the geo layout of each.
printf 'ncols 100000\nnrows 100000\nxllcorner -105.6\nyllcorner 40.0\ncellsize 0.0008\nNODATA_value -9999\n1 2\n3 4\n' >lie.asc
python3 -c "import zipfile; zipfile.ZipFile('lie.zip','w',zipfile.ZIP_DEFLATED).write('lie.asc')"
gzip -kf lie.asc
"$U" scenario >paper.json
python3 - "$ROOT" <<'PY'
import json, sys
root = sys.argv[1]
paper = json.load(open("paper.json"))
geo = json.load(open(root + "/examples/boulder_geo.json"))
geo["terrain"]["path"] = root + "/data/dem/srtmgl3_boulder_co.asc"
def write(name, s):
    json.dump(s, open(name, "w"))
g = json.loads(json.dumps(geo)); g["terrain"]["cell_m"] = 0.05; write("geo_cell.json", g)
g = json.loads(json.dumps(geo)); g["lattice"].update(h_x_m=2, h_y_m=1, h_z_m=1); write("geo_lattice.json", g)
g = json.loads(json.dumps(geo)); g["constraints"]["sampling_step_m"] = 1e-9; write("geo_step.json", g)
for tag, path in (("asc", "lie.asc"), ("zip", "/vsizip/lie.zip/lie.asc"), ("gz", "/vsigzip/lie.asc.gz")):
    g = json.loads(json.dumps(geo)); g["terrain"] = {"kind": "geo_raster", "path": path}; write("geo_" + tag + ".json", g)
    km = json.loads(json.dumps(paper))
    km["terrain"] = {"kind": "raster", "path": path.replace("lie.zip/lie.asc", "lie.zip"),
                     "xy_to_km": 1.0, "z_to_km": 0.001}
    write("km_" + tag + ".json", km)
open("objects.json", "w").write('{"name": [' + ",".join(["{}"] * 400000) + "]}")
PY
run() {
  local label="$1"
  shift
  local t0 t1 code
  t0=$(date +%s.%N)
  set +e
  bash -c 'ulimit -v 4194304; exec /usr/bin/time -f "%M" -o rss.txt "$@" >out.txt 2>err.txt' _ "$@"
  code=$?
  set -e
  t1=$(date +%s.%N)
  local rss msg
  rss=$(tail -1 rss.txt 2>/dev/null || echo 0)
  msg=$(grep -m1 "^error" err.txt | cut -c8-110 || true)
  printf '| %s | %d | %.2f | %d | %s |\n' "$label" "$code" "$(echo "$t1 - $t0" | bc)" \
    "$((rss / 1024))" "$msg"
}
echo "| input | exit | wall s | peak RSS MiB | message |"
echo "| --- | --- | --- | --- | --- |"
run "lattice --n 1000000" "$U" plan --quiet --n 1000000 --threads 1
run "dpga --threads 512" "$U" plan --quiet --algo dpga --threads 512
run "ga generations=1e9" "$U" plan --quiet --algo ga --opt generations=1000000000
run "ga population=1e9" "$U" plan --quiet --algo ga --opt population=1000000000
run "stages --stages-q 100000" "$U" experiment stages --stages-q 100000 --no-plots --quiet --out "$dir/exp"
run "geo terrain.cell_m 0.05" "$U" plan --quiet --scenario geo_cell.json
run "geo lattice 2 x 1 x 1 m" "$U" plan --quiet --scenario geo_lattice.json
run "geo sampling_step_m 1e-9" "$U" plan --quiet --scenario geo_step.json
for tag in asc zip gz; do
  run "1e10-cell ESRI header ($tag), km layout" "$U" plan --quiet --scenario "km_$tag.json"
  run "1e10-cell ESRI header ($tag), geo layout" "$U" plan --quiet --scenario "geo_$tag.json"
done
run "scenario of 400,000 empty objects" "$U" plan --quiet --scenario objects.json
