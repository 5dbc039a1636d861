"""A terrain from a numpy grid plans on certified edges and refines, checked here by a
bilinear reader of the grid written in numpy (not the library's raster code); a terrain given as
a Python callable does the same, checked against the callable itself; a geo scenario
plans and exports a mission, checked by reading the mission file."""
import json

import numpy as np
import pytest

import uavplan


def hill_grid():
    # 101 x 101 heights every 1 km over [0, 100]^2: a 2.5 km hill at (50, 40), sigma 12 km.
    x = np.arange(101.0)
    xx, yy = np.meshgrid(x, x)  # rows are y (south first), columns x
    return 0.2 + 2.5 * np.exp(-((xx - 50.0) ** 2 + (yy - 40.0) ** 2) / (2 * 12.0 ** 2))


def bilinear(z, x, y):
    """Height of the grid (1 km cells from the origin) at (x, y), bilinear between points."""
    c = np.clip(np.floor(x).astype(int), 0, z.shape[1] - 2)
    r = np.clip(np.floor(y).astype(int), 0, z.shape[0] - 2)
    fx, fy = x - c, y - r
    return ((1 - fx) * (1 - fy) * z[r, c] + fx * (1 - fy) * z[r, c + 1]
            + (1 - fx) * fy * z[r + 1, c] + fx * fy * z[r + 1, c + 1])


def min_margin(z, nodes, clearance_km, step_km=0.002):
    """min(z - ground - clearance) along every segment, sampled every step_km."""
    worst = np.inf
    for a, b in zip(nodes[:-1], nodes[1:]):
        m = max(1, int(np.ceil(np.hypot(*(b[:2] - a[:2])) / step_km)))
        t = np.linspace(0.0, 1.0, m + 1)
        p = a + (b - a) * t[:, None]
        worst = min(worst, float((p[:, 2] - bilinear(z, p[:, 0], p[:, 1]) - clearance_km).min()))
    return worst


@pytest.fixture(scope="module")
def grid_problem():
    d = uavplan.preset("paper", n=12).to_dict()
    d["threats"]["gaussian_peaks"] = []
    z = hill_grid()
    terrain = uavplan.grid_terrain(z, x0_km=0.0, y0_km=0.0, cell_x_km=1.0)
    assert terrain.extent == (0.0, 100.0, 0.0, 100.0)
    return z, d["constraints"]["clearance_km"], uavplan.Problem(uavplan.scenario(d), terrain,
                                                                 certified_edges=True)


def test_numpy_terrain_plans_with_certified_clearance(grid_problem):
    z, clearance, problem = grid_problem
    r = uavplan.plan(problem, "dp")
    assert r.solved, r.message
    e = uavplan.evaluate(problem, r.nodes, certified=True)
    assert e.certified_verdict == "clear"
    assert min_margin(z, r.nodes, clearance) >= -1e-12


def test_numpy_terrain_refines_and_stays_clear(grid_problem):
    z, clearance, problem = grid_problem
    r = uavplan.plan(problem, "dp")
    ref = uavplan.refine(r)
    assert ref.cost <= r.cost
    assert ref.evaluation.feasible and ref.certified_verdict == "clear"
    assert min_margin(z, ref.nodes, clearance) >= -1e-9
    assert ref.to_dict()["reported_trajectory"] == "refined"


# A smooth ridge field as a Python callable: A sin(a x) cos(b y) + c, in km. Its bounds, stated
# as a user would: |grad| <= A sqrt(a^2 + b^2), |d2z/ds2| <= A (a^2 + b^2) along any line.
RIDGE_A, RIDGE_a, RIDGE_b, RIDGE_c = 1.2, 1 / 8.0, 1 / 13.0, 1.4


def ridge(x, y):
    return RIDGE_c + RIDGE_A * np.sin(RIDGE_a * x) * np.cos(RIDGE_b * y)


def ridge_gradient(x, y):
    return (RIDGE_A * RIDGE_a * np.cos(RIDGE_a * x) * np.cos(RIDGE_b * y),
            -RIDGE_A * RIDGE_b * np.sin(RIDGE_a * x) * np.sin(RIDGE_b * y))


