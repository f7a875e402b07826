"""fields= of simulate and simulate_batch: only the quantities asked for are recorded, each equal to
the full recording's, and the others fail loudly when used."""

import copy
import pickle

import auvtrack
import numpy as np
import pytest
from auvtrack.batch import simd_paths
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.recorded_fields import FIELDS, NotRecorded, fields_arg, sample_bytes
from auvtrack.simulation import paper_initial_state
from auvtrack.trajectories import Helix, PitchLoop

DURATION = 2.0


def run(fields=None, controller=None, **kw):
    return auvtrack.simulate(
        auvtrack.Vehicle.odin(),
        controller if controller is not None else HierarchicalRise(),
        Helix(),
        duration=DURATION,
        dt=1e-3,
        fields=fields,
        **kw,
    )


@pytest.mark.parametrize(
    "fields",
    [
        ("position_error",),
        ("p", "R"),
        ("rotation_error",),
        ("u", "V", "p_d", "R_d"),
        (),
        FIELDS,
    ],
)
@pytest.mark.parametrize("controller", [HierarchicalRise, HierarchicalAdaptive, EulerRise])
def test_simulate_records_what_is_asked_equal_to_the_full_recording(fields, controller):
    full = run(controller=controller())
    part = run(fields=fields, controller=controller())
    assert part.fields == tuple(f for f in FIELDS if f == "t" or f in fields)
    for name in FIELDS:
        value = getattr(part, name)
        if name in part.fields:
            np.testing.assert_array_equal(value, getattr(full, name), err_msg=name)
        else:
            assert isinstance(value, NotRecorded)
    assert part.diverged == full.diverged and part.fault == full.fault


def test_a_missing_field_fails_on_every_use_with_its_name():
    r = run(fields=("position_error",))
    assert "p" not in r.fields and "position_error" in r.fields
    uses = [
        lambda: r.p[0],
        lambda: np.asarray(r.p),
        lambda: len(r.R),
        lambda: r.V.shape,
        lambda: r.u - 1.0,
        lambda: 2.0 * r.p_d,
        lambda: np.linalg.norm(r.R_d),
        lambda: list(r.rotation_error),
        lambda: float(r.rotation_error),
    ]
    for use in uses:
        with pytest.raises(AttributeError, match="was not recorded"):
            use()
    with pytest.raises(AttributeError, match="^p was not recorded"):
        r.p.max()
    assert not r.p and isinstance(r.p, NotRecorded)


def test_results_with_missing_fields_copy_pickle_and_print():
    r = run(fields=("position_error",))
    for other in (copy.deepcopy(r), pickle.loads(pickle.dumps(r))):
        assert other.fields == r.fields
        np.testing.assert_array_equal(other.position_error, r.position_error)
        assert isinstance(other.R, NotRecorded) and other.R == r.R
    text = repr(r)
    assert "fields t, position_error" in text and "final errors" in text and " m" in text
    assert "fields" not in repr(run())
    assert "completed" in repr(run(fields=()))


@pytest.mark.parametrize("bad", ["q", ("p", "x"), ("p", 3), 5, [None]])
def test_bad_fields_are_refused_with_the_allowed_names(bad):
    with pytest.raises(ValueError, match="fields"):
        run(fields=bad)
    with pytest.raises(ValueError, match="fields"):
        auvtrack.simulate_batch(
            auvtrack.Vehicle.odin(), HierarchicalRise(), Helix(), duration=0.1, fields=bad
        )


def test_the_core_refuses_bad_fields_itself():
    args = (
        auvtrack.Vehicle.odin(),
        HierarchicalRise(),
        Helix(),
        paper_initial_state(),
        0.01,
        1e-3,
        1,
        1,
    )
    with pytest.raises(ValueError, match="unknown name 'speed'"):
        auvtrack._core._simulate(*args, fields=["speed"])
    with pytest.raises(ValueError, match="list of names"):
        auvtrack._core._simulate(*args, fields="p")
    with pytest.raises(ValueError, match=r"names \(str\)"):
        auvtrack._core._simulate(*args, fields=[1])
    raw = auvtrack._core._simulate(*args, fields=["p"])
    assert {"t", "p"} <= set(raw) and not {"R", "rotation_error"} & set(raw)


