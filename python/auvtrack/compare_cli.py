"""The ``auvtrack compare`` sub-command: its arguments and what it runs.

Kept apart from :mod:`auvtrack.compare` so that building the ``auvtrack`` parser imports
nothing heavy (the simulation core is loaded only when the command runs).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "main"]

_SUITES_DIR = Path(__file__).resolve().parent / "data" / "suites"


def _suite_names() -> list[str]:
    return sorted(p.stem for p in _SUITES_DIR.glob("*.toml"))


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``compare`` sub-command to the ``auvtrack`` command's sub-parsers.

    Raises
    ------
    TypeError
        If ``subparsers`` is not the result of ``ArgumentParser.add_subparsers()``.
    """
    if not callable(getattr(subparsers, "add_parser", None)):
        raise TypeError(
            "add_parser: subparsers must be the result of argparse.ArgumentParser."
            f"add_subparsers(), got {type(subparsers).__name__}"
        )
    p = subparsers.add_parser(
        "compare",
        help="compare controllers on a suite of conditions and write one report",
        description="Run controllers (built-ins by name, yours as package.module:Name, each with "
        "gains: NAME,key=value,...) on every condition of a suite (the standard one by "
        "default) and write report.md, report.html, results.csv, runs.csv, results.json and "
        "figures into --out.",
    )
    p.add_argument(
        "controllers",
        nargs="*",
        metavar="CONTROLLER",
        help="1+, 2+, 1, 2, pid, computed_torque, or package.module:Name; gains as "
        "NAME,key=value,... (e.g. 'pid,kp=3' or 'mypkg.ctl:MyPid,label=mine')",
    )
    p.add_argument(
        "--suite",
        default="standard",
        metavar="NAME|FILE",
        help=f"a shipped suite ({', '.join(_suite_names())}) or a suite file (default: standard)",
    )
    p.add_argument("--out", default="compare", metavar="DIR", help="report directory")
    p.add_argument(
        "--force",
        action="store_true",
        help="allow a non-empty --out (its report files are replaced)",
    )
    p.add_argument("--workers", type=int, default=None, metavar="N", help="threads (default: CPUs)")
    p.add_argument(
        "--format",
        dest="fig_format",
        choices=("png", "pdf", "svg"),
        default="png",
        help="figure file format (default: png)",
    )
    p.add_argument(
        "--runs",
        type=int,
        default=None,
        metavar="N",
        help="runs of every Monte-Carlo set instead of the suite's (same draws for run i)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--copy-suite",
        metavar="DIR",
        default=None,
        help="copy the --suite file into DIR (to edit it) and exit",
    )
    return p


def main(args: argparse.Namespace) -> int:
    """Runs ``auvtrack compare`` with parsed arguments; returns the exit code (0 done, 1 a
    failure to write, 2 invalid arguments, 130 interrupted by Ctrl-C: the runs in flight are
    stopped and nothing is written).

    Raises
    ------
    TypeError
        If ``args`` is not an ``argparse.Namespace`` (the parsed arguments of ``auvtrack
        compare``).
    """
    if not isinstance(args, argparse.Namespace):
        raise TypeError(
            f"main: args must be an argparse.Namespace (parsed by auvtrack compare), got "
            f"{type(args).__name__}"
        )
    name = "auvtrack compare"
    if args.copy_suite is not None:
        try:
            from . import compare_suite

            src = compare_suite.resolve(args.suite)
            dest = Path(args.copy_suite)
            if not dest.is_dir():
                raise ValueError(f"--copy-suite: {str(dest)!r} is not a directory")
            target = dest / src.name
            if target.exists() and not args.force:
                raise ValueError(f"--copy-suite: {str(target)!r} exists (--force replaces it)")
            shutil.copyfile(src, target)
        except (ValueError, OSError) as e:
            print(f"{name}: error: {e}", file=sys.stderr)
            return 2
        print(f"wrote {target}")
        return 0
    if not args.controllers:
        print(f"{name}: error: give at least one CONTROLLER", file=sys.stderr)
        return 2
    for option, value in (("--workers", args.workers), ("--runs", args.runs)):
        if value is not None and value < 1:
            print(f"{name}: error: {option} must be >= 1", file=sys.stderr)
            return 2
    try:
        from .compare import run

        result = run(
            args.controllers,
            args.suite,
            out=args.out,
            force=args.force,
            progress=not args.quiet,
            max_workers=args.workers,
            fmt=args.fig_format,
            runs=args.runs,
            what="--out",
        )
    except ValueError as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{name}: error: cannot write to {args.out!r}: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    written = sorted(p.name for p in Path(args.out).iterdir())
    failed = sum(r["error"] is not None for r in result.rows)
    print(
        f"{len(result.rows)} runs in {result.wall_time:.1f} s"
        + (f" ({failed} raised: see the report)" if failed else "")
        + f"; {len(written)} files in {args.out}"
    )
    return 0
