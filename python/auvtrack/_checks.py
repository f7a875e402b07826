"""Argument checks of the Python entry points: a TypeError that names the function and argument.

The public helpers that take a result object, a scenario, rows or a mapping of runs check the
argument's class (or, for result objects, the attributes they read) first, so that a number or
a string passed by mistake gives ``TypeError("<function>: <argument> must be <what is allowed>,
got float")`` instead of an AttributeError or IndexError from deep inside (the robustness page,
section 1).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Union

__all__: list[str] = []

_Types = Union[type, tuple[type, ...]]

#: What the metrics read from a run: SimulationResult and ScenarioResult both have these.
RESULT_ATTRS = ("t", "position_error", "rotation_error", "diverged")
RESULT = "a SimulationResult or ScenarioResult"


def type_name(value: Any) -> str:
    """The class name used in the messages (``float``, ``str``, ``NoneType``)."""
    return type(value).__name__


def require(value: Any, types: _Types, *, func: str, arg: str, allowed: str) -> None:
    """Raises TypeError unless ``isinstance(value, types)``."""
    if not isinstance(value, types):
        raise TypeError(f"{func}: {arg} must be {allowed}, got {type_name(value)}")


def require_attrs(
    value: Any, attrs: Sequence[str], *, func: str, arg: str, allowed: str = RESULT
) -> None:
    """Raises TypeError unless ``value`` has every attribute of ``attrs`` (duck typing, so that
    any object with a run's arrays is accepted, as the metrics accept it)."""
    if isinstance(value, (str, bytes, int, float, complex)) or not all(
        hasattr(value, a) for a in attrs
    ):
        missing = [a for a in attrs if not hasattr(value, a)]
        what = f" (with {', '.join(attrs)})" if missing else ""
        raise TypeError(f"{func}: {arg} must be {allowed}{what}, got {type_name(value)}")


def require_result(value: Any, *, func: str, arg: str = "result") -> None:
    """Raises TypeError unless ``value`` looks like a run (:data:`RESULT_ATTRS`)."""
    require_attrs(value, RESULT_ATTRS, func=func, arg=arg)


def require_mapping(value: Any, *, func: str, arg: str, allowed: str = "a mapping") -> None:
    """Raises TypeError unless ``value`` is a :class:`~collections.abc.Mapping`."""
    require(value, Mapping, func=func, arg=arg, allowed=allowed)


def require_results(value: Any, *, func: str, arg: str = "results") -> None:
    """Raises TypeError unless ``value`` maps ``(controller, trajectory)`` pairs to runs."""
    allowed = f"a mapping of (controller, trajectory) to {RESULT}"
    require(value, Mapping, func=func, arg=arg, allowed=allowed)
    for key, res in value.items():
        if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(k, str) for k in key)):
            raise TypeError(f"{func}: {arg} must be {allowed}, got the key {key!r}")
        require_result(res, func=func, arg=f"{arg}[{key!r}]")


def require_rows(value: Any, *, func: str, arg: str = "rows") -> None:
    """Raises TypeError unless ``value`` is a sequence (list, tuple) of mappings."""
    allowed = "a sequence of mappings (one per run)"
    if isinstance(value, (str, bytes, bytearray)) or not isinstance(value, Sequence):
        raise TypeError(f"{func}: {arg} must be {allowed}, got {type_name(value)}")
    for i, row in enumerate(value):
        if not isinstance(row, Mapping):
            raise TypeError(f"{func}: {arg}[{i}] must be a mapping, got {type_name(row)}")


def require_scenario(
    value: Any, *, func: str, arg: str = "sc", attrs: Sequence[str] = ("name", "data")
) -> None:
    """Raises TypeError unless ``value`` looks like a :class:`auvtrack.scenario.Scenario` (has
    the attributes ``attrs`` the caller reads)."""
    require_attrs(value, attrs, func=func, arg=arg, allowed="a Scenario")


def require_keys(value: Mapping[Any, Any], keys: Sequence[Any], *, func: str, arg: str) -> None:
    """Raises ValueError naming the keys of ``keys`` that the mapping ``value`` lacks."""
    missing = [k for k in keys if k not in value]
    if missing:
        raise ValueError(f"{func}: {arg} lacks {', '.join(repr(k) for k in missing)}")


def require_tables(value: Any, order: Any, *, func: str, arg: str) -> None:
    """Raises TypeError unless ``value`` maps names to sequences of mappings (rows) and ``order``
    is a sequence of names; ValueError if a name of ``order`` is not in ``value``."""
    require(value, Mapping, func=func, arg=arg, allowed="a mapping of name to rows")
    for name, rows in value.items():
        require_rows(rows, func=func, arg=f"{arg}[{name!r}]")
    if order is not None:
        if isinstance(order, (str, bytes)) or not isinstance(order, Sequence):
            raise TypeError(
                f"{func}: order must be a sequence of names (str), got {type_name(order)}"
            )
        require_keys(value, list(order), func=func, arg=arg)


def require_comparison(value: Any, *, func: str, arg: str = "result") -> None:
    """Raises TypeError unless ``value`` is a :class:`auvtrack.compare.ComparisonResult`."""
    from .compare import ComparisonResult

    require(
        value,
        ComparisonResult,
        func=func,
        arg=arg,
        allowed="a ComparisonResult (from auvtrack.compare.run)",
    )


def real_array(value: Any, name: str) -> Any:
    """``value`` as a float64 array, refusing with a ValueError naming ``name`` what a cast
    would change or could not do: complex (the imaginary part would be dropped with a
    ComplexWarning), bool, strings, objects, ragged lists, a longdouble beyond float64."""
    import numpy as np

    try:
        a = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as e:  # ragged lists, ints beyond int64
        raise ValueError(f"{name} must be an array of real numbers: {e}") from None
    if a.dtype.kind not in "iuf":
        raise ValueError(
            f"{name} must hold real numbers (an integer or floating dtype), got dtype {a.dtype}"
        )
    beyond = f"{name} holds values beyond the float64 range"
    with np.errstate(over="raise"):
        try:
            out = a.astype(float, copy=False)
        except FloatingPointError:  # a longdouble beyond float64
            raise ValueError(beyond) from None
    # numpy < 1.24 casts a longdouble without the overflow check: the same test by hand.
    if a.dtype.kind == "f" and a.dtype.itemsize > 8 and (np.isinf(out) & np.isfinite(a)).any():
        raise ValueError(beyond)
    return out
