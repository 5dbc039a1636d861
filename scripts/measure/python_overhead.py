#!/usr/bin/env python3
"""Times uavplan.plan(uavplan.preset("paper", n=N), algo) from Python, the same work as the C++
benchmark plan_from_scenario/<algo>/n:N of bench/bench_planners.cpp (registry planner, problem
with the tables it needs, plan), and prints the median wall time per call of R repetitions.

With --bench PATH (the uavplan_bench binary) it alternates the two in ROUNDS rounds (the C++
benchmark's four cases in one process, then the same four cases from Python in the same order),
so load that comes and goes touches both alike, and prints per case the median over the rounds of
each and the Python call's excess over C++.

Usage: PYTHONPATH=build/python scripts/measure/python_overhead.py [repetitions]
       PYTHONPATH=build/python scripts/measure/python_overhead.py --bench build/bench/uavplan_bench
           [--rounds 7] [--repetitions 200]
"""
import argparse
import json
import statistics
import subprocess
import time

import uavplan

CASES = [("astar", 10), ("astar", 20), ("dp", 10), ("dp", 20)]


def median_ms(algo, n, repetitions):
    s = uavplan.preset("paper", n=n)
    uavplan.plan(s, algo)  # warm-up: first-use costs (imports, static tables)
    times = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        uavplan.plan(s, algo)
        times.append(time.perf_counter() - t0)
    return 1000.0 * statistics.median(times)


def cpp_ms(bench):
    """The C++ benchmark's time per call (ms) of every case, run in one process in CASES' order
    (as the Python side runs them): the DP's time depends on what the process allocated before
    (glibc returns or keeps freed tables depending on the heap's history), so both sides run the
    cases in the same order."""
    out = subprocess.run([bench, "--benchmark_filter=^plan_from_scenario/", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True)
    times = {}
    for run in json.loads(out.stdout)["benchmarks"]:
        scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6, "s": 1e3}[run["time_unit"]]
        times[run["name"]] = run["real_time"] * scale
    return {(a, n): times[f"plan_from_scenario/{a}/n:{n}/real_time"] for a, n in CASES}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("legacy_repetitions", nargs="?", type=int)
    ap.add_argument("--bench")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repetitions", type=int, default=200)
    a = ap.parse_args()
    reps = a.legacy_repetitions or a.repetitions
    if not a.bench:
        for algo, n in CASES:
            print(f"python plan_from_scenario/{algo}/n:{n}  median {median_ms(algo, n, reps):.3f} ms"
                  f"  ({reps} calls)")
        return
    print(f"{a.rounds} rounds; Python: median of {reps} calls a round")
    print("| planner, n | C++ median of rounds | Python median of rounds | Python over C++ |")
    print("| --- | --- | --- | --- |")
    cpp = {c: [] for c in CASES}
    py = {c: [] for c in CASES}
    for _ in range(a.rounds):
        for c, t in cpp_ms(a.bench).items():
            cpp[c].append(t)
        for c in CASES:
            py[c].append(median_ms(*c, reps))
    for algo, n in CASES:
        c, p = statistics.median(cpp[(algo, n)]), statistics.median(py[(algo, n)])
        print(f"| {algo}, {n} | {c:.3f} ms | {p:.3f} ms | {100.0 * (p - c) / c:+.1f} % |")


if __name__ == "__main__":
    main()
