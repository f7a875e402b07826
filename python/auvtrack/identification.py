"""Identification of an isotropic vehicle from published input statistics (the model side).

The paper simulates the ODIN vehicle, whose parameters are not published. What the paper does
publish are the max and mean ``|u_i|`` of every controller on the helix (Tables 1-4). On the
helix the desired body velocity is constant, so those statistics are set by a few vehicle
parameters: the translational mass (with added mass) and damping during the approach, and the
yaw damping once tracking. This module maps a small parameter vector to a vehicle, simulates the
controllers of a set of published statistics on it and returns the statistics and the log
misfit; the repository tool ``identify_vehicle.py`` (``make identify``) minimises that misfit
(scipy) and writes the vehicle file.

The vehicle is isotropic and neutrally buoyant, as the surrogate is (the *Vehicles* page of the
documentation):
``M = diag(m, m, m, I, I, I)``, ``D_l = diag(d, d, d, d_r, d_r, d_r)``,
``D_q = (q, q, q, q_r, q_r, q_r)``, ``W = B``, ``r_g = r_b = 0``. The identified parameters are
the five of :data:`PARAMETERS` (``m, q, d, I, d_r``); the rotational quadratic damping ``q_r``
is held at the surrogate's value (:data:`FIXED_ROTATIONAL_QUADRATIC`): on the helix the yaw rate
is the constant 0.1 rad/s, at which ``d_r`` and ``q_r`` only enter as ``0.1 d_r + 0.01 q_r``,
so the data cannot separate them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

from . import _checks, metrics
from . import paper_values as pv
from ._input import read_bounded

__all__ = [
    "PARAMETERS",
    "PARAMETER_TEXT",
    "FIXED_ROTATIONAL_QUADRATIC",
    "SURROGATE_PARAMETERS",
    "IDENTIFIED_FILE",
    "IDENTIFIED_MAXIMA_FILE",
    "Target",
    "paper_targets",
    "make_vehicle",
    "simulate_statistics",
    "targets_from_parameters",
    "log_residuals",
    "vehicle_toml",
]

#: Names of the identified parameters, in the order of a parameter vector.
PARAMETERS = ("mass", "D_quadratic", "D_linear", "inertia", "D_linear_rotational")

#: What each parameter is, with its unit.
PARAMETER_TEXT = {
    "mass": "translational mass with added mass, M11 = M22 = M33 (kg)",
    "D_quadratic": "translational quadratic damping, D_q,11..33 (kg/m)",
    "D_linear": "translational linear damping, D_l,11..33 (N s/m)",
    "inertia": "rotational inertia with added inertia, M44 = M55 = M66 (kg m^2)",
    "D_linear_rotational": "rotational linear damping, D_l,44..66 (N m s/rad)",
}

#: Rotational quadratic damping held fixed (the surrogate's), kg m^2; see the module docstring.
FIXED_ROTATIONAL_QUADRATIC = 5.0

#: The a-priori ODIN surrogate's values of :data:`PARAMETERS` (python/auvtrack/data/vehicles/
#: odin.toml): 125 + 64 kg, 77 kg/m, 35 N s/m, 4.8 + 0.5 kg m^2, 20 N m s.
SURROGATE_PARAMETERS = {
    "mass": 189.0,
    "D_quadratic": 77.0,
    "D_linear": 35.0,
    "inertia": 5.3,
    "D_linear_rotational": 20.0,
}

#: File name of the identified vehicle in python/auvtrack/data/vehicles/.
IDENTIFIED_FILE = "odin_identified.toml"
#: File name of the vehicle identified from Table 3 alone (the maxima), to predict Table 4.
IDENTIFIED_MAXIMA_FILE = "odin_identified_maxima.toml"

#: The rigid-body mass written into identified files: it sets W = B (neutral), not M.
_RIGID_MASS = 125.0
_GRAVITY = 9.81


@dataclass(frozen=True)
class Target:
    """One published statistic: ``statistic`` of ``|u_component|`` of a controller's run.

    Attributes
    ----------
    table : int
        Table number (1-4), or 0 for a synthetic target.
    controller : str
        ``"1"``, ``"1+"``, ``"2"`` or ``"2+"``.
    component : int
        Input component, 1-based (1-6).
    statistic : str
        ``"max"`` or ``"mean"``.
    window : tuple of float
        ``(t0, t1)`` in seconds.
    value : float
        The published (or simulated) value, > 0.
    """

    table: int
    controller: str
    component: int
    statistic: str
    window: tuple[float, float]
    value: float

    @property
    def label(self) -> str:
        """Short name, e.g. ``"T3 Ctr 2+ max u1"``."""
        return f"T{self.table} Ctr {self.controller} {self.statistic} u{self.component}"


def paper_targets(
    tables: Sequence[int] = (3, 4), components: Sequence[int] = (1, 2, 3, 6)
) -> list[Target]:
    """The published statistics of some of the paper's tables as :class:`Target` objects.

    Parameters
    ----------
    tables : sequence of int
        Table numbers (default Tables 3-4, the RISE pair).
    components : sequence of int
        Input components (default u1, u2, u3, u6: u4 and u5 are Sgn chatter on rounding noise,
        a property of the discretisation, not of the vehicle; see the report).

    Returns
    -------
    list of Target
        In table, controller, component order; entries the paper prints as 0 are skipped.
    """
    out = []
    for n in tables:
        tab = pv.table(n)
        for ctr in tab.controllers:
            for i in components:
                value = tab.values(ctr)[i - 1]
                if value > 0.0:
                    out.append(Target(n, ctr, i, tab.statistic, tab.window, value))
    return out


def _as_dict(params: Union[Mapping[str, float], Sequence[float], np.ndarray]) -> dict[str, float]:
    if isinstance(params, Mapping):
        missing = [k for k in PARAMETERS if k not in params]
        if missing:
            raise ValueError(f"params is missing {', '.join(missing)}")
        return {k: float(params[k]) for k in PARAMETERS}
    a = _checks.real_array(params, "params").ravel()
    if a.shape != (len(PARAMETERS),):
        raise ValueError(f"params must have {len(PARAMETERS)} values, got shape {a.shape}")
    return dict(zip(PARAMETERS, (float(x) for x in a)))


def make_vehicle(
    params: Union[Mapping[str, float], Sequence[float], np.ndarray], name: str = "isotropic"
) -> Any:
    """The isotropic, neutral vehicle of a parameter set (see the module docstring).

    Parameters
    ----------
    params : mapping or sequence of 5 floats
        Values of :data:`PARAMETERS` (by name, or in that order); mass and inertia > 0,
        dampings >= 0.
    name : str
        The vehicle's name.

    Returns
    -------
    auvtrack.Vehicle

    Raises
    ------
    ValueError
        If a value is missing, not finite or out of range.
    """
    from .vehicles import Vehicle

    p = _as_dict(params)
    for k, v in p.items():
        if not math.isfinite(v) or v < 0.0 or (k in ("mass", "inertia") and v <= 0.0):
            raise ValueError(
                f"{k} must be finite and {'> 0' if k in ('mass', 'inertia') else '>= 0'}"
            )
    m, q, d, inertia, dr = (p[k] for k in PARAMETERS)
    w = _RIGID_MASS * _GRAVITY
    return Vehicle(
        M=np.diag([m, m, m, inertia, inertia, inertia]),
        D_linear=np.diag([d, d, d, dr, dr, dr]),
        D_quadratic=np.array([q, q, q] + [FIXED_ROTATIONAL_QUADRATIC] * 3),
        W=w,
        B=w,
        r_g=np.zeros(3),
        r_b=np.zeros(3),
        name=name,
    )


def simulate_statistics(
    params: Union[Mapping[str, float], Sequence[float], np.ndarray],
    targets: Sequence[Target],
    dt: float = 1e-3,
) -> np.ndarray:
    """Simulate the targets' controllers on the helix and return the targets' statistics.

    Each controller of the targets runs once (paper gains, eq. 47 initial state) for the end of
    its targets' latest window; a run that diverges gives ``inf`` for its statistics.

    Parameters
    ----------
    params : mapping or sequence
        Vehicle parameters (:func:`make_vehicle`).
    targets : sequence of Target
        What to compute.
    dt : float
        Integration step and control period, s.

    Returns
    -------
    numpy.ndarray
        One simulated value per target, in order.
    """
    import auvtrack

    from .reproduce import make_controller, make_trajectory

    vehicle = make_vehicle(params)
    out = np.empty(len(targets))
    by_ctr: dict[str, list[int]] = {}
    for k, tg in enumerate(targets):
        by_ctr.setdefault(tg.controller, []).append(k)
    for ctr, idx in by_ctr.items():
        t_end = max(targets[k].window[1] for k in idx)
        res = auvtrack.simulate(
            vehicle, make_controller(ctr), make_trajectory("helix"), t_end, dt=dt
        )
        if bool(res.diverged):
            out[idx] = math.inf
            continue
        for k in idx:
            tg = targets[k]
            mx, mean = metrics.input_amplitudes(res, tg.window)
            out[k] = float((mx if tg.statistic == "max" else mean)[tg.component - 1])
    return out


def targets_from_parameters(
    params: Union[Mapping[str, float], Sequence[float], np.ndarray],
    like: Sequence[Target],
    dt: float = 1e-3,
) -> list[Target]:
    """Synthetic targets: the statistics of ``like`` simulated on a known vehicle.

    Used to check that the identification recovers parameters it knows (tests/python/
    test_identify.py).
    """
    values = simulate_statistics(params, like, dt)
    return [
        Target(0, t.controller, t.component, t.statistic, t.window, float(v))
        for t, v in zip(like, values)
    ]


def log_residuals(
    log_params: Sequence[float],
    targets: Sequence[Target],
    dt: float = 1e-3,
    fixed: Optional[Mapping[str, float]] = None,
    free: Sequence[str] = PARAMETERS,
) -> np.ndarray:
    """``log(simulated / target)`` per target, for natural-log parameters of ``free``.

    Parameters
    ----------
    log_params : sequence of float
        ``log`` of the free parameters, in the order of ``free``.
    targets : sequence of Target
        The statistics to fit.
    dt : float
        Integration step, s.
    fixed : mapping, optional
        Values of the parameters not in ``free``.
    free : sequence of str
        Names of the fitted parameters (default all of :data:`PARAMETERS`).

    Returns
    -------
    numpy.ndarray
        Residuals; a diverged run gives a large finite residual (10) so that optimisers can
        back off.
    """
    p = dict(fixed or {})
    p.update({k: math.exp(float(x)) for k, x in zip(free, log_params)})
    sim = simulate_statistics(p, targets, dt)
    value = np.array([t.value for t in targets])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.log(sim / value)
    r[~np.isfinite(r)] = 10.0
    return r


def vehicle_toml(
    params: Mapping[str, float],
    header: Sequence[str],
    name: str = "ODIN identified from Tables 3-4",
    source: str = "identified from the paper's Tables 3-4 (identify_vehicle.py, make identify)",
    thrusters_from: Optional[Union[str, os.PathLike[str]]] = None,
) -> str:
    """Text of a vehicle file for an identified parameter set.

    Parameters
    ----------
    params : mapping
        Values of :data:`PARAMETERS`.
    header : sequence of str
        Comment lines (without ``#``) that say how the values were obtained.
    name, source : str
        The file's ``name`` and ``source`` keys.
    thrusters_from : path, optional
        A vehicle file whose ``[thrusters]`` section (to the end of the file) is copied.

    Returns
    -------
    str
        TOML text loadable by :meth:`auvtrack.Vehicle.from_file`.
    """
    p = _as_dict(params)
    m, q, d, inertia, dr = (p[k] for k in PARAMETERS)
    qr = FIXED_ROTATIONAL_QUADRATIC

    def f(x: float) -> str:
        return f"{x:.6g}" if "e" in f"{x:.6g}" or "." in f"{x:.6g}" else f"{x:.6g}.0"

    lines = [f"# {h}".rstrip() for h in header]
    lines += [
        f'name = "{name}"',
        f'source = "{source}"',
        "",
        "# The whole inertia M = M_RB + M_A (kg, kg m^2), isotropic: the fitted quantities.",
        f"M = [{f(m)}, {f(m)}, {f(m)}, {f(inertia)}, {f(inertia)}, {f(inertia)}]",
        "",
        "[rigid_body]",
        f"mass = {f(_RIGID_MASS)}                      # kg: sets W = B (neutral), not M",
        "r_g = [0.0, 0.0, 0.0]",
        "",
        "[damping]",
        f"linear = [{f(d)}, {f(d)}, {f(d)}, {f(dr)}, {f(dr)}, {f(dr)}]  # N s/m, N m s/rad",
        f"quadratic = [{f(q)}, {f(q)}, {f(q)}, {f(qr)}, {f(qr)}, {f(qr)}]  # kg/m, kg m^2"
        " (rotational: held at the surrogate's)",
        "",
        "[hydrostatics]",
        f"gravity = {f(_GRAVITY)}",
        "neutral = true",
        "r_b = [0.0, 0.0, 0.0]",
        "",
    ]
    if thrusters_from is not None:
        with open(thrusters_from, encoding="utf-8") as fh:
            text = read_bounded(fh)
        at = text.find("\n# Thrusters")
        if at < 0:
            at = text.find("\n[thrusters]")
        if at >= 0:
            lines.append(text[at + 1 :].rstrip())
            lines.append("")
    return "\n".join(lines)
