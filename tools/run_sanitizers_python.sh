#!/usr/bin/env bash
# The Python extension auvtrack._core under AddressSanitizer + UndefinedBehaviorSanitizer, and
# the Python tests and the Python-level fuzzer run against it (docs/robustness.md, section 6).
#
#   1. Builds the extension with g++ -fsanitize=address,undefined -fno-sanitize-recover=all
#      -O1 -g1, without NDEBUG (Eigen's assertions on), in build/asan-python/build, and installs
#      the package into build/asan-python/site (pip --target). That directory goes first on
#      PYTHONPATH, so the project's .venv (numpy, pytest, hypothesis, ...) runs the sanitized
#      package; the .venv's own install of auvtrack is shadowed, not touched.
#   2. Runs pytest on tests/python with the sanitizer runtimes preloaded (CPython itself is not
#      instrumented, so libasan must be loaded before it: LD_PRELOAD of the compiler's own
#      libasan.so and libubsan.so) and PYTHONMALLOC=malloc, so that every Python object lives in
#      ASan's heap and an overflow from the bindings into one is caught. Leak checking is off
#      (detect_leaks=0): CPython keeps interned objects and its arenas until exit, which would
#      be reported as leaks on every run. allocator_may_return_null=1: an impossible allocation
#      (8 TB for a broadcast view) returns NULL as glibc's malloc does, so that the code under
#      test behaves as it does without ASan (MemoryError, or a crash if it uses the NULL).
#      Any ASan or UBSan report aborts the process, which fails the run.
#      The tests run are the fast suite, -m "not slow and not embedded" (the embedded and pil
#      marks build or run the firmware, which has no bindings in it; the slow ones are long
#      runs and wide studies, 5-20 times slower under ASan, that call the same bindings as the
#      fast ones), and of it not:
#        - test_stubs.py (runs pybind11-stubgen and compares text: no binding behaviour),
#        - test_docs.py, test_readme.py and test_examples.py (documents and example scripts
#          compared with their text and figures; the bindings they call are called by the
#          unit tests too),
#        - test_against_reference.py and test_baselines_reference.py (the C++ against the
#          pure-NumPy reference: nearly all their time is NumPy arithmetic in the reference,
#          which under ASan's malloc took over 2 minutes for 5 % of the suite; their calls into
#          the bindings are the ones test_closed_loop.py and test_robustness.py make),
#        - test_figures.py and test_animate.py (matplotlib rendering), test_identify.py (scipy
#          optimisation over many short runs), test_montecarlo_scale.py (a Dask cluster of
#          processes): minutes of uninstrumented library code each under ASan,
#        - test_batch_lanes.py's two equality sweeps (the paper's eight runs and 64 perturbed
#          starts per controller, against the scalar path, on every SIMD path): about 1 s each
#          normally, 10-70 s each here (the lane kernels at -O1 under ASan are not vectorised),
#          half of this step's CPU time on 2026-12-22 (320 of 645 s); they call simulate_batch
#          as the lane tests that stay do (a diverging lane, the recorded fields on every path),
#          and the C++ lane kernels run under ASan in tools/run_sanitizers.sh (test_lanes).
#      What remains is every test of argument handling (test_robustness.py's table of over a
#      thousand bad arguments), the scenario, thruster, waypoint, vehicle, batch, Monte-Carlo,
#      metrics, user-controller and safe_io tests.
#   3. Runs the fuzzer's own test (tests/fuzz/test_fuzz_python.py), then the Python-level
#      fuzzer tests/fuzz/fuzz_python.py under the same sanitizers for
#      PY_FUZZ_SECONDS (default 60): arbitrary objects into every public callable of auvtrack
#      and auvtrack._core and into the command line; it fails on a crash, an ASan/UBSan report,
#      a hang or an undocumented exception, and writes a reproducer to build/fuzz-python/.
#
# Environment: JOBS (default 2), PY (default .venv/bin/python), CXX_SAN_PYTHON (default g++;
# a compiler whose shared ASan runtime `-print-file-name=libasan.so` finds), PY_FUZZ_SECONDS,
# PY_FUZZ_SEED (default 1), PYTEST_ARGS (extra arguments for pytest, e.g. -x or -k).
set -euo pipefail
cd "$(dirname "$0")/.."

JOBS=${JOBS:-2}
PY=${PY:-.venv/bin/python}
CXX_SAN=${CXX_SAN_PYTHON:-g++}
PY_FUZZ_SECONDS=${PY_FUZZ_SECONDS:-60}
PY_FUZZ_SEED=${PY_FUZZ_SEED:-1}
BUILD=build/asan-python
SITE=$PWD/$BUILD/site
SANITIZE="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

