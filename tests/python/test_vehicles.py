"""Vehicle parameter files and the Vehicle constructor's validation."""

import shutil

import numpy as np
import pytest
from auvtrack import Vehicle
from auvtrack.vehicles import DATA_DIR

GOOD = dict(
    M=np.diag([189.0, 189, 189, 5.3, 5.3, 5.3]),
    D_linear=[35.0, 35, 35, 20, 20, 20],
    D_quadratic=[77.0, 77, 77, 5, 5, 5],
    W=1226.25,
    B=1226.25,
    r_g=[0.0, 0, 0],
    r_b=[0.0, 0, 0],
)


def test_builtin_vehicles_match_their_sources():
    odin = Vehicle.odin()
    assert np.allclose(odin.M, np.diag([189, 189, 189, 5.3, 5.3, 5.3]))
    assert np.allclose(odin.D_linear, np.diag([35, 35, 35, 20, 20, 20]))
    assert odin.W == odin.B == pytest.approx(125 * 9.81)
    fossen = Vehicle.fossen1994()
    assert np.allclose(np.diag(fossen.M), [215, 265, 265, 40, 80, 80])
    assert pytest.approx(185 * 9.8) == fossen.W and pytest.approx(185 * 9.8) == fossen.B
    rov = Vehicle.bluerov2_heavy()
    assert np.allclose(
        np.diag(rov.M),
        [13.5 + 6.3567, 13.5 + 7.1206, 13.5 + 18.6863, 0.26 + 0.1858, 0.23 + 0.1348, 0.37 + 0.2215],
    )
    assert pytest.approx(13.5 * 9.81) == rov.W
    assert pytest.approx(1000 * 9.81 * 0.0134) == rov.B
    assert np.allclose(rov.r_b, [0, 0, -0.01])


def test_copy_edit_and_load(tmp_path):
    path = tmp_path / "my_odin.toml"
    shutil.copy(DATA_DIR / "odin.toml", path)
    path.write_text(path.read_text().replace("mass = 125.0", "mass = 130.0"))
    v = Vehicle.from_file(path)
    assert v.M[0, 0] == pytest.approx(130 + 64)
    assert pytest.approx(130 * 9.81) == v.W


@pytest.mark.parametrize(
    "edit, message",
    [
        (("[damping]", "[dampinx]"), r"unknown key\(s\) \['dampinx'\]"),
        (("quadratic = ", "quadratik = "), r"unknown key\(s\) \['quadratik'\] in \[damping\]"),
        (
            ("linear = [35.0, 35.0, 35.0, 20.0, 20.0, 20.0]", "linear = [35.0, 35.0]"),
            r"\[damping\]\.linear must have shape \(6,\) or \(6, 6\), got \(2,\)",
        ),
        (("linear = [35.0,", "linear = [-35.0,"), "D_linear must be dissipative"),
        (("mass = 125.0", "mass = -125.0"), "M must be positive definite"),
        (("neutral = true", "buoyancy = nan"), "must be finite"),
        (("neutral = true", "neutral = false"), "neutral must be true"),
        (("neutral = true", "buoyancy = 1.0\nneutral = true"), "exactly one of"),
        (("gravity = 9.81", 'gravity = "g"'), r"gravity must be numbers|must be finite"),
        (("name = ", "name = = "), "not valid TOML"),
    ],
)
def test_bad_files_name_the_problem(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    text = (DATA_DIR / "odin.toml").read_text()
    assert edit[0] in text
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(ValueError, match=message) as err:
        Vehicle.from_file(path)
    assert "bad.toml" in str(err.value)


def test_missing_file():
    with pytest.raises(ValueError, match="not found"):
        Vehicle.from_file("/nonexistent/vehicle.toml")


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("M", np.full((6, 6), np.nan), "M must be finite"),
        ("M", np.eye(5), r"M must have shape \(6, 6\), got \(5, 5\)"),
        ("M", -np.eye(6), "M must be positive definite"),
        ("M", np.eye(6) + np.triu(np.ones((6, 6)), 1), "M must be symmetric"),
        ("D_linear", [-1.0, 0, 0, 0, 0, 0], "D_linear must be dissipative"),
        ("D_linear", np.zeros((3, 3)), r"D_linear must have shape \(6, 6\)"),
        ("D_quadratic", [0, 0, -1.0, 0, 0, 0], "D_quadratic must be >= 0"),
        ("r_b", [0, 0], r"r_b must have shape \(3,\), got \(2,\)"),
        ("W", float("inf"), "W must be a finite number"),
        ("B", -1.0, "B .*must be >= 0"),
    ],
)
def test_constructor_validation(key, value, message):
    kwargs = dict(GOOD)
    kwargs[key] = value
    with pytest.raises(ValueError, match=message):
        Vehicle(**kwargs)


def test_model_matrices_and_acceleration(rng):
    v = Vehicle(**GOOD)
    V = rng.normal(size=6)
    C = v.coriolis(V)
    assert np.allclose(C, -C.T)
    assert abs(V @ C @ V) < 1e-9
    assert np.allclose(
        v.damping(V), np.diag([35, 35, 35, 20, 20, 20]) + np.diag(GOOD["D_quadratic"] * np.abs(V))
    )
    a = v.acceleration(np.eye(3), V, np.zeros(6), d=np.ones(6))
    assert np.allclose(v.M @ a, -(C @ V) - v.damping(V) @ V - v.restoring(np.eye(3)) - np.ones(6))
    with pytest.raises(ValueError, match=r"u must have shape \(6,\)"):
        v.acceleration(np.eye(3), V, np.zeros(5))
    with pytest.raises(ValueError, match="d must be finite"):
        v.acceleration(np.eye(3), V, np.zeros(6), d=[np.nan] * 6)
