"""The vehicle identification (auvtrack.identification, tools/identify_vehicle.py)."""

import importlib.util
import math
import pathlib
import re

import numpy as np
import pytest
from auvtrack import Vehicle, identification, paper_values
from auvtrack.vehicles import DATA_DIR

ROOT = pathlib.Path(__file__).resolve().parents[2]


def load_tool():
    pytest.importorskip("scipy")
    spec = importlib.util.spec_from_file_location(
        "identify_vehicle", ROOT / "tools" / "identify_vehicle.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


TRUTH = {
    "mass": 150.0,
    "D_quadratic": 60.0,
    "D_linear": 10.0,
    "inertia": 8.0,
    "D_linear_rotational": 30.0,
}


def test_recovers_known_parameters_from_simulated_statistics():
    """Three parameters, 16 statistics of a 6 s run at dt = 5 ms simulated with them, a start
    25-30 % off: the fit must land within 2 % of each (it lands within ~0.1 %)."""
    tool = load_tool()
    like = [
        identification.Target(0, c, i, st, (0.0, 6.0), 1.0)
        for c in ("2", "2+")
        for st in ("max", "mean")
        for i in (1, 2, 3, 6)
    ]
    dt = 5e-3
    targets = identification.targets_from_parameters(TRUTH, like, dt=dt)
    assert all(t.value > 0 and math.isfinite(t.value) for t in targets)
    free = ("mass", "D_quadratic", "D_linear_rotational")
    fixed = {k: TRUTH[k] for k in identification.PARAMETERS if k not in free}
    start = [TRUTH[k] * f for k, f in zip(free, (1.25, 0.8, 1.3))]
    # the start is a poor fit: the test would pass without fitting otherwise
    r0 = identification.log_residuals(np.log(start), targets, dt, fixed, free)
    assert np.sqrt(np.mean(r0**2)) > 0.05
    fit = tool.fit(targets, start, dt, 15, free=free, fixed=fixed, polish=30)
    for name, value in zip(free, fit["x"]):
        assert value == pytest.approx(TRUTH[name], rel=0.02), name
    assert fit["rms"] < 0.01


def test_paper_targets_are_tables_3_4_without_u4_u5():
    targets = identification.paper_targets()
    assert len(targets) == 16
    assert {t.table for t in targets} == {3, 4}
    assert {t.component for t in targets} == {1, 2, 3, 6}
    for t in targets:
        assert t.value == paper_values.paper_value(t.table, t.controller, t.component)
        assert t.window == paper_values.TABLES[t.table].window


def test_make_vehicle_validates():
    with pytest.raises(ValueError, match="mass"):
        identification.make_vehicle({**TRUTH, "mass": -1.0})
    with pytest.raises(ValueError, match="5 values"):
        identification.make_vehicle([1.0, 2.0])
    v = identification.make_vehicle(TRUTH)
    assert np.allclose(np.diag(v.M), [150, 150, 150, 8, 8, 8])
    assert np.allclose(np.diag(v.D_linear), [10, 10, 10, 30, 30, 30])
    assert np.allclose(
        v.D_quadratic, [60, 60, 60] + [identification.FIXED_ROTATIONAL_QUADRATIC] * 3
    )


def test_vehicle_toml_round_trip(tmp_path):
    text = identification.vehicle_toml(
        TRUTH, ["made by a test", "second line"], thrusters_from=DATA_DIR / "odin.toml"
    )
    assert text.startswith("# made by a test\n# second line\n")
    path = tmp_path / "v.toml"
    path.write_text(text, encoding="utf-8")
    v = Vehicle.from_file(path)
    assert np.allclose(np.diag(v.M), [150, 150, 150, 8, 8, 8])
    assert v.thrusters is not None


@pytest.mark.parametrize(
    "fname, tables",
    [(identification.IDENTIFIED_FILE, (3, 4)), (identification.IDENTIFIED_MAXIMA_FILE, (3,))],
)
def test_shipped_identified_vehicles_reproduce_their_fit(fname, tables):
    """The shipped files say how they were obtained, and still fit their data with today's
    code: every fitted entry within 6 % (the tool's fit reaches about 5 %)."""
    path = DATA_DIR / fname
    text = path.read_text(encoding="utf-8")
    assert "tools/identify_vehicle.py" in text and "NOT a measured vehicle" in text
    for name in identification.PARAMETERS:
        assert re.search(rf"^#\s+{name} = [0-9.]+ \([0-9.]+-[0-9.]+; ", text, re.M), name
    v = Vehicle.from_file(path)
    m = np.diag(v.M)
    params = {
        "mass": m[0],
        "D_quadratic": v.D_quadratic[0],
        "D_linear": np.asarray(v.D_linear)[0, 0],
        "inertia": m[5],
        "D_linear_rotational": np.asarray(v.D_linear)[5, 5],
    }
    targets = identification.paper_targets(tables)
    sim = identification.simulate_statistics(params, targets, dt=1e-3)
    ratios = sim / np.array([t.value for t in targets])
    assert np.all(np.abs(np.log(ratios)) < math.log(1.06)), dict(
        zip([t.label for t in targets], ratios)
    )
