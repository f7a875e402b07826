"""Command-line interface of auvtrack.

Usage::

    auvtrack reproduce [--out DIR] [--dt DT] [--control-period T]
                       [--vehicle identified|surrogate|FILE] [--quiet]
    auvtrack simulate SCENARIO.toml [--out DIR] [--seed N] [--no-plots] [--quiet]
    auvtrack montecarlo SCENARIO.toml [--runs N] [--seed N] [--out DIR] [--workers N]
                        [--processes] [--no-plots] [--quiet]
    auvtrack --version

Exit codes: 0 on success, 1 if the command failed (e.g. the output could not be written),
2 for invalid usage.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from typing import Optional

__all__ = ["main", "build_parser"]


def _version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover
        pass
    else:
        try:
            return version("auvtrack")
        except PackageNotFoundError:
            pass
    try:
        import auvtrack

        return str(getattr(auvtrack, "__version__", "unknown"))
    except Exception:  # the compiled core may be missing
        return "unknown"


def _step(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 < value <= 0.1):
        raise argparse.ArgumentTypeError(f"must satisfy 0 < value <= 0.1 s, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of the ``auvtrack`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with the ``reproduce``, ``simulate`` and ``montecarlo`` sub-commands.
    """
    parser = argparse.ArgumentParser(
        prog="auvtrack",
        description="Trajectory tracking of underwater vehicles: simulation and reproduction "
        "of the hierarchical-control paper's results.",
    )
    parser.add_argument("--version", action="version", version=f"auvtrack {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    rep = sub.add_parser(
        "reproduce",
        help="run the paper's eight simulations and write report.md, tables.csv and figures",
        description="Run Controllers 1, 1+, 2, 2+ on the helix and the pitch loop with the "
        "paper's gains, and write report.md, tables.csv and PNG figures.",
    )
    rep.add_argument(
        "--out",
        default="results",
        metavar="DIR",
        help="output directory, created if needed (default: results)",
    )
    rep.add_argument(
        "--dt",
        type=_step,
        default=1e-3,
        metavar="DT",
        help="integration step in seconds, 0 < DT <= 0.1 (default: 0.001)",
    )
    rep.add_argument(
        "--control-period",
        type=_step,
        default=None,
        metavar="T",
        help="controller sampling period in seconds, >= DT (default: DT)",
    )
    rep.add_argument(
        "--vehicle",
        default="identified",
        metavar="identified|surrogate|FILE",
        help="the report's vehicle; the two built-in ones are always reported side by side "
        "(default: identified, the vehicle identified from the paper's Tables 3-4, the best "
        "estimate of the model the paper simulated)",
    )
    rep.add_argument("--quiet", action="store_true", help="do not print progress")

    sim = sub.add_parser(
        "simulate",
        help="run one scenario file and write its arrays (.npz), metrics and plots",
        description="Run the closed loop described by a scenario file (docs/scenarios.md) and "
        "write result.npz, metrics.json, metrics.csv and PNG plots into DIR.",
    )
    sim.add_argument("scenario", metavar="SCENARIO.toml", help="the scenario file")
    sim.add_argument("--out", default="out", metavar="DIR", help="output directory (default: out)")
    sim.add_argument(
        "--seed",
        type=_count(0),
        default=None,
        metavar="N",
        help="seed of the run's random generator (default: [simulation] seed)",
    )
    sim.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    sim.add_argument("--quiet", action="store_true", help="print nothing on success")

    mc = sub.add_parser(
        "montecarlo",
        help="run a Monte-Carlo study of a scenario file and write per-run metrics, a "
        "summary and plots",
        description="Sample the [montecarlo] distributions of a scenario file, run the runs in "
        "parallel and write runs.csv, summary.json, summary.md, traces.npz and PNG plots.",
    )
    mc.add_argument("scenario", metavar="SCENARIO.toml", help="the scenario file")
    mc.add_argument(
        "--runs",
        type=_count(1),
        default=None,
        metavar="N",
        help="number of runs (default: [montecarlo] runs)",
    )
    mc.add_argument(
        "--seed",
        type=_count(0),
        default=None,
        metavar="N",
        help="seed of the study (default: [montecarlo] seed)",
    )
    mc.add_argument("--out", default="out", metavar="DIR", help="output directory (default: out)")
    mc.add_argument(
        "--workers",
        type=_count(1),
        default=None,
        metavar="N",
        help="parallel workers (default: the number of CPUs)",
    )
    mc.add_argument(
        "--processes",
        action="store_true",
        help="use a process pool instead of threads (the C++ loop releases the GIL, so "
        "threads are usually enough)",
    )
    mc.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    mc.add_argument(
        "--quiet", action="store_true", help="no progress bar, print nothing on success"
    )
    from .pil import add_subparser as add_pil_subparser  # auvtrack pil: processor in the loop

    add_pil_subparser(sub)
    return parser


