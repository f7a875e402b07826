"""Which per-sample quantities a run records: the ``fields=`` of simulate and simulate_batch.

By default every sample holds the nine quantities of :data:`FIELDS` (39 float64). A run that
needs fewer asks for them by name; the C++ loop then writes only those arrays (and skips the
rotation error's atan2 when it is not asked for), which saves memory and time when many samples
are kept. ``t`` is always recorded. A quantity left out is a :class:`NotRecorded` placeholder in
the result: any use of it raises ``AttributeError`` naming the field and the argument that would
record it.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, NoReturn, Optional

from . import _core

__all__ = ["FIELDS", "NotRecorded"]

#: The recorded quantities, in the order of the result's attributes (the core's kSampleFields).
FIELDS: tuple[str, ...] = tuple(name for name, _ in _core._SAMPLE_FIELDS)
# float64 per sample of each quantity, from the core's table (sample_arrays.hpp, kSampleFields).
_WIDTHS: dict[str, int] = dict(_core._SAMPLE_FIELDS)


class NotRecorded:
    """Stands for a quantity that the run did not record (``fields=`` left it out).

    It is not an array: indexing it, converting it (``np.asarray``), taking its length, shape or
    any attribute, iterating over it or computing with it raises ``AttributeError`` that says
    which field is missing and how to record it. ``bool(x)`` is False, so
    ``isinstance(result.p, NotRecorded)`` or ``"p" in result.fields`` tell before use.
    """

    __slots__ = ("name",)

    def __init__(self, name: str):
        object.__setattr__(self, "name", name)

    def _fail(self, *_: Any, **__: Any) -> NoReturn:
        name = object.__getattribute__(self, "name")
        raise AttributeError(
            f"{name} was not recorded: this run's fields= left it out; pass fields=None (every "
            f"quantity) or include {name!r}"
        )

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__") and attr.endswith("__"):
            raise AttributeError(attr)  # protocols probed by numpy, copy, pickle: absent
        self._fail()

    def __repr__(self) -> str:
        return f"NotRecorded({object.__getattribute__(self, 'name')!r})"

    def __bool__(self) -> bool:
        return False

    def __eq__(self, other: object) -> bool:
        return isinstance(other, NotRecorded) and other.name == self.name

    def __hash__(self) -> int:
        return hash(("NotRecorded", self.name))

    def __reduce__(self) -> tuple:
        return (NotRecorded, (self.name,))

    __array__ = __getitem__ = __len__ = __iter__ = _fail
    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = _fail
    __truediv__ = __rtruediv__ = __neg__ = __abs__ = __pow__ = __matmul__ = __rmatmul__ = _fail
    __lt__ = __le__ = __gt__ = __ge__ = __float__ = __int__ = _fail


def fields_arg(
    fields: Optional[Any], name: str = "fields", allowed: tuple[str, ...] = FIELDS
) -> tuple[str, ...]:
    """The recorded names, in the order of ``allowed`` (:data:`FIELDS` unless given, e.g. a
    scenario run's :attr:`auvtrack.scenario.ScenarioResult.ARRAYS`), for a ``fields=`` argument
    (None: all of them). ``t`` is always recorded.

    Raises
    ------
    ValueError
        ``fields`` is neither None, a name nor an iterable of names of ``allowed``.
    """
    if fields is None:
        return allowed
    if isinstance(fields, str):
        fields = (fields,)
    if not isinstance(fields, Iterable):
        raise ValueError(
            f"{name} must be None or names from {allowed}, got {type(fields).__name__}"
        )
    asked = tuple(fields)
    for x in asked:
        if not isinstance(x, str) or x not in allowed:
            raise ValueError(f"{name} entries must be among {allowed}, got {x!r}")
    return tuple(f for f in allowed if f == "t" or f in asked)


def sample_bytes(fields: tuple[str, ...]) -> int:
    """Bytes of one recorded sample of these fields (float64)."""
    return 8 * sum(_WIDTHS[f] for f in fields)


def placeholders(
    fields: tuple[str, ...], allowed: tuple[str, ...] = FIELDS
) -> dict[str, NotRecorded]:
    """A :class:`NotRecorded` for each quantity of ``allowed`` (:data:`FIELDS` unless given)
    not in ``fields``."""
    return {f: NotRecorded(f) for f in allowed if f not in fields}
