"""Performance metrics of a simulated run.

Every function takes a *result*: any object with the attributes of
:class:`auvtrack.SimulationResult` that are used here,

``t`` (n,)
    Sample times in seconds, increasing.
``u`` (n, 6)
    Generalised input applied from each sample on (forces in N, torques in N m).
``position_error`` (n,)
    ``|p - p_d|`` in metres.
``rotation_error`` (n,)
    Rotation angle between desired and actual attitude, in radians.
``diverged`` (bool), ``diverged_at`` (float or None)
    Whether the run was stopped because it diverged, and when. After a divergence the arrays
    hold only the samples recorded before it.

Statistics over time are taken over the recorded samples. A simulation records at a fixed
step, so the sample mean is the time average over the covered interval.

Zero and one sample: a result without a sample (a run that diverged at t = 0) is refused by
every function with a ``ValueError`` saying so (there is no statistic over no time;
:func:`auvtrack.scenario.summarize` and Monte-Carlo studies report NaN for such a run instead).
A single sample is a valid result: its statistics are that sample's values, and
:func:`control_energy` is 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple, Optional

import numpy as np
import numpy.typing as npt

from . import _checks, resources

__all__ = [
    "ErrorPair",
    "window_mask",
    "input_amplitudes",
    "rms_errors",
    "max_errors",
    "final_errors",
    "settling_time",
    "control_energy",
]


class ErrorPair(NamedTuple):
    """A position and a rotation error statistic.

    Attributes
    ----------
    position : float
        Position error statistic, in metres.
    rotation : float
        Rotation error statistic, in radians.
    """

    position: float
    rotation: float


def _real(value: Any, name: str) -> npt.NDArray[np.float64]:
    """``value`` as a float64 array, refusing what a cast would change or could not do: complex
    (the imaginary part would be dropped with a ComplexWarning), bool, strings, objects."""
    out: npt.NDArray[np.float64] = _checks.real_array(value, name)
    return out


class _Checked:
    """The arrays of a result, checked once by :func:`_checked`: every statistic of
    :func:`auvtrack.scenario.summarize` takes it in place of the result and does not check the
    arrays again (six checks of the same arrays were most of a summary's time)."""

    __slots__ = ("arrays",)

    def __init__(self, arrays: dict[str, npt.NDArray[np.float64]]) -> None:
        self.arrays = arrays


def _checked(result: Any) -> _Checked:
    """``result``'s t, u and both errors, checked as :func:`_arrays` checks them."""
    return _Checked(_arrays(result, need_u=True, need_errors=True))


def _arrays(
    result: Any, need_u: bool = False, need_errors: bool = False
) -> dict[str, npt.NDArray[np.float64]]:
    """Fetch and check the arrays of ``result``; raise ValueError naming ``result``."""
    if isinstance(result, _Checked):  # checked already, with every array
        return result.arrays
    try:
        t = _real(result.t, "result.t")
    except AttributeError:
        raise ValueError("result has no attribute 't' (expected a SimulationResult)") from None
    # The statistics allocate a few arrays of len(t) (e.g. np.diff); a huge broadcast view
    # would pass every shape check and then exhaust memory. (Up to resources.SMALL_ALLOCATION,
    # 2^18 samples, the limits are not read: a summary of a short run checks six times.)
    resources.check_memory(4.0 * 8.0 * t.size, f"result.t of {t.size} samples")
    if t.ndim != 1:
        raise ValueError(f"result.t must be a non-empty 1-D array, got shape {t.shape}")
    if t.size == 0:
        # A run that diverged at t = 0 records nothing; no statistic over time exists.
        raise ValueError(
            "result holds no sample (result.t is empty: the run diverged at t = 0); "
            "result.t must be a non-empty 1-D array"
        )
    if not np.all(np.isfinite(t)):
        raise ValueError("result.t contains non-finite values")
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise ValueError("result.t must be strictly increasing")
    out = {"t": t}
    if need_u:
        try:
            u = _real(result.u, "result.u")
        except AttributeError:
            raise ValueError("result has no attribute 'u' (expected a SimulationResult)") from None
        if u.ndim != 2 or u.shape != (t.size, 6):
            raise ValueError(f"result.u must have shape ({t.size}, 6), got {u.shape}")
        out["u"] = u
    if need_errors:
        for name in ("position_error", "rotation_error"):
            try:
                e = _real(getattr(result, name), f"result.{name}")
            except AttributeError:
                raise ValueError(
                    f"result has no attribute {name!r} (expected a SimulationResult)"
                ) from None
            if e.shape != t.shape:
                raise ValueError(f"result.{name} must have shape {t.shape}, got {e.shape}")
            out[name] = e
    return out


def _check_window(window: Sequence[float] | None) -> Optional[tuple[float, float]]:
    if window is None:
        return None
    try:
        t0, t1 = window
        t0, t1 = float(t0), float(t1)
    except (TypeError, ValueError):
        raise ValueError(
            f"window must be None or a pair (t0, t1) of numbers, got {window!r}"
        ) from None
    if not (math.isfinite(t0) and math.isfinite(t1)):
        raise ValueError(f"window must be finite, got {window!r}")
    if t1 < t0:
        raise ValueError(f"window must satisfy t0 <= t1, got {window!r}")
    return t0, t1


def window_mask(t: npt.ArrayLike, window: Sequence[float] | None = None) -> np.ndarray:
    """Select the samples of a time vector that lie in a closed window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times in seconds.
    window : tuple of float, optional
        ``(t0, t1)`` with ``t0 <= t1``; samples with ``t0 <= t <= t1`` are selected. ``None``
        selects every sample.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
        The selection.

    Raises
    ------
    ValueError
        If ``window`` is not a finite, ordered pair, or selects no sample.
    """
    t = np.asarray(t, dtype=float)
    w = _check_window(window)
    if w is None:
        return np.ones(t.shape, dtype=bool)
    mask = (t >= w[0]) & (t <= w[1])
    if not np.any(mask):
        span = f"[{t.min():g}, {t.max():g}] s" if t.size else "no samples"
        raise ValueError(f"window {window!r} contains no sample (the result covers {span})")
    return mask


def _windowed(
    a: dict[str, npt.NDArray[np.float64]], window: Sequence[float] | None, *names: str
) -> list[npt.NDArray[np.float64]]:
    """The samples of ``a[name]`` for each name within ``window`` (:func:`window_mask`), as
    C-contiguous arrays: the same arrays as indexing with the mask, without that copy when the
    window is the whole run (an array that is C-contiguous already is returned as it is)."""
    if window is None:
        return [np.ascontiguousarray(a[n]) for n in names]
    mask = window_mask(a["t"], window)
    return [a[n][mask] for n in names]


def _column_max(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``x.max(axis=0)`` of an (n, k) array, along contiguous rows of its transpose: the same
    numbers (a maximum does not depend on the order), several times faster for a narrow x."""
    return np.ascontiguousarray(x.T).max(axis=1)


def input_amplitudes(
    result: Any, window: Sequence[float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Maximal and average amplitudes of the six input components.

    These are the statistics of the paper's Tables 1-4: ``max_t |u_i(t)|`` and
    ``mean_t |u_i(t)|`` over the samples with ``t0 <= t <= t1``.

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t`` and ``u``).
    window : tuple of float, optional
        ``(t0, t1)`` in seconds, both ends included. ``None`` uses the whole run. If the run
        diverged, only the recorded samples (before the divergence) are used.

    Returns
    -------
    max_abs : numpy.ndarray, shape (6,)
        ``max |u_i|`` over the window.
    mean_abs : numpy.ndarray, shape (6,)
        ``mean |u_i|`` over the window.

    Raises
    ------
    ValueError
        If ``result`` lacks the arrays or they have inconsistent shapes (message names
        ``result``), or ``window`` is malformed or holds no sample (message names ``window``).

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> r = SimpleNamespace(t=t, u=np.tile([1.0, -2.0, 0, 0, 0, 3.0], (11, 1)))
    >>> mx, mean = input_amplitudes(r)
    >>> mx.tolist()
    [1.0, 2.0, 0.0, 0.0, 0.0, 3.0]
    """
    a = _arrays(result, need_u=True)
    (u,) = _windowed(a, window, "u")
    absu = np.abs(u)
    return _column_max(absu), absu.mean(axis=0)


def rms_errors(result: Any, window: Sequence[float] | None = None) -> ErrorPair:
    """Root-mean-square position and rotation errors.

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t``, ``position_error`` and ``rotation_error``).
    window : tuple of float, optional
        ``(t0, t1)`` in seconds, both ends included; ``None`` uses the whole run.

    Returns
    -------
    ErrorPair
        ``sqrt(mean(|p - p_d|^2))`` in metres and ``sqrt(mean(dtheta^2))`` in radians.

    Raises
    ------
    ValueError
        If ``result`` is malformed or ``window`` is malformed or empty.
    """
    a = _arrays(result, need_errors=True)
    ep, er = _windowed(a, window, "position_error", "rotation_error")
    return ErrorPair(float(np.sqrt(np.mean(ep**2))), float(np.sqrt(np.mean(er**2))))


def max_errors(result: Any, window: Sequence[float] | None = None) -> ErrorPair:
    """Largest position and rotation errors.

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t``, ``position_error`` and ``rotation_error``).
    window : tuple of float, optional
        ``(t0, t1)`` in seconds, both ends included; ``None`` uses the whole run.

    Returns
    -------
    ErrorPair
        ``max |p - p_d|`` in metres and ``max dtheta`` in radians.

    Raises
    ------
    ValueError
        If ``result`` is malformed or ``window`` is malformed or empty.
    """
    a = _arrays(result, need_errors=True)
    ep, er = _windowed(a, window, "position_error", "rotation_error")
    return ErrorPair(float(np.max(ep)), float(np.max(er)))


def final_errors(result: Any, last: float = 1.0) -> ErrorPair:
    """Position and rotation errors at the end of a run.

    The errors are averaged over the last ``last`` seconds of the recorded samples, i.e. over
    ``t_end - last <= t <= t_end`` with ``t_end = result.t[-1]``; averaging makes the figure
    insensitive to small oscillations at the very last sample. For a run that diverged,
    ``t_end`` is the last sample before the divergence.

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t``, ``position_error`` and ``rotation_error``).
    last : float, optional
        Length of the averaging interval in seconds, > 0. Default 1 s.

    Returns
    -------
    ErrorPair
        Mean ``|p - p_d|`` in metres and mean ``dtheta`` in radians over the interval.

    Raises
    ------
    ValueError
        If ``last`` is not a positive finite number, or ``result`` is malformed.
    """
    try:
        last_f = float(last)
    except (TypeError, ValueError):
        raise ValueError(f"last must be a positive number of seconds, got {last!r}") from None
    if not (math.isfinite(last_f) and last_f > 0.0):
        raise ValueError(f"last must be a positive number of seconds, got {last!r}")
    a = _arrays(result, need_errors=True)
    t = a["t"]
    mask = t >= t[-1] - last_f
    return ErrorPair(
        float(np.mean(a["position_error"][mask])), float(np.mean(a["rotation_error"][mask]))
    )


def settling_time(result: Any, threshold: float, which: str = "position") -> Optional[float]:
    """Time after which an error stays below a threshold.

    Returns the first sample time ``t_k`` such that the error is ``< threshold`` at every
    sample ``j >= k`` up to the end of the run.

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t`` and the chosen error array; ``diverged`` if present).
    threshold : float
        Positive threshold, in metres for ``which="position"``, radians for ``"rotation"``.
    which : {"position", "rotation"}, optional
        Which error to use. Default ``"position"``.

    Returns
    -------
    float or None
        The settling time in seconds, ``result.t[0]`` if the error is below the threshold
        throughout, or ``None`` if the error is not below the threshold at the last sample or
        the run diverged (a run that ended in a divergence has not settled).

    Raises
    ------
    ValueError
        If ``threshold`` is not a positive finite number, ``which`` is not ``"position"`` or
        ``"rotation"``, or ``result`` is malformed.
    """
    if which not in ("position", "rotation"):
        raise ValueError(f"which must be 'position' or 'rotation', got {which!r}")
    try:
        thr = float(threshold)
    except (TypeError, ValueError):
        raise ValueError(f"threshold must be a positive number, got {threshold!r}") from None
    if not (math.isfinite(thr) and thr > 0.0):
        raise ValueError(f"threshold must be a positive number, got {threshold!r}")
    a = _arrays(result, need_errors=True)
    if bool(getattr(result, "diverged", False)):
        return None
    t = a["t"]
    e = a[f"{which}_error"]
    above = ~(e < thr)  # NaN counts as above
    if above[-1]:
        return None
    idx = np.flatnonzero(above)
    if idx.size == 0:
        return float(t[0])
    return float(t[idx[-1] + 1])


def control_energy(result: Any, window: Sequence[float] | None = None) -> float:
    """Integral of the squared input norm over time.

    ``E = integral |u(t)|^2 dt`` evaluated with the trapezoidal rule on the recorded samples
    (units N^2 s for the force part plus (N m)^2 s for the torque part; the sum is used as a
    single scalar effort measure).

    Parameters
    ----------
    result : SimulationResult
        A run (uses ``t`` and ``u``).
    window : tuple of float, optional
        ``(t0, t1)`` in seconds, both ends included; ``None`` uses the whole run.

    Returns
    -------
    float
        The integral; 0 if the window holds a single sample.

    Raises
    ------
    ValueError
        If ``result`` is malformed or ``window`` is malformed or empty.
    """
    a = _arrays(result, need_u=True)
    t, u = _windowed(a, window, "t", "u")
    q = np.sum(u**2, axis=1)
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(t)))
