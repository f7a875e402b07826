"""Metrics on synthetic results with known answers."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from auvtrack import metrics


def make_result(
    t, u=None, position_error=None, rotation_error=None, diverged=False, diverged_at=None
):
    t = np.asarray(t, dtype=float)
    n = t.size
    return SimpleNamespace(
        t=t,
        u=np.zeros((n, 6)) if u is None else np.asarray(u, dtype=float),
        position_error=np.zeros(n) if position_error is None else np.asarray(position_error, float),
        rotation_error=np.zeros(n) if rotation_error is None else np.asarray(rotation_error, float),
        diverged=diverged,
        diverged_at=diverged_at,
    )


# --------------------------------------------------------------------------- input_amplitudes


def test_input_amplitudes_constant_input():
    t = np.linspace(0.0, 10.0, 1001)
    c = np.array([3.0, -2.0, 0.5, 0.0, -1e-4, 7.0])
    mx, mean = metrics.input_amplitudes(make_result(t, u=np.tile(c, (t.size, 1))))
    np.testing.assert_allclose(mx, np.abs(c), rtol=0, atol=1e-15)
    np.testing.assert_allclose(mean, np.abs(c), rtol=1e-12)
    assert mx.shape == (6,) and mean.shape == (6,)


def test_input_amplitudes_window_is_closed_and_uses_absolute_values():
    t = np.arange(0.0, 10.0 + 1e-12, 0.5)  # 0, 0.5, ..., 10
    u = np.zeros((t.size, 6))
    u[:, 0] = t  # ramp
    u[:, 5] = -t  # negative ramp: amplitudes are |u|
    u[t > 4.0, 1] = 100.0  # outside the window: must not count
    mx, mean = metrics.input_amplitudes(make_result(t, u=u), window=(2.0, 4.0))
    # samples 2.0, 2.5, 3.0, 3.5, 4.0 (both ends included)
    assert mx[0] == pytest.approx(4.0)
    assert mean[0] == pytest.approx(3.0)
    assert mx[5] == pytest.approx(4.0)
    assert mean[5] == pytest.approx(3.0)
    assert mx[1] == 0.0


def test_input_amplitudes_window_beyond_a_diverged_run_uses_recorded_samples():
    t = np.linspace(0.0, 5.0, 51)
    u = np.zeros((t.size, 6))
    u[:, 2] = 2.0
    u[-1, 2] = -9.0
    r = make_result(t, u=u, diverged=True, diverged_at=5.05)
    mx, mean = metrics.input_amplitudes(r, window=(0.0, 25.0))
    assert mx[2] == 9.0
    assert mean[2] == pytest.approx((50 * 2.0 + 9.0) / 51)


@pytest.mark.parametrize(
    "window",
    [(4.0, 2.0), (0.0, float("nan")), (0.0, float("inf")), (1.0,), "ab", (20.0, 30.0), 5.0],
)
def test_input_amplitudes_bad_window(window):
    r = make_result(np.linspace(0.0, 10.0, 11), u=np.ones((11, 6)))
    with pytest.raises(ValueError, match="window"):
        metrics.input_amplitudes(r, window=window)


def test_bad_results_name_the_result():
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="result"):
        metrics.input_amplitudes(SimpleNamespace(t=t))  # no u
    with pytest.raises(ValueError, match="result.u"):
        metrics.input_amplitudes(SimpleNamespace(t=t, u=np.zeros((5, 3))))
    with pytest.raises(ValueError, match="result.t"):
        metrics.input_amplitudes(SimpleNamespace(t=np.array([]), u=np.zeros((0, 6))))
    with pytest.raises(ValueError, match="result.t"):
        metrics.input_amplitudes(SimpleNamespace(t=t[::-1], u=np.zeros((5, 6))))
    with pytest.raises(ValueError, match="result.position_error"):
        metrics.rms_errors(
            SimpleNamespace(t=t, position_error=np.zeros(4), rotation_error=np.zeros(5))
        )
    with pytest.raises(ValueError, match="result"):
        metrics.final_errors(object())


# --------------------------------------------------------------------------- errors


def test_rms_of_linear_error():
    # e(t) = t on [0, 1] sampled at N+1 points: mean of t_k^2 = (2N+1) / (6N)
    n = 1000
    t = np.linspace(0.0, 1.0, n + 1)
    r = make_result(t, position_error=t, rotation_error=2.0 * t)
    rms = metrics.rms_errors(r)
    exact = math.sqrt((2 * n + 1) / (6.0 * n))
    assert rms.position == pytest.approx(exact, rel=1e-12)
    assert rms.rotation == pytest.approx(2.0 * exact, rel=1e-12)
    assert rms.position == pytest.approx(1.0 / math.sqrt(3.0), rel=2e-3)
    # a window restricts the samples
    assert metrics.rms_errors(r, window=(0.5, 0.5)).position == pytest.approx(0.5)


def test_max_errors():
    t = np.linspace(0.0, 2.0, 201)
    r = make_result(t, position_error=np.sin(np.pi * t) ** 2, rotation_error=t)
    mx = metrics.max_errors(r)
    assert mx.position == pytest.approx(1.0)
    assert mx.rotation == pytest.approx(2.0)
    assert metrics.max_errors(r, window=(0.0, 1.0)).rotation == pytest.approx(1.0)


def test_final_errors_mean_over_last_seconds():
    t = np.linspace(0.0, 10.0, 10001)
    r = make_result(t, position_error=10.0 - t, rotation_error=np.full(t.size, 0.25))
    fe = metrics.final_errors(r, last=1.0)
    assert fe.position == pytest.approx(0.5, abs=1e-9)  # mean of 10 - t over [9, 10]
    assert fe.rotation == pytest.approx(0.25)
    assert metrics.final_errors(r, last=2.0).position == pytest.approx(1.0, abs=1e-9)
    # longer than the run: the whole run
    assert metrics.final_errors(r, last=100.0).position == pytest.approx(5.0, abs=1e-9)


@pytest.mark.parametrize("last", [0.0, -1.0, float("nan"), float("inf"), "x", None])
def test_final_errors_bad_last(last):
    r = make_result(np.linspace(0.0, 1.0, 11))
    with pytest.raises(ValueError, match="last"):
        metrics.final_errors(r, last=last)


# --------------------------------------------------------------------------- settling time


def test_settling_time_exponential_decay():
    dt = 1e-3
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    r = make_result(t, position_error=np.exp(-t), rotation_error=2.0 * np.exp(-2.0 * t))
    ts = metrics.settling_time(r, 0.1, "position")
    assert ts == pytest.approx(math.log(10.0), abs=dt)
    assert ts > math.log(10.0)  # first sample strictly below the threshold
    tr = metrics.settling_time(r, 0.1, which="rotation")
    assert tr == pytest.approx(math.log(20.0) / 2.0, abs=dt)


def test_settling_time_takes_the_last_crossing():
    t = np.linspace(0.0, 10.0, 1001)
    e = np.where(t < 2.0, 1.0, 0.01)  # below from t = 2 ...
    e[(t >= 5.0) & (t < 6.0)] = 0.5  # ... but back above during [5, 6)
    r = make_result(t, position_error=e)
    assert metrics.settling_time(r, 0.1) == pytest.approx(6.0)


def test_settling_time_none_and_start():
    t = np.linspace(0.0, 10.0, 101)
    never = make_result(t, position_error=np.full(t.size, 1.0))
    assert metrics.settling_time(never, 0.5) is None
    rising = make_result(t, position_error=t / 10.0)  # below at first, above at the end
    assert metrics.settling_time(rising, 0.5) is None
    always = make_result(t, position_error=np.full(t.size, 0.01))
    assert metrics.settling_time(always, 0.5) == 0.0
    diverged = make_result(t, position_error=np.full(t.size, 0.01), diverged=True, diverged_at=10.1)
    assert metrics.settling_time(diverged, 0.5) is None
    with_nan = make_result(t, position_error=np.r_[np.zeros(100), np.nan])
    assert metrics.settling_time(with_nan, 0.5) is None


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"threshold": 0.0}, "threshold"),
        ({"threshold": -1.0}, "threshold"),
        ({"threshold": float("nan")}, "threshold"),
        ({"threshold": "a"}, "threshold"),
        ({"threshold": 0.1, "which": "velocity"}, "which"),
    ],
)
def test_settling_time_bad_arguments(kwargs, name):
    r = make_result(np.linspace(0.0, 1.0, 11))
    with pytest.raises(ValueError, match=name):
        metrics.settling_time(r, **kwargs)


# --------------------------------------------------------------------------- control energy


def test_control_energy_constant_and_trapezoid():
    t = np.linspace(0.0, 4.0, 41)
    u = np.tile([1.0, 2.0, 0.0, 0.0, 0.0, 2.0], (t.size, 1))  # |u|^2 = 9
    assert metrics.control_energy(make_result(t, u=u)) == pytest.approx(36.0, rel=1e-12)
    assert metrics.control_energy(make_result(t, u=u), window=(1.0, 2.0)) == pytest.approx(9.0)
    # trapezoid on a coarse grid: u1 = t at t = 0, 1, 2 -> 0.5 (0 + 1) + 0.5 (1 + 4) = 3
    t3 = np.array([0.0, 1.0, 2.0])
    u3 = np.zeros((3, 6))
    u3[:, 0] = t3
    assert metrics.control_energy(make_result(t3, u=u3)) == pytest.approx(3.0, rel=1e-15)
    # a single sample has no extent
    assert metrics.control_energy(make_result(t3, u=u3), window=(1.0, 1.0)) == 0.0


def test_control_energy_bad_window():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="window"):
        metrics.control_energy(make_result(t), window=(1.0, 0.0))


def test_window_mask():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    assert metrics.window_mask(t).tolist() == [True] * 4
    assert metrics.window_mask(t, (1.0, 2.0)).tolist() == [False, True, True, False]
    with pytest.raises(ValueError, match="window"):
        metrics.window_mask(t, (3.5, 4.0))


# --------------------------------------------------------------------------- memory of a statistic


def test_a_result_beyond_the_memory_is_refused_before_any_statistic(monkeypatch):
    # A broadcast view of 10**9 samples passes every shape check; its statistics would need
    # 32 GB of temporaries. With a 1 GiB bound the metric refuses it, naming the samples.
    from auvtrack import resources

    monkeypatch.setattr(
        resources, "READERS", [lambda: [resources.MemoryLimit(2**30, "cgroup v2 memory.max")]]
    )
    n = 10**9
    huge = SimpleNamespace(
        t=np.broadcast_to(np.float64(0.0), (n,)),
        u=np.broadcast_to(np.float64(0.0), (n, 6)),
        position_error=np.broadcast_to(np.float64(0.0), (n,)),
        rotation_error=np.broadcast_to(np.float64(0.0), (n,)),
        diverged=False,
        diverged_at=None,
    )
    with pytest.raises(ValueError, match=r"result\.t of 1000000000 samples.*memory\.max"):
        metrics.rms_errors(huge)


def test_a_short_result_does_not_read_the_memory_limits(monkeypatch):
    # Reading /proc and the cgroup files costs more than the statistics of a short run (a
    # Monte-Carlo summary computes six): up to resources.SMALL_ALLOCATION of temporaries (32
    # bytes per sample) they are not read.
    from auvtrack import resources

    reads = []
    monkeypatch.setattr(resources, "READERS", [lambda: reads.append(1) or []])
    samples = resources.SMALL_ALLOCATION // 32
    t = np.linspace(0.0, 10.0, samples)
    result = make_result(t, position_error=np.exp(-t))
    metrics.rms_errors(result)
    metrics.final_errors(result)
    assert reads == []
    longer = make_result(np.linspace(0.0, 10.0, samples + 1))
    metrics.rms_errors(longer)
    assert reads == [1]
