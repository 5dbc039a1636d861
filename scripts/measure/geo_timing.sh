#!/bin/bash
# plan (DP, 1 thread) per DEM scenario: certified at the default planning step, certified at the
# source's own step, and the sampled fallback at the default step. user_s = CPU seconds of the
# whole command (load, envelope, lattice, DP, evaluation with the 1 m source check).
B=${UAVPLAN:-build/uavplan}; B=$(realpath "$B")
cd "${1:?usage: geo_timing.sh DIR (made by geo_scenarios.py)}"
printf "%-34s %-22s %7s %8s %9s %9s %10s %10s\n" scenario variant user_s cell_m lattice_s src_min_m raise_mean raise_max
for f in *.certified.json; do
  name=${f%.certified.json}
  for variant in default source_cell sampled; do
    case $variant in
      default) cp $f v.json ;;
      sampled) cp ${name}.sampled.json v.json ;;
      source_cell) python3 -c "
import json; j=json.load(open('$f')); r=json.load(open('r_default.json'))
j['terrain'].setdefault('cell_m', r['geo']['raster']['source_cell_m']); json.dump(j,open('v.json','w'))" ;;
    esac
    /usr/bin/time -f "%U" -o t.txt $B plan --scenario v.json --threads 1 --quiet --out r_$variant.json
    rc=$?
    python3 - "$name" "$variant" "$(cat t.txt)" "$rc" <<'PY'
import json,sys
n,v,u,rc=sys.argv[1:]
j=json.load(open(f'r_{v}.json')); ev=j['evaluation']; g=j['geo']['raster']
print(f"{n:34s} {v:22s} {float(u):7.2f} {g['cell_m']:8.1f} {j['problem']['lattice']['build_seconds']:9.3f} {ev['source_check']['min_clearance_m']:9.2f} {g['envelope_raise_mean_m']:10.2f} {g['envelope_raise_max_m']:10.2f}  rc={rc}")
PY
  done
done
