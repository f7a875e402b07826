"""Runs every benchmark of `make bench` and writes bench/RESULTS.md (figures only, no assertion).

1. The Google Benchmark executables bench_*.cpp in the build folder (JSON output kept next to
   them), summarised as median/min/max of the repetitions (wall clock and CPU).
2. valgrind --tool=callgrind instruction counts per step of bench/profile_closed_loop.cpp, which
   are stable on a noisy shared machine where timings are not.
3. bench/bench_python.py (simulate, the NumPy ratio, batch scaling, memory).

Usage: python bench/run_bench.py --build build/bench --out bench/RESULTS.md [--quick]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parents[1]
BENCHES = [
    "bench_so3",
    "bench_dynamics",
    "bench_rk4",
    "bench_virtual_velocity",
    "bench_controllers",
    "bench_closed_loop",
]
PROFILES = {
    "1+": "closed-loop step, Controller 1+",
    "2+": "closed-loop step, Controller 2+",
    "1": "closed-loop step, Controller 1",
    "2": "closed-loop step, Controller 2",
    "vv": "kinematic level (with the helix reference)",
    "rk4": "rk4_step on a State",
    "simulate": "simulate() step, Controller 1+, with a recorder",
    "simulate2+": "simulate() step, Controller 2+, ODIN, with a recorder",
    "simulate2+full": "simulate() step, Controller 2+, full-M vehicle, with a recorder",
    "simulate2+arrays": "simulate() step, Controller 2+, ODIN, into SampleArrays (all 39 doubles)",
    "simulate2+errors": "simulate() step, Controller 2+, ODIN, SampleArrays of t and abs(e_p) only",
}

# Instructions per step of profile_closed_loop before the optimisation (main at 15e2eca), measured
# with the same driver and command; kept here so that every RESULTS.md shows before and after.
IR_BEFORE = {
    "1+": 4352,
    "2+": 4456,
    "1": 5300,
    "2": 5296,
    "vv": 1434,
    "rk4": 2372,
    "simulate": 4697,
}

# The same counts at the start of issue 16 (main at c642ebd), the baseline of its changes.
IR_ISSUE16 = {
    "1+": 3163,
    "2+": 3278,
    "1": 4463,
    "2": 4596,
    "vv": 1112,
    "rk4": 1438,
    "simulate": 3448,
    "simulate2+": 3563,
    "simulate2+full": 4567,
}

# The same counts on main at bc7ea10 (SIMD lanes merged), before the scalar step's changes of
# issue 16 item 1 (all_finite as one comparison, the virtual velocity's products and the
# helix's sine and cosine written out).
IR_LANES = {
    "1+": 3197,
    "2+": 2883,
    "1": 4443,
    "2": 4614,
    "vv": 1134,
    "rk4": 1438,
    "simulate": 3482,
    "simulate2+": 3168,
    "simulate2+full": 4104,
}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run_cpp(build: Path, min_time: float) -> dict:
    for name in BENCHES:
        exe = build / "bench" / name
        out = build / "bench" / f"{name}.json"
        cmd = [
            str(exe),
            f"--benchmark_min_time={min_time}",
            "--benchmark_format=console",
            f"--benchmark_out={out}",
            "--benchmark_out_format=json",
        ]
        print("$", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    return load_cpp(build)


def load_cpp(build: Path) -> dict:
    results = {}
    for name in BENCHES:
        data = json.loads((build / "bench" / f"{name}.json").read_text())
        for b in data["benchmarks"]:
            if b.get("run_type") != "aggregate":
                continue
            entry = results.setdefault(b["run_name"], {"file": name, "unit": b["time_unit"]})
            entry[b["aggregate_name"]] = {
                "real": b["real_time"],
                "cpu": b["cpu_time"],
                "step": b.get("step"),
                "items_per_second": b.get("items_per_second"),
            }
    return results


def run_callgrind(build: Path, steps: int) -> dict:
    if not shutil.which("valgrind"):
        print("valgrind not found: no instruction counts")
        return {}
    exe = build / "bench" / "profile_closed_loop"
    out = {}
    for what in PROFILES:
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--callgrind-out-file=/dev/null",
            "--toggle-collect=*measured*",
            str(exe),
            what,
            str(steps),
        ]
        print("$", " ".join(cmd), flush=True)
        p = subprocess.run(cmd, capture_output=True, text=True, check=True)
        m = re.search(r"Collected : (\d+)", p.stderr)
        out[what] = int(m.group(1)) / steps if m else float("nan")
    return out


def _change(now: float, base: Optional[int]) -> str:
    """now against base in per cent, or "-" when there is no base."""
    return "-" if base is None else f"{100 * (now / base - 1):+.0f}%"


def fmt_ns(x: float) -> str:
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}"


def write_results(path: Path, meta: dict, cpp: dict, ir: dict, py: dict) -> None:
    def med(name, key="real"):
        return cpp[name]["median"][key]

    def step_target(name):
        e = cpp[name]
        return (
            f"{med(name):.0f} ns (CPU {med(name, 'cpu'):.0f}; min {e['min']['real']:.0f}, "
            f"max {e['max']['real']:.0f})"
        )

    closed = [
        ("Controller 1+", "BM_ClosedLoopStep_HierarchicalAdaptive<double>/repeats:10"),
        ("Controller 2+", "BM_ClosedLoopStep_HierarchicalRise<double>/repeats:10"),
        ("Controller 1", "BM_ClosedLoopStep_EulerAdaptive<double>/repeats:10"),
        ("Controller 2", "BM_ClosedLoopStep_EulerRise<double>/repeats:10"),
    ]
    vv = "BM_VirtualVelocity<double, Feedforward::paper>/repeats:10"
    sim = py["simulate"]
    worst_sim = max(sim.values(), key=lambda s: s["median"])
    ratios = py["numpy"]
    worst_ratio = min(r["ratio"] for r in ratios.values())
    batch = py["batch"]
    mem = py["memory"]["1000"]

    def verdict(ok: bool) -> str:
        return "met" if ok else "**missed**"

    lines = [
        "# auvtrack benchmark results",
        "",
        "Written by `make bench` (bench/run_bench.py); figures only, nothing here is "
        "asserted by the tests.",
        "",
        f"- Date: {meta['date']}",
        f"- Machine: {meta['cpu']}, {meta['cores']} cores, {meta['system']}; load average "
        f"{meta['load_start']:.2f} at the start, {meta['load_end']:.2f} at the end (the "
        "machine is shared: "
        "a load above 0 inflates wall-clock figures, CPU figures less so)",
        f"- Compiler: {meta['compiler']}; Release (-O3 -DNDEBUG), double unless stated",
        "- Commands: `make bench`, i.e. "
        "`cmake -S . -B build/bench -DCMAKE_BUILD_TYPE=Release -DAUVTRACK_BUILD_BENCH=ON "
        "-DAUVTRACK_BUILD_TESTS=OFF -DAUVTRACK_BUILD_PYTHON=OFF && cmake --build build/bench` then "
        f"`{meta['run_cmd']}`, which runs each `build/bench/bench/bench_*` "
        f"with `--benchmark_min_time={meta['min_time']}` (10 repetitions each), "
        "`valgrind --tool=callgrind --toggle-collect='*measured*' "
        "build/bench/bench/profile_closed_loop WHAT "
        f"{meta['ir_steps']}` and `.venv/bin/python bench/bench_python.py`",
        "",
        "## Targets",
        "",
        "| target | measured (median) | verdict |",
        "| --- | --- | --- |",
    ]
    for label, name in closed:
        lines.append(
            f"| closed-loop step (reference + kinematic level + controller + RK4), {label}: "
            f"<= 500 ns | {step_target(name)} | {verdict(med(name) <= 500)} |"
        )
    lines.append(
        f"| kinematic level alone (V_r, V_r'): <= 100 ns | {step_target(vv)} | "
        f"{verdict(med(vv) <= 100)} |"
    )
    lines.append(
        f"| `auvtrack.simulate`, 25 s helix, dt = 1 ms, recorded, from Python: <= 25 ms | "
        f"slowest controller {worst_sim['median']:.1f} ms (min {worst_sim['min']:.1f}, max "
        f"{worst_sim['max']:.1f}); per step at 2 500 / 25 000 / 250 000 steps: "
        + " / ".join(f"{v:.0f}" for v in py["linearity"].values())
        + " ns | "
        f"{verdict(worst_sim['median'] <= 25)} |"
    )
    lines.append(
        f"| per step against pure NumPy (tests/python/reference.py), same run: >= 300x | "
        f"smallest ratio {worst_ratio:.0f}x | {verdict(worst_ratio >= 300)} |"
    )
    control = ""
    t1 = cpp.get(
        "BM_ClosedLoopThroughput_HierarchicalAdaptive<double>/repeats:10/real_time/threads:1"
    )
    t2 = cpp.get(
        "BM_ClosedLoopThroughput_HierarchicalAdaptive<double>/repeats:10/real_time/threads:2"
    )
    if t1 and t2:
        ratio = t2["median"]["items_per_second"] / t1["median"]["items_per_second"]
        control = (
            f"; control: the C++ closed-loop step run on 2 threads at once gave {ratio:.2f}x the "
            "throughput of 1 thread in this same run, i.e. what the shared machine gave to "
            "parallel work"
        )
    lines.append(
        f"| `simulate_batch`, 2 threads against 1 (8 runs of the helix): >= 1.8x | "
        f"{batch['speedup']:.2f}x (medians; minima {batch['speedup_best']:.2f}x); process CPU time "
        f"over wall time with 2 threads {batch['2']['parallelism']:.2f}{control} | "
        f"{verdict(batch['speedup'] >= 1.8)} |"
    )
    lines.append(
        f"| 1-hour run at 1 kHz with record_every=1000: well under 1 GB | result "
        f"{mem['result_bytes'] / 1e6:.2f} MB, peak traced allocation "
        f"{mem['peak_traced_bytes'] / 1e6:.2f} MB "
        f"({mem['samples']} samples) | {verdict(mem['peak_traced_bytes'] < 1e8)} |"
    )
    lines += [
        "",
        "How to read these on a shared 2-core machine: the single-thread targets are "
        "wall-clock medians, "
        "with the CPU time next to them; the load average above says how busy the machine was. The "
        "batch scaling needs both cores free: when another process keeps one core busy, "
        "the kernel keeps "
        "both batch threads on the other core (CPU time over wall time stays near 1.0 however many "
        "threads run), and the C++ control row shows how much parallel throughput the "
        "machine gave at "
        "that time. A figure that misses for that reason is a property of the machine at "
        "that moment, "
        "not of the code: rerun `make bench` when `uptime` shows a load well below 1.",
    ]
    lines += [
        "",
        "## Instructions per step (callgrind; stable where timings are not)",
        "",
        "| what | before (main 15e2eca) | issue 16 start (c642ebd) | lanes merged (bc7ea10) | now "
        "| change since c642ebd | since bc7ea10 |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for what, label in PROFILES.items():
        now = ir.get(what)
        if now is None:
            continue
        before = IR_BEFORE.get(what, "-")
        start, lanes = IR_ISSUE16.get(what), IR_LANES.get(what)
        lines.append(
            f"| {label} | {before} | {start or '-'} | {lanes or '-'} | {now:.0f} | "
            f"{_change(now, start)} | {_change(now, lanes)} |"
        )
    lines += [
        "",
        "## Python (bench/bench_python.py)",
        "",
        "| controller | simulate 25 s helix median ms (min, max) | ns/step | NumPy us/step "
        "| ratio |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, s in sim.items():
        r = ratios[name]
        lines.append(
            f"| {name} | {s['median']:.2f} ({s['min']:.2f}, {s['max']:.2f}) | "
            f"{s['ns_per_step']:.0f} | "
            f"{r['numpy_ns_per_step'] / 1e3:.0f} | {r['ratio']:.0f}x |"
        )
    lines += [
        "",
        f"Batch of 8 runs of the 25 s helix: 1 thread {batch['1']['median']:.1f} ms "
        f"({batch['1']['steps_per_s'] / 1e6:.2f} M steps/s), 2 threads "
        f"{batch['2']['median']:.1f} ms "
        f"({batch['2']['steps_per_s'] / 1e6:.2f} M steps/s).",
        "",
    ]
    memory = py["memory"]
    lines += [
        "Memory of a 1-hour run at 1 kHz (3 600 000 steps): "
        + "; ".join(
            f"record_every={k}: {v['samples']} samples, {v['result_bytes'] / 1e6:.2f} MB held, "
            f"peak traced {v['peak_traced_bytes'] / 1e6:.2f} MB, {v['seconds']:.2f} s"
            for k, v in memory.items()
            if k.isdigit()
        )
        + f"; record_every=1 would hold {memory['record_every_1_bytes'] / 1e9:.2f} GB (not run).",
        "",
    ]
    lines += [
        "## All C++ benchmarks (wall clock; CPU in parentheses)",
        "",
        "| benchmark | median | min | max | unit |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, e in cpp.items():
        cell = {
            k: f"{fmt_ns(e[k]['real'])} ({fmt_ns(e[k]['cpu'])})" for k in ("median", "min", "max")
        }
        step = e["median"].get("step")
        extra = f"; per step {step * 1e9:.0f} ns" if step else ""
        lines.append(
            f"| {name.replace('/repeats:10', '')} | {cell['median']} | {cell['min']} | "
            f"{cell['max']} | "
            f"{e['unit']}{extra} |"
        )
    # The section of bench/bench_user_controllers.py is measured and written by hand (its figures
    # need a quiet machine and a note on the load): keep it across regenerations.
    kept = ""
    marker = "\n## User controllers and trajectories"
    if path.exists() and marker in path.read_text():
        old = path.read_text()
        kept = old[old.index(marker) :]
    path.write_text("\n".join(lines) + "\n" + kept)
    print(f"wrote {path}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", type=Path, default=ROOT / "build" / "bench")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "RESULTS.md")
    parser.add_argument(
        "--quick", action="store_true", help="short runs (a smoke test of the script)"
    )
    parser.add_argument(
        "--reuse",
        action="store_true",
        help="rewrite RESULTS.md from the JSON files of the last run (callgrind is rerun)",
    )
    args = parser.parse_args()
    min_time = 0.02 if args.quick else 0.2
    ir_steps = 2000 if args.quick else 20000
    compiler = subprocess.run(
        ["c++", "--version"], capture_output=True, text=True
    ).stdout.splitlines()[0]
    meta = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()}",
        "compiler": compiler,
        "load_start": os.getloadavg()[0],
        "min_time": min_time,
        "ir_steps": ir_steps,
        "run_cmd": "python bench/run_bench.py" + (" --quick" if args.quick else ""),
    }
    py_json = args.build / "bench_python.json"
    if args.reuse:
        cpp = load_cpp(args.build)
        meta.update(json.loads((args.build / "bench_meta.json").read_text()))
    else:
        cpp = run_cpp(args.build, min_time)
    ir = run_callgrind(args.build, ir_steps)
    if not args.reuse:
        cmd = [sys.executable, str(ROOT / "bench" / "bench_python.py"), "--json", str(py_json)]
        if args.quick:
            cmd.append("--quick")
        print("$", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    py = json.loads(py_json.read_text())
    if not args.reuse:
        meta["load_end"] = os.getloadavg()[0]
        (args.build / "bench_meta.json").write_text(json.dumps(meta))
    write_results(args.out, meta, cpp, ir, py)
    return 0


if __name__ == "__main__":
    sys.exit(main())
