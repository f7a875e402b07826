"""The firmware API from C++: builds examples/firmware_loop (a stand-alone CMake project that
finds the installed auvtrack with ``find_package``) and runs its host demo, which drives
``FixedRateController`` in a fixed-rate loop as firmware would (no heap, no exceptions; see
docs/embedded.md). Needs a source checkout, cmake, a C++17 compiler and Eigen.

Usage: python firmware_api.py [BUILD_DIR]
"""

import shutil
import subprocess
import sys
from pathlib import Path

root = Path(__file__).resolve().parents[1]
build = Path(sys.argv[1] if len(sys.argv) > 1 else root / "build" / "firmware_api").resolve()
cmake = shutil.which("cmake", path=str(Path(sys.executable).parent)) or shutil.which("cmake")
if cmake is None:
    sys.exit("firmware_api.py needs cmake")


def run(*cmd: str) -> str:
    print("$", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


prefix = build / "prefix"
run(
    cmake,
    "-S",
    str(root),
    "-B",
    str(build / "auvtrack"),
    "-DAUVTRACK_BUILD_TESTS=OFF",
    "-DAUVTRACK_BUILD_PYTHON=OFF",
)
run(cmake, "--install", str(build / "auvtrack"), "--prefix", str(prefix))
run(
    cmake,
    "-S",
    str(root / "examples" / "firmware_loop"),
    "-B",
    str(build / "firmware_loop"),
    "-DCMAKE_BUILD_TYPE=Release",
    f"-DCMAKE_PREFIX_PATH={prefix}",
)
run(cmake, "--build", str(build / "firmware_loop"), "-j", "2", "--target", "firmware_loop")
exe = build / "firmware_loop" / "firmware_loop"
print(
    run(
        str(exe),
        "--controller",
        "2+",
        "--trajectory",
        "pitch_loop",
        "--duration",
        "20",
        "--every",
        "5000",
    )
)
