"""The dynamic level: the paper's four controllers (implemented in C++).

- ``HierarchicalAdaptive``: Controller 1+ (eqs. 12, 13, 20, 22, 27).
- ``HierarchicalRise``: Controller 2+ (eqs. 12, 13, 28, 29).
- ``EulerAdaptive``: Controller 1, the Euler-angle adaptive baseline.
- ``EulerRise``: Controller 2, the Euler-angle RISE baseline.

All share ``step(t, state, reference, dt) -> u``, ``reset()`` and read-only internal state.
"""

from __future__ import annotations

from typing import Union

from ._core.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise

Controller = Union[HierarchicalAdaptive, HierarchicalRise, EulerAdaptive, EulerRise]
"""Any of the four controller classes (for annotations)."""

ALL: dict[str, type[Controller]] = {
    "1+": HierarchicalAdaptive,
    "2+": HierarchicalRise,
    "1": EulerAdaptive,
    "2": EulerRise,
}
"""The paper's names of the controllers, mapped to their classes."""

__all__ = ["ALL", "EulerAdaptive", "EulerRise", "HierarchicalAdaptive", "HierarchicalRise"]
