"""Vehicle files, scenario files and simulate_batch arguments refused with a ValueError that
names the file and key, or the argument (issue 12: "silently wrong" and "wrong exceptions")."""

from __future__ import annotations

import os
import re
import stat

import numpy as np
import pytest
from auvtrack import Vehicle, scenario, simulate_batch, vehicles
from auvtrack.controllers import HierarchicalAdaptive
from auvtrack.trajectories import Helix

ODIN_TEXT = (vehicles.DATA_DIR / "odin.toml").read_text()

BASE = {
    "vehicle": {"builtin": "odin"},
    "trajectory": {"type": "helix"},
    "controller": {"type": "1+"},
    "simulation": {"duration": 0.1},
}


def _vehicle_file(tmp_path, key, value):
    text = re.sub(rf"^{key}\s*=.*$", f"{key} = {value}", ODIN_TEXT, count=1, flags=re.M)
    assert text != ODIN_TEXT
    path = tmp_path / "v.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("value", ["true", '"125"', "[125.0]", "1e999", "-1e999"])
def test_vehicle_mass_that_is_not_a_number_names_file_and_key(tmp_path, value):
    path = _vehicle_file(tmp_path, "mass", value)
    with pytest.raises(ValueError, match=r"v.toml \[rigid_body\].mass must"):
        Vehicle.from_file(path)


@pytest.mark.parametrize("value", ["[true, 1.0, 1.0]", '["1", 2, 3]', "[[1, 2, 3]]"])
def test_vehicle_arrays_of_bools_or_strings_name_file_and_key(tmp_path, value):
    path = _vehicle_file(tmp_path, "r_g", value)
    with pytest.raises(ValueError, match=r"v.toml .*r_g must"):
        Vehicle.from_file(path)


def test_unreadable_files_are_value_errors(tmp_path):
    folder = tmp_path / "v.toml"
    folder.mkdir()
    with pytest.raises(ValueError, match="cannot read the vehicle file"):
        Vehicle.from_file(folder)
    with pytest.raises(ValueError, match="cannot read the scenario file"):
        scenario.load(folder)
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 20000 + "]" * 20000 + "\n")
    for load in (Vehicle.from_file, scenario.load):
        with pytest.raises(ValueError, match="deep.toml: not valid TOML"):
            load(deep)


def test_endless_or_huge_input_files_are_refused_quickly(tmp_path):
    """/dev/zero never ends and a sparse 17 MiB file is beyond any input: each reader refuses
    them after MAX_INPUT_BYTES, without reading on or holding the memory (the Python fuzzer
    found `auvtrack simulate /dev/full` and `data_files.describe("/dev/full")` reading
    forever)."""
    from auvtrack import _input, cli, compare_suite, data_files

    huge = tmp_path / "huge.toml"
    with open(huge, "wb") as f:
        f.truncate(_input.MAX_INPUT_BYTES + 1)
    # Only where they are the devices (a run as root that wrote to the path may have left a
    # regular file there).
    devices = [p for p in ("/dev/zero", "/dev/full") if os.path.exists(p)]
    paths = [huge] + [p for p in devices if stat.S_ISCHR(os.stat(p).st_mode)]
    readers = {
        "vehicle file": Vehicle.from_file,
        "scenario file": scenario.load,
        "suite file": compare_suite.load,
        "file": data_files.describe,
    }
    for path in paths:
        for what, read in readers.items():
            if what == "suite file" and path != huge:
                continue  # a suite must be a regular file: refused before it is opened
            with pytest.raises(ValueError, match=f"cannot read the {what}.*larger than"):
                read(path)
        assert cli.main(["simulate", str(path), "--out", str(tmp_path / "out"), "--no-plots"]) == 2
    small = tmp_path / "small.toml"
    small.write_text('name = "x"\n')
    assert data_files.describe(small) == "x"


def test_vehicle_init_again_is_refused_and_changes_nothing():
    v = Vehicle.odin()
    M = np.array(v.M)
    with pytest.raises(ValueError, match="already initialised"):
        v.__init__(
            M=2 * M, D_linear=[1] * 6, D_quadratic=[1] * 6, W=1.0, B=1.0, r_g=[0] * 3, r_b=[0] * 3
        )
    assert np.array_equal(v.M, M) and v.name == "ODIN surrogate"


@pytest.mark.parametrize(
    "section, key, value",
    [
        ("vehicle", "builtin", ["odin"]),
        ("trajectory", "type", {"helix": 1}),
        ("controller", "type", ["1+"]),
        ("simulation", "duration", "10"),
        ("simulation", "dt", True),
        ("simulation", "record_every", 10**30),
        ("simulation", "seed", 2**70),
        ("simulation", "duration", 10**400),
        ("mismatch", "inertia", 1e308),
        ("outputs", "npz", 1),
    ],
)
def test_scenario_values_of_the_wrong_type_name_file_and_key(section, key, value):
    data = {k: dict(v) for k, v in BASE.items()}
    data.setdefault(section, {})[key] = value
    with pytest.raises(ValueError, match=rf"^s.toml: \[{section}\]"):
        scenario.from_mapping(data, source="s.toml")


