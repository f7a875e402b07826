"""scenario.run(fields=...): a scenario run records only the arrays asked for."""

import copy
import pickle

import numpy as np
import pytest
from auvtrack import _core, data_files, montecarlo, scenario
from auvtrack.recorded_fields import NotRecorded
from auvtrack.scenario import ScenarioResult
from auvtrack.scenario_schema import SCENARIO_SAMPLE_BYTES, scenario_sample_bytes

ARRAYS = ScenarioResult.ARRAYS


def short(name="helix-thrusters-current", duration=2.0, record_every=5):
    """A shipped scenario, shortened: thrusters with lag and limits, a current, a disturbance
    wrench, sensor noise and a plant mismatch, so that every array holds something."""
    sc = copy.copy(scenario.load(data_files.scenario_path(name)))
    sc.duration = duration
    sc.record_every = record_every
    return sc


@pytest.fixture(scope="module")
def full():
    return scenario.run(short())


def test_by_default_every_array_is_recorded(full):
    assert full.fields == ARRAYS
    for k in ARRAYS:
        assert isinstance(getattr(full, k), np.ndarray), k
    assert full.u is full.u_applied


@pytest.mark.parametrize("name", ARRAYS)
def test_each_array_alone_equals_the_full_recording(full, name):
    r = scenario.run(short(), fields=[name])
    assert r.fields == tuple(dict.fromkeys(("t", name)))
    np.testing.assert_array_equal(r.t, full.t)
    got, want = getattr(r, name), getattr(full, name)
    assert got.dtype == want.dtype and got.shape == want.shape
    np.testing.assert_array_equal(got, want)
    for other in ARRAYS:
        if other not in r.fields:
            assert isinstance(getattr(r, other), NotRecorded), other
    # the outcome does not depend on what is recorded
    assert (r.diverged, r.fault, r.peak_thrust, r.peak_command, r.saturated_time) == (
        full.diverged,
        full.fault,
        full.peak_thrust,
        full.peak_command,
        full.saturated_time,
    )


def test_a_missing_array_fails_on_use_with_its_name():
    r = scenario.run(short(), fields=("position_error",))
    with pytest.raises(AttributeError, match="p was not recorded"):
        _ = r.p.shape
    with pytest.raises(AttributeError, match="u_applied was not recorded"):
        np.asarray(r.u)
    assert "fields t, position_error" in repr(r) and "final errors" in repr(r)
    assert "thrusters" not in repr(r) and "thrusters" in repr(scenario.run(short(duration=0.1)))
    back = pickle.loads(pickle.dumps(r))
    assert back.fields == r.fields and isinstance(back.R, NotRecorded)
    np.testing.assert_array_equal(back.position_error, r.position_error)


@pytest.mark.parametrize("bad", ["speed", ("p", "x"), ("p", 3), 5, [None]])
def test_bad_fields_are_refused_with_the_allowed_names(bad):
    with pytest.raises(ValueError, match="fields"):
        scenario.run(short(duration=0.1), fields=bad)


def test_the_core_refuses_bad_fields_itself():
    sc = short(duration=0.01, record_every=1)

    def raw(fields):
        return scenario._run_raw(sc, fields=fields)

    with pytest.raises(ValueError, match="unknown name 'speed'.*allowed: t, p, R"):
        raw(["speed"])
    with pytest.raises(ValueError, match="list of names"):
        _core.scenario._run_scenario(
            sc.plant,
            scenario._controllers.native(sc.make_controller()),
            scenario._trajectories.native(sc.trajectory),
            sc.thrusters,
            sc.initial,
            sc.duration,
            sc.dt,
            sc.control_every,
            sc.record_every,
            sc.current,
            sc.disturbance,
            sc.noise,
            0,
            fields="p",
        )
    got = raw(["limited", "f_applied"])
    assert {"t", "limited", "f_applied"} <= set(got) and not {"p", "R", "u_command"} & set(got)


def test_summarize_needs_its_arrays_and_gives_the_same_numbers(full):
    sc = short()
    fields = ("u_command", "u_applied", "position_error", "rotation_error")
    few = scenario.run(sc, fields=fields)
    assert scenario.summarize(few, sc) == scenario.summarize(full, sc)
    with pytest.raises(ValueError, match="left out u_command"):
        scenario.summarize(scenario.run(sc, fields=fields[1:]), sc)


def test_save_npz_writes_the_recorded_arrays(tmp_path):
    r = scenario.run(short(), fields=("p", "limited"))
    path = r.save_npz(tmp_path / "r.npz")
    with np.load(path) as f:
        assert {"t", "p", "limited"} <= set(f.files)
        assert not {"R", "u_applied", "position_error"} & set(f.files)
        np.testing.assert_array_equal(f["p"], r.p)


def test_bytes_per_sample_by_fields():
    assert scenario_sample_bytes() == SCENARIO_SAMPLE_BYTES == 633
    assert scenario_sample_bytes(ARRAYS) == SCENARIO_SAMPLE_BYTES
    assert scenario_sample_bytes(("t", "position_error")) == 16
    assert scenario_sample_bytes(("t", "limited")) == 9
    assert scenario_sample_bytes(("t", "R", "f_applied")) == 8 + 72 + 64


def test_a_recording_too_large_with_every_array_fits_with_fewer(monkeypatch):
    from auvtrack import resources

    sc = short(duration=2.0)
    steps = 2000
    # a limit between the two recordings' sizes (record_every = 1)
    full_bytes = (steps + 1) * SCENARIO_SAMPLE_BYTES
    monkeypatch.setattr(resources, "SMALL_ALLOCATION", 1)
    monkeypatch.setattr(
        resources,
        "usable_memory",
        lambda: resources.MemoryLimit(full_bytes // 4, "test limit"),
    )
    with pytest.raises(ValueError, match="record_every"):
        scenario.run(sc, record_every=1)
    r = scenario.run(sc, record_every=1, fields=("position_error",))
    assert r.t.size == steps + 1


def test_a_studys_rows_equal_those_of_full_recordings():
    """The study records only what its rows read (montecarlo._RUN_FIELDS): the same rows as
    from runs that record every array."""
    sc = short(duration=1.0)
    specs = montecarlo.sample(sc, runs=3, seed=4)
    for spec in specs:
        row = montecarlo.run_one(spec)
        built = scenario.from_mapping(spec.data, base_dir=spec.base_dir, source=spec.source)
        result = scenario.run(built, seed=spec.seed)
        want = montecarlo._row(spec, built, result, scenario.summarize(result, built))
        assert row.keys() == want.keys()
        for k in row:
            if isinstance(row[k], np.ndarray):
                np.testing.assert_array_equal(row[k], want[k])
            elif isinstance(row[k], float) and np.isnan(row[k]):
                assert np.isnan(want[k]), k
            else:
                assert row[k] == want[k], k