def test_a_single_name_and_duplicates_are_accepted():
    assert fields_arg("p") == ("t", "p")
    assert fields_arg(("rotation_error", "p", "p")) == ("t", "p", "rotation_error")
    assert fields_arg(None) == FIELDS
    assert sample_bytes(FIELDS) == 39 * 8 and sample_bytes(("t", "R")) == 80


def test_with_thrusters_the_asked_fields_are_kept():
    from auvtrack.thrusters import direct

    full = run(thrusters=direct(limit=40.0))
    part = run(fields=("u", "position_error"), thrusters=direct(limit=40.0))
    assert part.fields == ("t", "u", "position_error") and part.actuators == "thrusters"
    np.testing.assert_array_equal(part.u, full.u)
    np.testing.assert_array_equal(part.position_error, full.position_error)
    assert isinstance(part.p, NotRecorded) and part.u_command is not None
    # without u: the scenario loop records no applied wrench, but the command and the forces
    only_p = run(fields=("p",), thrusters=direct(limit=40.0))
    assert only_p.fields == ("t", "p") and isinstance(only_p.u, NotRecorded)
    np.testing.assert_array_equal(only_p.p, full.p)
    np.testing.assert_array_equal(only_p.u_command, full.u_command)
    np.testing.assert_array_equal(only_p.f_applied, full.f_applied)


def test_a_diverging_run_keeps_its_fields_up_to_the_divergence():
    # Controller 1 (Euler angles) fails where the pitch loop passes 90 deg (t ~ 5 pi).
    kw = dict(controller=EulerAdaptive(), trajectory=PitchLoop(), duration=18.0, dt=2e-3)
    full = auvtrack.simulate(auvtrack.Vehicle.odin(), **kw)
    part = auvtrack.simulate(auvtrack.Vehicle.odin(), fields=("p",), **kw)
    assert full.diverged and part.diverged and part.diverged_at == full.diverged_at
    np.testing.assert_array_equal(part.p, full.p)


def starts(n):
    rng = np.random.default_rng(7)
    return [
        auvtrack.State(R=np.eye(3), p=[5.0 + rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0])
        for _ in range(n)
    ]


@pytest.mark.parametrize("simd", simd_paths())
@pytest.mark.parametrize("fields", [("position_error",), ("p", "R", "u"), ("rotation_error",)])
def test_simulate_batch_records_what_is_asked_on_every_path(simd, fields):
    kw = dict(duration=DURATION, initial=starts(9), record_every=7, threads=2, simd=simd)
    full = auvtrack.simulate_batch(auvtrack.Vehicle.odin(), HierarchicalAdaptive(), Helix(), **kw)
    part = auvtrack.simulate_batch(
        auvtrack.Vehicle.odin(), HierarchicalAdaptive(), Helix(), fields=fields, **kw
    )
    assert part.fields == ("t",) + fields and part.simd == full.simd
    for name in FIELDS:
        if name in part.fields:
            np.testing.assert_array_equal(getattr(part, name), getattr(full, name), err_msg=name)
        else:
            assert isinstance(getattr(part, name), NotRecorded)
    one = part.run(3)
    assert one.fields == part.fields and isinstance(one.V, NotRecorded)
    np.testing.assert_array_equal(getattr(one, fields[0]), getattr(full.run(3), fields[0]))
    assert "fields t, " in repr(part)


@pytest.mark.parametrize("simd", simd_paths())
def test_a_batch_pads_only_the_recorded_arrays_after_a_divergence(simd):
    healthy = auvtrack.State(p=[5.0, 0.0, 0.0])
    runaway = auvtrack.State(p=[5.0, 0.0, 0.0], V=[2e3, 0, 0, 0, 0, 0])  # above max_speed
    res = auvtrack.simulate_batch(
        auvtrack.Vehicle.odin(),
        HierarchicalAdaptive(),
        Helix(),
        duration=1.0,
        initial=[runaway] + [healthy] * 7,
        simd=simd,
        fields=("position_error",),
    )
    assert res.diverged.tolist() == [True] + [False] * 7 and res.samples[0] == 0
    assert np.isnan(res.position_error[0]).all() and np.isnan(res.t[0]).all()
    assert np.isfinite(res.position_error[1:]).all() and np.isfinite(res.t[1:]).all()
