"""The checked-in type stubs of auvtrack._core are current."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_stubs_match_the_compiled_module():
    pytest.importorskip("pybind11_stubgen")
    result = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "generate_stubs.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_package_is_typed():
    import auvtrack

    assert (Path(auvtrack.__file__).parent / "py.typed").exists()
