"""Published numbers of the reproduced paper, as data.

The paper's Section 5 reports, for the first desired trajectory (the helix, eq. 48), the
maximal and the average amplitudes of the six generalised input components
``u = (u_1, ..., u_6)`` (body-frame forces in N, torques in N m):

* Table 1 -- max ``|u_i|``, Controllers 1 and 1+, during 0-25 s;
* Table 2 -- mean ``|u_i|``, Controllers 1 and 1+, during 0-25 s;
* Table 3 -- max ``|u_i|``, Controllers 2 and 2+, during 0-20 s;
* Table 4 -- mean ``|u_i|``, Controllers 2 and 2+, during 0-20 s.

The values are kept exactly as printed (as strings, so that the printed number of digits is
preserved) and as floats. The paper states that in Tables 1 and 2 the entries for ``u_4`` and
``u_5`` are printed as 0 because both controllers produce less than 0.0005 there; that bound is
available as :data:`ZERO_ENTRY_BOUND`.

The simulation settings of the paper's Section 5.1 (gains of each controller, initial state,
trajectory durations of the figures) are also recorded here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "PaperTable",
    "TABLES",
    "ZERO_ENTRY_BOUND",
    "PAPER_GAINS",
    "INITIAL_STATE",
    "SINGULAR_TIME",
    "CONTROLLER_NAMES",
    "table",
    "paper_value",
]

#: The paper prints 0 for ``u_4`` and ``u_5`` in Tables 1 and 2 because both controllers stay
#: below this amplitude (Section 5.2.1).
ZERO_ENTRY_BOUND = 0.0005

#: First time at which the pitch-loop reference (eq. 49) passes a pitch of -90 deg, the
#: singularity of the ZYX Euler angles: ``t = 5 pi`` s.
SINGULAR_TIME = 5.0 * math.pi


@dataclass(frozen=True)
class PaperTable:
    """One of the paper's input-amplitude tables.

    Attributes
    ----------
    number : int
        Table number in the paper (1-4).
    statistic : str
        ``"max"`` (maximal amplitude ``max_t |u_i|``) or ``"mean"`` (average amplitude
        ``mean_t |u_i|``).
    trajectory : str
        Desired trajectory, always ``"helix"`` (the paper's first trajectory, eq. 48).
    window : tuple of float
        Time window ``(t0, t1)`` in seconds over which the statistic is taken.
    printed : dict
        Controller name (``"1"``, ``"1+"``, ``"2"``, ``"2+"``) to the six entries
        ``u_1 ... u_6`` as printed in the paper.
    caption : str
        The table's caption as printed.
    """

    number: int
    statistic: str
    trajectory: str
    window: tuple[float, float]
    printed: dict[str, tuple[str, ...]]
    caption: str

    @property
    def controllers(self) -> tuple[str, ...]:
        """Controller names of the table's rows, in printed order."""
        return tuple(self.printed)

    def values(self, controller: str) -> tuple[float, ...]:
        """Return the six entries of one row as floats.

        Parameters
        ----------
        controller : str
            Row name, e.g. ``"1+"``.

        Returns
        -------
        tuple of float
            ``(u_1, ..., u_6)`` entries of the row.

        Raises
        ------
        ValueError
            If ``controller`` is not a row of this table.
        """
        if controller not in self.printed:
            raise ValueError(
                f"controller {controller!r} is not in Table {self.number} "
                f"(rows: {', '.join(self.printed)})"
            )
        return tuple(float(v) for v in self.printed[controller])


#: Tables 1-4 of the paper, keyed by table number.
TABLES: dict[int, PaperTable] = {
    1: PaperTable(
        number=1,
        statistic="max",
        trajectory="helix",
        window=(0.0, 25.0),
        printed={
            "1": ("190", "85.8", "20.0", "0", "0", "121.6"),
            "1+": ("103.4", "39.9", "6.8", "0", "0", "5.57"),
        },
        caption=(
            "The maximal amplitudes (max.am) of inputs by Controller 1 and Controller 1 "
            "for the first desired trajectory during 0 ~ 25s"
        ),
    ),
    2: PaperTable(
        number=2,
        statistic="mean",
        trajectory="helix",
        window=(0.0, 25.0),
        printed={
            "1": ("36.9", "13.5", "1.73", "0", "0", "4.67"),
            "1+": ("20.38", "9.7", "1.91", "0", "0", "2.32"),
        },
        caption=(
            "The average amplitudes (ave.am) of inputs by Controller 1 and Controller 1 "
            "for the first desired trajectory during 0 ~ 25s"
        ),
    ),
    3: PaperTable(
        number=3,
        statistic="max",
        trajectory="helix",
        window=(0.0, 20.0),
        printed={
            "2": ("406", "152", "19.03", "0.016", "0.018", "5.44"),
            "2+": ("91.67", "37.18", "16.27", "0.015", "0.009", "5.51"),
        },
        caption=(
            "The maximal amplitudes (max.am) of inputs by Controller 2 and Controller 2+ "
            "during 0 ~ 20s for the first desired trajectory"
        ),
    ),
    4: PaperTable(
        number=4,
        statistic="mean",
        trajectory="helix",
        window=(0.0, 20.0),
        printed={
            "2": ("65.88", "30.90", "6.31", "0.0048", "0.0049", "3.85"),
            "2+": ("19.01", "7.9", "2.79", "0.0046", "0.0047", "3.84"),
        },
        caption=(
            "The average amplitudes (ave.am) of inputs by Controller 2 and Controller 2+ "
            "during 0 ~ 20s for the first desired trajectory"
        ),
    ),
}

#: Long names of the four controllers.
CONTROLLER_NAMES: dict[str, str] = {
    "1": "Controller 1 (Euler-angle adaptive baseline, after Zhao & Yuh 2005)",
    "1+": "Controller 1+ (hierarchical adaptive, eqs. 12, 13, 20, 22, 27)",
    "2": "Controller 2 (Euler-angle RISE baseline, after Fischer et al. 2014)",
    "2+": "Controller 2+ (hierarchical RISE, eqs. 12, 13, 28, 29)",
}

#: Gains of Section 5.1, per controller, with the keyword names of the auvtrack controllers.
PAPER_GAINS: dict[str, dict[str, float]] = {
    "1": {"sigma": 1.0, "f": 1.0, "delta": 0.1, "theta0": 0.0},
    "1+": {"k1": 4.0, "k2": math.sqrt(2.0), "f": 1.0, "delta": 0.1, "theta0": 0.0},
    "2": {"alpha1": 1.0, "alpha2": 1.0, "ks": 200.0, "beta": 20.0},
    "2+": {"k1": 1.0, "k2": math.sqrt(2.0) / 2.0, "k": 200.0, "beta0": 20.0},
}

#: Initial state of every run, eq. (47): ``R0 = I``, ``p0 = (5, 0, 0)``, ``V0 = 0``.
INITIAL_STATE = {
    "R": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "p": (5.0, 0.0, 0.0),
    "V": (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
}


def table(number: int) -> PaperTable:
    """Return one of the paper's Tables 1-4.

    Parameters
    ----------
    number : int
        Table number, 1 to 4.

    Returns
    -------
    PaperTable
        The table.

    Raises
    ------
    ValueError
        If ``number`` is not 1, 2, 3 or 4.
    """
    if number not in TABLES:
        raise ValueError(f"number must be one of 1, 2, 3, 4, got {number!r}")
    return TABLES[number]


def paper_value(number: int, controller: str, component: int) -> float:
    """Return a single entry of Tables 1-4.

    Parameters
    ----------
    number : int
        Table number, 1 to 4.
    controller : str
        Row name (``"1"``, ``"1+"``, ``"2"`` or ``"2+"``).
    component : int
        Input component, 1-based as in the paper (1 to 6).

    Returns
    -------
    float
        The printed entry.

    Raises
    ------
    ValueError
        If any argument does not name an entry of the tables.
    """
    tab = table(number)
    if not isinstance(component, int) or not 1 <= component <= 6:
        raise ValueError(f"component must be an integer from 1 to 6, got {component!r}")
    return tab.values(controller)[component - 1]