def test_scenario_current_direction_of_huge_components(recwarn):
    # Its norm is computed without overflow (no RuntimeWarning, which warnings-as-errors would
    # turn into an exception); a zero or non-finite direction is refused with file and key.
    from auvtrack import montecarlo

    data = {k: dict(v) for k, v in BASE.items()}
    data["montecarlo"] = {"current": {"speed": 0.1, "direction": [1e308, 1e308, 1e308]}}
    (spec,) = montecarlo.sample(scenario.from_mapping(data, source="s.toml"), runs=1)
    assert np.allclose(spec.data["current"]["mean"], [0.1 / np.sqrt(3)] * 3)
    assert not recwarn.list
    for bad in ([0, 0, 0], [1e308, float("inf"), 0]):
        data["montecarlo"]["current"]["direction"] = bad
        sc = scenario.from_mapping(data, source="s.toml")
        with pytest.raises(ValueError, match=r"s.toml: \[montecarlo.current\].direction"):
            montecarlo.sample(sc)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(record_every=10**30), "record_every"),
        (dict(threads=10**30), "threads"),
        (dict(threads=np.bool_(True)), "threads"),
        (dict(control_period=1e300), "control_period"),
        (dict(duration=1e300, dt=1e-300), "duration"),
        (dict(dt="0.001"), "dt"),
        (dict(duration=1j), "duration"),
    ],
)
def test_simulate_batch_argument_errors_name_the_argument(kwargs, name):
    args = dict(duration=0.01)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        simulate_batch(Vehicle.odin(), HierarchicalAdaptive(), Helix(), **args)


_ODD = [
    True,
    "x",
    ["a"],
    {"k": 1},
    10**30,
    [[1, 2], [3]],
    [True, 1, 2],
    -1,
    0,
    1e308,
    [],
    [1e308] * 3,
    {"uniform": [True, 2]},
    {"normal": ["a", 1]},
    {"uniform": [0, 1], "shared": "yes"},
]


def _key_paths(data):
    """(section, key) and (montecarlo, table, key) of every key a scenario may hold."""
    from auvtrack import montecarlo

    paths = []
    for sec, t in data.items():
        if not isinstance(t, dict):
            continue
        for k in set(t) | set(scenario.SECTIONS.get(sec, ())):
            if sec == "montecarlo" and k in montecarlo.DISTRIBUTION_KEYS:
                keys = set(t.get(k, {})) | set(montecarlo.DISTRIBUTION_KEYS[k])
                paths += [(sec, k, kk) for kk in sorted(keys)]
            elif not isinstance(t.get(k), dict):
                paths.append((sec, k))
    return sorted(paths)


@pytest.mark.parametrize("name", ["helix-thrusters-current", "pitch-loop-saturated-mc"])
def test_every_key_of_a_shipped_scenario_given_odd_values_is_a_named_value_error(name):
    import copy

    from auvtrack import data_files, montecarlo

    path = data_files.scenario_path(name)
    base_dir = str(path.parent)
    data = scenario.read_mapping(path)
    for table in montecarlo.DISTRIBUTION_KEYS:
        data.setdefault("montecarlo", {}).setdefault(table, {})
    data["simulation"]["duration"] = min(data["simulation"]["duration"], 0.2)
    tried = 0
    for key_path in _key_paths(data):
        for value in _ODD:
            d = copy.deepcopy(data)
            target = d
            for part in key_path[:-1]:
                target = target[part]
            target[key_path[-1]] = value
            tried += 1
            try:
                montecarlo.sample(scenario.from_mapping(d, base_dir=base_dir, source="f.toml"), 1)
            except ValueError as e:
                assert str(e).startswith("f.toml"), (key_path, value, e)
    assert tried > 700


@pytest.mark.parametrize("bad", ["complex", "folder", "missing key"])
def test_sampled_trajectory_files_that_cannot_be_used(tmp_path, bad):
    t = np.linspace(0.0, 1.0, 5)
    arrays = dict(times=t, positions=np.zeros((5, 3)), quaternions=np.tile([0, 0, 0, 1.0], (5, 1)))
    if bad == "complex":
        arrays["positions"] = arrays["positions"] + 1j
    if bad == "missing key":
        del arrays["quaternions"]
    if bad == "folder":
        (tmp_path / "s.npz").mkdir()
    else:
        np.savez(tmp_path / "s.npz", **arrays)
    data = {k: dict(v) for k, v in BASE.items()}
    data["trajectory"] = {"type": "sampled", "file": "s.npz"}
    with pytest.raises(ValueError, match=r"^s.toml: \[trajectory\].file: cannot read samples"):
        scenario.from_mapping(data, base_dir=tmp_path, source="s.toml")
