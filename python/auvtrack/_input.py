"""Input files read with a bound on their size (scenario, vehicle, suite and thruster files).

A path may name a device or a pipe that never ends (``/dev/zero``, ``/dev/full``) or a file far
larger than any input auvtrack reads: ``tomllib.load`` would read it whole, holding memory and
ignoring Ctrl-C while it does. :func:`read_bounded` reads at most :data:`MAX_INPUT_BYTES` and
raises :class:`OSError` (``EFBIG``) beyond it, which every reader already reports as "cannot
read the file".
"""

from __future__ import annotations

import errno
import sys
from typing import IO, Any, AnyStr

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised only on Python < 3.11
    import tomli as tomllib

#: What :func:`load_toml` raises for a file that is not valid TOML (a ValueError).
TOMLDecodeError = tomllib.TOMLDecodeError

#: Largest input file read, in bytes (or characters of a text file): far above any scenario,
#: vehicle, suite or thruster file (a few KiB; a sampled trajectory of 1024 samples under 1 MiB).
MAX_INPUT_BYTES = 16 * 2**20


def read_bounded(f: IO[AnyStr], limit: int = MAX_INPUT_BYTES) -> AnyStr:
    """``f.read()``, but at most ``limit`` bytes (characters in text mode).

    Raises
    ------
    OSError
        ``errno.EFBIG`` when ``f`` holds more than ``limit``.
    """
    # A pipe or a device may return less than asked for before its end (/dev/full does, in
    # pages, on Python < 3.11): read until the end or past the limit.
    chunks = []
    total = 0
    while total <= limit:
        chunk = f.read(limit + 1 - total)
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
    if total > limit:
        raise OSError(
            errno.EFBIG, f"larger than {limit} bytes, more than any input file auvtrack reads"
        )
    return chunks[0][:0].join(chunks) if chunks else f.read(0)


def load_toml(f: IO[bytes]) -> dict[str, Any]:
    """``tomllib.load(f)`` of at most :data:`MAX_INPUT_BYTES` (see :func:`read_bounded`)."""
    return tomllib.loads(read_bounded(f).decode())
