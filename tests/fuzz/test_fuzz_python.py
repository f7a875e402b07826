"""The Python-level fuzzer reports what it must and nothing else (tests/fuzz/fuzz_python.py).

Run by tools/run_sanitizers_python.sh before the fuzzing itself; on its own:
``.venv/bin/python -m pytest tests/fuzz/test_fuzz_python.py``.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SELFTEST_TARGETS = HERE / "selftest_targets.py"


def run_fuzzer(targets: Path, args: list[str], timeout: float, **env: str):
    """fuzz_python.py with ``args`` on the targets of ``targets`` (AUVTRACK_FUZZ_TARGETS) and the
    extra environment ``env``, without the sanitizers' LD_PRELOAD; its completed process."""
    full_env = dict(os.environ, AUVTRACK_FUZZ_TARGETS=str(targets), **env)
    full_env.pop("LD_PRELOAD", None)
    return subprocess.run(
        [sys.executable, str(HERE / "fuzz_python.py"), *args],
        env=full_env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_fuzzer_reports_crashes_hangs_and_undocumented_exceptions_only(tmp_path):
    # Ten targets, each called exactly once (cases 0-9 go round the sorted list); a short
    # timeout so that the two long ones are interrupted after 1 s.
    out = tmp_path / "findings"
    proc = run_fuzzer(
        SELFTEST_TARGETS,
        ["--cases", "10", "--seconds", "120", "--timeout", "1", "--grace", "2", "--out", str(out)],
        timeout=300,
    )
    report = proc.stdout
    assert proc.returncode == 1, report + proc.stderr
    assert "10 cases" in report, report
    assert "findings: 4 (4 distinct)" in report, report
    assert "RuntimeError: fuzz_targets.raises_runtime_error" in report
    assert "crash: fuzz_targets.segfaults" in report
    assert "hang: fuzz_targets.ignores_ctrl_c" in report
    assert "interrupted" in report  # long_but_interruptible: KeyboardInterrupt within the grace
    # An OSError subclass is documented where the Raises section names OSError, and only there
    # (a mention in the prose does not count).
    assert "FileExistsError: fuzz_targets.raises_undocumented_os_error" in report, report
    assert "raises_documented_os_error" not in report, report
    assert "FileExistsError (documented)" in report, report
    # The exception of the argument's own __float__ passed through is not the target's.
    assert "propagates_argument_error" not in report, report
    assert "ArithmeticError (the argument's own)" in report, report
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 4, files
    crash = next(p for p in out.iterdir() if "crash" in p.read_text().splitlines()[0])
    assert "replay: python tests/fuzz/fuzz_python.py --replay 1:" in crash.read_text()


def test_fail_on_severe_counts_crashes_and_hangs_but_not_exception_types(tmp_path):
    proc = run_fuzzer(
        SELFTEST_TARGETS,
        ["--cases", "10", "--seconds", "120", "--timeout", "1", "--grace", "2"]
        + ["--fail-on", "severe", "--out", str(tmp_path)],
        timeout=300,
    )
    report = proc.stdout
    assert proc.returncode == 1, report + proc.stderr
    assert "findings: 4 (4 distinct)" in report, report  # all four still reported
    assert "): 2" in report.splitlines()[-1], report  # the crash and the hang fail the run


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_a_case_that_replaces_a_device_is_a_severe_finding_and_the_device_is_made_again(
    tmp_path,
):
    # As root an atomic write renames a regular file over /dev/null; the fuzzer must notice.
    # A device node of the test's own (the numbers of /dev/null) stands for the real one.
    device = tmp_path / "null"
    os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    targets = tmp_path / "targets.py"
    targets.write_text(
        "import os\n\n\n"
        "def replaces_the_device(x: float = 0.0) -> None:\n"
        '    """Renames a regular file over the device."""\n'
        f"    open({str(device) + '.tmp'!r}, 'w').close()\n"
        f"    os.replace({str(device) + '.tmp'!r}, {str(device)!r})\n"
    )
    proc = run_fuzzer(
        targets,
        ["--cases", "1", "--seconds", "60", "--fail-on", "severe"]
        + ["--out", str(tmp_path / "findings")],
        timeout=120,
        AUVTRACK_FUZZ_DEVICES=str(device),
    )
    report = proc.stdout
    assert proc.returncode == 1, report + proc.stderr
    assert "system file replaced: fuzz_targets.replaces_the_device" in report, report
    assert stat.S_ISCHR(os.lstat(device).st_mode)
    assert os.lstat(device).st_rdev == os.makedev(1, 3)
