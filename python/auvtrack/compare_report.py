"""The report of a comparison: ``report.md``, a self-contained ``report.html``, CSV and JSON.

:func:`write` puts into one directory

``report.md``
    Controllers, conditions, success rates with 95 % Wilson intervals, the ranking per
    condition, every metric side by side per condition, the runs that raised, the figures.
``report.html``
    The same, one file with the figures embedded (base64), readable offline.
``results.csv``
    One row per controller, condition and vehicle: rank, runs, successes, success rate and its
    interval, and the median, 5th and 95th percentile of every metric.
``runs.csv``
    One row per run with all its metrics (and the error of a run that raised).
``results.json``
    All of it, strict JSON (NaN as null).

Both reports are rendered from one list of blocks (headings, paragraphs, tables, images), so
they say the same. Every file goes through :mod:`auvtrack.safe_io` (atomic writes).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

from . import _checks, safe_io
from . import compare_metrics as cm

if TYPE_CHECKING:
    from .compare import ComparisonResult

__all__ = ["blocks", "cell_rows", "markdown", "render_html", "run_rows", "write"]

Block = tuple[Any, ...]

#: Columns of the per-condition tables: (metric, heading, digits).
_COLUMNS = (
    ("rms_position_error", "RMS pos (m)", 3),
    ("rms_rotation_error", "RMS att (rad)", 3),
    ("final_position_error", "final pos (m)", 3),
    ("final_rotation_error", "final att (rad)", 3),
    ("settling_time_position", "settle pos (s)", 3),
    ("settling_time_rotation", "settle att (s)", 3),
    ("peak_abs_u_max", "peak abs u (N, N m)", 3),
    ("mean_abs_u_mean", "mean abs u (N, N m)", 3),
    ("control_energy", "energy (N^2 s)", 3),
    ("saturated_time", "saturated (s)", 3),
)


def _g(x: Optional[float], digits: int = 3) -> str:
    if x is None or x != x:
        return "—"
    return f"{x:.{digits}g}"


def _stat(stats: dict[str, Any], runs: int, digits: int) -> str:
    """The median, with [p5, p95] for a Monte-Carlo set; how many runs it covers if not all."""
    if stats["median"] is None:
        return "—"
    text = _g(stats["median"], digits)
    if runs > 1:
        text += f" [{_g(stats['p5'], 2)}, {_g(stats['p95'], 2)}]"
    if stats["n"] < runs:
        text += f" ({stats['n']}/{runs})"
    return text


def _success(cell: dict[str, Any]) -> str:
    return (
        f"{cell['successes']}/{cell['runs']} = {100 * cell['success_rate']:.0f} % "
        f"[{100 * cell['wilson_low']:.0f}, {100 * cell['wilson_high']:.0f}]"
    )


def _gains(spec: Any) -> str:
    if not spec.gains:
        return "defaults"
    return ", ".join(
        f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in spec.gains.items()
    )


def blocks(result: ComparisonResult, figures: dict[str, str]) -> list[Block]:
    """The report as blocks: ``("h", level, text)``, ``("p", text)``, ``("table", header,
    rows)``, ``("img", alt, file name)``, ``("ul", items)``.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult or ``figures`` not a mapping.
    """
    _checks.require_comparison(result, func="blocks")
    _checks.require_mapping(
        figures, func="blocks", arg="figures", allowed="a mapping of id to path"
    )
    st = result.suite
    labels = [s.label for s in result.controllers]
    load = ", ".join(f"{x:.2f}" for x in result.load_average)
    out: list[Block] = [
        ("h", 1, f"Comparison of controllers on the suite '{st.name}'"),
        ("p", st.description),
        (
            "p",
            f"{len(result.rows)} runs of {len(labels)} controllers in {result.wall_time:.1f} s "
            f"of wall time on {os.cpu_count()} CPUs (load average {load} when the runs ended). "
            f"Suite file: `{Path(st.source).name}`.",
        ),
        ("h", 2, "Controllers"),
        (
            "table",
            ["label", "specification", "kind", "gains"],
            [[s.label, f"`{s.spec}`", s.kind, _gains(s)] for s in result.controllers],
        ),
        ("h", 2, "Conditions"),
        (
            "table",
            ["condition", "group", "vehicles", "runs", "description"],
            [
                [
                    c.name,
                    c.group,
                    ", ".join(_short(v) for v in c.vehicles),
                    str(c.runs),
                    c.description,
                ]
                for c in st.conditions
                if any(k[0] == c.name for k in result.cells)
            ],
        ),
    ]
    if result.thrust_limits:
        limited = list(dict.fromkeys((c, v) for c, v, _ in result.thrust_limits))
        out += [
            (
                "p",
                "Thrust limits of the conditions with `peak_fraction` (N): each controller's own, "
                "the fraction times its largest thruster force in its unsaturated nominal run.",
            ),
            (
                "table",
                ["condition", "vehicle", *labels],
                [
                    [c, v, *(_g(result.thrust_limits.get((c, v, k)), 4) for k in labels)]
                    for c, v in limited
                ],
            ),
        ]
    out += [
        (
            "p",
            "A run succeeds when it does not diverge and its position and attitude errors, "
            "averaged over the last seconds of the run (the condition's [success] window), are "
            "below the condition's thresholds. Success rates carry their 95 % Wilson score "
            "interval. Other metrics: the median over the runs, with the 5th and 95th "
            "percentiles in brackets for a Monte-Carlo set; a count (k/n) when a metric exists "
            "for only some runs (settling: the error stays below "
            f"{st.metrics['settle_position']:g} m or {st.metrics['settle_rotation']:g} rad from "
            "then on). Rank: by success rate, "
            "then median RMS position error, then median RMS attitude error.",
        ),
        ("h", 2, "Success rates"),
    ]
    if "success" in figures:
        out.append(("img", "success rates", figures["success"]))
    for vehicle in result.vehicles():
        conditions = result.conditions(vehicle)
        out.append(("h", 3, f"{vehicle}"))
        rows = []
        for c in conditions:
            row = [c]
            for label in labels:
                cell = result.cells.get((c, vehicle, label))
                row.append("" if cell is None else _success(cell))
            rows.append(row)
        out.append(("table", ["condition", *labels], rows))
    out.append(("h", 2, "Ranking per condition"))
    for vehicle in result.vehicles():
        conditions = result.conditions(vehicle)
        rows = []
        totals: dict[str, list[int]] = {k: [] for k in labels}
        for c in conditions:
            ranks = result.ranks.get((c, vehicle), {})
            rows.append([c, *[str(ranks.get(k, "")) for k in labels]])
            for k, r in ranks.items():
                totals[k].append(r)
        rows.append(
            [
                "**mean rank**",
                *[
                    f"**{sum(totals[k]) / len(totals[k]):.2f}**" if totals[k] else ""
                    for k in labels
                ],
            ]
        )
        out += [("h", 3, vehicle), ("table", ["condition", *labels], rows)]
    out.append(("h", 2, "Metrics side by side"))
    for vehicle in result.vehicles():
        for c in result.conditions(vehicle):
            runs = result.runs_of(c)
            ranks = result.ranks.get((c, vehicle), {})
            rows = []
            for label in sorted(
                (k for k in labels if (c, vehicle, k) in result.cells), key=lambda k: ranks[k]
            ):
                cell = result.cells[(c, vehicle, label)]
                rows.append(
                    [
                        str(ranks[label]),
                        label,
                        _success(cell),
                        *[_stat(cell[m], runs, d) for m, _, d in _COLUMNS],
                    ]
                )
            out += [
                ("h", 3, f"{c} on {vehicle}"),
                ("table", ["rank", "controller", "success", *[h for _, h, _ in _COLUMNS]], rows),
            ]
    failures = [run_row for run_row in result.rows if run_row.get("error")]
    diverged = [run_row for run_row in result.rows if run_row.get("diverged")]
    out.append(("h", 2, "Runs that failed"))
    if diverged:
        groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
        for run_row in diverged:
            key = (run_row["controller"], run_row["condition"], run_row["vehicle"])
            groups.setdefault(key, []).append(run_row)
        out.append(
            (
                "p",
                "Diverged (the run stopped on a non-finite or absurd value, or a controller "
                "fault):",
            )
        )
        out.append(
            (
                "table",
                ["controller", "condition", "vehicle", "runs", "earliest at (s)", "fault"],
                [
                    [
                        k,
                        c,
                        v,
                        f"{len(g)}/{result.runs_of(c)}",
                        _g(min(x["diverged_at"] or math.inf for x in g)),
                        ", ".join(sorted({str(x["fault"]) for x in g})),
                    ]
                    for (k, c, v), g in groups.items()
                ],
            )
        )
    if failures:
        seen: dict[tuple[str, str], list[dict[str, Any]]] = {}
        for run_row in failures:
            seen.setdefault((run_row["controller"], run_row["error"]), []).append(run_row)
        out.append(("p", "Raised an exception (the run counts as a failure):"))
        out.append(
            (
                "table",
                ["controller", "runs", "first at", "error"],
                [
                    [
                        k,
                        str(len(v)),
                        f"{v[0]['condition']} on {v[0]['vehicle']}, run {v[0]['run']}",
                        f"`{_one_line(msg)}`",
                    ]
                    for (k, msg), v in seen.items()
                ],
            )
        )
    if not diverged and not failures:
        out.append(("p", "None: every run ended without divergence or exception."))
    out.append(("h", 2, "Error envelopes"))
    for fig_id, fig_path in figures.items():
        if fig_id.startswith("envelopes_"):
            out.append(("img", fig_id.replace("_", " "), fig_path))
    out.append(("h", 2, "Effort against accuracy"))
    if "effort" in figures:
        out.append(("img", "effort against accuracy", figures["effort"]))
    out.append(
        (
            "p",
            "Files: `results.csv` (one row per controller, condition and vehicle), `runs.csv` "
            "(one row per run), `results.json` (both, strict JSON).",
        )
    )
    return out


def _short(vehicle: str) -> str:
    from .compare import vehicle_label

    return vehicle_label(vehicle)


def _one_line(text: str, limit: int = 160) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 1] + "…"


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(items: Sequence[Block]) -> str:
    """Markdown of report blocks (tables as GitHub pipe tables).

    Raises
    ------
    TypeError
        If ``items`` is not a sequence of blocks (tuples, :func:`blocks`).
    """
    _check_blocks(items, "markdown")
    lines: list[str] = []
    for b in items:
        if b[0] == "h":
            lines += ["#" * b[1] + " " + b[2], ""]
        elif b[0] == "p":
            lines += [b[1], ""]
        elif b[0] == "ul":
            lines += [f"- {x}" for x in b[1]] + [""]
        elif b[0] == "img":
            lines += [f"![{b[1]}]({Path(b[2]).name})", ""]
        elif b[0] == "table":
            header, rows = b[1], b[2]
            lines.append("| " + " | ".join(_md_cell(h) for h in header) + " |")
            lines.append("|" + "---|" * len(header))
            lines += ["| " + " | ".join(_md_cell(x) for x in r) + " |" for r in rows]
            lines.append("")
    return "\n".join(lines)


def _inline(text: str) -> str:
    """Escaped HTML of a line, with `code` and **bold** of the Markdown kept."""
    s = html.escape(str(text))
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", s)


_MIME = {".png": "image/png", ".svg": "image/svg+xml"}

_CSS = (
    "body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;"
    "color:#222}table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}"
    "th,td{border:1px solid #ccc;padding:0.25em 0.5em;text-align:left}th{background:#f3f3f3}"
    "img{max-width:100%;height:auto}code{background:#f3f3f3;padding:0 0.2em}"
)


def _check_blocks(items: Any, func: str) -> None:
    allowed = "a sequence of report blocks (tuples from blocks())"
    if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise TypeError(f"{func}: items must be {allowed}, got {type(items).__name__}")
    for i, b in enumerate(items):
        if not (isinstance(b, tuple) and b and isinstance(b[0], str)):
            raise TypeError(f"{func}: items[{i}] must be a block (a tuple), got {b!r:.60}")


def render_html(items: Sequence[Block], title: str) -> str:
    """A self-contained HTML page of report blocks: the PNG or SVG figures are embedded as
    base64 data URIs (a PDF figure is linked, browsers do not inline it).

    Raises
    ------
    TypeError
        If ``items`` is not a sequence of blocks (tuples, :func:`blocks`) or ``title`` not a str.
    OSError
        When a figure file of an ``img`` block cannot be read.
    """
    _check_blocks(items, "render_html")
    _checks.require(title, str, func="render_html", arg="title", allowed="a str")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
    ]
    for b in items:
        if b[0] == "h":
            parts.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            parts.append(f"<p>{_inline(b[1])}</p>")
        elif b[0] == "ul":
            parts.append("<ul>" + "".join(f"<li>{_inline(x)}</li>" for x in b[1]) + "</ul>")
        elif b[0] == "img":
            path = Path(b[2])
            mime = _MIME.get(path.suffix.lower())
            if mime is None:
                parts.append(f'<p><a href="{html.escape(path.name)}">{html.escape(b[1])}</a></p>')
            else:
                data = base64.b64encode(path.read_bytes()).decode("ascii")
                parts.append(
                    f'<p><img alt="{html.escape(b[1])}" src="data:{mime};base64,{data}"></p>'
                )
        elif b[0] == "table":
            head = "".join(f"<th>{_inline(h)}</th>" for h in b[1])
            body = "".join(
                "<tr>" + "".join(f"<td>{_inline(x)}</td>" for x in r) + "</tr>" for r in b[2]
            )
            parts.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def cell_rows(result: ComparisonResult) -> list[dict[str, Any]]:
    """One flat row per controller, condition and vehicle (the rows of ``results.csv``).

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    """
    _checks.require_comparison(result, func="cell_rows")
    groups = {c.name: c.group for c in result.suite.conditions}
    out = []
    for (c, v, k), cell in result.cells.items():
        row: dict[str, Any] = {
            "condition": c,
            "group": groups[c],
            "vehicle": v,
            "controller": k,
            "rank": result.ranks[(c, v)][k],
        }
        row.update(
            {
                key: cell[key]
                for key in (
                    "runs",
                    "successes",
                    "success_rate",
                    "wilson_low",
                    "wilson_high",
                    "diverged",
                    "errors",
                )
            }
        )
        if (c, v, k) in result.thrust_limits:  # a peak_fraction condition: its own limit
            row["thrust_limit"] = result.thrust_limits[(c, v, k)]
        for m in cm.SCALARS:
            for s in ("median", "p5", "p95"):
                row[f"{m}_{s}"] = cell[m][s]
        out.append(row)
    return out


def run_rows(result: ComparisonResult) -> list[dict[str, Any]]:
    """One flat row per run (the rows of ``runs.csv``): the 6 entries of ``peak_abs_u`` and
    ``mean_abs_u`` as ``peak_abs_u_1`` ... ``mean_abs_u_6``.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    """
    _checks.require_comparison(result, func="run_rows")
    out = []
    for r in result.rows:
        row = {k: v for k, v in r.items() if k not in ("peak_abs_u", "mean_abs_u")}
        for key in ("peak_abs_u", "mean_abs_u"):
            values = r.get(key) or [None] * 6
            row.update({f"{key}_{i + 1}": x for i, x in enumerate(values)})
        out.append(row)
    return out


def _csv_text(rows: Sequence[dict[str, Any]]) -> str:
    columns: list[str] = []
    for r in rows:
        columns.extend(k for k in r if k not in columns)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
    return buf.getvalue()


def write(
    result: ComparisonResult,
    out_dir: Union[str, os.PathLike],
    *,
    force: bool = False,
    fmt: str = "png",
) -> list[str]:
    """Writes the report, the tables and the figures into ``out_dir``; returns the files.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    ValueError
        If ``out_dir`` is not usable (:func:`auvtrack.safe_io.prepare_output_dir`), or ``fmt``
        is not png, pdf or svg.
    OSError
        When a file cannot be written (:mod:`auvtrack.safe_io`; files replaced are left as they
        were).
    """
    _checks.require_comparison(result, func="write")
    from . import compare_figures

    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"fmt must be png, pdf or svg, got {fmt!r}")
    out = safe_io.prepare_output_dir(out_dir, force=force, what="out")
    figures = compare_figures.write_all(result, out, fmt=fmt)
    items = blocks(result, figures)
    title = f"Comparison of controllers: {result.suite.name}"
    written = list(figures.values())
    written.append(safe_io.write_text(out / "report.md", markdown(items)))
    written.append(safe_io.write_text(out / "report.html", render_html(items, title)))
    cells = cell_rows(result)
    runs = run_rows(result)
    written.append(safe_io.write_text(out / "results.csv", _csv_text(cells)))
    written.append(safe_io.write_text(out / "runs.csv", _csv_text(runs)))
    doc = {
        "suite": {
            "name": result.suite.name,
            "description": result.suite.description,
            "file": result.suite.source,
            "metrics": result.suite.metrics,
        },
        "controllers": [
            {"label": s.label, "spec": s.spec, "kind": s.kind, "gains": _plain(s.gains)}
            for s in result.controllers
        ],
        "conditions": [
            {
                "name": c.name,
                "group": c.group,
                "description": c.description,
                "vehicles": c.vehicles,
                "runs": c.runs,
            }
            for c in result.suite.conditions
        ],
        "wall_time": result.wall_time,
        "load_average": list(result.load_average),
        "cells": cells,
        "runs": runs,
    }
    written.append(safe_io.write_json(out / "results.json", doc))
    return written


def _plain(gains: dict[str, Any]) -> dict[str, Any]:
    """Gains as JSON values (an object, e.g. a vehicle model, by its repr)."""
    return {
        k: v if isinstance(v, (int, float, str, bool, list)) or v is None else repr(v)
        for k, v in gains.items()
    }
