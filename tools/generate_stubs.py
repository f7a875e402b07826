"""Generates python/auvtrack/_core.pyi (and its submodules) from the installed extension module.

Usage: python tools/generate_stubs.py [--check]
With --check it writes nothing and exits 1 if the checked-in stubs differ from freshly generated
ones (tests/python/test_stubs.py runs that check).
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "python" / "auvtrack" / "_core"


def generate(out_dir: Path) -> Path:
    """Runs pybind11-stubgen on auvtrack._core into out_dir; returns the generated package dir."""
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pybind11_stubgen",
            "auvtrack._core",
            "--output-dir",
            str(out_dir),
            "--numpy-array-wrap-with-annotated",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return out_dir / "auvtrack" / "_core"


def differences(a: Path, b: Path) -> list[str]:
    """Relative paths of .pyi files that differ between directories a and b."""
    names = {p.relative_to(a) for p in a.rglob("*.pyi")} | {
        p.relative_to(b) for p in b.rglob("*.pyi")
    }
    return sorted(
        str(n)
        for n in names
        if not (a / n).exists()
        or not (b / n).exists()
        or not filecmp.cmp(a / n, b / n, shallow=False)
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare, write nothing")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        fresh = generate(Path(tmp))
        if args.check:
            diff = differences(fresh, TARGET)
            if diff:
                print("stale stubs (run `make stubs`):", ", ".join(diff))
                return 1
            return 0
        if TARGET.exists():
            shutil.rmtree(TARGET)
        shutil.copytree(fresh, TARGET)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
