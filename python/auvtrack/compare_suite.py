"""Suite files of ``auvtrack compare``: the conditions every controller is run under.

A suite is a TOML file: a name, a description, ``[defaults]`` (scenario sections merged into
every condition), ``[metrics]`` (thresholds of the settling times and the envelopes' grid) and a
list of ``[[conditions]]``. Each condition is a scenario (the documentation's *Scenarios* page)
without ``[vehicle]``, ``[controller]`` and ``[outputs]``: its ``vehicles`` list says which
vehicles it runs on, ``controllers`` (optional) which controllers, ``record`` (optional) which
optional channels of the closed loop to record (``"internal"``, ``"virtual_velocity"``: see
:func:`auvtrack.simulate`), and a ``[montecarlo]`` table makes it a Monte-Carlo set with a fixed
seed. ``[thrusters] peak_fraction`` (with ``peak_window``) gives each controller limits of that
fraction of *its own* peak thruster force in the condition's nominal run (nominal plant and
initial state, no limits, current, disturbance or noise; see
:func:`auvtrack.scenario.nominal_peak_thrust`): the limits differ between controllers, the
draws of a Monte-Carlo set do not. Every mistake is refused with a ``ValueError`` that
names the file, the condition and the key.

>>> from auvtrack import compare_suite                 # doctest: +SKIP
>>> suite = compare_suite.load(compare_suite.STANDARD)  # doctest: +SKIP
>>> [c.name for c in suite.conditions]                 # doctest: +SKIP
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

from . import scenario as scn
from ._input import TOMLDecodeError, load_toml

__all__ = [
    "CONDITION_KEYS",
    "GROUPS",
    "RECORD_CHANNELS",
    "METRIC_KEYS",
    "PAPER",
    "STANDARD",
    "SUITES_DIR",
    "Condition",
    "Suite",
    "from_mapping",
    "load",
    "resolve",
    "suite_names",
    "with_thrust_limit",
]

#: Folder of the suite files shipped with the package.
SUITES_DIR = Path(__file__).resolve().parent / "data" / "suites"
#: The standard suite of ``auvtrack compare`` (nominal and perturbed runs on two vehicles).
STANDARD = SUITES_DIR / "standard.toml"
#: The paper's eight runs (Section 5): the comparison behind ``auvtrack reproduce``.
PAPER = SUITES_DIR / "paper.toml"

#: The groups a condition may belong to (the report lists them in this order).
GROUPS = ("nominal", "perturbed")
#: Scenario sections a condition (or ``[defaults]``) may hold.
SCENARIO_SECTIONS = (
    "trajectory",
    "initial",
    "thrusters",
    "current",
    "disturbance",
    "noise",
    "mismatch",
    "simulation",
    "success",
    "montecarlo",
)
#: The optional recordings a condition may ask for (``record``), as ``auvtrack.simulate`` names
#: them: the controller's internal state (the adaptive gains) and the virtual velocity V_r, V_r'.
RECORD_CHANNELS = ("internal", "virtual_velocity")
#: Every key of a ``[[conditions]]`` entry.
CONDITION_KEYS = {"name", "group", "description", "vehicles", "controllers", "record"} | set(
    SCENARIO_SECTIONS
)
#: The keys of ``[metrics]`` and their defaults: the settling-time thresholds (m, rad) and the
#: number of points of the error envelopes.
METRIC_KEYS: dict[str, Any] = {
    "settle_position": 0.05,
    "settle_rotation": 0.005,
    "envelope_points": 200,
}
_TOP = {"name", "description", "defaults", "metrics", "conditions"}
#: The sections that make a condition need the scenario loop (thrusters, disturbances, noise,
#: mismatch, Monte-Carlo); without them it runs on ideal actuators in ``simulate_batch``.
PERTURBING = ("thrusters", "current", "disturbance", "noise", "mismatch", "montecarlo")


@dataclass
class Condition:
    """One condition of a suite, validated against the scenario schema on every vehicle.

    Attributes
    ----------
    name, group, description : str
    vehicles : list of str
        Built-in vehicle names (``auvtrack.scenario.BUILTIN_VEHICLES``) or vehicle files.
    controllers : list of str or None
        The controller labels that run this condition (None: all of them).
    data : dict
        The scenario mapping without ``[vehicle]`` and ``[controller]`` (defaults merged in).
    runs : int
        Runs per controller and vehicle: ``[montecarlo] runs``, or 1.
    ideal : bool
        Whether it runs on ideal actuators with no disturbance (``simulate`` or
        ``simulate_batch``) rather than in the scenario loop.
    record : tuple of str
        Optional channels every run records (:data:`RECORD_CHANNELS`); an ideal condition that
        records any runs each controller through ``simulate`` (``simulate_batch`` records none).
    peak_fraction : float or None
        ``[thrusters] peak_fraction``: each controller's thrust limits are +-peak_fraction times
        its own nominal peak thruster force (:meth:`thrust_limit`); None for limits common to
        all.
    peak_window : float or None
        ``[thrusters] peak_window``: only the first seconds of the nominal run count, s.
    """

    name: str
    group: str
    description: str
    vehicles: list[str]
    controllers: Optional[list[str]]
    data: dict
    runs: int
    ideal: bool
    record: tuple[str, ...] = ()
    peak_fraction: Optional[float] = None
    peak_window: Optional[float] = None

    def scenario_mapping(self, vehicle: str) -> dict:
        """The scenario mapping of this condition on ``vehicle``, with a placeholder controller
        (the comparison supplies its own controllers) and, for a ``peak_fraction`` condition,
        the thrusters without the per-controller limits (:meth:`thrust_limit` and
        :func:`with_thrust_limit` add them)."""
        data = copy.deepcopy(self.data)
        if self.peak_fraction is not None:
            t = data["thrusters"]
            t.pop("peak_fraction")
            t.pop("peak_window", None)
            if t.get("use", "vehicle") == "direct":
                t.setdefault("saturation", "scale")  # as a scenario with peak_fraction does
        data["name"] = self.name
        path = Path(vehicle)
        if vehicle in scn.BUILTIN_VEHICLES:
            data["vehicle"] = {"builtin": vehicle}
        else:
            data["vehicle"] = {"file": str(path)}
        data["controller"] = {"type": "1+"}
        return data

    def thrust_limit(self, sc: scn.Scenario, controller: Any) -> float:
        """The thrust limit of ``controller`` under this ``peak_fraction`` condition, N:
        ``peak_fraction`` times the largest thruster force of its nominal run of ``sc`` (the
        scenario of :meth:`scenario_mapping`) over ``peak_window``; the same number a scenario
        file with that ``[controller]`` and ``peak_fraction`` derives.

        Raises
        ------
        ValueError
            If the condition has no ``peak_fraction``, or the nominal run needs no thrust.
        """
        if self.peak_fraction is None:
            raise ValueError(f"condition {self.name!r} has no [thrusters] peak_fraction")
        peak = scn.nominal_peak_thrust(sc, window=self.peak_window, controller=controller)
        if not peak > 0:
            raise ValueError(
                f"condition {self.name!r}: [thrusters].peak_fraction: the unsaturated nominal "
                "run needs no thrust, so no limit can be derived from its peak"
            )
        return self.peak_fraction * peak


def with_thrust_limit(data: Mapping, limit: float, note: str = "") -> dict:
    """A copy of a scenario mapping whose thrusters are limited to +-``limit`` N (``f_max`` and
    ``f_min``), ``note`` appended to ``[thrusters] note``: a run of a ``peak_fraction``
    condition with one controller's limit (:meth:`Condition.thrust_limit`)."""
    out = copy.deepcopy(dict(data))
    t = out.setdefault("thrusters", {})
    t["f_max"], t["f_min"] = float(limit), -float(limit)
    if note:
        t["note"] = (str(t.get("note", "")) + f" ({note})").strip()
    return out


