"""simulate_batch's SIMD lanes against its scalar path (the reference), on every path forced.

Tolerances (tests/cpp/test_lanes.cpp gives the reasons and the measured figures): Controller 1+
runs agree with the scalar path sample by sample to 1e-12 (state, errors) and 1e-9 (u);
Controller 2+ runs, whose Sgn(e) may flip on rounding noise, agree in their statistics (RMS
position and rotation errors, mean |u|, final position error) to 1e-6 relative.
"""

import numpy as np
import pytest
from auvtrack import State, Vehicle, simulate, simulate_batch, so3
from auvtrack.batch import simd_paths
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop

LANE_PATHS = [p for p in simd_paths() if p != "scalar"]
STATE = ("p", "R", "V", "position_error", "rotation_error")


def full_m_vehicle():
    """ODIN with off-diagonal added mass and damping and r_g != r_b (bench/bench_peers.py)."""
    odin = Vehicle.odin()
    M = np.array(odin.M, dtype=float)
    M[0, 4] = M[4, 0] = 2.0
    M[1, 3] = M[3, 1] = -2.0
    M[0, 1] = M[1, 0] = 3.0
    Dl = np.array(odin.D_linear, dtype=float)
    Dl[0, 4] = Dl[4, 0] = 1.0
    Dl[2, 5] = Dl[5, 2] = 0.5
    return Vehicle(
        M=M,
        D_linear=Dl,
        D_quadratic=odin.D_quadratic,
        W=odin.W,
        B=odin.B,
        r_g=[0.0, 0.0, 0.02],
        r_b=[0.0, 0.0, 0.0],
    )


def assert_same_run(lane, scalar):
    n = scalar.samples
    assert lane.samples == n and lane.diverged == scalar.diverged
    assert lane.fault == scalar.fault
    assert np.array_equal(lane.t[:n], scalar.t[:n])
    assert np.array_equal(lane.p_d[:n], scalar.p_d[:n])  # the reference: bit for bit
    for k in STATE:
        np.testing.assert_allclose(getattr(lane, k)[:n], getattr(scalar, k)[:n], rtol=0, atol=1e-12)
    np.testing.assert_allclose(lane.u[:n], scalar.u[:n], rtol=0, atol=1e-9)


def statistics(r, n):
    return np.array(
        [
            np.sqrt(np.mean(r.position_error[:n] ** 2)),
            np.sqrt(np.mean(r.rotation_error[:n] ** 2)),
            np.mean(np.abs(r.u[:n])),
            r.position_error[n - 1],
        ]
    )


def assert_same_statistics(lane, scalar):
    n = scalar.samples
    assert lane.samples == n and lane.diverged == scalar.diverged
    np.testing.assert_allclose(statistics(lane, n), statistics(scalar, n), rtol=1e-6)


class Row:
    """Run i of a BatchResult, as arrays (without copying)."""

    def __init__(self, batch, i):
        self.samples = int(batch.samples[i])
        self.diverged = bool(batch.diverged[i])
        self.fault = batch.fault[i]
        for k in ("t", "p_d", "u") + STATE:
            setattr(self, k, getattr(batch, k)[i])


def test_simd_paths_lists_what_the_cpu_supports():
    paths = simd_paths()
    assert paths[-1] == "scalar"
    assert set(paths) <= {"avx512", "avx2", "sse2", "scalar"}
    # The x86-64 baseline (the wheel's own build) has SSE2 lanes; a build without xsimd or off
    # x86-64 has no lanes at all.
    assert "sse2" in paths or paths == ("scalar",)
    order = ["avx512", "avx2", "sse2", "scalar"]
    assert list(paths) == sorted(paths, key=order.index)  # widest first


def test_default_is_the_scalar_path_equal_to_simulate(monkeypatch):
    monkeypatch.delenv("AUVTRACK_SIMD", raising=False)
    odin = Vehicle.odin()
    batch = simulate_batch(odin, [HierarchicalRise()] * 4, Helix(), duration=0.5)
    assert batch.simd == "scalar"
    single = simulate(odin, HierarchicalRise(), Helix(), duration=0.5)
    assert np.array_equal(batch.run(3).u, single.u)


