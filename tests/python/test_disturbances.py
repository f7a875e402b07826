"""Disturbances in the scenario loop: currents, the disturbance wrench, sensor noise, model
mismatch and thruster dynamics, each checked on what the C++ loop records."""

import auvtrack
import numpy as np
import pytest
from auvtrack import scenario
from auvtrack._core.scenario import Current, ParameterScaling, SensorNoise, WrenchDisturbance


def base(**sections):
    data = {
        "vehicle": {"builtin": "odin"},
        "trajectory": {"type": "helix"},
        "controller": {"type": "2+"},
        "initial": {"position": [2.0, 0.0, 0.0]},
        "simulation": {"duration": 10.0, "dt": 1e-3, "record_every": 10, "seed": 3},
    }
    data.update(sections)
    return scenario.from_mapping(data)


def test_condition_objects_validate_their_arguments():
    with pytest.raises(ValueError, match="time_constant must be finite and > 0 when sigma > 0"):
        Current(mean=[0.1, 0, 0], sigma=0.1, time_constant=0.0)
    with pytest.raises(ValueError, match="sigma must be finite and >= 0"):
        WrenchDisturbance(sigma=-1.0, time_constant=1.0)
    with pytest.raises(ValueError, match="standard deviations must be finite and >= 0"):
        SensorNoise(position=-0.1)
    with pytest.raises(ValueError, match="inertia factors must be finite and > 0"):
        ParameterScaling(inertia=0.0)
    with pytest.raises(ValueError, match="mean must have shape"):
        Current(mean=[0.1, 0.0])


def test_constant_current_is_recorded_and_pushes_the_vehicle():
    still = scenario.run(base())
    sc = base(current={"mean": [0.3, 0.0, 0.0]})
    r = scenario.run(sc)
    np.testing.assert_array_equal(r.current, np.tile([0.3, 0.0, 0.0], (len(r.t), 1)))
    # The controllers still track (model-free), but they have to push against the water: once
    # converged, the world-frame applied force has a mean component against the current's drag
    # relative to the still-water run.
    late = r.t > 5.0
    world = np.einsum("nij,nj->ni", r.R[late], r.u_applied[late, :3])
    world_still = np.einsum("nij,nj->ni", still.R[late], still.u_applied[late, :3])
    assert np.mean(world[:, 0] - world_still[:, 0]) < -5.0  # N, against the +x current
    assert r.position_error[-1] < 0.05
    assert np.max(np.abs(r.p - still.p)) > 1e-4


def test_gauss_markov_current_is_reproducible_and_has_its_spread():
    sc = base(
        current={"mean": [0.1, 0.0, 0.0], "sigma": 0.05, "time_constant": 0.5},
        simulation={"duration": 100.0, "dt": 1e-2, "record_every": 10, "seed": 11},
    )
    a, b = scenario.run(sc), scenario.run(sc)
    np.testing.assert_array_equal(a.current, b.current)
    c = scenario.run(sc, seed=12)
    assert np.max(np.abs(c.current - a.current)) > 1e-3
    assert abs(np.mean(a.current[:, 0]) - 0.1) < 0.02
    assert 0.035 < np.std(a.current[:, 1]) < 0.065


def test_disturbance_wrench_is_constant_plus_sinusoid():
    sc = base(
        disturbance={
            "constant": [5.0, 0, 0, 0, 0, 0],
            "amplitude": [0, 10.0, 0, 0, 0, 0],
            "frequency": [0, 0.5, 0, 0, 0, 0],
            "phase": [0, 0.3, 0, 0, 0, 0],
        }
    )
    r = scenario.run(sc)
    np.testing.assert_allclose(r.disturbance[:, 0], 5.0)
    np.testing.assert_allclose(r.disturbance[:, 1], 10.0 * np.sin(0.5 * r.t + 0.3), atol=1e-12)
    np.testing.assert_allclose(r.disturbance[:, 2:], 0.0)
    # d enters eq. (3) like an input of the opposite sign: the RISE controller compensates it,
    # so its surge input ends up about +5 N above the undisturbed run's.
    free = scenario.run(base())
    late = r.t > 8.0
    assert abs(np.mean(r.u_applied[late, 0] - free.u_applied[late, 0]) - 5.0) < 1.0


