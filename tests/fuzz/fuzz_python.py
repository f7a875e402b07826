"""Python-level fuzzer: arbitrary objects into the whole public API of auvtrack and its CLI.

Every public callable of ``auvtrack`` (its modules found with ``pkgutil``) and of
``auvtrack._core`` (its submodules), every public method and settable property of their classes,
and the command line ``auvtrack.cli.main(argv)`` are discovered by introspection, so that a new
function is fuzzed without an edit here. Case ``i`` of a run with seed ``s`` calls target
``i mod N`` (N targets sorted by name, then the CLI once more for every ten of them) with
arguments drawn from ``random.Random(f"{s}:{i}")``: the numbers and arrays a caller may mean (the
shapes the numpydoc ``Parameters`` section names, instances of the package's own classes) mixed with
hostile ones (NaN, +-Inf, huge and negative numbers, complex, bool, str, bytes, None, nested and
ragged lists, numpy arrays of every dtype and of many shapes including 0-d, read-only,
non-contiguous, byte-swapped and broadcast views such as ``np.broadcast_to(0.0, (10**12,))``, and
objects whose ``__float__``, ``__index__``, ``__len__`` or ``__array__`` raise). Half of the cases
run with warnings turned into errors, as pytest's ``filterwarnings = error`` does. CLI cases build
argument lists from the parser's own options with values from a pool of hostile strings, shipped and
mutated scenario and vehicle files, and temporary directories.

The oracle (docs/robustness.md, section 6):

- no crash: the cases run in a worker process (with the ASan and UBSan runtimes preloaded under
  ``tools/run_sanitizers_python.sh``); a worker that dies (a signal, an ASan or UBSan report) is
  a finding, and a fresh worker goes on with the next case;
- no hang: a call still running after ``--timeout`` seconds gets SIGINT, and must then raise
  KeyboardInterrupt within ``--grace`` seconds (the interruptible runs of issue 12); one that
  does not is a finding and its worker is killed. A worker whose resident memory exceeds
  ``--max-rss-mb`` is killed too (unbounded allocation, also a finding);
- only documented exceptions: a call may return or raise ValueError, or TypeError (for an
  argument of the wrong class), or an exception of a class its docstring's numpydoc ``Raises``
  section names (or a subclass of one: FileExistsError for OSError), or let an exception of one
  of the hostile arguments below through unchanged (the argument's own); anything else
  (RuntimeError, OverflowError, MemoryError, RecursionError, an undocumented OSError, a warning
  turned error, a KeyboardInterrupt that was not asked for) is a finding. ``cli.main`` must
  return 0, 1 or 2 and raise nothing.
- no system file destroyed: the generated paths name the devices ``/dev/full`` and
  ``/dev/null``; a case after which one of them is no longer that device (a write renamed a
  regular file over it, which root may do) is a finding, and the device is made again.

Each finding is written to ``--out`` as ``finding-<seed>-<case>.txt``: the target, the
arguments (repr), the traceback or the worker's last output (the sanitizer's report) and the
command that replays it, ``python tests/fuzz/fuzz_python.py --replay SEED:CASE``. The run ends
after ``--seconds`` (or ``--cases``) and prints the counts per outcome and per target. It exits 1
if a finding of a failing kind was found: with ``--fail-on all`` (the default) every finding;
with ``--fail-on severe`` (what CI runs) a crash, a hang, unbounded memory, a KeyboardInterrupt
nobody asked for, a CLI exit status other than 0, 1, 2 (130 after the fuzzer's own Ctrl-C) or a
replaced device,
while the undocumented exception types are still reported and written but do not fail the run
(docs/robustness.md, section 7, says which remain).
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import io
import json
import math
import os
import pkgutil
import random
import re
import select
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

REPO = Path(__file__).resolve().parents[2]
# Modules of the package that are not fuzzed, and why: none of them is reachable by a caller's
# data in a way the rest does not cover.
#   auvtrack.pil: drives qemu-system-arm and a serial link (processes and devices, not data).
SKIP_MODULES = {"auvtrack.pil"}
# Callables not fuzzed: dask_client starts a cluster of worker processes (a resource, not data);
# the command line's --dask is left out for the same reason.
SKIP_CALLABLES = {"auvtrack.montecarlo.dask_client"}
# Exceptions that docs/robustness.md promises of every call: ValueError naming the argument, and
# TypeError for an argument of the wrong class. A target may document more in the numpydoc
# ``Raises`` section of its docstring (OSError for a failed write, NotImplementedError of an
# abstract base); an exception of a class named there, or of a subclass of one (FileExistsError
# for OSError), is documented for that target too.
DOCUMENTED = (ValueError, TypeError)
# The methods of the hostile objects below: an exception they raise that reaches the caller
# unchanged is the argument's own (as ``float(x)`` lets ``x.__float__``'s error through), not an
# undocumented exception of the target.
HOSTILE_METHODS = {"__float__", "__index__", "__int__", "__array__", "__len__", "__getitem__"}


# --------------------------------------------------------------------------------------------
# Hostile objects


class RaisingFloat:
    """A number-like object whose conversions raise (``__float__``, ``__index__``, ...)."""

    def __float__(self) -> float:
        raise ArithmeticError("__float__ raised")

    def __index__(self) -> int:
        raise ArithmeticError("__index__ raised")

    def __int__(self) -> int:
        raise ArithmeticError("__int__ raised")

    def __repr__(self) -> str:
        return "RaisingFloat()"


class RaisingArray:
    """An array-like whose ``__array__`` and ``__len__`` raise, and whose items never end."""

    def __array__(self, *args: Any, **kwargs: Any) -> Any:
        raise ArithmeticError("__array__ raised")

    def __len__(self) -> int:
        raise ArithmeticError("__len__ raised")

    def __getitem__(self, i: int) -> float:
        return 1.0

    def __repr__(self) -> str:
        return "RaisingArray()"


class LyingLen:
    """A sequence that claims 3 items but raises IndexError at once (a lying ``__len__``)."""

    def __len__(self) -> int:
        return 3

    def __getitem__(self, i: int) -> float:
        raise IndexError(i)

    def __repr__(self) -> str:
        return "LyingLen()"


def _recursive_list() -> list:
    items: list = [1.0]
    items.append(items)
    return items


# --------------------------------------------------------------------------------------------
# Value generation


SHAPES = [(), (0,), (1,), (2,), (3,), (4,), (5,), (6,), (8,), (3, 3), (6, 6), (4, 4), (3, 1)]
SHAPES += [(1, 3), (2, 3), (5, 3), (3, 6), (0, 3), (6, 8), (2, 3, 3), (100, 3), (1, 1, 1)]
DTYPES = ["float64", "float32", "float16", "longdouble", "int8", "int64", "uint64", "bool"]
DTYPES += ["complex64", "complex128", "object", "U3", "S3", "datetime64[s]", ">f8", "<i2"]


#: The devices among the generated paths (Gen.path_like): no case may replace them. The
#: fuzzer's own test names a device node of its own in AUVTRACK_FUZZ_DEVICES (paths, ":"-separated).
DEVICES = tuple(
    p for p in os.environ.get("AUVTRACK_FUZZ_DEVICES", "/dev/full:/dev/null").split(":") if p
)


class Gen:
    """Draws arguments from one case's random generator (everything here is deterministic)."""

    def __init__(self, rng: random.Random, np: Any, auvtrack: Any, tmp: Path) -> None:
        self.rng = rng
        self.np = np
        self.npr = np.random.default_rng(rng.getrandbits(64))
        self.auvtrack = auvtrack
        self.tmp = tmp

    # numbers ---------------------------------------------------------------------------------
    def number(self) -> float:
        """A float from every range: ordinary, tiny, huge, signed zero, NaN and infinities."""
        r = self.rng.random()
        if r < 0.35:
            return self.rng.uniform(-10.0, 10.0)
        if r < 0.55:
            return self.rng.uniform(0.0, 2.0)
        if r < 0.75:
            return self.rng.choice([0.0, -0.0, 1.0, -1.0, 1e-3, 0.1, 2.0, 10.0, 100.0])
        return self.rng.choice(
            [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 1e-300, 1e18, 2.0**53, 1e9]
        )

    def scalar(self) -> Any:
        """Anything a caller might pass where a number is expected."""
        np = self.np
        pool: list[Callable[[], Any]] = [
            self.number,
            self.number,
            self.number,
            lambda: self.rng.choice([0, 1, -1, 3, 1000, 2**31, 2**63, -(2**63), 10**18, 10**400]),
            lambda: self.rng.choice([True, False, None, 1j, complex(math.nan, 1), "1.0", "abc"]),
            lambda: self.rng.choice([b"1", "", "nan", [], (), {}, object(), RaisingFloat()]),
            lambda: self.rng.choice(
                [
                    np.float32(self.number()),
                    np.int64(7),
                    np.bool_(True),
                    np.longdouble("1e4000"),
                    np.complex128(1 + 2j),
                    np.array(self.number()),
                    np.array([self.number()]),
                    np.uint64(2**64 - 1),
                ]
            ),
        ]
        return self.rng.choice(pool)()

    def array(self, shape: Optional[tuple] = None) -> Any:
        """A numpy array of a random (or the given) shape and dtype, often a strange view."""
        np = self.np
        if shape is None:
            shape = self.rng.choice(SHAPES)
        r = self.rng.random()
        if r < 0.6:
            dtype = "float64"
        elif r < 0.7:
            dtype = "float32"
        else:
            dtype = self.rng.choice(DTYPES)
        values = self.npr.normal(size=shape) * self.rng.choice([1.0, 1.0, 10.0, 1e-300, 1e300])
        if self.rng.random() < 0.2 and values.size:
            values.flat[self.rng.randrange(values.size)] = self.rng.choice(
                [math.nan, math.inf, -math.inf, 1e308]
            )
        if self.rng.random() < 0.1 and len(shape) == 2 and shape[0] == shape[1]:
            values = np.eye(shape[0]) * self.rng.choice([1.0, -1.0, 0.0, 1e-12, 2.0])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                arr = values.astype(dtype) if dtype != "object" else values.astype(object)
            except (TypeError, ValueError):
                arr = values
        view = self.rng.random()
        if view < 0.08:
            arr = np.asfortranarray(arr)
        elif view < 0.16 and arr.ndim:
            arr = np.repeat(arr, 2, axis=0)[::2]  # a non-contiguous view of the same shape
        elif view < 0.22:
            arr.setflags(write=False)
        elif view < 0.26 and arr.ndim:
            arr = np.broadcast_to(arr[..., :1], shape) if shape[-1] else arr
        return arr

    def hostile(self) -> Any:
        """An object no argument should accept quietly."""
        np = self.np
        pool: list[Callable[[], Any]] = [
            lambda: np.broadcast_to(0.0, (10**12,)),
            lambda: np.broadcast_to(1.0, (3,)),
            lambda: np.broadcast_to(0.0, (10**6, 3)),
            lambda: np.zeros((0, 0)),
            lambda: np.array(1.0),
            lambda: np.array(["a", "b", "c"]),
            lambda: np.array([1 + 1j, 2, 3]),
            lambda: np.array([np.longdouble("1e4000")] * 3),
            lambda: [1.0, "x", 3.0],
            lambda: [1.0, 2.0, 3j],
            lambda: [1.0, None, 3.0],
            lambda: [[1.0, 2.0], [3.0]],
            lambda: [[[1.0]]],
            lambda: (1, 2, 3),
            lambda: {"a": 1},
            lambda: {1.0, 2.0, 3.0},
            _recursive_list,
            RaisingFloat,
            RaisingArray,
            LyingLen,
            lambda: iter([1.0, 2.0, 3.0]),
            lambda: b"\x00" * 24,
            lambda: bytearray(24),
            lambda: memoryview(b"\x00" * 24),
            lambda: "abc",
            lambda: "",
            lambda: None,
            lambda: print,
            lambda: type,
            lambda: np.ma.masked_array([1.0, 2.0, 3.0], mask=[0, 1, 0]),
            lambda: np.array([1.0, 2.0, 3.0], dtype=[("x", "f8")]) if False else np.zeros(3, "V8"),
        ]
        return self.rng.choice(pool)()

    # the package's own objects ---------------------------------------------------------------
    def instance(self, name: str) -> Any:
        """A valid instance of a class of the package, by (a part of) its name; None if unknown."""
        a = self.auvtrack
        try:
            if name == "Vehicle":
                return getattr(
                    a.Vehicle, self.rng.choice(["odin", "bluerov2_heavy", "fossen1994"])
                )()
            if name == "State":
                return a.State()
            if name == "Pose":
                return a.Pose()
            if name in ("Trajectory", "Helix"):
                return a.trajectories.Helix()
            if name == "PitchLoop":
                return a.trajectories.PitchLoop()
            if name == "Reference":
                return a.trajectories.Helix().at(self.rng.uniform(0.0, 10.0))
            if name in ("Controller", "AnyController"):
                cls = self.rng.choice(
                    ["HierarchicalAdaptive", "HierarchicalRise", "EulerAdaptive", "EulerRise"]
                )
                return getattr(a.controllers, cls)()
            if name == "ndarray":
                return self.array()
        except Exception:  # an instance the package cannot make today is simply not offered
            return None
        return None

    def plausible(self, hint: str) -> Any:
        """A value of the kind the parameter's documentation asks for (shape, number, class)."""
        m = re.search(r"\((\d+(?:,\s*\d+)*)\)", hint)
        if m and ("array" in hint or "ndarray" in hint or "," in m.group(1) or "(3" in hint):
            shape = tuple(int(x) for x in m.group(1).split(","))
            if self.rng.random() < 0.2 and len(shape) == 1:
                return [self.number() for _ in range(shape[0])]
            return self.array(shape)
        for cls in ("Vehicle", "State", "Pose", "Reference", "Trajectory", "Controller"):
            if cls in hint:
                return self.instance(cls)
        if "bool" in hint:
            return self.rng.choice([True, False])
        if "int" in hint:
            return self.rng.choice([0, 1, 2, 3, 10, 100, -1, 2**53])
        if "float" in hint or "number" in hint or not hint:
            return self.number()
        if "str" in hint or "path" in hint.lower() or "file" in hint.lower():
            return self.path_like()
        return self.number()

    def path_like(self) -> Any:
        """Strings and paths: names of shipped files, temporary files and directories, junk."""
        pool = [
            "",
            ".",
            "nonexistent.toml",
            str(self.tmp),
            str(self.tmp / "out"),
            str(self.tmp / "file.txt"),
            *DEVICES,
            "/nonexistent/dir/x",
            "odin",
            "odin_identified",
            "helix_thrusters_current",
            "bluerov2_waypoints",
            "pitch_loop_saturated_mc",
            "\x00",
            "a" * 5000,
            str(self.mutated_file()),
        ]
        return self.rng.choice(pool)

    def mutated_file(self) -> Path:
        """A shipped scenario or vehicle file with some values replaced by hostile ones."""
        sources = sorted((REPO / "scenarios").glob("*.toml"))
        sources += sorted((REPO / "python/auvtrack/data/vehicles").glob("*.toml"))
        text = self.rng.choice(sources).read_text()
        numbers = list(re.finditer(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?(?![\w.])", text))
        replacements = [
            "1e18",
            "1000000000",
            "-1",
            "0",
            "nan",
            "inf",
            "true",
            '"125"',
            "1e9",
            "[1, 2]",
            "{}",
            "9" * 40,
            "1e-300",
            "[]",
        ]
        for _ in range(self.rng.randint(1, 3)):
            if not numbers:
                break
            m = self.rng.choice(numbers)
            text = text[: m.start()] + self.rng.choice(replacements) + text[m.end() :]
            numbers = list(re.finditer(r"(?<![\w.])-?\d+(?:\.\d+)?(?![\w.])", text))
        if self.rng.random() < 0.1:
            text = text[: self.rng.randrange(len(text) + 1)]  # truncated
        path = self.tmp / f"mutated_{self.rng.getrandbits(32):08x}.toml"
        path.write_text(text)
        return path

    def value(self, hint: str) -> Any:
        """One argument: plausible two times in three, else scalar, array or hostile."""
        r = self.rng.random()
        if r < 0.65:
            return self.plausible(hint)
        if r < 0.75:
            return self.scalar()
        if r < 0.85:
            return self.array()
        return self.hostile()


# --------------------------------------------------------------------------------------------
# Targets, found by introspection


@dataclass
class Param:
    """One parameter of a target: its name, whether it must be given, and its documented kind."""

    name: str
    required: bool
    keyword_only: bool
    hint: str


@dataclass
class Target:
    """A callable to fuzz: a function, a constructor, a method or a property setter."""

    name: str
    kind: str  # "function", "method", "setter", "cli"
    obj: Any
    params: list
    owner: Optional[str] = None  # the class of a method or setter
    raises: frozenset = frozenset()  # the exception names of its docstring's Raises section

    def __post_init__(self) -> None:
        if not self.raises and self.kind in ("function", "method") and self.obj is not None:
            docs = [inspect.getdoc(self.obj) or ""]
            if inspect.isclass(self.obj) and "__init__" in vars(self.obj):
                docs.append(inspect.getdoc(self.obj.__init__) or "")
            self.raises = frozenset().union(*(raises_section(d) for d in docs))

    def documents(self, exc: BaseException) -> bool:
        """Whether the exception's class, or a base class of it, is named in ``Raises``."""
        return any(cls.__name__ in self.raises for cls in type(exc).__mro__)


def raises_section(doc: str) -> frozenset:
    """The exception names of a numpydoc ``Raises`` section: the lines at the section's own
    indentation up to the next section (a title underlined with dashes), ``A, B`` split."""
    lines = doc.splitlines()
    names: set = set()
    for i, line in enumerate(lines[:-1]):
        if line.strip() != "Raises" or not re.fullmatch(r"\s*-{3,}\s*", lines[i + 1]):
            continue
        indent = len(line) - len(line.lstrip())
        for j in range(i + 2, len(lines)):
            text = lines[j]
            if j + 1 < len(lines) and re.fullmatch(r"\s*-{3,}\s*", lines[j + 1]):
                break  # the next section's title
            if text.strip() and len(text) - len(text.lstrip()) == indent:
                names.update(n.strip() for n in text.split(",") if n.strip().isidentifier())
    return frozenset(names)


def _from_argument(exc: BaseException) -> bool:
    """Whether ``exc`` was raised by one of this file's hostile objects and reached the caller
    unchanged (its innermost frame is one of :data:`HOSTILE_METHODS` here)."""
    tb = exc.__traceback__
    if tb is None:
        return False
    while tb.tb_next is not None:
        tb = tb.tb_next
    code = tb.tb_frame.f_code
    return (
        code.co_name in HOSTILE_METHODS
        and Path(code.co_filename).resolve() == Path(__file__).resolve()
    )


def _doc_hints(doc: str) -> dict:
    """Map parameter names to their numpydoc description line (``R : array_like (3, 3)``)."""
    hints: dict = {}
    for line in doc.splitlines():
        m = re.match(r"^\s*([A-Za-z_][\w, ]*?)\s*:\s*(.+)$", line)
        if m and not line.startswith(" " * 8):
            for name in m.group(1).split(","):
                hints.setdefault(name.strip(), m.group(2))
    return hints


def _split_top_level(text: str) -> list:
    parts, depth, current = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += ch
    if current.strip():
        parts.append(current)
    return parts


def _params(obj: Any, drop_self: bool) -> list:
    """The parameters of a Python function (inspect) or of a pybind11 one (its signature line)."""
    doc = inspect.getdoc(obj) or ""
    hints = _doc_hints(doc)
    try:
        sig = inspect.signature(obj)
        out = []
        for i, p in enumerate(sig.parameters.values()):
            if drop_self and i == 0:
                continue
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            hint = hints.get(p.name, "") + " " + str(p.annotation)
            out.append(Param(p.name, p.default is p.empty, p.kind == p.KEYWORD_ONLY, hint))
        return out
    except (TypeError, ValueError):
        pass
    # pybind11: "name(self: T, a: int, b: float = 1.0, *, c: str = '') -> R" (first overload)
    m = re.search(r"\w+\((.*?)\)\s*->", doc.replace("\n", " "))
    if not m:
        return []
    out, keyword_only = [], False
    for i, part in enumerate(_split_top_level(m.group(1))):
        part = part.strip()
        if part == "*":
            keyword_only = True
            continue
        if part.startswith("*") or (drop_self and i == 0):
            continue
        name = part.split(":")[0].split("=")[0].strip()
        if not name.isidentifier():
            continue
        annotation = part.split(":", 1)[1] if ":" in part else ""
        hint = hints.get(name, "") + " " + annotation
        out.append(Param(name, "=" not in part, keyword_only, hint))
    return out


def discover(auvtrack: Any) -> list:
    """Every public function, class (constructor, methods, setters) and the CLI, sorted by name.

    With ``AUVTRACK_FUZZ_TARGETS=FILE.py`` in the environment, the public functions of that file
    instead (the fuzzer's own test, tests/fuzz/test_fuzz_python.py, gives it targets that crash,
    hang or raise, to check that each is reported).
    """
    override = os.environ.get("AUVTRACK_FUZZ_TARGETS")
    if override:
        import importlib.util

        spec = importlib.util.spec_from_file_location("fuzz_targets", override)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return [
            Target(f"fuzz_targets.{n}", "function", f, _params(f, False))
            for n, f in sorted(vars(mod).items())
            if inspect.isfunction(f) and not n.startswith("_") and f.__module__ == "fuzz_targets"
        ]
    modules = {"auvtrack": auvtrack}
    for info in pkgutil.walk_packages(auvtrack.__path__, "auvtrack."):
        short = info.name.rsplit(".", 1)[-1]
        if short.startswith("_") or info.name in SKIP_MODULES:
            continue
        try:
            modules[info.name] = __import__(info.name, fromlist=["_"])
        except ImportError:
            continue
    core = auvtrack._core
    modules["auvtrack._core"] = core
    for name in dir(core):
        sub = getattr(core, name)
        if inspect.ismodule(sub) and not name.startswith("_"):
            modules[f"auvtrack._core.{name}"] = sub
    targets: dict = {}
    for _modname, mod in sorted(modules.items()):
        names = getattr(mod, "__all__", None) or [n for n in dir(mod) if not n.startswith("_")]
        for name in names:
            obj = getattr(mod, name, None)
            home = getattr(obj, "__module__", "") or ""
            if not home.startswith("auvtrack") or inspect.ismodule(obj):
                continue
            if inspect.isclass(obj):
                if issubclass(obj, BaseException):
                    continue
                _add_class(targets, f"{home}.{obj.__qualname__}", obj)
            elif callable(obj):
                # pybind11 functions carry no useful __module__: named by the module found in.
                key = f"{_modname}.{name}" if home == _modname or "pybind11" in home else ""
                key = key or f"{home}.{getattr(obj, '__qualname__', name)}"
                if key not in SKIP_CALLABLES:
                    targets.setdefault(key, Target(key, "function", obj, _params(obj, False)))
    targets["auvtrack.cli.main"] = Target("auvtrack.cli.main", "cli", None, [])
    return [targets[k] for k in sorted(targets)]


def _add_class(targets: dict, qual: str, cls: Any) -> None:
    if qual in targets:
        return
    init = cls.__init__ if "__init__" in cls.__dict__ else cls
    params = _params(init, drop_self=init is not cls)
    if not params and cls.__doc__:
        params = _params(cls, False)
    targets[qual] = Target(qual, "function", cls, params)
    for attr, member in sorted(vars(cls).items()):
        if attr.startswith("_"):
            continue
        if isinstance(member, property) or type(member).__name__ == "property":
            if getattr(member, "fset", None) is not None:
                hint = (inspect.getdoc(member) or "").splitlines()[:1]
                param = Param("value", True, False, " ".join(hint))
                targets[f"{qual}.{attr}="] = Target(
                    f"{qual}.{attr}=",
                    "setter",
                    attr,
                    [param],
                    qual,
                    raises_section(inspect.getdoc(member) or ""),
                )
            continue
        if isinstance(member, (staticmethod, classmethod)):
            func = getattr(cls, attr)
            targets[f"{qual}.{attr}"] = Target(
                f"{qual}.{attr}", "function", func, _params(func, False)
            )
        elif callable(member):
            targets[f"{qual}.{attr}"] = Target(
                f"{qual}.{attr}", "method", member, _params(member, True), qual
            )


# --------------------------------------------------------------------------------------------
# Cases


def _owner_instance(gen: Gen, target: Target, by_name: dict) -> Any:
    """An instance of a method's class: from the valid-object pool, else its constructor."""
    short = target.owner.rsplit(".", 1)[-1]
    obj = gen.instance(short)
    if obj is not None and type(obj).__name__ == short:
        return obj
    cls = by_name[target.owner].obj
    for _ in range(8):  # a few tries with arguments the documentation asks for
        args = {p.name: gen.plausible(p.hint) for p in by_name[target.owner].params if p.required}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return cls(**args)
        except Exception:
            continue
    return None


def build_case(target: Target, gen: Gen, by_name: dict, cli_options: dict) -> tuple:
    """The call of one case: (callable, args, kwargs); None as callable if it cannot be made."""
    if target.kind == "cli":
        return None, [cli_argv(gen, cli_options)], {}
    rng = gen.rng
    args: list = []
    kwargs: dict = {}
    for p in target.params:
        if not p.required and rng.random() < 0.5:
            continue  # the default
        v = gen.value(p.hint)
        if p.keyword_only or (not args and rng.random() < 0.3) or kwargs:
            kwargs[p.name] = v
        else:
            args.append(v)
    if rng.random() < 0.03:
        args.append(gen.scalar())  # one too many
    if rng.random() < 0.03:
        kwargs["no_such_argument"] = 1.0
    if target.kind == "function":
        return target.obj, args, kwargs
    owner = _owner_instance(gen, target, by_name)
    if owner is None:
        return None, args, kwargs
    if target.kind == "setter":
        attr = target.obj
        return (lambda v: setattr(owner, attr, v)), [gen.value(target.params[0].hint)], {}
    return getattr(owner, target.name.rsplit(".", 1)[-1]), args, kwargs


def cli_parser_options(auvtrack: Any) -> dict:
    """Each sub-command's option strings and number of positionals, read from the parser."""
    import auvtrack.cli as cli

    parser = cli.build_parser()
    out: dict = {}

    def walk(p: argparse.ArgumentParser, prefix: list) -> None:
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, prefix + [name])
        options = [a for a in p._actions if a.option_strings and a.dest not in ("help",)]
        positionals = [
            a
            for a in p._actions
            if not a.option_strings and not isinstance(a, argparse._SubParsersAction)
        ]
        if prefix:
            out[" ".join(prefix)] = (
                [(a.option_strings[-1], a.nargs != 0) for a in options],
                len(positionals),
            )

    walk(parser, [])
    del auvtrack
    return out


CLI_VALUES = ["0", "1", "-1", "2", "1e18", "nan", "inf", "0.001", "1e-300", "9" * 30, "abc", ""]


def cli_argv(gen: Gen, cli_options: dict) -> list:
    """An argument list for ``auvtrack.cli.main``: a sub-command, options, positionals."""
    rng = gen.rng
    if rng.random() < 0.05:
        return [rng.choice(CLI_VALUES + ["--version", "--help", "-x"])]
    command = rng.choice(sorted(cli_options))
    options, n_positional = cli_options[command]
    argv = command.split()
    for _ in range(n_positional if rng.random() < 0.9 else rng.randint(0, 2)):
        argv.append(gen.path_like() if rng.random() < 0.8 else rng.choice(CLI_VALUES))
    options = [o for o in options if o[0] != "--dask"]
    for option, takes_value in rng.sample(options, k=min(len(options), rng.randint(0, 4))):
        argv.append(option)
        if takes_value:
            if option == "--out" or rng.random() < 0.3:
                argv.append(gen.path_like())
            else:
                argv.append(rng.choice(CLI_VALUES))
    if "--out" not in argv and rng.random() < 0.8:
        argv += ["--out", str(gen.tmp / f"out{rng.randrange(3)}")]  # never the cwd by default
    if command in ("simulate", "montecarlo", "reproduce") and rng.random() < 0.7:
        argv.append("--no-plots" if command != "reproduce" else "--no-animation")
    return argv


def _safe_repr(obj: Any, limit: int = 400) -> str:
    try:
        text = repr(obj)
    except Exception as exc:  # a repr that raises is itself worth showing
        text = f"<repr raised {type(exc).__name__}>"
    return text if len(text) <= limit else text[:limit] + "...(truncated)"


# --------------------------------------------------------------------------------------------
# The worker: runs cases, reports each on stdout as one JSON line


_interrupt_requested = False


def _on_sigint(signum: int, frame: Any) -> None:
    global _interrupt_requested
    _interrupt_requested = True
    raise KeyboardInterrupt


def _device_numbers() -> dict:
    """The character devices of DEVICES that this machine has, with their device numbers."""
    found = {}
    for path in DEVICES:
        with contextlib.suppress(OSError):
            st = os.lstat(path)
            if stat.S_ISCHR(st.st_mode):
                found[path] = st.st_rdev
    return found


def _replaced_devices(devices: dict) -> list:
    """The devices of ``devices`` that are no longer themselves; each is made again if possible."""
    replaced = [p for p, rdev in devices.items() if _device_numbers().get(p) != rdev]
    for path in replaced:
        with contextlib.suppress(OSError):  # mknod needs root, as replacing the device did
            os.unlink(path)
            os.mknod(path, 0o666 | stat.S_IFCHR, devices[path])
            os.chmod(path, 0o666)
    return replaced


def worker(seed: int, start: int, stop: int, report: Any) -> None:
    """Run cases start..stop-1 of the seed, one JSON line before and one after each call."""
    global _interrupt_requested
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np

    if os.environ.get("AUVTRACK_FUZZ_TARGETS"):  # the fuzzer's own test: no package needed
        auvtrack, cli_options = None, {}
    else:
        import auvtrack

        cli_options = cli_parser_options(auvtrack)
    targets = discover(auvtrack)
    by_name = {t.name: t for t in targets}
    # The command line is one target but a whole program: it gets about a tenth of the cases.
    targets += [t for t in targets if t.kind == "cli"] * (len(targets) // 10)
    signal.signal(signal.SIGINT, _on_sigint)
    home = Path(tempfile.mkdtemp(prefix="auvtrack-fuzz-"))
    os.chdir(home)
    devices = _device_numbers()
    for i in range(start, stop):
        target = targets[i % len(targets)]
        rng = random.Random(f"{seed}:{i}")
        tmp = home / f"case{i}"
        tmp.mkdir()
        gen = Gen(rng, np, auvtrack, tmp)
        strict = rng.random() < 0.5
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                func, args, kwargs = build_case(target, gen, by_name, cli_options)
        except Exception as exc:  # noqa: BLE001 - the generator must never stop the run
            func, args, kwargs = None, [], {"generator error": repr(exc)}
        call = f"{target.name}(*{_safe_repr(args)}, **{_safe_repr(kwargs)})"
        line = {"case": i, "target": target.name, "call": call, "strict": strict}
        report.write(json.dumps({"start": line}) + "\n")
        report.flush()
        outcome, detail = _run_one(target, func, args, kwargs, strict)
        replaced = _replaced_devices(devices)
        if replaced:
            outcome, detail = "finding:system file replaced", f"no longer a device: {replaced}"
        if _interrupt_requested:
            outcome = "interrupted" if outcome == "KeyboardInterrupt" else outcome
            _interrupt_requested = False
        report.write(json.dumps({"end": {"case": i, "outcome": outcome, "detail": detail}}) + "\n")
        report.flush()
        shutil.rmtree(tmp, ignore_errors=True)
        os.chdir(home)
    shutil.rmtree(home, ignore_errors=True)


def _run_one(target: Target, func: Any, args: list, kwargs: dict, strict: bool) -> tuple:
    """Call once; the outcome: "returned", a documented exception's name, or "finding:..."."""
    if target.kind != "cli" and func is None:
        return "not built", ""
    sink = io.StringIO()
    try:
        with (
            warnings.catch_warnings(),
            contextlib.redirect_stdout(sink),
            contextlib.redirect_stderr(sink),
        ):
            warnings.simplefilter("error" if strict else "ignore")
            if target.kind == "cli":
                import auvtrack.cli

                code = auvtrack.cli.main(args[0])
                if code == 130 and _interrupt_requested:  # the documented Ctrl-C status
                    return "KeyboardInterrupt", ""
                if code not in (0, 1, 2):
                    return "finding:exit code", f"main returned {code!r}"
                return f"exit {code}", ""
            func(*args, **kwargs)
        return "returned", ""
    except KeyboardInterrupt:
        if _interrupt_requested:
            return "KeyboardInterrupt", ""
        return "finding:KeyboardInterrupt", traceback.format_exc(limit=20)
    except BaseException as exc:  # noqa: BLE001 - classified here
        if target.kind == "cli":  # the command line reports errors by its exit status
            return f"finding:{type(exc).__name__}", traceback.format_exc(limit=20)
        if isinstance(exc, DOCUMENTED):
            return type(exc).__name__, ""
        if target.documents(exc):
            return f"{type(exc).__name__} (documented)", ""
        if isinstance(exc, Exception) and _from_argument(exc):
            return f"{type(exc).__name__} (the argument's own)", ""
        return f"finding:{type(exc).__name__}", traceback.format_exc(limit=20)


# --------------------------------------------------------------------------------------------
# The driver: starts workers, watches time and memory, records findings


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


class Worker:
    """A worker process: its report pipe (one JSON line per event) and its stderr in a file."""

    def __init__(self, args: argparse.Namespace, start: int, stop: int) -> None:
        env = dict(os.environ)
        if args.preload:
            env["LD_PRELOAD"] = args.preload
        read_end, write_end = os.pipe()
        self.stderr = tempfile.TemporaryFile()  # noqa: SIM115 - lives as long as the worker
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker"]
        cmd.append(f"{args.seed}:{start}:{stop}:{write_end}")
        # The report has a pipe of its own: what the code under test prints (to stdout or
        # from C++) cannot corrupt it. stderr, where the sanitizers report, goes to a file.
        self.proc = subprocess.Popen(
            cmd,
            stdout=subprocess.DEVNULL,
            stderr=self.stderr,
            stdin=subprocess.DEVNULL,
            env=env,
            pass_fds=(write_end,),
            start_new_session=True,  # its own process group: pools it starts end with it
        )
        os.close(write_end)
        self.report = read_end
        self.pid = self.proc.pid

    def kill(self) -> str:
        """End the worker's process group; return the tail of its stderr."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=10)
        os.close(self.report)
        self.stderr.seek(0)
        return self.stderr.read()[-200000:].decode(errors="replace")


#: The kinds of finding that fail a ``--fail-on severe`` run (the first word of the kind).
SEVERE = ("crash", "hang", "memory", "KeyboardInterrupt", "exit", "system")


class Findings:
    """The findings of a run, one reproducer file per distinct (target, kind of failure)."""

    def __init__(self, out: Path, seed: int) -> None:
        self.out = out
        self.seed = seed
        self.first: dict = {}  # (target, kind) -> (case, path)
        self.count: Counter = Counter()

    def record(self, info: dict, kind: str, detail: str) -> None:
        """Count a finding; write its reproducer if it is the first of its kind for the target."""
        key = (info["target"], kind.split(" (")[0])
        self.count[key] += 1
        if key in self.first:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        # A sanitizer's report is kept from its first line (its stack traces are long); anything
        # else (a traceback) by its end.
        starts = [
            detail.find(m) for m in ("ERROR: AddressSanitizer", "runtime error:", "Fatal Python")
        ]
        starts = [i for i in starts if i >= 0]
        detail = detail[min(starts) : min(starts) + 8000] if starts else detail[-6000:]
        path = self.out / f"finding-{self.seed}-{info['case']}.txt"
        replay = f"python tests/fuzz/fuzz_python.py --replay {self.seed}:{info['case']}"
        path.write_text(
            f"finding: {kind}\ntarget: {info['target']}\nwarnings as errors: {info['strict']}\n"
            f"call: {info['call']}\nreplay: {replay}  (add --preload for the sanitized build)\n\n"
            f"{detail}\n"
        )
        self.first[key] = (info["case"], path)

    def __len__(self) -> int:
        return sum(self.count.values())

    def failing(self, fail_on: str) -> int:
        """How many findings fail the run: all of them, or only the SEVERE kinds."""
        if fail_on == "all":
            return len(self)
        return sum(n for (_, kind), n in self.count.items() if kind.split(" ")[0] in SEVERE)

    def print(self) -> None:
        """One line per distinct finding: kind, target, how often, the reproducer."""
        print(f"findings: {len(self)} ({len(self.first)} distinct)")
        for (target, kind), (case, path) in sorted(self.first.items()):
            n = self.count[(target, kind)]
            print(f"  {kind}: {target} x{n} (first: case {case}) -> {path}")


def drive(args: argparse.Namespace) -> int:
    """Run cases in workers until the budget is spent; print counts; 1 if anything was found."""
    out = Path(args.out)
    for stale in out.glob("finding-*.txt"):  # the findings of an earlier run
        stale.unlink()
    deadline = time.monotonic() + args.seconds
    first, last = args.start, args.start + args.cases
    outcomes: Counter = Counter()
    per_target: Counter = Counter()
    findings = Findings(out, args.seed)
    case = first
    t0 = time.monotonic()
    while case < last and time.monotonic() < deadline:
        proc = Worker(args, case, last)
        current: Optional[dict] = None
        started = 0.0
        interrupted_at: Optional[float] = None
        buffer = ""
        while True:
            now = time.monotonic()
            if current is None and now >= deadline:
                proc.kill()
                break
            ready, _, _ = select.select([proc.report], [], [], 0.05)
            if ready:
                chunk = os.read(proc.report, 65536).decode(errors="replace")
                if not chunk:  # the worker exited, or closed its report after its last case
                    if current is None:  # let it end by itself: killed, it would not be 0
                        with contextlib.suppress(subprocess.TimeoutExpired):
                            proc.proc.wait(timeout=10)
                    err = proc.kill()
                    if current is not None:
                        kind = f"crash (exit {proc.proc.returncode})"
                        findings.record(current, kind, err)
                        outcomes["finding:crash"] += 1
                        case = current["case"] + 1
                    else:
                        case = last if proc.proc.returncode == 0 else case
                        if proc.proc.returncode != 0:
                            print(err[-3000:], file=sys.stderr)
                            return 3  # the worker could not start: not a finding, an error
                    break
                buffer += chunk
                *lines, buffer = buffer.split("\n")
                for line in lines:
                    msg = json.loads(line)
                    if "start" in msg:
                        current, started, interrupted_at = msg["start"], time.monotonic(), None
                    else:
                        end = msg["end"]
                        assert current is not None
                        outcomes[end["outcome"]] += 1
                        per_target[current["target"]] += 1
                        if end["outcome"].startswith("finding:"):
                            findings.record(current, end["outcome"][8:], end["detail"])
                        case = current["case"] + 1
                        current = None
                continue
            if current is None:
                continue
            if _rss_mb(proc.pid) > args.max_rss_mb:
                err = proc.kill()
                kind = f"memory (resident set beyond {args.max_rss_mb} MB)"
                findings.record(current, kind, err)
                outcomes["finding:memory"] += 1
                case = current["case"] + 1
                break
            if interrupted_at is None and now - started > args.timeout:
                os.kill(proc.pid, signal.SIGINT)  # Ctrl-C: must raise within the grace period
                interrupted_at = now
            elif interrupted_at is not None and now - interrupted_at > args.grace:
                err = proc.kill()
                kind = (
                    f"hang (no KeyboardInterrupt {args.grace} s after SIGINT at {args.timeout} s)"
                )
                findings.record(current, kind, err)
                outcomes["finding:hang"] += 1
                case = current["case"] + 1
                break
    elapsed = time.monotonic() - t0
    total = sum(outcomes.values())
    print(
        f"fuzz_python: seed {args.seed}, {total} cases in {elapsed:.0f} s, "
        f"{len(per_target)} targets called"
    )
    for outcome, n in sorted(outcomes.items()):
        print(f"  {outcome:40s} {n}")
    findings.print()
    failing = findings.failing(args.fail_on)
    if args.fail_on == "severe":
        print(f"failing (--fail-on severe: {', '.join(SEVERE)}): {failing}")
    return 1 if failing else 0


def replay(args: argparse.Namespace) -> int:
    """Run one case in this process, print the call and what happened (no watchdog)."""
    seed, case = (int(x) for x in args.replay.split(":"))
    if args.preload and "LD_PRELOAD" not in os.environ:
        os.environ["LD_PRELOAD"] = args.preload
        os.execv(sys.executable, [sys.executable, *sys.argv])
    worker(seed, case, case + 1, sys.stdout)
    return 0


def main(argv: Optional[list] = None) -> int:
    """The command line: drive a fuzzing run, replay one case, or (internally) be a worker."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=60.0, help="time budget (default: 60)")
    p.add_argument("--cases", type=int, default=10**9, help="case budget (default: unbounded)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--start", type=int, default=0, help="first case number (default: 0)")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds before SIGINT")
    p.add_argument("--grace", type=float, default=2.0, help="seconds for KeyboardInterrupt")
    p.add_argument("--max-rss-mb", type=float, default=4096.0)
    p.add_argument("--out", default="build/fuzz-python", help="where findings are written")
    p.add_argument("--preload", default="", help="LD_PRELOAD for the workers (sanitizers)")
    p.add_argument(
        "--fail-on",
        choices=("all", "severe"),
        default="all",
        help="exit 1 on every finding (all) or on crashes, hangs, memory, stray "
        "KeyboardInterrupts and CLI exit codes only (severe)",
    )
    p.add_argument("--replay", default=None, metavar="SEED:CASE")
    p.add_argument("--list", action="store_true", help="print the targets and exit")
    p.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        seed, start, stop, fd = (int(x) for x in args.worker.split(":"))
        with os.fdopen(fd, "w") as report:
            worker(seed, start, stop, report)
        return 0
    if args.replay:
        return replay(args)
    if args.list:
        import auvtrack

        for t in discover(auvtrack):
            print(f"{t.kind:8s} {t.name}({', '.join(p.name for p in t.params)})")
        return 0
    return drive(args)


if __name__ == "__main__":
    sys.exit(main())