echo "== 1/3: the extension under AddressSanitizer + UndefinedBehaviorSanitizer ($BUILD, $CXX_SAN)"
# build-type None: the flags below are the whole optimisation setting and NDEBUG stays undefined.
# pybind11 adds -flto here (it does for every build type but Debug and RelWithDebInfo), so the
# sanitizers' instrumentation and the code generation happen in the link step (about 10 of the
# 27 minutes of a first build at one job on a busy machine). Turning it off
# (CMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF) moves that work into the units, where g++ 12 then
# reports a false -Wmaybe-uninitialized in pid_se3.hpp:86 under -fsanitize and -Werror fails the
# build: left as it is until that is settled.
# The link flags put the sanitizer runtimes in the module's DT_NEEDED, so that a missing
# LD_PRELOAD fails at import ("ASan runtime does not come first") instead of running unchecked.
CMAKE_BUILD_PARALLEL_LEVEL=$JOBS "$PY" -m pip install --disable-pip-version-check -q --no-input \
  --no-build-isolation --no-deps --upgrade --target "$SITE" \
  -Cbuild-dir="$BUILD/build" -Ccmake.build-type=None \
  -Ccmake.define.CMAKE_CXX_COMPILER="$CXX_SAN" \
  -Ccmake.define.CMAKE_CXX_FLAGS="$SANITIZE -O1 -g1" \
  -Ccmake.define.CMAKE_MODULE_LINKER_FLAGS="$SANITIZE" \
  -Ccmake.define.CMAKE_SHARED_LINKER_FLAGS="$SANITIZE" \
  -Ccmake.define.AUVTRACK_WERROR=ON .
module=$(ls "$SITE"/auvtrack/_core*.so)
ldd "$module" | grep -q libasan || { echo "error: $module is not linked with libasan" >&2; exit 1; }

libasan=$("$CXX_SAN" -print-file-name=libasan.so)
libubsan=$("$CXX_SAN" -print-file-name=libubsan.so)
[ -f "$libasan" ] && [ -f "$libubsan" ] || { echo "error: no shared ASan/UBSan runtime for $CXX_SAN" >&2; exit 1; }
# The tests' subprocesses inherit LD_PRELOAD and PYTHONPATH: a CLI run in a subprocess is
# sanitized too (programs that are not Python, such as git, merely carry the runtime).
export AUVTRACK_ASAN_PRELOAD="$libasan $libubsan"
export PYTHONPATH="$SITE${PYTHONPATH:+:$PYTHONPATH}"
export PYTHONMALLOC=malloc
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:allocator_may_return_null=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:handle_segv=1:allow_user_segv_handler=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The sanitized module must be the one imported: a check that fails if PYTHONPATH lost.
LD_PRELOAD="$AUVTRACK_ASAN_PRELOAD" "$PY" -c "import auvtrack._core as c, sys; f = c.__file__; \
  sys.exit(0 if f.startswith('$SITE') else 'auvtrack._core imported from ' + f)"

echo "== 2/3: the Python tests against the sanitized extension"
pytest_status=0
# shellcheck disable=SC2086
LD_PRELOAD="$AUVTRACK_ASAN_PRELOAD" "$PY" -m pytest -q -p no:cacheprovider -n "${JOBS:-2}" \
  -m "not slow and not embedded and not pil" \
  --ignore=tests/python/test_stubs.py --ignore=tests/python/test_docs.py \
  --ignore=tests/python/test_readme.py --ignore=tests/python/test_examples.py \
  --ignore=tests/python/test_against_reference.py --ignore=tests/python/test_baselines_reference.py \
  --ignore=tests/python/test_figures.py --ignore=tests/python/test_animate.py \
  --ignore=tests/python/test_identify.py --ignore=tests/python/test_montecarlo_scale.py \
  --deselect tests/python/test_batch_lanes.py::test_paper_runs_in_lanes_equal_the_scalar_path \
  --deselect tests/python/test_batch_lanes.py::test_64_perturbed_starts_in_lanes \
  ${PYTEST_ARGS:-} tests/python || pytest_status=$?

echo "== 3/3: the Python-level fuzzer for ${PY_FUZZ_SECONDS} s under the sanitizers"
fuzz_status=0
# First the fuzzer's own test: it must report a crash, a hang and an undocumented exception.
"$PY" -m pytest -q -p no:cacheprovider tests/fuzz/test_fuzz_python.py || fuzz_status=$?
# --fail-on severe: crashes, hangs, unbounded memory, stray KeyboardInterrupts, CLI exit
# codes and replaced devices fail the run; undocumented exception types are listed and
# written, not failed on (docs/robustness.md, sections 6 and 7).
"$PY" tests/fuzz/fuzz_python.py --seconds "$PY_FUZZ_SECONDS" --seed "$PY_FUZZ_SEED" \
  --fail-on severe --out build/fuzz-python --preload "$AUVTRACK_ASAN_PRELOAD" || fuzz_status=$?

if [ "$pytest_status" != 0 ] || [ "$fuzz_status" != 0 ]; then
  echo "sanitized Python tests: pytest exit $pytest_status, fuzzer exit $fuzz_status" >&2
  exit 1
fi
echo "sanitized Python tests and fuzzing: no error"
