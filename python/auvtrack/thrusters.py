"""Thrusters: allocation of the body-frame wrench u to N thruster forces, saturation, dynamics.

The C++ classes (``auvtrack/thrusters.hpp``) have a fixed thruster count; the binding offers
N = 6 (``Thrusters6``) and N = 8 (``Thrusters8``), and :func:`make_thrusters` picks the class
from the shape of the allocation matrix.

- ``u = B f`` with column i of B equal to ``(d_i, r_i x d_i)`` (:func:`allocation_from_geometry`);
- minimum-norm allocation ``f = B^+ u``, ``B^+ = B^T (B B^T)^-1`` (precomputed);
- saturation per thruster: ``"clip"`` (each force clamped), ``"scale"`` (one factor for all,
  which keeps the wrench direction) or ``"none"``;
- optional first-order thruster dynamics ``T f' = f_s - f``, integrated exactly over a step.
"""

from __future__ import annotations

from typing import Optional, Union

import numpy as np
import numpy.typing as npt

from . import _checks
from ._core.thrusters import Thrusters6, Thrusters8

__all__ = [
    "SUPPORTED_COUNTS",
    "Thrusters",
    "Thrusters6",
    "Thrusters8",
    "allocation_from_geometry",
    "direct",
    "make_thrusters",
    "with_limits",
]

Thrusters = Union[Thrusters6, Thrusters8]
"""Either thruster class."""

SUPPORTED_COUNTS: dict[int, type[Thrusters]] = {6: Thrusters6, 8: Thrusters8}
"""Thruster counts the Python binding is compiled for (C++ users can pick any N >= 6)."""


def allocation_from_geometry(positions: npt.ArrayLike, directions: npt.ArrayLike) -> np.ndarray:
    """The allocation matrix B (6, N) of thrusters at ``positions`` pushing along ``directions``.

    Parameters
    ----------
    positions : array_like (N, 3)
        Thruster positions in the body frame, m (relative to the body origin, the centre of
        gravity in auvtrack's models).
    directions : array_like (N, 3)
        Thrust directions in the body frame (normalised here; a positive force pushes the
        vehicle along the direction).

    Returns
    -------
    ndarray (6, N)
        Column i is ``(d_i, r_i x d_i)`` with ``d_i`` the unit direction.

    Raises
    ------
    ValueError
        For wrong shapes, non-finite values (also a longdouble beyond float64), arrays that
        are not real numbers, or a zero direction (naming the argument).
    """
    r = _checks.real_array(positions, "positions")
    d = _checks.real_array(directions, "directions")
    if r.ndim != 2 or r.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {r.shape}")
    if d.shape != r.shape:
        raise ValueError(f"directions must have the shape of positions {r.shape}, got {d.shape}")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(d))):
        raise ValueError("positions and directions must be finite")
    norms = np.linalg.norm(d, axis=1)
    if np.any(norms <= 0.0):
        raise ValueError(f"directions must be non-zero, but row {int(np.argmin(norms))} is zero")
    d = d / norms[:, None]
    return np.vstack([d.T, np.cross(r, d).T])


def make_thrusters(
    allocation: npt.ArrayLike,
    f_min: npt.ArrayLike = -np.inf,
    f_max: npt.ArrayLike = np.inf,
    saturation: str = "scale",
    time_constant: float = 0.0,
) -> Thrusters:
    """Builds the thrusters of allocation matrix ``allocation`` (6, N).

    N is one of :data:`SUPPORTED_COUNTS`.

    Parameters
    ----------
    allocation : array_like (6, N)
        The allocation matrix B (rank 6).
    f_min, f_max : float or array_like (N,)
        Thrust limits, N, with f_min <= 0 <= f_max (``-inf``/``inf``: no limit).
    saturation : {"scale", "clip", "none"}
        How the limits are enforced.
    time_constant : float
        First-order thruster lag, s (0: none).

    Raises
    ------
    ValueError
        For an unsupported N, a wrong shape, rank < 6, inconsistent limits, or arrays that are
        not real numbers (complex, bool, strings; naming the argument).
    """
    B = _checks.real_array(allocation, "allocation")
    if B.ndim != 2 or B.shape[0] != 6:
        raise ValueError(f"allocation must have shape (6, N), got {B.shape}")
    cls = SUPPORTED_COUNTS.get(B.shape[1])
    if cls is None:
        raise ValueError(
            f"allocation has {B.shape[1]} thrusters; the Python binding supports N in "
            f"{sorted(SUPPORTED_COUNTS)} (other counts: use the C++ template Thrusters<S, N>)"
        )
    return cls(B, _limit(f_min, "f_min"), _limit(f_max, "f_max"), saturation, float(time_constant))


def _limit(x: npt.ArrayLike, name: str) -> float | npt.NDArray[np.float64]:
    a = _checks.real_array(x, name)
    return float(a) if a.ndim == 0 else a


def direct(limit: Optional[float] = None, saturation: str = "scale") -> Thrusters6:
    """No thrusters: the wrench is applied as commanded (B = I), optionally limited per axis.

    Parameters
    ----------
    limit : float or array_like (6,), optional
        Per-axis bound on |u_i| (N, N m); none if omitted.
    saturation : {"scale", "clip", "none"}

    Raises
    ------
    ValueError
        If ``limit`` is not a real number or an array of six (complex, bool, strings; naming
        the argument), or the limits or ``saturation`` are invalid.
    """
    if limit is None:
        return Thrusters6(np.eye(6), -np.inf, np.inf, "none", 0.0)
    lim_in = _checks.real_array(limit, "limit")
    try:
        lim = np.broadcast_to(lim_in, (6,)).copy()
    except ValueError:
        raise ValueError(
            f"limit must be a number or an array of 6 per-axis bounds, got shape {lim_in.shape}"
        ) from None
    return Thrusters6(np.eye(6), -lim, lim, saturation, 0.0)


def with_limits(
    thrusters: Thrusters,
    f_min: npt.ArrayLike | None = None,
    f_max: npt.ArrayLike | None = None,
    saturation: str | None = None,
    time_constant: float | None = None,
) -> Thrusters:
    """A copy of ``thrusters`` with some settings replaced (None keeps the current one).

    Raises
    ------
    TypeError
        If ``thrusters`` is not a Thrusters6 or Thrusters8.
    ValueError
        See :func:`make_thrusters`.
    """
    _checks.require(
        thrusters,
        (Thrusters6, Thrusters8),
        func="with_limits",
        arg="thrusters",
        allowed="a Thrusters6 or Thrusters8",
    )
    return make_thrusters(
        thrusters.allocation,
        thrusters.f_min if f_min is None else f_min,
        thrusters.f_max if f_max is None else f_max,
        thrusters.saturation if saturation is None else saturation,
        thrusters.time_constant if time_constant is None else time_constant,
    )
