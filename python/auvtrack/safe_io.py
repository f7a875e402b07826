"""Output files that never lose data: checked output directories, atomic writes, strict JSON.

Every file auvtrack writes goes through this module:

- :func:`prepare_output_dir` checks an output directory *before* any work is done: ``''`` is
  refused, an existing file is refused, a non-empty directory is refused unless ``force=True``,
  and the directory must be writable (a probe file is created and removed).
- :func:`atomic_writer` (and :func:`write_text`, :func:`write_bytes`, :func:`savez`,
  :func:`savefig` built on it) writes to a temporary file in the target's directory, flushes and
  fsyncs it, then renames it over the target with :func:`os.replace`. A failed write (a full
  disk, an exception while producing the content, Ctrl-C) removes the temporary file and leaves
  the previous file, if any, exactly as it was. A symbolic link is followed: the file it names
  is replaced, the link stays. A target that exists and is neither a regular file nor a
  directory (a device such as ``/dev/null``, a named pipe) is not renamed over, which would
  replace the device node (as root) with a regular file: the finished content, written first to
  a temporary file in the system's temporary directory, is copied into it, so that a failed
  write sends nothing and formats that seek while writing (``.npz``) work there too.
- :func:`to_strict_json` / :func:`json_text` produce standard JSON (``allow_nan=False``): NaN
  and infinities become ``null``, numpy scalars and arrays become numbers and lists. Strict
  readers (JavaScript's ``JSON.parse``, Go, jq) reject the ``NaN``/``Infinity`` tokens that
  Python's :mod:`json` writes by default.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any, Union

import numpy as np

from . import _interrupt, resources

__all__ = [
    "atomic_path",
    "atomic_writer",
    "check_output_file",
    "json_text",
    "prepare_output_dir",
    "savefig",
    "savez",
    "to_strict_json",
    "write_bytes",
    "write_json",
    "write_text",
]

PathLike = Union[str, "os.PathLike[str]"]


def prepare_output_dir(path: PathLike, *, force: bool = False, what: str = "--out") -> Path:
    """Checks (and creates) an output directory before anything is computed.

    Parameters
    ----------
    path : str or os.PathLike
        The directory. It may not exist yet (it is created with its parents).
    force : bool
        Allow a directory that already holds files; the files auvtrack writes there are then
        replaced (each atomically), other files are left alone.
    what : str
        How the caller names the argument in error messages (a CLI option, a keyword).

    Returns
    -------
    pathlib.Path
        The directory, created.

    Raises
    ------
    ValueError
        ``path`` is empty, is an existing file, is a non-empty directory and ``force`` is false,
        or cannot be created or written.
    """
    text = os.fspath(path)
    if not isinstance(text, str) or text.strip() == "":
        raise ValueError(f"{what}: an empty path is not an output directory")
    out = Path(text)
    try:  # stat() itself fails on a name too long, a loop of links, a directory not readable
        exists, is_dir = out.exists(), out.is_dir()
        full = is_dir and any(out.iterdir())
    except OSError as e:
        raise ValueError(f"{what}: cannot use {text!r}: {e.strerror or e}") from e
    if exists and not is_dir:
        raise ValueError(f"{what}: {text!r} exists and is not a directory")
    if full and not force:
        raise ValueError(
            f"{what}: {text!r} is not empty; choose a new directory or pass force "
            "(--force) to replace the files written there"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
        # Writable? Probe with a temporary file rather than trusting permission bits (read-only
        # mounts, ACLs, quotas).
        fd, probe = tempfile.mkstemp(prefix=".auvtrack-probe-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ValueError(f"{what}: cannot write into {text!r}: {e.strerror or e}") from e
    return out


def check_output_file(path: PathLike, *, what: str = "--out") -> Path:
    """Checks, before anything is computed, that a file can be written at ``path``.

    The parent directory must exist and be writable, and ``path`` must not be a directory. The
    file itself is not created.

    Raises
    ------
    ValueError
        Naming ``what`` and the reason.
    """
    text = os.fspath(path)
    if not isinstance(text, str) or text.strip() == "":
        raise ValueError(f"{what}: an empty path is not an output file")
    target = Path(text)
    parent = target.parent if str(target.parent) else Path(".")
    try:  # stat() itself fails on a name too long, a loop of links
        is_dir, parent_is_dir = target.is_dir(), parent.is_dir()
    except OSError as e:
        raise ValueError(f"{what}: cannot use {text!r}: {e.strerror or e}") from e
    if is_dir:
        raise ValueError(f"{what}: {text!r} is a directory, not a file")
    if _is_device_or_pipe(target):  # its directory (/dev) need not be writable: atomic_path
        if not os.access(target, os.W_OK):
            raise ValueError(f"{what}: {text!r} is not writable")
        return target
    if not parent_is_dir:
        raise ValueError(f"{what}: the directory of {text!r} does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=".auvtrack-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ValueError(f"{what}: cannot write into {str(parent)!r}: {e.strerror or e}") from e
    return target


@contextlib.contextmanager
def atomic_path(path: PathLike) -> Iterator[str]:
    """A temporary path beside ``path`` (same suffix) for writers that need a file name.

    For libraries that open the file themselves (matplotlib's movie writers, ffmpeg): write to
    the yielded name; on success it replaces ``path`` atomically, on failure it is removed and
    ``path`` is left as it was.

    Raises
    ------
    OSError
        The subclass of the failure, as :func:`open` raises it: the temporary file cannot be
        created (FileNotFoundError for a missing directory, PermissionError, an over-long name)
        or the rename fails (IsADirectoryError when ``path`` is a directory); the block's own
        exception propagates unchanged.
    KeyboardInterrupt
        Within a command of ``auvtrack`` that Ctrl-C interrupted (:mod:`auvtrack._interrupt`):
        no file is started, and the finished temporary file is removed, not put in place.

    A symbolic link is followed (the file it names is replaced; the link stays). An existing
    target that is neither a regular file nor a directory (a device, a named pipe) receives a
    copy of the finished temporary file, which then lives in the system's temporary directory
    (the device's own directory, ``/dev``, need not be writable).
    """
    _interrupt.checkpoint()  # a command interrupted by Ctrl-C starts no further file
    target = Path(os.fspath(path))
    copied_into = _is_device_or_pipe(target)
    if not copied_into and target.is_symlink():  # replace the file the link names, not the link
        target = Path(os.path.realpath(target))
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=target.suffix, dir=None if copied_into else target.parent
    )
    os.close(fd)
    try:
        yield tmp
        _interrupt.checkpoint()  # nor puts one in place (the temporary file is removed)
        if copied_into:
            with open(tmp, "rb") as source, open(target, "wb") as sink:
                shutil.copyfileobj(source, sink)
        else:
            # mkstemp creates 0600; give the file the permissions a plain open() would have.
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    if copied_into:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


@contextlib.contextmanager
def atomic_writer(path: PathLike, mode: str = "w", **open_kwargs: Any) -> Iterator[IO[Any]]:
    """Opens a temporary file beside ``path``; on success it replaces ``path`` atomically.

    ``mode`` is ``"w"`` (text; ``newline``/``encoding`` may be given, UTF-8 by default) or
    ``"wb"``. If the block raises (or the write, flush or fsync fails), the temporary file is
    removed and ``path`` is left as it was.

    Raises
    ------
    ValueError
        For a ``mode`` other than ``"w"`` and ``"wb"``.
    OSError
        When the file cannot be written (see :func:`atomic_path`; a full disk's OSError from the
        write, flush or fsync).
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode: 'w' or 'wb', not {mode!r}")
    if mode == "w":
        open_kwargs.setdefault("encoding", "utf-8")
    with atomic_path(path) as tmp, open(tmp, mode, **open_kwargs) as f:
        yield f
        f.flush()
        os.fsync(f.fileno())


def _is_device_or_pipe(target: Path) -> bool:
    """Whether ``target`` exists and is neither a regular file nor a directory (links followed)."""
    try:
        mode = os.stat(target).st_mode
    except (OSError, ValueError):  # missing, a dangling link, a name too long, a NUL byte
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def write_text(path: PathLike, text: str) -> str:
    """Writes ``text`` (UTF-8) to ``path`` atomically; returns ``str(path)``.

    Raises
    ------
    OSError
        When the file cannot be written (:func:`atomic_writer`); ``path`` is then unchanged.
    """
    with atomic_writer(path, "w") as f:
        f.write(text)
    return os.fspath(path)


def write_bytes(path: PathLike, data: bytes) -> str:
    """Writes ``data`` to ``path`` atomically; returns ``str(path)``.

    Raises
    ------
    OSError
        When the file cannot be written (:func:`atomic_writer`); ``path`` is then unchanged.
    """
    with atomic_writer(path, "wb") as f:
        f.write(data)
    return os.fspath(path)


def savez(path: PathLike, **arrays: Any) -> str:
    """:func:`numpy.savez_compressed` of ``arrays`` to ``path``, atomically; returns the path.

    Raises
    ------
    OSError
        When the file cannot be written (:func:`atomic_writer`); ``path`` is then unchanged.
    """
    with atomic_writer(path, "wb") as f:
        np.savez_compressed(f, **arrays)
    return os.fspath(path)


def savefig(fig: Any, path: PathLike, **kwargs: Any) -> str:
    """``fig.savefig(path, **kwargs)`` atomically (the format from ``path``'s suffix).

    Raises
    ------
    TypeError
        If ``fig`` is not a matplotlib Figure (an object with ``savefig``).
    ValueError
        For a format or option matplotlib refuses.
    OSError
        When the file cannot be written (:func:`atomic_writer`); ``path`` is then unchanged.
    """
    if not callable(getattr(fig, "savefig", None)):
        raise TypeError(f"savefig: fig must be a matplotlib Figure, got {type(fig).__name__}")
    kwargs.setdefault("format", Path(os.fspath(path)).suffix.lstrip(".") or None)
    with atomic_writer(path, "wb") as f:
        fig.savefig(f, **kwargs)
    return os.fspath(path)


def to_strict_json(x: Any) -> Any:
    """``x`` with every non-finite float replaced by ``None`` and numpy values made plain.

    Mappings keep their keys (made ``str``), sequences and arrays become lists, numpy scalars
    become Python numbers, ``bool`` stays ``bool``. Other objects are returned as they are (and
    :func:`json.dumps` decides whether it can write them).

    Raises
    ------
    ValueError
        For a container that contains itself (as :func:`json.dumps` refuses one), and for an
        array whose list would not fit in memory (:func:`auvtrack.resources.check_memory`; a
        broadcast view such as ``np.broadcast_to(0.0, (10**12,))``).
    """
    return _strict(x, set())


def _strict(x: Any, parents: set[int]) -> Any:
    if isinstance(x, (Mapping, list, tuple, np.ndarray)):
        if id(x) in parents:
            raise ValueError("x contains itself (a circular reference): it has no JSON text")
        parents = parents | {id(x)}
    if isinstance(x, Mapping):
        return {str(k): _strict(v, parents) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_strict(v, parents) for v in x]
    if isinstance(x, np.ndarray):
        # tolist() makes one Python object of ~32 bytes per element, JSON text ~25 more.
        if x.size > 1_000_000:  # read the memory bound only for arrays that could exceed it
            resources.check_memory(64.0 * x.size, f"x (an array of {x.size} elements)")
        return [_strict(v, parents) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        value = float(x)
        return value if math.isfinite(value) else None
    return x


def json_text(x: Any, *, indent: int = 2) -> str:
    """Standard JSON text of ``x`` (see :func:`to_strict_json`), ending in a newline.

    Raises
    ------
    ValueError
        See :func:`to_strict_json`.
    TypeError
        For an object :func:`json.dumps` cannot write (a set, a custom class).
    ValueError
        Also for an ``indent`` that is not an integer from 0 to 64.
    """
    if isinstance(indent, bool) or not isinstance(indent, int) or not 0 <= indent <= 64:
        raise ValueError(f"json_text: indent must be an integer from 0 to 64, got {indent!r:.60}")
    return json.dumps(to_strict_json(x), indent=indent, allow_nan=False) + "\n"


def write_json(path: PathLike, x: Any, *, indent: int = 2) -> str:
    """Writes :func:`json_text` of ``x`` to ``path`` atomically; returns the path.

    Raises
    ------
    ValueError, TypeError
        See :func:`json_text`; nothing is written then.
    OSError
        When the file cannot be written (:func:`atomic_writer`); ``path`` is then unchanged.
    """
    return write_text(path, json_text(x, indent=indent))