@pytest.mark.parametrize("path", LANE_PATHS)
@pytest.mark.parametrize("vehicle", ["odin", "full-M"])
def test_paper_runs_in_lanes_equal_the_scalar_path(path, vehicle):
    """The paper's eight runs (Helix and PitchLoop x the four controllers), each 8 times so that
    every lane of a group holds one; only 1+ and 2+ have lanes, the Euler baselines take the
    scalar path in both batches and stay bit for bit."""
    v = Vehicle.odin() if vehicle == "odin" else full_m_vehicle()
    paper = [
        (c, t)
        for t in (Helix(), PitchLoop())
        for c in (HierarchicalAdaptive(), HierarchicalRise(), EulerAdaptive(), EulerRise())
    ]
    controllers = [c for c, _ in paper for _ in range(8)]
    trajectories = [t for _, t in paper for _ in range(8)]
    kwargs = dict(duration=25.0, record_every=5)
    scalar = simulate_batch(v, controllers, trajectories, simd="scalar", **kwargs)
    lanes = simulate_batch(v, controllers, trajectories, simd=path, **kwargs)
    assert scalar.simd == "scalar" and lanes.simd == path
    for i, c in enumerate(controllers):
        a, b = Row(lanes, i), Row(scalar, i)
        if isinstance(c, HierarchicalAdaptive):
            assert_same_run(a, b)
        elif isinstance(c, HierarchicalRise):
            assert_same_statistics(a, b)
        else:
            for k in ("u",) + STATE:
                assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k


def perturbed_starts(n, seed):
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(n):
        axis = rng.normal(size=3)
        starts.append(
            State(
                R=so3.exp(rng.uniform(0.0, 2.0) * axis / np.linalg.norm(axis)),
                p=np.array([5.0, 0.0, 0.0]) + rng.uniform(-2.0, 2.0, size=3),
                V=rng.uniform(-0.3, 0.3, size=6),
            )
        )
    return starts


@pytest.mark.parametrize("path", LANE_PATHS)
@pytest.mark.parametrize("controller", [HierarchicalAdaptive, HierarchicalRise])
def test_64_perturbed_starts_in_lanes(path, controller):
    starts = perturbed_starts(64, seed=16)
    odin = Vehicle.odin()
    kwargs = dict(duration=10.0, record_every=10, threads=2)
    scalar = simulate_batch(odin, controller(), Helix(), initial=starts, simd="scalar", **kwargs)
    lanes = simulate_batch(odin, controller(), Helix(), initial=starts, simd=path, **kwargs)
    assert lanes.simd == path
    for i in range(64):
        if controller is HierarchicalAdaptive:
            assert_same_run(Row(lanes, i), Row(scalar, i))
        else:
            assert_same_statistics(Row(lanes, i), Row(scalar, i))


@pytest.mark.parametrize("path", LANE_PATHS)
def test_a_diverging_lane_drops_out_without_disturbing_the_others(path):
    odin = Vehicle.odin()
    healthy = State(p=[5.0, 0.0, 0.0])
    runaway = State(p=[5.0, 0.0, 0.0], V=[2e3, 0, 0, 0, 0, 0])  # above max_speed at t = 0
    far = State(p=[5e4, 0.0, 0.0])  # beyond max_position_error at t = 0
    starts = [runaway, healthy, far, healthy, healthy, healthy, healthy, healthy]
    kwargs = dict(duration=2.0, record_every=4)
    mixed = simulate_batch(
        odin, HierarchicalAdaptive(), Helix(), initial=starts, simd=path, **kwargs
    )
    clean = simulate_batch(
        odin, HierarchicalAdaptive(), Helix(), initial=[healthy] * 8, simd=path, **kwargs
    )
    scalar = simulate_batch(
        odin, HierarchicalAdaptive(), Helix(), initial=starts, simd="scalar", **kwargs
    )
    np.testing.assert_array_equal(mixed.diverged, scalar.diverged)
    np.testing.assert_array_equal(mixed.samples, scalar.samples)
    np.testing.assert_array_equal(mixed.diverged_at, scalar.diverged_at)
    assert mixed.fault == scalar.fault
    assert mixed.diverged[0] and mixed.diverged[2] and mixed.diverged_at[0] == 0.0
    assert np.isnan(mixed.p[0]).all()  # padded like the scalar path's
    for i in (1, 3, 4, 5, 6, 7):
        assert not mixed.diverged[i]
        # bit for bit what the lane computes beside healthy neighbours
        assert np.array_equal(mixed.p[i], clean.p[i]) and np.array_equal(mixed.u[i], clean.u[i])
        assert_same_run(Row(mixed, i), Row(scalar, i))


