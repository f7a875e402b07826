"""Targets with known failures, for the fuzzer's own test (tests/fuzz/test_fuzz_python.py).

Each public function stands for one class of finding the fuzzer must report (or must not):
"""

from __future__ import annotations

import ctypes
import signal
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
