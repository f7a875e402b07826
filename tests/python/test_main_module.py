"""``python -m auvtrack`` is the ``auvtrack`` command."""

import subprocess
import sys


def test_python_dash_m_runs_the_command_line():
    out = subprocess.run(
        [sys.executable, "-m", "auvtrack", "--help"], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0, out.stderr
    assert "compare" in out.stdout and "reproduce" in out.stdout


def test_python_dash_m_reports_a_usage_error():
    out = subprocess.run(
        [sys.executable, "-m", "auvtrack", "no-such-command"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 2
    assert "invalid choice" in out.stderr
