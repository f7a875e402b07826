"""The controllers of a comparison: built-ins by name, your own by ``module:Name``, with gains.

A specification is ``NAME`` or ``NAME,key=value,key=value``:

- ``NAME`` a key of :data:`auvtrack.controllers.ALL` (``1+``, ``2+``, ``1``, ``2``, ``pid``,
  ``computed_torque``). The paper's four controllers get the paper's gains (Section 5.1,
  :data:`auvtrack.paper_values.PAPER_GAINS`), the other built-ins their defaults; the given
  gains replace them. ``computed_torque`` gets the condition's nominal vehicle as its model
  unless ``vehicle`` is given (the plant may differ from it: model mismatch).
- ``package.module:Name`` (importable from the current directory or ``PYTHONPATH``), where
  ``Name`` is a subclass of :class:`auvtrack.controllers.Controller` (``Name(**gains)`` for each
  run), a ``numba.cfunc`` or ctypes function with the C ABI (wrapped in
  :class:`auvtrack.controllers.CFunction` with ``state_size`` and the other gains as its
  arguments), or a function returning a fresh controller (``Name(**gains)``).

Values are parsed as Python literals (numbers, lists, strings, True/False); anything else is a
string. A label (``label=NAME``) names the controller in the report (default: the name).
"""

from __future__ import annotations

import ast
import importlib
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

from . import controllers as _controllers
from . import paper_values as pv

__all__ = ["ControllerSpec", "parse", "parse_all"]


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of a comparison.

    Attributes
    ----------
    label : str
        Its name in the report (unique within a comparison).
    spec : str
        What was given (``1+``, ``pkg.mod:MyController,kp=2``).
    kind : str
        ``"builtin"``, ``"python"`` (a Controller subclass or a factory) or ``"cfunc"``.
    gains : dict
        The constructor arguments (for the paper's controllers, the paper's gains with the given
        ones replacing them).
    native : bool
        Whether it runs without the GIL (built-ins and C functions), so that many runs of it go
        through ``simulate_batch`` at once.
    """

    label: str
    spec: str
    kind: str
    gains: dict
    native: bool
    _factory: Callable[..., Any] = field(repr=False, compare=False)

    def make(self, vehicle: Any = None) -> Any:
        """A fresh controller; ``vehicle`` (the condition's nominal vehicle) is the model of
        ``computed_torque`` when its gains name none.

        Raises
        ------
        ValueError
            For gains the controller refuses (naming the controller).
        """
        gains = dict(self.gains)
        if self.kind == "builtin" and "vehicle" in getattr(_builtin_class(self.spec), "GAINS", ()):
            gains.setdefault("vehicle", vehicle)
        try:
            return self._factory(**gains)
        except (TypeError, ValueError) as e:
            raise ValueError(f"controller {self.label!r}: {e}") from None


def _builtin_class(spec: str) -> type:
    return _controllers.ALL[spec.split(",", 1)[0]]


def _value(text: str) -> Any:
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def _import(path: str) -> Any:
    module_name, _, name = path.partition(":")
    if not module_name or not name:
        raise ValueError(f"{path!r}: expected package.module:Name")
    if os.getcwd() not in sys.path and "" not in sys.path:
        sys.path.insert(0, os.getcwd())  # a user's module next to where the command runs
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise ValueError(f"{path!r}: cannot import {module_name!r} ({e})") from None
    try:
        return getattr(module, name)
    except AttributeError:
        raise ValueError(f"{path!r}: module {module_name!r} has no {name!r}") from None


def _is_cfunc(obj: Any) -> bool:
    import ctypes

    return isinstance(getattr(obj, "address", None), int) or isinstance(
        obj,
        ctypes._CFuncPtr,  # type: ignore[attr-defined]
    )


def parse(text: str, gains: Optional[Mapping[str, Any]] = None) -> ControllerSpec:
    """Parses one specification (``NAME`` or ``NAME,key=value,...``; see the module).

    Parameters
    ----------
    text : str
    gains : mapping, optional
        More gains (from Python), applied after those of ``text``.

    Raises
    ------
    ValueError
        For an unknown controller, an unknown gain or a name that cannot be imported.
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"a controller must be a non-empty string, got {text!r}")
    head, *items = [part.strip() for part in text.split(",")]
    given: dict[str, Any] = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise ValueError(f"controller {text!r}: expected key=value, got {item!r}")
        given[key.strip()] = _value(value.strip())
    given.update(dict(gains or {}))
    label = str(given.pop("label", head.rpartition(":")[2] if ":" in head else head))
    if head in _controllers.ALL:
        cls = _controllers.ALL[head]
        unknown = _controllers.gains_error(cls, given)
        if unknown:
            raise ValueError(f"controller {text!r}: {unknown}")
        full = {**pv.PAPER_GAINS.get(head, {}), **given}
        return ControllerSpec(label, head, "builtin", full, True, cls)
    if ":" not in head:
        raise ValueError(
            f"controller {head!r}: expected a built-in ({', '.join(_controllers.ALL)}) or "
            "package.module:Name"
        )
    obj = _import(head)
    if isinstance(obj, type) and issubclass(obj, _controllers.Controller):
        return ControllerSpec(label, head, "python", given, False, obj)
    if _is_cfunc(obj):

        def make_cfunction(**kw: Any) -> Any:
            return _controllers.CFunction(obj, **kw)

        return ControllerSpec(label, head, "cfunc", given, True, make_cfunction)
    if callable(obj) and not isinstance(obj, type):
        return ControllerSpec(label, head, "python", given, False, obj)
    raise ValueError(
        f"controller {head!r}: {type(obj).__name__} is neither a subclass of "
        "auvtrack.controllers.Controller, a C-ABI function (numba.cfunc, ctypes) nor a function "
        "that returns a controller"
    )


def parse_all(items: Any) -> list[ControllerSpec]:
    """Parses a list of specifications (strings, or ``ControllerSpec`` kept as they are).

    Raises
    ------
    ValueError
        For an empty list, an invalid specification or two controllers with the same label.
    """
    if isinstance(items, (str, ControllerSpec)):
        items = [items]
    specs = [x if isinstance(x, ControllerSpec) else parse(x) for x in items]
    if not specs:
        raise ValueError("a comparison needs at least one controller")
    labels = [s.label for s in specs]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ValueError(f"controllers with the same label {dup}: give label=NAME to tell apart")
    return specs
