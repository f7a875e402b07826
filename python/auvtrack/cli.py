"""Command-line interface of auvtrack.

Usage::

    auvtrack reproduce [--out DIR] [--force] [--dt DT] [--control-period T]
                       [--vehicle identified|surrogate|FILE] [--format png|pdf|svg]
                       [--dpi N] [--no-animation] [--quiet]
    auvtrack simulate SCENARIO.toml [--out DIR] [--force] [--seed N] [--format png|pdf|svg]
                      [--dpi N] [--no-plots] [--quiet]
    auvtrack montecarlo SCENARIO.toml [--runs N] [--seed N] [--out DIR] [--force] [--workers N]
                        [--processes | --dask local|tcp://HOST:PORT] [--simd PATH]
                        [--format F] [--dpi N] [--no-plots] [--quiet]
    auvtrack pil [--controller 1+|2+] [--trajectory helix|pitch_loop] [--duration S]
                 [--period T] [--target qemu|host] [--out DIR] [--no-plots]
    auvtrack animate RESULT.npz [--out run.gif|run.mp4] [--fps N] [--speed X] [--dpi N]
                     [--follow M]
    auvtrack scenarios list | show NAME | copy NAME DIR [--force]
    auvtrack vehicles list | show NAME | copy NAME DIR [--force]
    auvtrack --version

``SCENARIO.toml`` is a file, or the name of a shipped scenario (``auvtrack scenarios list``).

``--out DIR`` must be a new or empty directory: a directory holding files is refused unless
``--force`` is given (then the files auvtrack writes are replaced, each atomically, and other
files are left alone), and ``''`` is refused. The directory is checked (created, and a probe
file written) before any simulation runs, and every file is written to a temporary name and
renamed over its target, so an interrupted or failed write never leaves a truncated file.

Exit codes: 0 on success, 1 if the command failed (e.g. the output could not be written),
2 for invalid usage (including a refused ``--out``), 130 when interrupted by Ctrl-C (``auvtrack
montecarlo`` first writes the runs that had finished, marked as partial).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from typing import Optional

from . import _interrupt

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
        The parser, with the ``reproduce``, ``simulate``, ``montecarlo``, ``animate``,
        ``scenarios`` and ``vehicles`` sub-commands.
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
    _force_option(rep)
    rep.add_argument("--quiet", action="store_true", help="do not print progress")
    _figure_options(rep)
    rep.add_argument(
        "--no-animation",
        action="store_true",
        help="do not write pitch_loop_all_controllers.gif (about a minute of CPU)",
    )

    sim = sub.add_parser(
        "simulate",
        help="run one scenario file and write its arrays (.npz), metrics and plots",
        description="Run the closed loop described by a scenario file (the documentation's "
        "Scenarios page; `auvtrack scenarios list` shows the shipped ones) and write "
        "result.npz, metrics.json, metrics.csv and figures into DIR.",
    )
    sim.add_argument(
        "scenario",
        metavar="SCENARIO.toml",
        help="the scenario file, or the name of a shipped one (auvtrack scenarios list)",
    )
    sim.add_argument("--out", default="out", metavar="DIR", help="output directory (default: out)")
    _force_option(sim)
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
        "parallel (threads, processes or a Dask cluster) and write runs.csv, summary.json, "
        "summary.md, traces.npz and figures.",
    )
    mc.add_argument(
        "scenario",
        metavar="SCENARIO.toml",
        help="the scenario file, or the name of a shipped one (auvtrack scenarios list)",
    )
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
    _force_option(mc)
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
    mc.add_argument(
        "--simd",
        default=None,
        metavar="PATH",
        help="step the runs that can go in SIMD lanes several at once: auto, avx512, avx2, sse2, "
        "or scalar for none (default: AUVTRACK_SIMD, else scalar); their rows equal the scalar "
        "study's to rounding",
    )
    mc.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    mc.add_argument(
        "--quiet", action="store_true", help="no progress bar, print nothing on success"
    )
    _figure_options(sim)

    mc.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS",
        help="run on a Dask cluster: 'local' starts a LocalCluster of --workers processes on "
        "this machine, tcp://HOST:PORT connects to a running scheduler (needs auvtrack[dask])",
    )
    _figure_options(mc)

    ani = sub.add_parser(
        "animate",
        help="animate a run (result.npz of auvtrack simulate) as a GIF or an MP4",
        description="Draw the vehicle as a body with its axes moving along the desired and "
        "actual paths, with the time, the errors and the inputs beside it. GIF by Pillow; MP4 "
        "by ffmpeg, which must be on the PATH.",
    )
    ani.add_argument("result", metavar="RESULT.npz", help="a result.npz of auvtrack simulate")
    ani.add_argument(
        "--out", default="run.gif", metavar="FILE", help="run.gif or run.mp4 (default: run.gif)"
    )
    ani.add_argument(
        "--fps", type=_count(1), default=10, metavar="N", help="frames per second (default: 10)"
    )
    ani.add_argument(
        "--speed",
        type=_positive,
        default=2.0,
        metavar="X",
        help="simulated seconds per second of animation (default: 2)",
    )
    ani.add_argument(
        "--dpi", type=_count(20, _MAX_DPI), default=80, metavar="N", help="resolution (default: 80)"
    )
    ani.add_argument(
        "--follow",
        type=_positive,
        default=None,
        metavar="M",
        help="a view of half-width M metres that moves with the desired position (default: "
        "the whole paths)",
    )
    ani.add_argument("--title", default=None, help="title (default: from the file)")
    ani.add_argument("--quiet", action="store_true", help="print nothing on success")

    for kind in ("scenarios", "vehicles"):
        what = "scenario" if kind == "scenarios" else "vehicle"
        p = sub.add_parser(
            kind,
            help=f"list, show or copy the {what} files that ship with auvtrack",
            description=f"The {what} files installed with auvtrack: list their names, print "
            "one, or copy one into a folder to edit it.",
        )
        acts = p.add_subparsers(dest="action", metavar="ACTION")
        acts.add_parser("list", help=f"the shipped {kind} and where they are")
        show = acts.add_parser("show", help=f"print a {what} file")
        show.add_argument("name", metavar="NAME")
        cp = acts.add_parser("copy", help=f"copy a {what} file into DIR")
        cp.add_argument("name", metavar="NAME")
        cp.add_argument("dir", metavar="DIR", nargs="?", default=".", help="default: .")
        cp.add_argument("--force", action="store_true", help="overwrite an existing copy")

    from .pil import add_subparser as add_pil_subparser  # auvtrack pil: processor in the loop

    add_pil_subparser(sub)
    from . import compare_cli  # auvtrack compare: controllers side by side on a suite

    compare_cli.add_parser(sub).set_defaults(func=compare_cli.main)
    return parser


def _force_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--force",
        action="store_true",
        help="write into a --out directory that already holds files (the files written are "
        "replaced; without --force such a directory is refused)",
    )


def _output_dir(command: str, args: argparse.Namespace) -> Optional[str]:
    """Checks and creates ``--out`` before any work; None (after printing why) if refused."""
    from . import safe_io

    try:
        safe_io.prepare_output_dir(args.out, force=args.force, what="--out")
    except ValueError as exc:
        print(f"auvtrack {command}: error: {exc}", file=sys.stderr)
        return None
    return str(args.out)


def _interrupted(command: str) -> int:
    print(f"auvtrack {command}: interrupted", file=sys.stderr)
    return 130


def _figure_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--format",
        dest="fig_format",
        choices=("png", "pdf", "svg"),
        default="png",
        help="file format of the figures (default: png; pdf and svg are vector formats)",
    )
    p.add_argument(
        "--dpi",
        type=_count(20, _MAX_DPI),
        default=None,
        metavar="N",
        help="resolution of the figures, dots per inch (default: 120)",
    )


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


#: auvtrack.plotting.MAX_DPI (not imported here: matplotlib would load for every command).
_MAX_DPI = 1200


def _count(minimum: int, maximum: Optional[int] = None) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise argparse.ArgumentTypeError(f"must be <= {maximum}, got {value}")
        return value

    return parse


def _scenario_file(arg: str) -> str:
    """A scenario argument: an existing file, else the name of a shipped scenario."""
    import os

    from . import data_files

    if os.path.exists(arg) or arg.endswith(".toml") and ("/" in arg or os.sep in arg):
        return arg
    try:
        return str(data_files.scenario_path(arg))
    except ValueError:
        raise ValueError(
            f"scenario file not found: {arg} (nor is it the name of a shipped scenario: "
            f"{', '.join(data_files.scenario_names())})"
        ) from None


def _simulate(args: argparse.Namespace) -> int:
    from . import scenario, scenario_plots

    try:
        sc = scenario.load(_scenario_file(args.scenario))
    except ValueError as exc:
        print(f"auvtrack simulate: error: {exc}", file=sys.stderr)
        return 2
    if _output_dir("simulate", args) is None:
        return 2
    try:
        plots = bool(sc.outputs["plots"]) and not args.no_plots
        sc.outputs["plots"] = False  # drawn below, in the format asked for
        result = scenario.run(sc, seed=args.seed)
    except ValueError as exc:
        print(f"auvtrack simulate: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted("simulate")
    try:
        files = scenario.write_outputs(result, sc, args.out)
        if plots and result.t.size:
            files += scenario_plots.scenario_figures(
                result, sc, args.out, fmt=args.fig_format, dpi=args.dpi
            )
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
            f"{sc.name}: {state}; final errors {s['final_position_error']:.4g} m, "  # NaN: none
            f"{s['final_rotation_error']:.4g} rad; peak thrust {s['peak_thrust']:.4g} N; "
            f"saturated {s['saturated_time']:.3g} s"
        )
        for f in files:
            print(f"  wrote {f}")
    return 0


def _montecarlo(args: argparse.Namespace) -> int:
    import concurrent.futures as cf
    import contextlib
    import os
    import warnings

    from . import _core, montecarlo, scenario

    if args.dask is not None and args.processes:
        print(
            "auvtrack montecarlo: error: --dask and --processes exclude each other", file=sys.stderr
        )
        return 2
    try:
        sc = scenario.load(_scenario_file(args.scenario))
        montecarlo.sample(sc, runs=1, seed=0)  # validates [montecarlo] before any work
        # The memory of the whole study, before --out is created (run() checks it again).
        cfg = montecarlo._parse(sc.montecarlo or {}, sc.source)
        runs = args.runs if args.runs is not None else cfg["runs"]
        local = args.dask is None and not args.processes  # runs in this process's threads
        workers = (args.workers or os.cpu_count() or 2) if local else 1
        montecarlo.check_study_memory(sc, runs, cfg["envelope_points"], min(workers, runs))
        _core._resolve_simd(args.simd)  # an unknown or unsupported path, before --out
    except ValueError as exc:
        print(f"auvtrack montecarlo: error: {exc}", file=sys.stderr)
        return 2
    if _output_dir("montecarlo", args) is None:
        return 2
    partial = False
    with contextlib.ExitStack() as stack:
        executor: Optional[cf.Executor] = None
        client = None
        if args.dask is not None:
            try:
                client = stack.enter_context(
                    montecarlo.dask_client(args.dask, workers=args.workers)
                )
            except (ImportError, ValueError, OSError) as exc:
                print(f"auvtrack montecarlo: error: --dask {args.dask}: {exc}", file=sys.stderr)
                return 2 if isinstance(exc, (ImportError, ValueError)) else 1
        elif args.processes:
            executor = stack.enter_context(cf.ProcessPoolExecutor(max_workers=args.workers))
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", montecarlo.NothingRandomWarning)
                study = montecarlo.run(
                    sc,
                    runs=args.runs,
                    seed=args.seed,
                    executor=executor,
                    client=client,
                    max_workers=args.workers,
                    progress=not args.quiet,
                    simd=args.simd,
                )
        except ValueError as exc:
            print(f"auvtrack montecarlo: error: {exc}", file=sys.stderr)
            return 2
        except montecarlo.StudyInterrupted as exc:
            study, partial = exc.result, True
            caught = []
            _interrupt.handled()  # this Ctrl-C is answered: the finished runs are written below
        except KeyboardInterrupt:  # before the study started (e.g. starting the cluster)
            return _interrupted("montecarlo")
        for w in caught:
            if issubclass(w.category, montecarlo.NothingRandomWarning):
                print(f"auvtrack montecarlo: warning: {w.message}", file=sys.stderr)
            else:  # pragma: no cover - passed on as they came
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    try:
        files = study.write(args.out, plots=not args.no_plots, fmt=args.fig_format, dpi=args.dpi)
    except OSError as exc:
        print(f"auvtrack montecarlo: error: cannot write to {args.out!r}: {exc}", file=sys.stderr)
        return 1
    if partial:
        s = study.summary
        print(
            f"auvtrack montecarlo: interrupted: wrote the {s['runs']} of {s['runs_requested']} "
            f"runs that had finished (partial) into {args.out}",
            file=sys.stderr,
        )
        return 130
    if not args.quiet:
        s = study.summary
        fp = s["final_position_error"]
        print(
            f"{sc.name}: {s['runs']} runs, success {100 * s['success_rate']:.1f} %, diverged "
            f"{s['diverged']}, failed {s['failed']}; final position error median "
            f"{fp.get('p50', float('nan')):.4g} m, "
            f"p95 {fp.get('p95', float('nan')):.4g} m"
        )
        for f in files:
            print(f"  wrote {f}")
    return 0


def _animate(args: argparse.Namespace) -> int:
    from . import animate, safe_io

    try:
        # Before any drawing: '' , a directory or a missing folder is refused. An existing file
        # named by --out is replaced, atomically (a failed encoding leaves it as it was).
        safe_io.check_output_file(args.out, what="--out")
        path = animate.animate_file(
            args.result,
            args.out,
            fps=args.fps,
            speed=args.speed,
            dpi=args.dpi,
            title=args.title,
            follow=args.follow,
        )
    except (ValueError, RuntimeError) as exc:
        print(f"auvtrack animate: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"auvtrack animate: error: cannot write {args.out!r}: {exc}", file=sys.stderr)
        return 1
    if not args.quiet:
        print(f"wrote {path}")
    return 0


def _data(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from . import data_files

    kind = args.command
    scen = kind == "scenarios"
    if args.action is None:
        print(f"auvtrack {kind}: error: give an action: list, show or copy", file=sys.stderr)
        return 2
    if args.action == "list":
        folder = data_files.SCENARIOS_DIR if scen else data_files.VEHICLES_DIR
        names = data_files.scenario_names() if scen else data_files.vehicle_names()
        print(f"{kind} in {folder}:")
        width = max(len(n) for n in names) if names else 0
        for n in names:
            path = data_files.scenario_path(n) if scen else data_files.vehicle_path(n)
            print(
                f"  {n:<{width}}  {path.relative_to(folder).as_posix():<32} "
                f"{data_files.describe(path)}".rstrip()
            )
        return 0
    try:
        if args.action == "show":
            path = (
                data_files.scenario_path(args.name) if scen else data_files.vehicle_path(args.name)
            )
            sys.stdout.write(path.read_text())
            return 0
        copy = data_files.copy_scenario if scen else data_files.copy_vehicle
        target = copy(args.name, args.dir, overwrite=args.force)
    except (ValueError, FileExistsError) as exc:
        print(f"auvtrack {kind}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"auvtrack {kind}: error: cannot copy into {args.dir!r}: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {target}")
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
        Exit code: 0 on success, 1 if the command failed, 2 for invalid usage, 130 when Ctrl-C
        interrupted it (also when the command's KeyboardInterrupt was lost and it ran on:
        :mod:`auvtrack._interrupt`).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors
        return int(exc.code) if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    with _interrupt.latched():
        try:
            code = _run_command(args, parser)
        except KeyboardInterrupt:  # one that a command does not report itself
            return _interrupted(args.command or "")
        if _interrupt.tripped() and code != 130:
            return _interrupted(args.command or "")
        return code


def _run_command(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    """The command ``args`` names (parsed by ``parser``); its exit code."""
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
            from .reproduce import resolve_vehicle, run_paper
        except ImportError as exc:
            print(f"auvtrack: error: cannot load the simulation core: {exc}", file=sys.stderr)
            return 1
        # Every argument is checked before --out is created: a bad --vehicle leaves no folder.
        try:
            resolve_vehicle(args.vehicle)
        except ValueError as exc:
            print(f"auvtrack reproduce: error: {exc}", file=sys.stderr)
            return 2
        if _output_dir("reproduce", args) is None:
            return 2
        try:
            run_paper(
                args.out,
                dt=args.dt,
                control_period=args.control_period,
                progress=None if args.quiet else print,
                vehicle=args.vehicle,
                fig_format=args.fig_format,
                dpi=args.dpi,
                animation=not args.no_animation,
            )
        except OSError as exc:
            print(
                f"auvtrack reproduce: error: cannot write to {args.out!r}: {exc}", file=sys.stderr
            )
            return 1
        except ValueError as exc:
            print(f"auvtrack reproduce: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            return _interrupted("reproduce")
        return 0
    if args.command in ("pil", "compare"):
        return int(args.func(args))
    if args.command == "simulate":
        return _simulate(args)
    if args.command == "montecarlo":
        return _montecarlo(args)
    if args.command == "animate":
        return _animate(args)
    if args.command in ("scenarios", "vehicles"):
        return _data(args, parser)
    parser.print_help(sys.stderr)  # pragma: no cover  (argparse rejects unknown commands)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
