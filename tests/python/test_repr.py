"""The printed form of results and scenarios: sizes, duration and outcome, never the arrays."""

import auvtrack
from auvtrack import controllers, data_files, scenario, trajectories


def test_simulation_and_batch_results():
    v = auvtrack.Vehicle.odin()
    r = auvtrack.simulate(v, controllers.HierarchicalRise(), trajectories.Helix(), 2.0, dt=1e-2)
    text = repr(r)
    assert text.startswith("SimulationResult(201 samples over 2 s, dt = 0.01 s")
    assert "final errors" in text and "array" not in text and len(text) < 200
    bad = auvtrack.simulate(v, controllers.EulerRise(), trajectories.PitchLoop(), 20.0, dt=1e-2)
    assert "diverged at t = " in repr(bad)
    b = auvtrack.simulate_batch(
        v,
        [controllers.HierarchicalRise(), controllers.HierarchicalAdaptive()],
        trajectories.Helix(),
        1.0,
        dt=1e-2,
    )
    assert repr(b) == "BatchResult(2 runs of up to 101 samples over 1 s, dt = 0.01 s; 0 diverged)"


def test_scenario_and_scenario_result():
    sc = scenario.load(data_files.scenario_path("helix-thrusters-current"))
    text = repr(sc)
    assert text.startswith(
        "Scenario('helix, Controller 2+, thrusters, current, noise, mismatch': Controller 2+ on "
        "the helix with odin, thrusters, current, disturbance, noise, mismatch; 40 s"
    )
    sc.duration = 1.0
    res = scenario.run(sc)
    text = repr(res)
    assert text.startswith("ScenarioResult(101 samples over 1 s, 8 thrusters, saturated")
    assert "array" not in text and len(text) < 200
