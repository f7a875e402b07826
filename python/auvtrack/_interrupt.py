"""A Ctrl-C that stops a command even when the KeyboardInterrupt it raised was lost.

Python raises KeyboardInterrupt wherever its main thread happens to be when SIGINT's handler
runs. Now and then that is inside code that drops the exception: under the sanitized build of
``tools/run_sanitizers_python.sh``, 2 Ctrl-Cs of 110 sent during ``auvtrack reproduce``'s
figures vanished without a trace (no "Exception ignored" message; the handler was still
Python's own), and the command went on for seconds and exited 0. Where it is lost was not found
(the robustness guide's "A lost Ctrl-C").

:func:`latched` makes the command line robust to it: while a command runs, SIGINT's handler
also sets a flag (a latch) before it raises, and :func:`checkpoint` raises KeyboardInterrupt
again if the latch is set. Every file the package writes passes two checkpoints (at the start
and before the file is put in place, in :func:`auvtrack.safe_io.atomic_path`, which
:func:`~auvtrack.safe_io.atomic_writer` and the figure writers use), so an interrupted
command stops at its next file and puts no further file in place; ``auvtrack`` reports a command
that ran to its end after a Ctrl-C as interrupted (exit 130). A command that answers a Ctrl-C by
writing what it finished (``auvtrack montecarlo``'s partial study) clears the latch first
(:func:`handled`).

Outside :func:`latched` (a program that imports auvtrack), nothing changes: SIGINT keeps the
handler its program gave it and :func:`checkpoint` never raises.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Optional

_tripped = False
_active = False


def _handler(signum: int, frame: Optional[FrameType]) -> None:
    global _tripped
    _tripped = True
    raise KeyboardInterrupt


@contextlib.contextmanager
def latched() -> Iterator[None]:
    """Within the block, Ctrl-C raises KeyboardInterrupt and sets the latch that
    :func:`checkpoint` and :func:`tripped` read.

    Only on the main thread, and only where SIGINT has Python's default handler (a program's
    own handler, or SIGINT ignored, is left as it is); the previous handler is restored on exit.
    """
    global _tripped, _active
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
        or _active
    ):
        yield
        return
    _tripped = False
    _active = True
    previous = signal.signal(signal.SIGINT, _handler)
    try:
        yield
    finally:
        _active = False
        signal.signal(signal.SIGINT, previous)


def tripped() -> bool:
    """Whether Ctrl-C was pressed within the current (or the last) :func:`latched` block."""
    return _tripped


def handled() -> None:
    """Clears the latch: the command caught this Ctrl-C's KeyboardInterrupt and goes on to write
    what it finished (``auvtrack montecarlo``'s partial study); a further Ctrl-C sets it again."""
    global _tripped
    _tripped = False


def checkpoint() -> None:
    """Raises KeyboardInterrupt if Ctrl-C was pressed within the current :func:`latched` block
    (also when its first KeyboardInterrupt was lost); does nothing outside one.

    Raises
    ------
    KeyboardInterrupt
        If the latch is set.
    """
    if _active and _tripped:
        raise KeyboardInterrupt