def test_the_environment_forces_a_path(monkeypatch):
    odin = Vehicle.odin()
    for path in simd_paths():
        monkeypatch.setenv("AUVTRACK_SIMD", path)
        batch = simulate_batch(
            odin, HierarchicalRise(), Helix(), initial=[State()] * 8, duration=0.1
        )
        assert batch.simd == path
    monkeypatch.setenv("AUVTRACK_SIMD", "auto")
    batch = simulate_batch(odin, HierarchicalRise(), Helix(), initial=[State()] * 8, duration=0.1)
    assert batch.simd == simd_paths()[0]
    monkeypatch.setenv("AUVTRACK_SIMD", "avx9")
    with pytest.raises(ValueError, match="AUVTRACK_SIMD must be one of"):
        simulate_batch(odin, HierarchicalRise(), Helix(), duration=0.1)


def test_simd_argument_is_checked():
    odin = Vehicle.odin()
    with pytest.raises(ValueError, match="simd must be"):
        simulate_batch(odin, HierarchicalRise(), Helix(), duration=0.1, simd="neon")
    with pytest.raises(ValueError, match="simd must be"):
        simulate_batch(odin, HierarchicalRise(), Helix(), duration=0.1, simd=4)
    for path in {"sse2", "avx2", "avx512"} - set(simd_paths()):
        with pytest.raises(ValueError, match="not supported"):
            simulate_batch(odin, HierarchicalRise(), Helix(), duration=0.1, simd=path)


def _raw_batch(controllers, simd, **kw):
    """The low-level batch (what montecarlo_lanes calls) of len(controllers) runs on the helix."""
    from auvtrack import _core
    from auvtrack.controllers import native

    runs = len(controllers)
    start = State(p=[5.0, 0.0, 0.0])
    return _core._simulate_batch(
        [Vehicle.odin()] * runs,
        [native(c) for c in controllers],
        [Helix()] * runs,
        [start] * runs,
        2.0,
        0.001,
        2,
        10,
        1,
        simd=simd,
        **kw,
    )


@pytest.mark.skipif(
    not set(LANE_PATHS) & {"avx2", "avx512"}, reason="no lane path of 4 or more lanes here"
)
def test_all_in_lanes_puts_a_short_group_in_lanes_and_reports_each_runs_peak_input():
    path = LANE_PATHS[0]  # the widest: a single run is fewer than half its lanes
    one = [HierarchicalAdaptive()]
    alone = _raw_batch(one, path)
    assert alone["simd"] == "scalar" and np.isnan(alone["peak_input"][0])  # the scalar path
    lanes = _raw_batch(one, path, all_in_lanes=True)
    assert lanes["simd"] == path and lanes["lane_runs"] == 1
    n = int(lanes["samples"][0])
    # u is held over the control period and recorded every 10th step: the recorded peak is a
    # lower bound of the peak over every command.
    assert lanes["peak_input"][0] >= np.max(np.abs(lanes["u"][0, :n])) > 0.0
    # simulate recording every step holds every command: its peak, to Controller 1+'s rounding.
    scalar = simulate(
        Vehicle.odin(),
        HierarchicalAdaptive(),
        Helix(),
        2.0,
        dt=0.001,
        control_period=0.002,
        initial=State(p=[5.0, 0.0, 0.0]),
    )
    np.testing.assert_allclose(lanes["peak_input"][0], np.max(np.abs(scalar.u)), rtol=1e-12)


@pytest.mark.skipif(not LANE_PATHS, reason="no SIMD lane path on this machine")
def test_all_in_lanes_refuses_a_run_that_cannot_go_in_lanes_and_the_scalar_path():
    with pytest.raises(ValueError, match=r"run 1 cannot run in SIMD lanes"):
        _raw_batch([HierarchicalRise(), EulerRise()], LANE_PATHS[0], all_in_lanes=True)
    with pytest.raises(ValueError, match="all_in_lanes needs a SIMD path"):
        _raw_batch([HierarchicalRise()], "scalar", all_in_lanes=True)
