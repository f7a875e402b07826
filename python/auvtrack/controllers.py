"""The dynamic level: the built-in controllers (implemented in C++) and your own.

Built-in (the registry of ``auvtrack/registry.hpp``; ``ALL`` maps their short names to classes):

- ``HierarchicalAdaptive``: Controller 1+ (eqs. 12, 13, 20, 22, 27).
- ``HierarchicalRise``: Controller 2+ (eqs. 12, 13, 28, 29).
- ``EulerAdaptive``: Controller 1, the Euler-angle adaptive baseline.
- ``EulerRise``: Controller 2, the Euler-angle RISE baseline.

All share ``step(t, state, reference, dt) -> u``, ``reset()``, ``fault``, ``internal_state`` and
read-only gains (``GAINS`` lists a class's gain keywords; an unknown one raises ValueError).

Your own controller, in Python: subclass ``Controller`` and implement ``step`` (and ``reset`` if it
has state). At native speed without writing C++: a ``numba.cfunc`` or a ctypes function with the C
ABI of ``auvtrack/c_abi.h``, wrapped in ``CFunction``. Both run in ``simulate``,
``simulate_batch``, scenario files and ``auvtrack montecarlo`` (the *Controllers* page of
the documentation).
"""

from __future__ import annotations

import ctypes
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

from . import _core
from ._core.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise

#: Size of the input array of the C ABI (t, R, p, V, R_d, p_d, v_d, w_d, v_d', w_d', dt).
C_INPUT_SIZE = 44
#: Largest state buffer of a C-ABI controller.
C_MAX_STATE = 64

#: The C-ABI signature as a ctypes function type:
#: ``int32 step(const double* input, double* state, double* u, void* user_data)``.
CFUNCTYPE = ctypes.CFUNCTYPE(
    ctypes.c_int32,
    ctypes.POINTER(ctypes.c_double),
    ctypes.POINTER(ctypes.c_double),
    ctypes.POINTER(ctypes.c_double),
    ctypes.c_void_p,
)


def _registry() -> dict[str, type]:
    classes = {}
    for key, name in _core.controllers.REGISTRY:
        classes[key] = getattr(_core.controllers, name)
    return classes


ALL: dict[str, type] = _registry()
"""The short names of the built-in controllers (the paper's "1+", "2+", "1", "2", and the
baselines "pid", "computed_torque"), mapped to their classes, in registry order
(``auvtrack/registry.hpp``)."""

# Every registered controller is importable from here (auvtrack.controllers.PidSE3, ...), so that
# a new built-in needs no edit of this module.
globals().update({cls.__name__: cls for cls in ALL.values()})


class Controller:
    """Base class of a controller written in Python.

    Subclass it and implement ``step(t, state, reference, dt) -> u`` (u: 6 floats, body-frame
    force in N and torque in N m) and, if the controller has internal state, ``reset()``, which
    every run calls first. It runs in the C++ loops of ``simulate``, ``simulate_batch``
    (each call takes the GIL, so batch runs of Python controllers are serialised), scenario
    files (``[controller] type = "python"``) and ``auvtrack montecarlo``. An exception raised
    in ``step`` stops the run and is raised again by the call that ran it.
    """

    def step(self, t: float, state: _core.State, reference: Any, dt: float) -> npt.ArrayLike:
        """The control input u (6,) at time t; dt is the control period, s.

        Raises
        ------
        NotImplementedError
            Always, here: a subclass implements it (the base class is abstract).
        """
        raise NotImplementedError(
            f"{type(self).__name__} must implement step(t, state, reference, dt)"
        )

    def reset(self) -> None:
        """Restores the initial internal state (nothing to do for a stateless controller)."""


def _address(fn: Any) -> int:
    if isinstance(fn, (int, np.integer)) and not isinstance(fn, bool):
        return int(fn)
    address = getattr(fn, "address", None)  # numba.cfunc
    if isinstance(address, int):
        return address
    if isinstance(fn, ctypes._CFuncPtr):  # type: ignore[attr-defined]
        value = ctypes.cast(fn, ctypes.c_void_p).value
        return int(value or 0)
    raise ValueError(
        "fn must be a numba.cfunc, a ctypes function pointer (e.g. auvtrack.controllers."
        f"CFUNCTYPE(f)) or an int address, got {type(fn).__name__}"
    )


