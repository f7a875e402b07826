"""Interruptible runs (issue 12, item 2): Ctrl-C stops a long simulate, simulate_batch or
scenario run within 0.5 s and raises KeyboardInterrupt; a CancelToken cancelled from another
thread stops a run with RunCancelled; a run not interrupted gives exactly what it gave before.

The SIGINT tests run the long run in a child interpreter, send SIGINT 1 s after the run has
started, and measure in the child (CLOCK_MONOTONIC is shared by the two processes) the time from
the signal to the KeyboardInterrupt.
"""

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import auvtrack
import numpy as np
import pytest
from auvtrack import _core
from auvtrack._core import trajectories as tr

# 10**8 integration steps with almost nothing recorded: minutes when not interrupted.
LONG = dict(duration=1e5, dt=1e-3, record_every=10**7)

CHILD = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    import auvtrack
    from auvtrack import _core
    from auvtrack._core import thrusters as th, trajectories as tr
    vehicle = auvtrack.Vehicle.odin()
    controller = auvtrack.controllers.HierarchicalAdaptive()
    kind = sys.argv[1]
    LONG = dict(duration=1e5, dt=1e-3, record_every=10**7)
    if kind != "compare":  # (compare says "start" once its runs are under way)
        print("start", flush=True)
    try:
        if kind == "simulate":
            auvtrack.simulate(vehicle, controller, tr.Helix(), **LONG)
        elif kind == "batch":
            auvtrack.simulate_batch(vehicle, controller, [tr.Helix()] * 4, threads=2, **LONG)
        elif kind == "scenario":
            auvtrack.simulate(vehicle, controller, tr.Helix(), thrusters=th.Thrusters6(np.eye(6)),
                              **LONG)
        elif kind == "python_controller":
            class P(auvtrack.controllers.Controller):
                def step(self, t, state, reference, dt):
                    return np.zeros(6)
            auvtrack.simulate(vehicle, P(), tr.Helix(), **LONG)
        elif kind == "compare":
            # The standard suite: about 2 000 short runs queued on a thread pool (half a
            # minute); Ctrl-C must drop the queue and stop the runs in flight. "start" once the
            # first job is done: the suite's parsing before it is not what is measured.
            import auvtrack.compare
            started = []
            def progress(done, total):
                if not started:
                    started.append(done)
                    print("start", flush=True)
            auvtrack.compare.run(["1+", "2+", "pid"], suite="standard", progress=progress)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
    else:
        print("finished", flush=True)
    """
)


def _interrupt(kind):
    """Starts the child, sends SIGINT 1 s after it starts its run; returns (outcome, latency)."""
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, kind],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "start"
        time.sleep(1.0)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
    words = out.split()
    assert words and words[0] == "interrupted", out + err
    return float(words[1]) - sent


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
@pytest.mark.parametrize("kind", ["simulate", "batch", "scenario", "python_controller", "compare"])
def test_ctrl_c_raises_keyboard_interrupt_within_half_a_second(kind):
    latency = _interrupt(kind)
    print(f"{kind}: KeyboardInterrupt {latency * 1e3:.1f} ms after SIGINT")
    assert 0.0 <= latency < 0.5


def _cancel_after(token, seconds):
    timer = threading.Timer(seconds, token.cancel)
    timer.start()
    return timer


def test_cancel_token_is_thread_safe_and_read_only():
    token = _core.CancelToken()
    assert token.cancelled is False
    with pytest.raises(AttributeError):
        token.cancelled = True
    threads = [threading.Thread(target=token.cancel) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert token.cancelled is True
    assert issubclass(_core.RunCancelled, RuntimeError)


def _inputs():
    return (
        auvtrack.Vehicle.odin(),
        auvtrack.controllers.HierarchicalAdaptive(),
        tr.Helix(),
        _core.State(),
    )


def test_cancel_stops_simulate_with_run_cancelled():
    vehicle, controller, trajectory, x = _inputs()
    token = _core.CancelToken()
    timer = _cancel_after(token, 0.3)
    start = time.monotonic()
    with pytest.raises(_core.RunCancelled, match="cancelled"):
        _core._simulate(vehicle, controller, trajectory, x, 1e5, 1e-3, 1, 10**7, cancel=token)
    assert time.monotonic() - start < 5.0
    timer.join()


def test_cancel_stops_a_batch_with_run_cancelled():
    vehicle, controller, trajectory, x = _inputs()
    token = _core.CancelToken()
    timer = _cancel_after(token, 0.3)
    start = time.monotonic()
    with pytest.raises(_core.RunCancelled):
        _core._simulate_batch(
            [vehicle] * 3,
            [controller] * 3,
            [trajectory] * 3,
            [x] * 3,
            1e5,
            1e-3,
            1,
            10**7,
            2,
            cancel=token,
        )
    assert time.monotonic() - start < 5.0
    timer.join()


def test_cancel_stops_a_scenario_run_with_run_cancelled():
    from auvtrack._core import scenario as sc
    from auvtrack._core import thrusters as th

    vehicle, controller, trajectory, x = _inputs()
    token = _core.CancelToken()
    token.cancel()  # already cancelled: stops at the first poll
    with pytest.raises(_core.RunCancelled):
        sc._run_scenario(
            vehicle,
            controller,
            trajectory,
            th.Thrusters6(np.eye(6)),
            x,
            1e5,
            1e-3,
            1,
            10**7,
            sc.Current(),
            sc.WrenchDisturbance(),
            sc.SensorNoise(),
            0,
            cancel=token,
        )


def test_cancel_from_a_python_thread_running_the_simulation():
    # Not the main thread: signals are not polled there, the token still is.
    vehicle, controller, trajectory, x = _inputs()
    token = _core.CancelToken()
    caught = []

    def run():
        try:
            _core._simulate(vehicle, controller, trajectory, x, 1e5, 1e-3, 1, 10**7, cancel=token)
        except _core.RunCancelled as e:
            caught.append(e)

    worker = threading.Thread(target=run)
    worker.start()
    time.sleep(0.3)
    token.cancel()
    worker.join(timeout=5.0)
    assert not worker.is_alive()
    assert len(caught) == 1


def test_an_uncancelled_token_changes_nothing():
    vehicle, controller, trajectory, x = _inputs()
    plain = _core._simulate(vehicle, controller, trajectory, x, 5.0, 1e-3, 1, 1)
    with_token = _core._simulate(
        vehicle, controller, trajectory, x, 5.0, 1e-3, 1, 1, cancel=_core.CancelToken()
    )
    for key in ("t", "p", "R", "V", "u", "position_error"):
        np.testing.assert_array_equal(plain[key], with_token[key])
    a = auvtrack.simulate_batch(vehicle, controller, [trajectory] * 3, 2.0, threads=2)
    b = auvtrack.simulate_batch(vehicle, controller, [trajectory] * 3, 2.0, threads=1)
    np.testing.assert_array_equal(a.p, b.p)
    np.testing.assert_array_equal(a.u, b.u)
    for i in range(3):
        one = auvtrack.simulate(vehicle, controller, trajectory, 2.0)
        np.testing.assert_array_equal(a.p[i], one.p)


# Thread safety (issue 12, item 6): a run uses a copy of the controller (written back at the
# end), and while it runs the controller refuses step() and reset() from anyone else.


def test_controller_in_use_by_a_run_refuses_step_and_reset_from_another_thread():
    vehicle, controller, trajectory, x = _inputs()
    token = _core.CancelToken()
    errors = []

    def run():
        with contextlib.suppress(_core.RunCancelled):
            _core._simulate(vehicle, controller, trajectory, x, 1e5, 1e-3, 1, 10**7, cancel=token)

    worker = threading.Thread(target=run)
    worker.start()
    time.sleep(0.3)
    ref = trajectory.at(0.0)
    for call in (controller.reset, lambda: controller.step(0.0, x, ref, 0.01)):
        try:
            call()
        except RuntimeError as e:
            errors.append(str(e))
    token.cancel()
    worker.join(timeout=5.0)
    assert len(errors) == 2
    assert all("in use by a running simulation" in e for e in errors)
    # once the run has ended the controller works again
    controller.reset()
    controller.step(0.0, x, ref, 0.01)


def test_changes_from_another_thread_cannot_change_the_result():
    # Another thread hammering reset() during the run (refused) leaves the run exactly as an
    # undisturbed one.
    vehicle, controller, trajectory, x = _inputs()
    expected = _core._simulate(vehicle, controller, trajectory, x, 20.0, 1e-3, 1, 1)
    stop = threading.Event()
    refused = []

    def hammer():
        while not stop.is_set():
            try:
                controller.reset()
            except RuntimeError:
                refused.append(1)

    other = threading.Thread(target=hammer)
    other.start()
    try:
        got = _core._simulate(vehicle, controller, trajectory, x, 20.0, 1e-3, 1, 1)
    finally:
        stop.set()
        other.join()
    for key in ("p", "R", "V", "u"):
        np.testing.assert_array_equal(got[key], expected[key])


def test_the_run_writes_the_final_controller_state_back():
    vehicle, controller, trajectory, x = _inputs()
    before = np.array(controller.internal_state)
    raw = _core._simulate(vehicle, controller, trajectory, x, 2.0, 1e-3, 1, 1, record=["internal"])
    after = np.array(controller.internal_state)
    assert not np.array_equal(before, after)  # the adaptive gains moved during the run
    np.testing.assert_allclose(after, raw["internal"][raw["samples"] - 1], rtol=1e-3, atol=1e-6)


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
def test_ctrl_c_on_cli_compare_exits_130_and_writes_nothing(tmp_path):
    """`auvtrack compare` interrupted 1 s into the standard suite (about half a minute of runs):
    exit 130 within seconds, "interrupted" on stderr, the report directory left empty."""
    out = tmp_path / "cmp"
    child = subprocess.Popen(
        [sys.executable, "-m", "auvtrack", "compare", "1+", "2+", "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        time.sleep(1.5)  # the import, the suite's parsing, then runs
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
        elapsed = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130, err
    assert "auvtrack compare: interrupted" in err
    assert elapsed < 5.0, elapsed
    assert not out.exists() or not any(out.iterdir())


def _lost_ctrl_c():
    """Ctrl-C whose KeyboardInterrupt some code drops (as 2 of 110 were lost during the
    sanitized build's figures: auvtrack._interrupt)."""
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(1.0)  # the handler runs here
    except KeyboardInterrupt:
        pass
    else:  # pragma: no cover
        raise AssertionError("SIGINT raised no KeyboardInterrupt")


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to this process")
def test_a_lost_keyboard_interrupt_stops_the_next_file_and_leaves_it_unwritten(tmp_path):
    from auvtrack import _interrupt, safe_io

    target = tmp_path / "report.md"
    with _interrupt.latched():
        safe_io.write_text(target, "before")  # not interrupted: written
        _lost_ctrl_c()
        assert _interrupt.tripped()
        with pytest.raises(KeyboardInterrupt):
            safe_io.write_text(target, "after")
        # also a file whose writing had begun
        with pytest.raises(KeyboardInterrupt), safe_io.atomic_writer(tmp_path / "b.csv") as f:
            _lost_ctrl_c()
            f.write("x")
        # A command that answers the Ctrl-C by writing what it finished clears the latch first.
        _interrupt.handled()
        safe_io.write_text(tmp_path / "partial.json", "{}")
        _lost_ctrl_c()  # and a further Ctrl-C sets it again
        with pytest.raises(KeyboardInterrupt):
            safe_io.write_text(tmp_path / "more.json", "{}")
    (tmp_path / "partial.json").unlink()
    assert target.read_text() == "before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]  # no temporary file
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to this process")
def test_the_command_line_reports_a_command_that_ran_on_after_a_lost_ctrl_c(monkeypatch, capsys):
    from auvtrack import cli

    def command(args, parser):
        _lost_ctrl_c()
        return 0  # ran to its end

    monkeypatch.setattr(cli, "_run_command", command)
    assert cli.main(["scenarios", "list"]) == 130
    assert "auvtrack scenarios: interrupted" in capsys.readouterr().err

    def uncaught(args, parser):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_run_command", uncaught)
    assert cli.main(["scenarios", "list"]) == 130  # reported, not raised


def test_outside_the_command_line_the_latch_changes_nothing(tmp_path):
    from auvtrack import _interrupt, safe_io

    before = signal.getsignal(signal.SIGINT)
    _interrupt.checkpoint()  # never raises outside latched()
    safe_io.write_text(tmp_path / "a.txt", "a")
    # A program's own handler is left as it is, and so is a latched() off the main thread.
    own = signal.signal(signal.SIGINT, lambda *a: None)
    try:
        with _interrupt.latched():
            assert signal.getsignal(signal.SIGINT) is not _interrupt._handler
    finally:
        signal.signal(signal.SIGINT, own)
    seen = []
    worker = threading.Thread(target=lambda: seen.append(_latched_handler()))
    worker.start()
    worker.join()
    assert seen == [before]
    assert signal.getsignal(signal.SIGINT) is before


def _latched_handler():
    from auvtrack import _interrupt

    with _interrupt.latched():
        return signal.getsignal(signal.SIGINT)
