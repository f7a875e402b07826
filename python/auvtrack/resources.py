"""Bounded resources: the step limit and the memory this process may use, one place for both.

Every path that allocates in proportion to a user's number (``simulate``, ``simulate_batch``,
scenario runs, Monte-Carlo studies and their envelopes) checks it here *before* allocating, and
refuses with a ``ValueError`` that names the argument (or the file and key) rather than being
killed by the kernel's out-of-memory killer half-way through.

The memory a process may use is the smallest of:

- the machine's physical memory (``sysconf``);
- ``MemAvailable`` of ``/proc/meminfo`` (what can be allocated now without swapping);
- the soft ``RLIMIT_AS`` minus the address space in use (``VmSize``) and the soft
  ``RLIMIT_DATA`` minus the data segment in use (``VmData``), from ``ulimit -v`` / ``-d``;
- the cgroup v2 ``memory.max`` minus ``memory.current`` of this process's cgroup and of each of
  its ancestors (containers, ``systemd-run -p MemoryMax=``);
- the cgroup v1 ``memory.limit_in_bytes`` minus ``memory.usage_in_bytes``.

A reader that finds nothing (another OS, no cgroup file) contributes nothing; if none does, the
memory is unknown and only the step limit is enforced. The figure is a bound checked once, before
the run: memory taken by other processes while it runs is not accounted for.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

__all__ = [
    "MAX_STEPS",
    "MemoryLimit",
    "SMALL_ALLOCATION",
    "check_memory",
    "memory_limits",
    "step_count",
    "usable_memory",
]

#: Largest number of integration steps of a run: the step index k and t_k = k dt stay exact in
#: float64 and int64 (round(duration / dt) beyond this is refused on every path).
MAX_STEPS = 2**53

_CGROUP_ROOT = Path("/sys/fs/cgroup")
_PROC = Path("/proc")


@dataclass(frozen=True)
class MemoryLimit:
    """A bound on the memory this process may still allocate.

    Attributes
    ----------
    bytes : int
        The bound, bytes (>= 0).
    source : str
        Where it comes from ("physical memory", "MemAvailable", "RLIMIT_AS", "cgroup v2
        memory.max", ...), for error messages.
    """

    bytes: int
    source: str


def _physical() -> list[MemoryLimit]:
    try:
        n = int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - non-POSIX systems
        return []
    return [MemoryLimit(n, "physical memory")] if n > 0 else []


def _kib_fields(path: Path, names: tuple[str, ...]) -> dict[str, int]:
    """``Name:  123 kB`` lines of a /proc file, in bytes (missing file or field: left out)."""
    out: dict[str, int] = {}
    try:
        text = path.read_text()
    except OSError:
        return out
    for line in text.splitlines():
        name, _, rest = line.partition(":")
        if name in names:
            parts = rest.split()
            if parts and parts[0].isdigit():
                out[name] = int(parts[0]) * 1024
    return out


def _meminfo() -> list[MemoryLimit]:
    fields = _kib_fields(_PROC / "meminfo", ("MemAvailable",))
    return [MemoryLimit(fields["MemAvailable"], "MemAvailable")] if fields else []


def _rlimits() -> list[MemoryLimit]:
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return []
    used = _kib_fields(_PROC / "self" / "status", ("VmSize", "VmData"))
    out = []
    for name, in_use in (("RLIMIT_AS", "VmSize"), ("RLIMIT_DATA", "VmData")):
        which = getattr(resource, name, None)
        if which is None:  # pragma: no cover - platform without this limit
            continue
        soft, _hard = resource.getrlimit(which)
        if soft != resource.RLIM_INFINITY and soft >= 0:
            out.append(MemoryLimit(max(0, soft - used.get(in_use, 0)), name))
    return out


def _read_int(path: Path) -> Optional[int]:
    """An integer file of a cgroup (``max`` or a missing file: None)."""
    try:
        text = path.read_text().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _cgroup_paths() -> dict[str, str]:
    """This process's cgroup: ``{"v2": "/a/b", "memory": "/x"}`` from /proc/self/cgroup."""
    out: dict[str, str] = {}
    try:
        text = (_PROC / "self" / "cgroup").read_text()
    except OSError:
        return out
    for line in text.splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _hid, controllers, path = parts
        if controllers == "":
            out["v2"] = path
        elif "memory" in controllers.split(","):
            out["memory"] = path
    return out


def _candidates(mount: Path, path: str) -> list[Path]:
    """The cgroup's folder and its ancestors under ``mount`` (the mount itself last).

    In a container the cgroup path of /proc/self/cgroup may not exist under the mount (a cgroup
    namespace shows the container's cgroup as the root); the folders that do exist are kept.
    """
    parts = [p for p in path.strip("/").split("/") if p]
    folders = [mount.joinpath(*parts[:i]) for i in range(len(parts), 0, -1)] + [mount]
    return [f for f in folders if f.is_dir()]


def _cgroup_v2() -> list[MemoryLimit]:
    path = _cgroup_paths().get("v2")
    if path is None:
        return []
    mount = _CGROUP_ROOT / "unified" if (_CGROUP_ROOT / "unified").is_dir() else _CGROUP_ROOT
    out = []
    for folder in _candidates(mount, path):
        limit = _read_int(folder / "memory.max")
        if limit is None:
            continue
        current = _read_int(folder / "memory.current") or 0
        out.append(MemoryLimit(max(0, limit - current), f"cgroup v2 memory.max of {folder}"))
    return out


def _cgroup_v1() -> list[MemoryLimit]:
    path = _cgroup_paths().get("memory")
    if path is None:
        return []
    out = []
    for folder in _candidates(_CGROUP_ROOT / "memory", path):
        limit = _read_int(folder / "memory.limit_in_bytes")
        # "No limit" is written as the largest page-aligned int64, not as "max".
        if limit is None or limit >= 2**62:
            continue
        usage = _read_int(folder / "memory.usage_in_bytes") or 0
        out.append(
            MemoryLimit(max(0, limit - usage), f"cgroup v1 memory.limit_in_bytes of {folder}")
        )
    return out


#: The readers, in the order their limits are reported; tests replace them to fake limits.
READERS: list[Callable[[], list[MemoryLimit]]] = [
    _physical,
    _meminfo,
    _rlimits,
    _cgroup_v2,
    _cgroup_v1,
]


def memory_limits() -> list[MemoryLimit]:
    """Every bound found on the memory this process may allocate (see the module's notes)."""
    out: list[MemoryLimit] = []
    for reader in READERS:
        try:
            out.extend(reader())
        except (OSError, ValueError):  # an unreadable or odd file bounds nothing
            continue
    return out


def usable_memory() -> Optional[MemoryLimit]:
    """The smallest of :func:`memory_limits`, or None when no bound is known."""
    limits = memory_limits()
    return min(limits, key=lambda m: m.bytes) if limits else None


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


#: Allocations of at most this many bytes (8 MiB) are not checked: reading the limits (/proc and
#: the cgroup files, about 0.15 ms) would cost more than a short run, and a process that cannot
#: find 8 MiB fails in Python itself before such a check could help.
SMALL_ALLOCATION = 8 * 2**20


def check_memory(nbytes: float, what: str, hint: str = "") -> None:
    """Refuses an allocation of ``nbytes`` that does not fit in :func:`usable_memory`.

    An allocation of at most :data:`SMALL_ALLOCATION` bytes is accepted without reading the
    limits.

    Parameters
    ----------
    nbytes : float
        The bytes the work would allocate (a float, so that a product of huge counts does not
        need to be exact).
    what : str
        What to name in the message: the argument (``"duration"``), or the file and key
        (``"study.toml: [montecarlo] envelope_points"``), with the counts behind ``nbytes``.
    hint : str
        How to make it fit, appended to the message.

    Raises
    ------
    TypeError
        If ``nbytes`` is not a real number (an int or float, numpy's included; not a bool or an
        array).
    ValueError
        ``what ... would need X GiB, but this process may use only Y GiB (source) of memory``;
        or ``nbytes`` is NaN or negative.
    """
    if isinstance(nbytes, bool) or not isinstance(nbytes, numbers.Real):
        raise TypeError(f"check_memory: nbytes must be a number, got {type(nbytes).__name__}")
    if not nbytes >= 0:  # NaN too
        raise ValueError(f"check_memory: nbytes must be a number of bytes >= 0, got {nbytes!r}")
    if nbytes <= SMALL_ALLOCATION:
        return
    limit = usable_memory()
    if limit is None or nbytes <= limit.bytes:
        return
    raise ValueError(
        f"{what} would need {_gib(nbytes)}, but this process may use only {_gib(limit.bytes)} "
        f"({limit.source}) of memory" + (f": {hint}" if hint else "")
    )


def step_count(duration: float, dt: float, what: str = "duration") -> int:
    """``round(duration / dt)``, refused beyond :data:`MAX_STEPS` (and on an overflow to inf).

    Parameters
    ----------
    duration, dt : float
        Finite, ``duration >= 0`` and ``dt > 0`` (already checked by the caller).
    what : str
        How to name the duration in the message (an argument, or a file and key).

    Raises
    ------
    ValueError
        Naming ``what``, the duration, dt and the number of steps (also for a negative count or
        a dt that is not positive, which a caller that did not check them would pass).
    """
    if not dt > 0:  # (a zero dt would raise ZeroDivisionError below)
        raise ValueError(f"{what}: dt must be > 0, got {dt!r}")
    steps_real = duration / dt
    if steps_real < 0:
        raise ValueError(f"{what}: duration / dt must be >= 0, got {duration!r} / {dt!r}")
    if not steps_real <= MAX_STEPS:  # also catches an overflow to inf
        raise ValueError(
            f"{what}: duration / dt must be <= 2**53 steps (so that the step index and t stay "
            f"exact), got duration={duration!r}, dt={dt!r}: {steps_real:.3g} steps"
        )
    return int(round(steps_real))
