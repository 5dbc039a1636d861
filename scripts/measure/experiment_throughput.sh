#!/bin/bash
# Experiment throughput: the same experiment run by `uavplan experiment` (one process) and by
# `mpirun -np R uavplan-mpi experiment` for each R given, one thread per run, each into a fresh
# directory; prints wall seconds (whole command, /usr/bin/time), runs per second and the load
# average (marked LOADED above 1), and checks that every run wrote the same files
# (--no-timings). Experiment: table4 on the paper preset (DP, GA, DPGA q = 4 fixed and eq. 18)
# with RUNS runs per planner (default 25: 100 runs), --no-plots.
#   scripts/measure/experiment_throughput.sh DIR [RUNS] [RANKS...]     e.g. /tmp/etp 25 1 2
set -euo pipefail
B=$(realpath "${UAVPLAN:-build-test/uavplan}")
M=$(realpath "${UAVPLAN_MPI:-build-test/uavplan-mpi}")
dir=${1:?usage: experiment_throughput.sh DIR [RUNS] [RANKS...]}
runs=${2:-25}
shift $(( $# >= 2 ? 2 : 1 ))
ranks=("$@")
[ ${#ranks[@]} -eq 0 ] && ranks=(1 2)
total=$(( runs * 4 ))
mkdir -p "$dir"
cd "$dir"
rm -rf single np*
load() {
  local l
  l=$(cut -d' ' -f1 /proc/loadavg)
  if [ "$(echo "$l > 1" | bc)" = 1 ]; then echo "load $l LOADED"; else echo "load $l quiet"; fi
}
date -u +"%Y-%m-%d %H:%M:%S UTC"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPUs; $(load)"
args=(experiment table4 --runs "$runs" --threads 1 --no-plots --no-timings --quiet)
run() {  # label, command...
  local label=$1; shift
  local before
  before=$(load)
  /usr/bin/time -f "%e %U %S %M" -o t.txt "$@" > /dev/null
  read -r wall user sys peak < t.txt
  printf "%-7s %3d runs  wall %7.2f s  user+sys %7.2f s  %6.2f runs/s  peak %d KiB  (%s before, %s after)\n" \
    "$label" "$total" "$wall" "$(echo "$user + $sys" | bc)" "$(echo "$total / $wall" | bc -l)" \
    "$peak" "$before" "$(load)"
}
run single "$B" "${args[@]}" --out single
for r in "${ranks[@]}"; do
  run "np $r" mpirun --allow-run-as-root --oversubscribe -np "$r" "$M" "${args[@]}" --out "np$r"
  diff -r single "np$r" > /dev/null && echo "np $r: same files as single" || echo "np $r: FILES DIFFER"
done