@dataclass
class Suite:
    """A validated suite file.

    Attributes
    ----------
    name, description, source : str
    base_dir : str
        Folder that relative vehicle files are resolved against.
    metrics : dict
        ``[metrics]`` with its defaults (:data:`METRIC_KEYS`).
    conditions : list of Condition
    """

    name: str
    description: str
    source: str
    base_dir: str
    metrics: dict
    conditions: list[Condition] = field(default_factory=list)

    def vehicles(self) -> list[str]:
        """Every vehicle of the suite, in order of first appearance."""
        out: list[str] = []
        for c in self.conditions:
            out.extend(v for v in c.vehicles if v not in out)
        return out


def suite_names() -> list[str]:
    """The names of the shipped suites (``standard``, ``paper``, ...)."""
    return sorted(p.stem for p in SUITES_DIR.glob("*.toml"))


def resolve(name_or_path: Union[str, os.PathLike]) -> Path:
    """The file of a suite given by shipped name (``standard``) or path.

    Raises
    ------
    ValueError
        If it is neither a shipped suite nor an existing file.
    """
    text = os.fspath(name_or_path)
    if not isinstance(text, str):
        raise ValueError(f"suite {text!r}: a suite name or path must be a str")
    if text in suite_names():
        return SUITES_DIR / f"{text}.toml"
    path = Path(text)
    try:
        is_file = path.is_file()
    except OSError as e:  # a name too long, a loop of links
        raise ValueError(f"suite {text[:80]!r}: {e.strerror or e}") from None
    if is_file:
        return path
    raise ValueError(
        f"suite {text!r}: neither a shipped suite ({', '.join(suite_names())}) nor a file"
    )