@pytest.fixture(scope="module")
def callable_problem():
    d = uavplan.preset("paper", n=12).to_dict()
    d["threats"]["gaussian_peaks"] = []
    terrain = uavplan.function_terrain(
        lambda x, y: float(ridge(x, y)), extent=(0.0, 100.0, 0.0, 100.0),
        slope_bound=RIDGE_A * np.hypot(RIDGE_a, RIDGE_b),
        curvature_bound=RIDGE_A * (RIDGE_a ** 2 + RIDGE_b ** 2),
        gradient=lambda x, y: tuple(float(v) for v in ridge_gradient(x, y)))
    assert terrain.extent == (0.0, 100.0, 0.0, 100.0)
    assert terrain.height_km(16.0, 0.0) == pytest.approx(float(ridge(16.0, 0.0)))
    return d["constraints"]["clearance_km"], uavplan.Problem(uavplan.scenario(d), terrain,
                                                             threads=2, certified_edges=True)


def ridge_min_margin(nodes, clearance_km, step_km=0.002):
    """min(z - ground - clearance) along every segment, the ground from ridge() itself."""
    nodes = np.asarray(nodes)
    worst = np.inf
    for a, b in zip(nodes[:-1], nodes[1:]):
        m = max(1, int(np.ceil(np.hypot(*(b[:2] - a[:2])) / step_km)))
        p = a + (b - a) * np.linspace(0.0, 1.0, m + 1)[:, None]
        worst = min(worst, float((p[:, 2] - ridge(p[:, 0], p[:, 1]) - clearance_km).min()))
    return worst


def test_callable_terrain_plans_and_refines_with_certified_clearance(callable_problem):
    clearance, problem = callable_problem
    r = uavplan.plan(problem, "dp", threads=2)
    assert r.solved, r.message
    assert uavplan.evaluate(problem, r.nodes, certified=True).certified_verdict == "clear"
    assert ridge_min_margin(r.nodes, clearance) >= -1e-12
    ref = uavplan.refine(r)
    assert ref.cost <= r.cost
    assert ref.evaluation.feasible and ref.certified_verdict == "clear"
    assert ridge_min_margin(ref.nodes, clearance) >= -1e-9


def test_callable_terrain_errors_name_the_argument_and_carry_python_errors():
    box = (0.0, 100.0, 0.0, 100.0)
    for kwargs, field in ((dict(height=3.0, extent=box, slope_bound=1.0), "height"),
                          (dict(height=ridge, extent=box, slope_bound=float("inf")), "slope_bound"),
                          (dict(height=ridge, extent=(0.0, 1.0), slope_bound=1.0), "extent"),
                          (dict(height=ridge, extent=(5.0, 1.0, 0.0, 1.0), slope_bound=1.0),
                           "extent")):
        with pytest.raises(uavplan.InputError) as e:
            uavplan.function_terrain(**kwargs)
        assert e.value.field == field

    def broken(x, y):
        raise ValueError("no ground here")

    d = uavplan.preset("paper", n=6).to_dict()
    d["threats"]["gaussian_peaks"] = []
    terrain = uavplan.function_terrain(broken, extent=box, slope_bound=0.1)
    with pytest.raises(Exception, match="the terrain function raised: ValueError: no ground here"):
        uavplan.Problem(uavplan.scenario(d), terrain, threads=2)


def test_grid_errors_name_the_argument():
    with pytest.raises(uavplan.InputError) as e:
        uavplan.grid_terrain(np.zeros(5))
    assert e.value.field == "heights_km"
    with pytest.raises(uavplan.InputError) as e:
        uavplan.grid_terrain(np.zeros((3, 3)), cell_x_km=-1.0)
    assert e.value.field == "cell_km"


def test_geo_scenario_plans_and_exports_a_mission(root, tmp_path):
    s = uavplan.scenario(root / "examples" / "boulder_geo.json")
    assert s.is_geo
    r = uavplan.plan(s, "astar")
    assert r.solved, r.message
    out = tmp_path / "boulder.plan"
    info = uavplan.export(r, out, "qgc")
    assert info["refusal"] == ""
    plan = json.loads(out.read_text())
    items = plan["mission"]["items"]
    coords = [i["params"][4:7] for i in items]
    spec = json.loads((root / "examples" / "boulder_geo.json").read_text())
    lat0, lon0 = coords[0][0], coords[0][1]
    lat1, lon1 = coords[-1][0], coords[-1][1]
    assert abs(lat0 - spec["start"]["lat_deg"]) < 1e-6 and abs(lon0 - spec["start"]["lon_deg"]) < 1e-6
    assert abs(lat1 - spec["target"]["lat_deg"]) < 1e-6 and abs(lon1 - spec["target"]["lon_deg"]) < 1e-6
    assert max(c[2] for c in coords) <= spec["constraints"]["z_max_m"]
    csv = tmp_path / "boulder.csv"
    uavplan.export(r, csv, "csv")
    assert len(csv.read_text().strip().splitlines()) == len(r.nodes) + 1
