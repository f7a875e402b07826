"""Targets with known failures, for the fuzzer's own test (tests/fuzz/test_fuzz_python.py).

Each public function stands for one class of finding the fuzzer must report (or must not):
"""

from __future__ import annotations

import ctypes
import signal
import sys
import time


def returns(x: float = 0.0) -> float:
    """Returns: not a finding."""
    return 1.0


def raises_value_error(x: float = 0.0) -> None:
    """Raises the documented ValueError: not a finding."""
    raise ValueError("x must be finite")


def raises_type_error(x: float = 0.0) -> None:
    """Raises the documented TypeError: not a finding."""
    raise TypeError("x must be a number")


def raises_runtime_error(x: float = 0.0) -> None:
    """An undocumented exception (as pybind11's "unable to cast"): a finding."""
    raise RuntimeError("unable to cast")


def segfaults(x: float = 0.0) -> None:
    """Dereferences a null pointer (as a failed conversion's result used unchecked): a crash."""
    ctypes.string_at(0)


def ignores_ctrl_c(x: float = 0.0) -> None:
    """Blocks SIGINT and sleeps (as a C++ loop that never checks for signals): a hang."""
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    time.sleep(60.0)


def long_but_interruptible(x: float = 0.0) -> None:
    """Runs long but raises KeyboardInterrupt at Ctrl-C: not a finding."""
    time.sleep(60.0)


def raises_documented_os_error(x: float = 0.0) -> None:
    """A failed write raising the OSError subclass it documents: not a finding.

    Raises
    ------
    ValueError
        Never here.
    OSError
        When the file cannot be written (FileExistsError is one).
    """
    raise FileExistsError("out exists")


def raises_undocumented_os_error(x: float = 0.0) -> None:
    """An OSError subclass its docstring names only in prose, not in Raises: a finding.

    The word OSError here is not a Raises section.

    Returns
    -------
    None
    """
    raise FileExistsError("out exists")


def propagates_argument_error(x: float = 0.0) -> None:
    """Lets the exception of the argument's own ``__float__`` through: not a finding.

    The fuzzer's RaisingFloat stands for the argument (the fuzzer chooses the arguments, so
    this target makes the one it converts).
    """
    float(_fuzzer().RaisingFloat())


def _fuzzer():
    """The fuzzer's module, for its hostile objects (their frames are what it recognises)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent / "fuzz_python.py"
    spec = importlib.util.spec_from_file_location("fuzz_python_objects", path)
    assert spec is not None and spec.loader is not None
    mod = sys.modules.setdefault(spec.name, importlib.util.module_from_spec(spec))
    spec.loader.exec_module(mod)
    return mod