class CFunction:
    """A controller with the C ABI of ``auvtrack/c_abi.h``, called by the C++ loops without the GIL.

    Parameters
    ----------
    fn : numba.cfunc, ctypes function pointer or int
        ``int32 step(const double* input, double* state, double* u, void* user_data)``, e.g. a
        ``numba.cfunc("int32(CPointer(float64), CPointer(float64), CPointer(float64), voidptr)")``.
        ``input`` holds ``C_INPUT_SIZE`` = 44 doubles: t, R (row-major), p, V, R_d, p_d, v_d,
        w_d, v_d', w_d', dt. It returns 0, or a fault code (see the *Controllers* page).
    state_size : int
        Doubles of internal state (0 to ``C_MAX_STATE`` = 64); the loops commit the state only
        when a step succeeds.
    initial_state : array-like, optional
        The state after ``reset()`` (zeros if omitted).
    user_data : int
        A pointer passed through to ``fn`` untouched (0 if omitted).
    """

    def __init__(
        self,
        fn: Any,
        state_size: int = 0,
        initial_state: Optional[npt.ArrayLike] = None,
        user_data: int = 0,
    ) -> None:
        self.fn = fn
        self._handle = _core.controllers._UserController.from_address(
            _address(fn), int(state_size), initial_state, int(user_data), fn
        )

    def step(self, t: float, state: _core.State, reference: Any, dt: float) -> np.ndarray:
        """One step (outside a loop), like the built-ins' ``step``."""
        return np.asarray(self._handle.step(t, state, reference, dt))

    def reset(self) -> None:
        """Restores the initial state."""
        self._handle.reset()

    @property
    def internal_state(self) -> np.ndarray:
        """The state buffer (state_size,)."""
        return np.asarray(self._handle.internal_state)

    @property
    def fault(self) -> str:
        """The fault of the last step ('none' when it succeeded)."""
        return str(self._handle.fault)


AnyController = Union[
    HierarchicalAdaptive, HierarchicalRise, EulerAdaptive, EulerRise, Controller, CFunction
]
"""Anything ``simulate`` accepts as a controller (for annotations)."""

_BUILTIN = tuple(ALL.values())


def describe_allowed() -> str:
    """The controllers ``simulate`` accepts, for error messages."""
    names = ", ".join(f"{cls.__name__} ({key})" for key, cls in ALL.items())
    return (
        f"one of auvtrack.controllers ({names}), a subclass of auvtrack.controllers.Controller, "
        "or an auvtrack.controllers.CFunction"
    )


def _builtin_base(obj: Any) -> Optional[type]:
    for cls in _BUILTIN:
        if isinstance(obj, cls):
            return cls
    return None


def native(obj: Any, where: str = "controller") -> Any:
    """The object the C++ loops run for a controller.

    A built-in runs as itself. A Python subclass of a built-in that overrides ``step`` or
    ``reset`` runs through Python (its override, never the C++ base silently); one that
    overrides neither runs as the built-in. A ``Controller`` runs through Python with the GIL
    taken for each call; a ``CFunction`` as its C function, without the GIL.

    Raises
    ------
    ValueError
        For anything else, naming what is allowed.
    """
    base = _builtin_base(obj)
    if base is not None:
        cls = type(obj)
        same = all(getattr(cls, m) is getattr(base, m) for m in ("step", "reset"))
        if cls is base or same:
            return obj
        return _core.controllers._UserController.from_python(obj)
    if isinstance(obj, Controller):
        if type(obj).step is Controller.step:
            raise ValueError(
                f"{where}: {type(obj).__name__} must implement step(t, state, reference, dt)"
            )
        return _core.controllers._UserController.from_python(obj)
    if isinstance(obj, CFunction):
        return obj._handle
    raise ValueError(f"{where} must be {describe_allowed()}, got {type(obj).__name__}")


def gains_error(cls: type, gains: dict) -> Optional[str]:
    """The message for keyword gains that ``cls`` does not accept (None when all are known)."""
    allowed = getattr(cls, "GAINS", None)
    if allowed is None:
        return None
    unknown = sorted(k for k in gains if k not in allowed)
    if not unknown:
        return None
    names = ", ".join(repr(k) for k in unknown)
    return f"unknown gain {names}; the allowed gains are {', '.join(allowed)}"


__all__ = [
    "ALL",
    "C_INPUT_SIZE",
    "C_MAX_STATE",
    "CFUNCTYPE",
    "AnyController",
    "CFunction",
    "Controller",
    "EulerAdaptive",
    "EulerRise",
    "HierarchicalAdaptive",
    "HierarchicalRise",
    "native",
]