def load(path: Union[str, os.PathLike]) -> Suite:
    """Reads and validates a suite file (a shipped name such as ``standard`` or a path).

    Raises
    ------
    ValueError
        Naming the file, the condition and the key, for anything missing, unknown or invalid.
    """
    file = resolve(path)
    try:
        with file.open("rb") as f:
            data = load_toml(f)
    except TOMLDecodeError as e:
        raise ValueError(f"{file}: not valid TOML: {e}") from None
    except OSError as e:  # unreadable
        raise ValueError(f"{file}: cannot read the suite file: {e.strerror or e}") from None
    except RecursionError:
        raise ValueError(f"{file}: not valid TOML: nested too deeply") from None
    return from_mapping(data, base_dir=str(file.resolve().parent), source=str(file))


def _merge(base: Mapping, over: Mapping) -> dict:
    """``over`` merged into a copy of ``base``, tables recursively (``over`` wins)."""
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _strings(value: Any, where: str) -> list[str]:
    if not isinstance(value, list) or not value or not all(isinstance(x, str) and x for x in value):
        raise ValueError(f"{where} must be a non-empty list of strings, got {value!r}")
    return list(value)


def _metrics(t: Any, source: str) -> dict:
    if not isinstance(t, Mapping):
        raise ValueError(f"{source}: [metrics] must be a table")
    extra = set(t) - set(METRIC_KEYS)
    if extra:
        raise ValueError(
            f"{source}: [metrics]: unknown key(s) {sorted(extra)}; allowed: {sorted(METRIC_KEYS)}"
        )
    out = dict(METRIC_KEYS)
    for key, value in t.items():
        where = f"{source}: [metrics].{key}"
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise ValueError(f"{where} must be a number > 0, got {value!r}")
        if key == "envelope_points" and (not isinstance(value, int) or value < 2):
            raise ValueError(f"{where} must be an integer >= 2, got {value!r}")
        out[key] = value
    return out