def _count(minimum: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value

    return parse


def _simulate(args: argparse.Namespace) -> int:
    from . import scenario

    try:
        sc = scenario.load(args.scenario)
        if args.no_plots:
            sc.outputs["plots"] = False
        result = scenario.run(sc, seed=args.seed)
    except ValueError as exc:
        print(f"auvtrack simulate: error: {exc}", file=sys.stderr)
        return 2
    try:
        files = scenario.write_outputs(result, sc, args.out)
    except OSError as exc:
        print(f"auvtrack simulate: error: cannot write to {args.out!r}: {exc}", file=sys.stderr)
        return 1
    if not args.quiet:
        s = scenario.summarize(result, sc)
        state = (
            f"diverged at t = {result.diverged_at:.3f} s"
            if result.diverged
            else ("success" if s["success"] else "no success")
        )
        print(
            f"{sc.name}: {state}; final errors {s['final_position_error']:.4g} m, "
            f"{s['final_rotation_error']:.4g} rad; peak thrust {s['peak_thrust']:.4g} N; "
            f"saturated {s['saturated_time']:.3g} s"
        )
        for f in files:
            print(f"  wrote {f}")
    return 0


def _montecarlo(args: argparse.Namespace) -> int:

    import concurrent.futures as cf

    from . import montecarlo, scenario

    try:
        sc = scenario.load(args.scenario)
        montecarlo.sample(sc, runs=1, seed=0)  # validates [montecarlo] before any work
    except ValueError as exc:
        print(f"auvtrack montecarlo: error: {exc}", file=sys.stderr)
        return 2
    executor = cf.ProcessPoolExecutor(max_workers=args.workers) if args.processes else None
    try:
        study = montecarlo.run(
            sc,
            runs=args.runs,
            seed=args.seed,
            executor=executor,
            max_workers=args.workers,
            progress=not args.quiet,
        )
    except ValueError as exc:
        print(f"auvtrack montecarlo: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if executor is not None:
            executor.shutdown()
    try:
        files = study.write(args.out, plots=not args.no_plots)
    except OSError as exc:
        print(f"auvtrack montecarlo: error: cannot write to {args.out!r}: {exc}", file=sys.stderr)
        return 1
    if not args.quiet:
        s = study.summary
        fp = s["final_position_error"]
        print(
            f"{sc.name}: {s['runs']} runs, success {100 * s['success_rate']:.1f} %, diverged "
            f"{s['diverged']}; final position error median {fp.get('p50', float('nan')):.4g} m, "
            f"p95 {fp.get('p95', float('nan')):.4g} m"
        )
        for f in files:
            print(f"  wrote {f}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the ``auvtrack`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``None`` uses ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 on success, 1 if the command failed, 2 for invalid usage.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors
        return int(exc.code) if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    if args.command == "reproduce":
        if args.control_period is not None and args.control_period < args.dt:
            print(
                f"auvtrack reproduce: error: --control-period ({args.control_period:g}) must "
                f"be >= --dt ({args.dt:g})",
                file=sys.stderr,
            )
            return 2
        try:
            from .reproduce import run_paper
        except ImportError as exc:
            print(f"auvtrack: error: cannot load the simulation core: {exc}", file=sys.stderr)
            return 1
        try:
            run_paper(
                args.out,
                dt=args.dt,
                control_period=args.control_period,
                progress=None if args.quiet else print,
                vehicle=args.vehicle,
            )
        except OSError as exc:
            print(
                f"auvtrack reproduce: error: cannot write to {args.out!r}: {exc}", file=sys.stderr
            )
            return 1
        except ValueError as exc:
            print(f"auvtrack reproduce: error: {exc}", file=sys.stderr)
            return 2
        return 0
    if args.command == "pil":
        return int(args.func(args))
    if args.command == "simulate":
        return _simulate(args)
    if args.command == "montecarlo":
        return _montecarlo(args)
    parser.print_help(sys.stderr)  # pragma: no cover  (argparse rejects unknown commands)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
