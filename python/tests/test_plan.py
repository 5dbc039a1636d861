"""Python plans equal the CLI's bit for bit, on every built-in planner, and errors carry the
library's messages."""
import math
import subprocess
import sys

import numpy as np
import pytest

import uavplan

BUILTIN = ["astar", "dp", "ga", "dpga"]


def test_the_one_liner_prints_the_cli_cost(cli_plan):
    printed = subprocess.run(
        [sys.executable, "-c",
         "import uavplan; r = uavplan.plan(uavplan.preset('paper')); print(r.cost)"],
        check=True, capture_output=True, text=True).stdout.strip()
    stored = cli_plan("--preset", "paper")
    assert printed == repr(float(stored["cost"]))


@pytest.mark.parametrize("n", [10, 20])
@pytest.mark.parametrize("algo", BUILTIN)
def test_every_planner_equals_the_cli_bit_for_bit(cli_plan, algo, n):
    cli = cli_plan("--preset", "paper", "--n", str(n), "--algo", algo, "--seed", "1")
    r = uavplan.plan(uavplan.preset("paper", n=n), algo, seed=1)
    assert r.status == cli["status"]
    assert r.cost == cli["cost"]
    assert r.evaluations == cli["evaluations"]
    assert r.nodes.dtype == np.float64 and r.nodes.shape == (n, 3)
    assert r.nodes.tolist() == cli["nodes"]
    assert r.options == cli["options"]


def test_threads_and_options_as_keywords():
    s = uavplan.preset("paper", n=10)
    a = uavplan.plan(s, "ga", seed=5, threads=1, population=30, generations=20)
    b = uavplan.plan(s, "ga", seed=5, threads=2, population=30, generations=20)
    assert a.cost == b.cost and (a.nodes == b.nodes).all()
    assert a.options["population"] == 30
    assert len(a.history) == 21


def test_result_arrays_and_samples_come_from_the_evaluator():
    r = uavplan.plan(uavplan.preset("paper", n=10), "dp")
    e = uavplan.evaluate(r.problem, r.nodes)
    assert e.feasible and e.cost == r.cost
    assert e.samples.shape == (e.samples_checked, 6)
    assert e.clearance_km.min() == pytest.approx(e.min_clearance_km, abs=0)
    clearance = r.problem.scenario.to_dict()["constraints"]["clearance_km"]
    assert (e.clearance_km >= clearance - 1e-12).all()
    assert r.to_dict()["cost"] == r.cost


def test_bad_option_is_the_cli_message(cli):
    run = subprocess.run([cli, "plan", "--preset", "paper", "--algo", "ga", "--opt",
                          "populaton=5", "--quiet"], capture_output=True, text=True)
    assert run.returncode == 2
    with pytest.raises(uavplan.InputError) as e:
        uavplan.plan(uavplan.preset("paper", n=10), "ga", populaton=5)
    assert run.stderr.strip() == "error: " + str(e.value)
    assert e.value.field == "options.populaton"
    assert "allowed: population" in e.value.rule
    assert isinstance(e.value, uavplan.Error)


def test_scenario_errors_name_the_key():
    d = uavplan.preset("paper").to_dict()
    d["constraints"]["max_turn_deg"] = -5
    with pytest.raises(uavplan.InputError) as e:
        uavplan.scenario(d)
    assert e.value.field == "constraints.max_turn_deg"
    with pytest.raises(uavplan.InputError, match="unknown planner; known: astar, dp, ga, dpga"):
        uavplan.plan(uavplan.preset("paper", n=10), "nope")


def test_time_limit_is_a_result_not_an_exception():
    r = uavplan.plan(uavplan.preset("paper", n=10), "ga", time_limit_s=1e-9)
    assert r.status == "budget_exhausted" and "time limit" in r.message
    assert r.cost == r.evaluation.cost or math.isnan(r.cost)


def test_help_texts():
    for obj in (uavplan.plan, uavplan.Problem, uavplan.grid_terrain, uavplan.function_terrain,
                uavplan.Planner,
                uavplan.register_planner, uavplan.evaluate, uavplan.PlanResult):
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
