"""Thrusters: allocation from geometry, minimum-norm allocation, saturation, vehicle files."""

import pickle

import auvtrack
import numpy as np
import pytest
from auvtrack import thrusters as thr


def odin_like():
    az = np.pi / 4 + np.pi / 2 * np.arange(4)
    r = np.array([[0.356 * np.cos(a), 0.356 * np.sin(a), 0.0] for a in az] * 2)
    d = np.array([[-np.sin(a), np.cos(a), 0.0] for a in az] + [[0.0, 0.0, 1.0]] * 4)
    return r, d


def test_allocation_from_geometry_has_force_and_moment_columns():
    r, d = odin_like()
    B = thr.allocation_from_geometry(r, 3.0 * d)  # directions are normalised
    assert B.shape == (6, 8)
    for i in range(8):
        np.testing.assert_allclose(B[:3, i], d[i] / np.linalg.norm(d[i]), atol=1e-15)
        np.testing.assert_allclose(
            B[3:, i], np.cross(r[i], d[i] / np.linalg.norm(d[i])), atol=1e-15
        )
    np.testing.assert_allclose(B[5, :4], 0.356, atol=1e-12)  # yaw lever arm of the horizontal ones
    with pytest.raises(ValueError, match="directions must be non-zero"):
        thr.allocation_from_geometry(r, np.zeros_like(d))
    with pytest.raises(ValueError, match="positions must have shape"):
        thr.allocation_from_geometry(r[:, :2], d)


def test_unsaturated_allocation_is_exact_and_the_minimum_norm_solution(rng):
    B = thr.allocation_from_geometry(*odin_like())
    t = thr.make_thrusters(B)
    assert isinstance(t, thr.Thrusters8)
    np.testing.assert_allclose(t.pseudo_inverse, np.linalg.pinv(B), atol=1e-12)
    for _ in range(20):
        u = rng.normal(scale=50.0, size=6)
        f = t.allocate(u)
        np.testing.assert_allclose(t.wrench(f), u, atol=1e-10)
        np.testing.assert_allclose(f, np.linalg.lstsq(B, u, rcond=None)[0], atol=1e-10)
        fs, limited = t.saturate(f)
        assert not limited
        np.testing.assert_array_equal(fs, f)


