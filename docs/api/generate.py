"""Writes the module pages of the API reference (docs/api/<module>.rst) from the package's
``__all__`` lists: one autosummary table per module, one generated page per public name.

Run it after adding a public name (``python docs/api/generate.py``);
tests/python/test_docs.py fails while a page is stale.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: (module, what it holds); the order of the reference.
MODULES = [
    ("auvtrack.simulation", "One closed-loop run in C++: simulate, SimulationResult"),
    ("auvtrack.batch", "Many runs on threads: simulate_batch, BatchResult"),
    ("auvtrack.recorded_fields", "Recording only some quantities: fields=, NotRecorded"),
    ("auvtrack.controllers", "The registered controllers (C++) and your own (Python, C ABI)"),
    ("auvtrack.trajectories", "Helix, pitch loop, waypoints, sampled, your own (C++)"),
    ("auvtrack.so3", "SO(3) operations (C++)"),
    ("auvtrack.vehicles", "Vehicle models and their parameter files"),
    ("auvtrack.thrusters", "Thruster layouts, allocation and saturation"),
    ("auvtrack.scenario", "Scenario files: load, run, summarize, write"),
    ("auvtrack.scenario_schema", "Scenario files: the parsing and validation of each section"),
    ("auvtrack.scenario_result", "The recorded samples of a scenario run"),
    ("auvtrack.scenario_outputs", "A scenario run's metrics and output files"),
    ("auvtrack.montecarlo", "Monte-Carlo studies on threads, processes or a Dask cluster"),
    ("auvtrack.montecarlo_lanes", "A Monte-Carlo study's runs in SIMD lanes (simd=)"),
    ("auvtrack.metrics", "Tracking and effort metrics"),
    ("auvtrack.plotting", "Figures of runs (PNG, PDF, SVG)"),
    ("auvtrack.scenario_plots", "Figures of scenario runs and Monte-Carlo studies"),
    ("auvtrack.animate", "Animations of runs (GIF, MP4)"),
    ("auvtrack.gain_plots", "Figures of the adaptive gains from recorded internal state"),
    ("auvtrack.data_files", "The shipped scenarios and vehicle files"),
    ("auvtrack.compare", "auvtrack compare: controllers side by side on a suite, one report"),
    ("auvtrack.compare_suite", "Suite files of auvtrack compare (the standard and paper suites)"),
    ("auvtrack.compare_controllers", "Controller specifications of a comparison, with gains"),
    ("auvtrack.compare_metrics", "Metrics of a comparison: Wilson intervals, percentiles, ranks"),
    ("auvtrack.compare_report", "report.md, report.html, results.csv and results.json"),
    ("auvtrack.compare_figures", "Envelopes, success rates and effort against accuracy"),
    ("auvtrack.compare_cli", "The compare sub-command's arguments"),
    ("auvtrack.reproduce", "The paper's Section 5 reproduction"),
    ("auvtrack.paper_runs", "The paper's eight runs: controllers, trajectories, vehicles"),
    ("auvtrack.paper_metrics", "Outcomes and Tables 1-4 of the paper's runs"),
    ("auvtrack.paper_report", "The text of the reproduction's report"),
    ("auvtrack.paper_plots", "The paper's Figs. 1-6 and A.1-A.4 from the reproduction's runs"),
    ("auvtrack.reproduction_evidence", "The reproduction's claim scores and computed evidence"),
    ("auvtrack.identification", "The vehicle identified from the paper's published inputs"),
    ("auvtrack.paper_values", "The paper's published numbers"),
    ("auvtrack.safe_io", "Checked output directories, atomic writes, strict JSON"),
    ("auvtrack.resources", "Step and memory limits: the memory this process may use"),
    ("auvtrack.pil", "Processor in the loop: the firmware image in QEMU flies the plant"),
    ("auvtrack.cli", "The auvtrack command"),
    ("auvtrack._core", "The compiled core: state, pose, vehicle, virtual velocity, RK4"),
    ("auvtrack._core.scenario", "The conditions of a scenario run (C++)"),
    ("auvtrack._core.thrusters", "Thruster sets of six and eight (C++)"),
]


def public_names(module: str) -> list[str]:
    """The names a module makes public: its ``__all__``, or (compiled modules) every name
    without a leading underscore that is not a submodule."""
    mod = importlib.import_module(module)
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [
            n
            for n in dir(mod)
            if not n.startswith("_") and type(getattr(mod, n)).__name__ != "module"
        ]
    return sorted(n for n in names if not n.startswith("__"))


def _page_name(module: str) -> str:
    return module.replace("auvtrack._core", "core").replace("auvtrack.", "")


def module_page(module: str) -> str:
    title = f"``{module}``"
    lines = [title, "=" * len(title), "", f".. automodule:: {module}", "   :no-members:", ""]
    lines += [f".. currentmodule:: {module}", "", ".. autosummary::", "   :toctree: generated", ""]
    lines += [f"   {name}" for name in public_names(module)]
    return "\n".join(lines) + "\n"


def index_page() -> str:
    lines = [
        "API reference",
        "=============",
        "",
        "Every public name of the Python package, one page each, from the docstrings (numpydoc)",
        "of the package and of the compiled module ``auvtrack._core`` (whose signatures are those",
        "of its checked-in type stubs); the C++ headers are documented by Doxygen.",
        "",
        "The top-level names are those of their modules: ``auvtrack.simulate`` is",
        ":func:`auvtrack.simulation.simulate`, ``auvtrack.simulate_batch`` is",
        ":func:`auvtrack.batch.simulate_batch`, ``auvtrack.Vehicle`` is",
        ":class:`auvtrack.vehicles.Vehicle`, and ``State``, ``Pose``, ``VirtualVelocity`` and",
        "``rk4_step`` are in :doc:`auvtrack._core <core>`.",
        "",
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 32 68",
        "",
        "   * - module",
        "     - what it holds",
    ]
    for module, what in MODULES:
        lines += [f"   * - :doc:`{module} <{_page_name(module)}>`", f"     - {what}"]
    lines += [
        "   * - `C++ headers <../cpp/index.html>`__",
        "     - The header-only C++17 / Eigen core (Doxygen)",
        "",
        ".. toctree::",
        "   :hidden:",
        "",
    ]
    lines += [f"   {_page_name(m)}" for m, _ in MODULES]
    return "\n".join(lines) + "\n"


def pages() -> dict[str, str]:
    """File name (in docs/api) to content."""
    out = {"index.rst": index_page()}
    out.update({f"{_page_name(m)}.rst": module_page(m) for m, _ in MODULES})
    return out


def main() -> int:
    for name, text in pages().items():
        (HERE / name).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