def test_sensor_noise_reaches_the_controller_only():
    sc = base(
        noise={"position": 0.02, "attitude": 0.0, "linear_velocity": 0.01, "angular_velocity": 0.0},
        simulation={"duration": 10.0, "dt": 1e-3, "record_every": 1, "seed": 5},
    )
    r = scenario.run(sc)
    dp = r.measured_p - r.p
    dv = r.measured_V - r.V
    # measured at every control step (= every step here)
    assert abs(np.std(dp) - 0.02) < 0.002
    assert abs(np.std(dv[:, :3]) - 0.01) < 0.001
    np.testing.assert_array_equal(dv[:, 3:], 0.0)
    clean = scenario.run(
        base(simulation={"duration": 10.0, "dt": 1e-3, "record_every": 1, "seed": 5})
    )
    np.testing.assert_array_equal(clean.measured_p, clean.p)


def test_model_mismatch_scales_the_plant_not_the_nominal_vehicle():
    sc = base(
        mismatch={
            "inertia": [1.5, 1.5, 1.5, 0.5, 0.5, 0.5],
            "damping_linear": 2.0,
            "damping_quadratic": 0.5,
            "buoyancy": 1.01,
        }
    )
    nominal = auvtrack.Vehicle.odin()
    np.testing.assert_allclose(
        np.diag(sc.plant.M), np.diag(nominal.M) * [1.5, 1.5, 1.5, 0.5, 0.5, 0.5]
    )
    np.testing.assert_allclose(np.diag(sc.plant.D_linear), 2.0 * np.diag(nominal.D_linear))
    np.testing.assert_allclose(sc.plant.D_quadratic, 0.5 * nominal.D_quadratic)
    assert pytest.approx(1.01 * nominal.B) == sc.plant.B
    np.testing.assert_array_equal(sc.vehicle.M, nominal.M)
    r, free = scenario.run(sc), scenario.run(base())
    assert np.max(np.abs(r.p - free.p)) > 1e-3
    # net buoyancy of 1 % of B: the converged heave input holds about 12 N against it
    assert (
        abs(np.mean(r.u_applied[r.t > 8.0, 2] - free.u_applied[free.t > 8.0, 2]) - 0.01 * nominal.B)
        < 2.0
    )


def test_thruster_lag_delays_the_applied_forces():
    sc = base(
        thrusters={"use": "vehicle", "time_constant": 0.2},
        simulation={"duration": 2.0, "dt": 1e-3, "record_every": 1},
    )
    r = scenario.run(sc)
    np.testing.assert_array_equal(r.f_applied[0], 0.0)  # nothing yet at t = 0
    assert (
        np.max(np.abs(r.f_command)) > 10.0 and np.max(np.abs(r.f_command)) < 100.0
    )  # within limits
    # exact first-order lag over each held step: f(t + dt) = f_c + (f(t) - f_c) exp(-dt / T)
    a = np.exp(-1e-3 / 0.2)
    expected = r.f_command[:-1] + (r.f_applied[:-1] - r.f_command[:-1]) * a
    np.testing.assert_allclose(r.f_applied[1:], expected, atol=1e-10)
    assert np.max(np.abs(r.f_applied - r.f_command)) > 1.0
    np.testing.assert_allclose(r.u_applied, r.f_applied @ sc.thrusters.allocation.T, atol=1e-9)
    instant = scenario.run(
        base(
            thrusters={"use": "vehicle"},
            simulation={"duration": 2.0, "dt": 1e-3, "record_every": 1},
        )
    )
    np.testing.assert_allclose(
        instant.f_applied, instant.f_command, atol=1e-12
    )  # 100 N never reached here
