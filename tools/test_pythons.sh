#!/usr/bin/env bash
# Builds and tests auvtrack on every CPython from 3.9 to 3.13 that this machine has (pyenv keeps
# them under ~/.pyenv/versions; a missing one is skipped with a printed line), each with the
# oldest and the newest numpy that it supports. One wheel is built per Python (the extension does
# not compile against numpy's headers, so one build serves both numpy versions); each
# (Python, numpy) pair gets its own virtual environment under build/pythons/ and runs the fast
# test suite (pytest -m "not slow and not embedded"; the full suite runs on the main Python in
# `make test-python`). A summary table is printed at the end; any failure fails the script.
#
# What it costs, and what keeps it down (make test's time budget, CONTRIBUTING.md):
#   - The wheels are built with -O1 and without link-time optimisation (WHEEL_OPT,
#     CMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG", CMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF, which
#     stops pybind11's -flto): they test the Python layer, the bindings and the ABI on each
#     Python, not speed, and build in a fraction of the time of -O3 with LTO (the figures are
#     in CONTRIBUTING.md). The results are the same:
#     the tests compare with tolerances of 1e-9, far above what a different optimisation level
#     changes. The wheel of the project's own .venv Python is built with the same settings as
#     `make install` (-O3) instead, so that its build directory (build/<wheel tag>) is reused
#     as it is rather than rebuilt.
#   - The venv with the newest numpy is made once (the wheel, numpy, pytest, hypothesis and the
#     package's dependencies); the one with the oldest numpy is a copy of it in which only numpy
#     is replaced.
#   - With JOBS >= 2 the two test runs of a Python (oldest and newest numpy) run side by side.
#
# Usage: tools/test_pythons.sh [VERSION ...]     (default: 3.9 3.10 3.11 3.12 3.13)
# Environment: PYENV_VERSIONS (default ~/.pyenv/versions), JOBS (default 2), WHEEL_OPT (default
# -O1) and WHEEL_LTO (default OFF): WHEEL_OPT=-O3 WHEEL_LTO=ON builds the wheels as a release.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
versions=("$@")
[ ${#versions[@]} -gt 0 ] || versions=(3.9 3.10 3.11 3.12 3.13)
pyenv_versions=${PYENV_VERSIONS:-$HOME/.pyenv/versions}
work="$root/build/pythons"
mkdir -p "$work/wheels"
pip_flags=(--disable-pip-version-check -q --no-input)

# The oldest numpy with wheels for each Python (and at least the package's own floor, 1.23).
oldest_numpy() {
  case "$1" in
    3.9 | 3.10) echo 1.23.0 ;;
    3.11) echo 1.23.2 ;;
    3.12) echo 1.26.0 ;;
    3.13) echo 2.1.0 ;;
    *) echo "error: no oldest numpy known for Python $1" >&2; return 1 ;;
  esac
}

summary=()
status=0
for version in "${versions[@]}"; do
  # The newest installed patch release of this minor version.
  python=$(ls -d "$pyenv_versions/$version".*/bin/python3 2>/dev/null | sort -V | tail -n 1 || true)
  if [ -z "$python" ]; then
    echo "skipped: CPython $version is not installed under $pyenv_versions"
    summary+=("$(printf '%-8s %-10s %s' "$version" "-" "skipped (not installed)")")
    continue
  fi
  full=$("$python" -c 'import platform; print(platform.python_version())')
  echo "== CPython $full ($python)"
  # The wheel is built by the project's own .venv when it runs this Python (its build directory,
  # build/<wheel tag>, is then the one `make install` keeps up to date), else by a build venv.
  if [ -x .venv/bin/python ] && [ "$(.venv/bin/python -c 'import platform; print(platform.python_version())')" = "$full" ]; then
    builder=.venv
  else
    builder="$work/py$version-build"
    [ -x "$builder/bin/python" ] || "$python" -m venv "$builder"
    # scikit-build-core is not pinned here: requirements-dev.txt's 1.2.0 needs Python >= 3.10.
    "$builder/bin/python" -m pip install "${pip_flags[@]}" "scikit-build-core>=0.10" pybind11==3.1.0 ninja
  fi
  rm -f "$work/wheels"/auvtrack-*-cp${version/./}-*.whl
  opt_settings=()
  if [ "$builder" != .venv ]; then
    opt_settings=(--config-settings="cmake.define.CMAKE_CXX_FLAGS_RELEASE=${WHEEL_OPT:--O1} -DNDEBUG"
      --config-settings=cmake.define.CMAKE_INTERPROCEDURAL_OPTIMIZATION="${WHEEL_LTO:-OFF}")
  fi
  # Otherwise the same CMake options as `make install`, so that the main Python's build
  # directory (build/<wheel tag>) is reused incrementally rather than rebuilt.
  CMAKE_BUILD_PARALLEL_LEVEL=${JOBS:-2} "$builder/bin/python" -m pip wheel "${pip_flags[@]}" \
    --no-build-isolation --no-deps --config-settings=cmake.define.AUVTRACK_WERROR=ON \
    ${opt_settings[@]+"${opt_settings[@]}"} -w "$work/wheels" .
  wheel=$(ls "$work/wheels"/auvtrack-*-cp${version/./}-*.whl)
  newest="$work/py$version-numpy-newest"
  oldest="$work/py$version-numpy-oldest"
  rm -rf "$newest" "$oldest"
  "$python" -m venv "$newest"
  "$newest/bin/python" -m pip install "${pip_flags[@]}" "$wheel" numpy pytest hypothesis
  # A copy of the venv (its scripts are not used: everything runs as bin/python -m ...), with
  # numpy replaced by the oldest supported one; the wheel is named again so that pip re-resolves
  # its dependencies (matplotlib) against that numpy, as a fresh venv would.
  cp -a "$newest" "$oldest"
  sed -i "s|$newest|$oldest|g" "$oldest/pyvenv.cfg"
  "$oldest/bin/python" -m pip install "${pip_flags[@]}" "$wheel" "numpy==$(oldest_numpy "$version")"
  # Run from an empty directory so that the installed package, not python/, is imported.
  run_suite() {
    (cd "$1" && "$1/bin/python" -m pytest -q -p no:cacheprovider -c "$root/pyproject.toml" \
      --rootdir "$root" -m "not slow and not embedded" "$root/tests/python") >"$1/pytest.log" 2>&1
    echo $? >"$1/pytest.status"
  }
  if [ "${JOBS:-2}" -ge 2 ]; then
    run_suite "$oldest" &
    run_suite "$newest"
    wait
  else
    run_suite "$oldest"
    run_suite "$newest"
  fi
  for env in "$oldest" "$newest"; do
    numpy=$("$env/bin/python" -c 'import numpy; print(numpy.__version__)')
    log="$env/pytest.log"
    if [ "$(cat "$env/pytest.status")" = 0 ]; then
      result=$(tail -n 1 "$log" | sed 's/^=* *//; s/ *=*$//')
    else
      result="FAILED: $(tail -n 1 "$log" | sed 's/^=* *//; s/ *=*$//') (see $log)"
      status=1
      tail -n 30 "$log"
    fi
    echo "   numpy $numpy: $result"
    summary+=("$(printf '%-8s %-10s %s' "$full" "$numpy" "$result")")
  done
done
echo
echo "== make test-pythons: fast suite (not slow, not embedded) per Python and numpy"
printf '%-8s %-10s %s\n' Python numpy result
printf '%s\n' "${summary[@]}"
exit $status
