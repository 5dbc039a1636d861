"""uavplan: 3-D UAV trajectory planning over terrain (the DPGA paper's lattice), from Python.

The package wraps the C++ library (the compiled module ``uavplan._uavplan``): scenarios,
problems, every registered planner, the evaluator, refinement and mission export. Results carry
numpy arrays. Planning releases the GIL and Ctrl-C stops a long plan (KeyboardInterrupt).

    >>> import uavplan
    >>> r = uavplan.plan(uavplan.preset("paper"))
    >>> r.cost, r.nodes.shape

Errors are the library's, as exceptions of the same names: ``uavplan.InputError`` (with
``field``, ``value`` and ``rule``), ``MemoryLimitError``, ``IoError``, ``ToolError`` and
``CancelledError``, all under ``uavplan.Error``. See docs/python.md.
"""

import math as _math
import os as _os

from . import _uavplan
from ._uavplan import (  # noqa: F401  (the public names)
    BenchmarkLog,
    CancelledError,
    Deadline,
    Error,
    Evaluation,
    InputError,
    IoError,
    Lattice,
    MemoryLimitError,
    PlanRequest,
    PlanResult,
    PlanRunner,
    Problem,
    RefineResult,
    Scenario,
    Terrain,
    ToolError,
    check_contract,
    diagnose_infeasible,
    evaluate,
    function_terrain,
    grid_terrain,
    planners,
    unregister_planner,
)

__version__ = _uavplan.__version__


def preset(name="paper", n=None):
    """A built-in scenario preset ("paper": Tables 1 and 3 of the paper); n sets lattice.n."""
    s = Scenario.preset(name)
    if n is not None:
        s.n = n
    return s


def scenario(source, base_dir=None):
    """A scenario from a dict (the scenario file's keys), a JSON file path, or a Scenario."""
    if isinstance(source, Scenario):
        return source.copy()
    if isinstance(source, dict):
        return Scenario.from_dict(source, base_dir or ".")
    return Scenario.load(_os.fspath(source))


def plan(scenario_or_problem, algo="astar", *, seed=1, threads=1, time_limit_s=_math.inf,
         max_memory_bytes=0, certified_edges=False, terrain=None, progress=None, **options):
    """Plans a trajectory and returns a PlanResult re-checked by the evaluator.

    scenario_or_problem: a Scenario (the problem is built as `uavplan plan` builds it) or a
    Problem. algo: a registered planner (`planners()`); its options are keyword arguments
    (e.g. ``plan(s, "ga", population=50)``); an unknown one raises InputError naming it and the
    allowed ones. seed: every random engine's seed. threads: results do not depend on it.
    time_limit_s: past it the result is 'budget_exhausted'. terrain: a Terrain replacing the
    scenario's (e.g. grid_terrain). progress: callable(fraction, what), called from the
    planning thread. Ctrl-C stops the plan within one planner step (KeyboardInterrupt).
    """
    return _uavplan._plan(scenario_or_problem, algo, seed, threads, time_limit_s,
                          max_memory_bytes, certified_edges, terrain, progress, dict(options))


def refine(result, **options):
    """Continuous refinement of a PlanResult's trajectory (NLopt SLSQP, never worse than it).

    Keyword arguments are RefineOptions fields: max_evaluations, rounds, time_limit_s,
    sample_step_km, validation_step_km, angle_margin_deg, move_x, ... Returns a RefineResult.
    """
    return result.refine(**options)


def export(result, path, format="qgc", altitude="amsl", allow_infeasible=False):
    """Writes a geo scenario's PlanResult or RefineResult as a mission file.

    format: qgc, wpl, kml, geojson or csv; altitude: amsl or relative (qgc, wpl). A result
    that is not solved and feasible is refused unless allow_infeasible. Returns a dict
    (refusal, marked).
    """
    return result.export(_os.fspath(path), format, altitude, allow_infeasible)


class Planner:
    """Base of a planner written in Python; register it with register_planner.

    Subclasses set ``name`` and implement ``solve(problem, request, deadline)`` returning a dict:
    ``status`` ('solved', 'infeasible' or 'budget_exhausted'), ``message``, ``nodes`` (an (N, 3)
    array from S to T, or empty), and optionally ``evaluations``, ``history``, ``details``.
    The library then times the call, re-checks the nodes with the evaluator (a 'solved' result
    it rejects becomes 'infeasible') and reports the evaluator's cost, as for a built-in planner.
    Poll ``deadline.passed()`` between steps and return 'budget_exhausted' with "time limit" in
    the message when it is true (the time limit passed, or the caller cancelled: Ctrl-C).
    Options are the keyword arguments of the constructor; ``option_defaults`` lists them.
    """

    name = None
    summary = ""
    option_defaults = {}
    needs_lattice_tables = True

    def __init__(self, **options):
        unknown = set(options) - set(self.option_defaults)
        if unknown:  # the registry refuses them first; this guards direct construction
            raise InputError(f"options.{sorted(unknown)[0]}: not an option of planner "
                             f"'{self.name}'")
        self.options = {**self.option_defaults, **options}

    def options_json(self):
        return dict(self.options)

    def solve(self, problem, request, deadline):
        raise NotImplementedError


def register_planner(cls, name=None, summary=None):
    """Registers a Planner subclass under ``name`` (default ``cls.name``): from then on
    ``plan(..., algo=name)``, PlanRunner and check_contract build it like a built-in planner.
    A taken or malformed name raises InputError."""
    _uavplan._register_planner(cls, name or cls.name, summary if summary is not None
                               else (cls.summary or (cls.__doc__ or "").strip().split("\n")[0]),
                               dict(cls.option_defaults))
    return cls
