#!/usr/bin/env python3
# The price of the certified guarantee against the planning grid's step: for every scenario of
# geo_scenarios.py (each DEM of data/dem and examples/boulder_geo.json, certified rule), plan with
# the default planner at each planning-grid step asked for and print, as a markdown table, the
# excess clearance over the source DEM (flown altitude above the source minus the requested
# clearance, median and max over the route at the evaluator's source step; the result's
# evaluation.source_check) and the wall time of the whole `plan` command (grid build included).
# Usage: excess_grid.py CLI [--refine] [CELL ...]   CELL: "default" (the scenario's own
# terrain.cell_m or the built-in default) or a step in metres; default: default 10 5. --refine
# plans with `plan --refine` (the reported trajectory is then the refined one).
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: excess_grid.py CLI [CELL ...]")
    cli = sys.argv[1]
    args = sys.argv[2:]
    refine = "--refine" in args
    cells = [a for a in args if a != "--refine"] or ["default", "10", "5"]
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, os.path.join(HERE, "geo_scenarios.py"), tmp], check=True)
        names = sorted(f for f in os.listdir(tmp) if f.endswith(".certified.json"))
        print("| scenario | cell | planning cell_m | excess median m | excess max m | min clearance m | plan s |")
        print("|---|---|---:|---:|---:|---:|---:|")
        for name in names:
            base = json.load(open(os.path.join(tmp, name)))
            for cell in cells:
                sc = json.loads(json.dumps(base))
                if cell != "default":
                    sc["terrain"]["cell_m"] = float(cell)
                path = os.path.join(tmp, "run.json")
                out = os.path.join(tmp, "result.json")
                json.dump(sc, open(path, "w"))
                t0 = time.monotonic()
                cmd = [cli, "plan", "--quiet", "--threads", "1", "--scenario", path, "--out", out]
                p = subprocess.run(cmd + (["--refine"] if refine else []), capture_output=True,
                                   text=True)
                seconds = time.monotonic() - t0
                label = name.replace(".certified.json", "")
                if p.returncode != 0:
                    print(f"| {label} | {cell} | | exit {p.returncode} | | | {seconds:.2f} |")
                    continue
                r = json.load(open(out))
                s = r["evaluation"]["source_check"]  # of the reported (refined) trajectory
                print(f"| {label} | {cell} | {r['geo']['raster']['cell_m']:.2f} | "
                      f"{s['excess_median_m']:.2f} | {s['excess_max_m']:.2f} | "
                      f"{s['min_clearance_m']:.2f} | {seconds:.2f} |", flush=True)


if __name__ == "__main__":
    main()