def test_scaling_keeps_the_wrench_direction_and_clipping_does_not(rng):
    B = thr.allocation_from_geometry(*odin_like())
    scale = thr.make_thrusters(B, f_min=-20.0, f_max=30.0, saturation="scale")
    clip = thr.make_thrusters(B, f_min=-20.0, f_max=30.0, saturation="clip")
    cosines = []
    for _ in range(50):
        u = rng.normal(scale=150.0, size=6)
        f = scale.allocate(u)
        fs, limited = scale.saturate(f)
        assert limited
        assert fs.max() <= 30.0 + 1e-12 and fs.min() >= -20.0 - 1e-12
        w = scale.wrench(fs)
        alpha = w @ u / (u @ u)
        assert 0.0 < alpha < 1.0
        np.testing.assert_allclose(w, alpha * u, atol=1e-9 * np.linalg.norm(u))
        fc, limited = clip.saturate(f)
        np.testing.assert_array_equal(fc, np.clip(f, -20.0, 30.0))
        wc = clip.wrench(fc)
        cosines.append(wc @ u / np.linalg.norm(wc) / np.linalg.norm(u))
    assert min(cosines) < 0.999  # clipping turned the wrench


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        (dict(allocation=np.zeros((6, 8))), "rank 6"),
        (dict(allocation=np.eye(6)[:, :5]), "5 thrusters"),
        (dict(allocation=np.eye(6), f_max=-1.0), "f_min <= 0 <= f_max"),
        (dict(allocation=np.eye(6), f_max=np.nan), "NaN"),
        (dict(allocation=np.eye(6), saturation="squash"), "saturation must be"),
        (dict(allocation=np.eye(6), time_constant=-0.1), "time_constant"),
        (dict(allocation=np.eye(6), f_max=np.ones(5)), "f_max must have shape"),
    ],
)
def test_make_thrusters_rejects_bad_settings(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        thr.make_thrusters(**kwargs)


def test_direct_thrusters_pass_the_wrench_through():
    t = thr.direct()
    u = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    np.testing.assert_array_equal(t.wrench(t.allocate(u)), u)
    lim = thr.direct(limit=[10, 10, 10, 1, 1, 1])
    fs, limited = lim.saturate(np.array([20.0, 0, 0, 0, 0, 0.5]))
    assert limited
    np.testing.assert_allclose(fs, [10.0, 0, 0, 0, 0, 0.25])


@pytest.mark.parametrize(
    "limit, fragment",
    [
        (np.array([1 + 1j, 2, 3, 4, 5, 6]), "limit must hold real numbers"),  # no ComplexWarning
        ([True] * 6, "limit must hold real numbers"),
        ("10", "limit must hold real numbers"),
        ([1.0, 2.0, 3.0], "limit must be a number or an array of 6"),
        ([[1.0]], "limit must be a number or an array of 6"),
    ],
)
def test_direct_refuses_limits_that_are_not_six_real_bounds(limit, fragment):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a cast that warns is not a refusal
        with pytest.raises(ValueError, match=fragment):
            thr.direct(limit=limit)


def test_thrusters_pickle():
    t = thr.make_thrusters(
        thr.allocation_from_geometry(*odin_like()),
        f_max=40.0,
        f_min=-30.0,
        saturation="clip",
        time_constant=0.1,
    )
    t2 = pickle.loads(pickle.dumps(t))
    np.testing.assert_array_equal(t2.allocation, t.allocation)
    np.testing.assert_array_equal(t2.f_max, t.f_max)
    assert (t2.saturation, t2.time_constant) == ("clip", 0.1)


def test_shipped_vehicles_have_their_thrusters():
    odin = auvtrack.Vehicle.odin()
    assert odin.thrusters.count == 8
    np.testing.assert_allclose(odin.thrusters.allocation[5, :4], 0.356, atol=1e-4)  # yaw arm
    np.testing.assert_allclose(
        np.abs(odin.thrusters.allocation[3, 4:]), 0.2517, atol=1e-4
    )  # roll arm
    np.testing.assert_array_equal(odin.thrusters.f_max, 100.0)
    rov = auvtrack.Vehicle.bluerov2_heavy()
    B = rov.thrusters.allocation
    # von Benzon et al. (2022): yaw row +-0.1888, roll/pitch of the horizontal ones +-0.06,
    # vertical thrusters' roll arm 0.218 and pitch arm 0.12.
    np.testing.assert_allclose(np.abs(B[5, :4]), (0.156 + 0.111) / np.sqrt(2), atol=1e-12)
    np.testing.assert_allclose(np.abs(B[3:5, :4]), 0.085 / np.sqrt(2), atol=1e-12)
    np.testing.assert_allclose(np.abs(B[3, 4:]), 0.218)
    np.testing.assert_allclose(np.abs(B[4, 4:]), 0.120)
    np.testing.assert_array_equal(rov.thrusters.f_max, 51.5)
    np.testing.assert_array_equal(rov.thrusters.f_min, -40.2)
    assert auvtrack.Vehicle.fossen1994().thrusters is None


def _vehicle_file(tmp_path, thrusters_toml):
    text = (
        (auvtrack.vehicles.DATA_DIR / "fossen1994.toml").read_text()
        + "\n[thrusters]\n"
        + thrusters_toml
    )
    path = tmp_path / "v.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "section, fragment",
    [
        ("positions = [[0, 0, 0]]\n", "missing key 'directions'"),
        ("allocation = [[1, 0], [0, 1]]\n", "allocation must be 6 rows"),
        (
            "positions = [[0,0,0]]\ndirections = [[1,0,0]]\nallocation = [[1]]\n",
            "either 'positions'",
        ),
        (
            "allocation = "
            "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]\n"
            "f_max = [1, 2]\n",
            r"\[thrusters\].f_max",
        ),
        (
            "allocation = "
            "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]\n"
            "spin = 3\n",
            "unknown key",
        ),
        (
            "allocation = "
            "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]\n"
            "saturation = 'soft'\n",
            "saturation must be",
        ),
    ],
)
def test_vehicle_file_thruster_section_errors_name_the_key(tmp_path, section, fragment):
    with pytest.raises(ValueError, match=fragment):
        auvtrack.Vehicle.from_file(_vehicle_file(tmp_path, section))


def test_vehicle_file_with_an_allocation_matrix(tmp_path):
    path = _vehicle_file(
        tmp_path,
        "allocation = [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],"
        "[0,0,0,0,1,0],[0,0,0,0,0,1]]\nf_max = 50\nf_min = -50\ntime_constant = 0.1\n",
    )
    v = auvtrack.Vehicle.from_file(path)
    assert isinstance(v.thrusters, thr.Thrusters6)
    assert v.thrusters.time_constant == 0.1
    np.testing.assert_array_equal(v.thrusters.f_min, -50.0)