def _positive(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
        raise ValueError(f"{where} must be a finite number > 0, got {value!r}")
    return float(value)


def _peak(t: Any, head: str) -> tuple[Optional[float], Optional[float]]:
    """``[thrusters] peak_fraction`` and ``peak_window`` (None if absent), checked as a scenario
    checks them; the scenario schema checks the rest of ``[thrusters]``."""
    if not isinstance(t, Mapping):
        return None, None
    if "peak_window" in t and "peak_fraction" not in t:
        raise ValueError(f"{head}: [thrusters].peak_window needs 'peak_fraction'")
    if "peak_fraction" not in t:
        return None, None
    if "f_max" in t or "f_min" in t:
        raise ValueError(
            f"{head}: [thrusters]: give either 'peak_fraction' (each controller's own limits) "
            "or 'f_max'/'f_min' (the same for all), not both"
        )
    fraction = _positive(t["peak_fraction"], f"{head}: [thrusters].peak_fraction")
    window = None
    if "peak_window" in t:
        window = _positive(t["peak_window"], f"{head}: [thrusters].peak_window")
    return fraction, window


def _condition(
    entry: Any, index: int, defaults: Mapping, source: str, base_dir: str, seen: set
) -> Condition:
    head = f"{source}: [[conditions]][{index}]"
    if not isinstance(entry, Mapping):
        raise ValueError(f"{head} must be a table")
    name = entry.get("name")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{head}.name must be a non-empty string, got {name!r}")
    head = f"{source}: condition {name!r}"
    if name in seen:
        raise ValueError(f"{head}.name: the name is used by an earlier condition")
    seen.add(name)
    extra = set(entry) - CONDITION_KEYS
    if extra:
        raise ValueError(
            f"{head}: unknown key(s) {sorted(extra)}; allowed: {sorted(CONDITION_KEYS)}"
        )
    group = entry.get("group", "nominal")
    if group not in GROUPS:
        raise ValueError(f"{head}.group must be one of {list(GROUPS)}, got {group!r}")
    description = entry.get("description", "")
    if not isinstance(description, str):
        raise ValueError(f"{head}.description must be a string")
    if "vehicles" not in entry:
        raise ValueError(f"{head}: missing key 'vehicles'")
    vehicles = _strings(entry["vehicles"], f"{head}.vehicles")
    controllers = None
    if "controllers" in entry:
        controllers = _strings(entry["controllers"], f"{head}.controllers")
    record: tuple[str, ...] = ()
    if "record" in entry:
        items = entry["record"]
        if not isinstance(items, list) or not all(isinstance(x, str) for x in items):
            raise ValueError(f"{head}.record must be a list of strings, got {items!r}")
        unknown = [x for x in items if x not in RECORD_CHANNELS]
        if unknown:
            raise ValueError(
                f"{head}.record: unknown channel(s) {unknown}; allowed: {list(RECORD_CHANNELS)}"
            )
        record = tuple(dict.fromkeys(items))
    sections = {k: v for k, v in entry.items() if k in SCENARIO_SECTIONS}
    data = _merge(defaults, sections)
    peak_fraction, peak_window = _peak(data.get("thrusters"), head)
    runs = 1
    if "montecarlo" in data:
        mc = data["montecarlo"]
        if not isinstance(mc, Mapping):
            raise ValueError(f"{head}.montecarlo must be a table")
        runs = mc.get("runs", 100)
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise ValueError(f"{head}.montecarlo.runs must be an integer >= 1, got {runs!r}")
    condition = Condition(
        name=name,
        group=group,
        description=description,
        vehicles=vehicles,
        controllers=controllers,
        data=data,
        runs=runs,
        ideal=not any(k in data for k in PERTURBING),
        record=record,
        peak_fraction=peak_fraction,
        peak_window=peak_window,
    )
    # The scenario schema does the rest, with the condition as the source of its messages.
    for vehicle in vehicles:
        mapping = condition.scenario_mapping(vehicle)
        sc = scn.from_mapping(mapping, base_dir=base_dir, source=head)
        if sc.montecarlo is not None:
            from . import montecarlo

            montecarlo.sample(sc, runs=1)  # validates [montecarlo] now, naming the key
    return condition


def from_mapping(data: Any, base_dir: str = ".", source: str = "<mapping>") -> Suite:
    """Validates a parsed suite (see :func:`load`)."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a suite must be a table, got {type(data).__name__}")
    extra = set(data) - _TOP
    if extra:
        raise ValueError(f"{source}: unknown key(s) {sorted(extra)}; allowed: {sorted(_TOP)}")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ValueError(f"{source}: '{key}' must be a string")
    defaults = data.get("defaults", {})
    if not isinstance(defaults, Mapping):
        raise ValueError(f"{source}: [defaults] must be a table")
    bad = set(defaults) - set(SCENARIO_SECTIONS)
    if bad:
        raise ValueError(
            f"{source}: [defaults]: unknown section(s) {sorted(bad)}; allowed: "
            f"{list(SCENARIO_SECTIONS)}"
        )
    metrics = _metrics(data.get("metrics", {}), source)
    entries = data.get("conditions")
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{source}: missing [[conditions]] (at least one condition)")
    seen: set = set()
    conditions = [_condition(e, i, defaults, source, base_dir, seen) for i, e in enumerate(entries)]
    return Suite(
        name=str(data.get("name", Path(source).stem)),
        description=str(data.get("description", "")),
        source=source,
        base_dir=base_dir,
        metrics=metrics,
        conditions=conditions,
    )
