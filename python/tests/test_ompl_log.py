"""Runs gathered from Python into an OMPL benchmark log, read back by a parser of the grammar in
OMPL's doc/markdown/benchmark.md ("The benchmark logfile format") written here from the grammar:
the counts it announces (planners, properties, runs) matched by what follows, each measurement a
number, inf, nan or empty."""
import re

import uavplan

NUM = re.compile(r"^(-?([0-9]+\.?[0-9]*([eE][-+]?[0-9]+)?|inf)|nan|)$")


def parse(text):
    """Planner name -> (property names, rows of fields); asserts every production on the way."""
    lines = text.splitlines()
    at = 0

    def take(pattern):
        nonlocal at
        m = re.fullmatch(pattern, lines[at])
        assert m, f"line {at + 1}: {lines[at]!r} does not match {pattern!r}"
        at += 1
        return m

    def multi_line_string():
        nonlocal at
        take(r"<<<\|")
        first = at
        while lines[at] != "|>>>":
            at += 1
        assert at > first, "empty multi_line_string"
        take(r"\|>>>")

    take(r"\S+ version \S+")
    take(r"Experiment [^ \t]+")
    if lines[at].endswith(" experiment properties"):
        for _ in range(int(take(r"([0-9]+) experiment properties")[1])):
            take(r".+ (BOOLEAN|INTEGER|REAL)=.+")
    take(r"Running on [^ \t]+")
    take(r"Starting at [^ \t]+")
    multi_line_string()  # setup
    if lines[at] == "<<<|":
        multi_line_string()  # cpuinfo
    take(r"-?[0-9]+ is the random seed")
    take(r"-?([0-9.eE+-]+|inf) seconds per run")
    take(r"-?([0-9.eE+-]+|inf) MB per run")
    if lines[at].endswith(" runs per planner"):
        take(r"[0-9]+ runs per planner")
    take(r"[0-9.eE+-]+ seconds spent to collect the data")
    found = {}
    for _ in range(int(take(r"([0-9]+) planners")[1])):
        name = take(r"([^ \t]+)")[1]
        for _ in range(int(take(r"([0-9]+) common properties")[1])):
            take(r".+ = .*")
        props = [take(r"(.+) (BOOLEAN|INTEGER|REAL)")[1]
                 for _ in range(int(take(r"([0-9]+) properties for each run")[1]))]
        runs = int(take(r"([0-9]+) runs")[1])
        rows = []
        for _ in range(runs):
            line = lines[at]
            at += 1
            assert line.endswith("; "), line
            fields = line[:-2].split("; ")
            assert len(fields) == len(props), (fields, props)
            assert all(NUM.match(f) for f in fields), fields
            rows.append(fields)
        take(r"\.")
        found[name] = (props, rows)
    assert at == len(lines), f"{len(lines) - at} lines after the last planner"
    return found


def test_runs_from_python_make_an_ompl_log(tmp_path):
    problem = uavplan.Problem(uavplan.preset("paper", n=10))
    runner = uavplan.PlanRunner()
    log = uavplan.BenchmarkLog("py-study", seed=5, setup=["scenario paper n=10"])
    for seed in (1, 2, 3):
        log.add(runner.run(problem, "ga", seed=seed, options={"population": 20,
                                                               "generations": 10}), run=seed - 1)
    log.add(runner.run(problem, "astar"), label="exact")
    assert len(log) == 4
    path = tmp_path / "benchmark.log"
    log.write(str(path))
    found = parse(path.read_text())
    assert {name: len(rows) for name, (_, rows) in found.items()} == {"ga_[python]": 3,
                                                                      "exact_[python]": 1}
    props, rows = found["exact_[python]"]
    assert "time" in props and "best cost" in props, props
    # The exact optimum is in the log as the evaluator computed it.
    logged = float(rows[0][props.index("best cost")])
    assert abs(logged - runner.run(problem, "astar").cost) < 1e-9
