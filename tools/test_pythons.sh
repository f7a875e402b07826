#!/usr/bin/env bash
# Builds and tests auvtrack on every CPython from 3.9 to 3.13 that this machine has (pyenv keeps
# them under ~/.pyenv/versions; a missing one is skipped with a printed line), each with the
# oldest and the newest numpy that it supports, or with the one named (VERSION:oldest,
# VERSION:newest; see below). One wheel is built per Python (the extension does
# not compile against numpy's headers, so one build serves both numpy versions); each
# (Python, numpy) pair gets its own virtual environment under build/pythons/ and runs the fast
# test suite (pytest -m "not slow and not embedded"; the full suite runs on the main Python in
# `make test-python`). A summary table is printed at the end; any failure fails the script.
#
# What it costs, and what keeps it down (make test's time budget, CONTRIBUTING.md):
#   - The wheels are built as `make install` builds (-O3, pybind11's LTO); the wheel of the
#     project's own .venv Python reuses `make install`'s build directory (build/<wheel tag>).
#     -O1 without LTO was measured and is no faster: the build is bound by the front end
#     (Eigen and pybind11 templates), and -O3 with LTO defers code generation to a short link
#     (27 s of CPU for the 17 units) while -O1 generates code in every unit (CONTRIBUTING.md).
#   - The venv with the newest numpy is made once (the wheel, numpy, pytest, hypothesis and the
#     package's dependencies); the one with the oldest numpy is a copy of it in which only numpy
#     is replaced.
#   - With JOBS >= 2 the two test runs of a Python (oldest and newest numpy) run side by side.
#
#   - A version may name one numpy: VERSION:oldest or VERSION:newest (`make test`, CI, takes
#     3.9:oldest and 3.13:newest, the two ends of both ranges, the main Python running the whole
#     suite with the newest numpy). That Python then has one venv, made directly, and its one
#     suite runs on JOBS pytest-xdist workers.
#
# Usage: tools/test_pythons.sh [VERSION[:oldest|:newest] ...]   (default: 3.9 3.10 3.11 3.12 3.13,
#        each with both numpy versions)
# Environment: PYENV_VERSIONS (default ~/.pyenv/versions), JOBS (default 2).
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
for spec in "${versions[@]}"; do
  version=${spec%%:*}
  numpys=both
  [ "$spec" = "$version" ] || numpys=${spec#*:}
  case "$numpys" in
    both | oldest | newest) ;;
    *) echo "error: $spec: the numpy must be oldest or newest" >&2; exit 2 ;;
  esac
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
  # The same CMake options as `make install`, so that the main Python's build directory
  # (build/<wheel tag>) is reused incrementally rather than rebuilt.
  CMAKE_BUILD_PARALLEL_LEVEL=${JOBS:-2} "$builder/bin/python" -m pip wheel "${pip_flags[@]}" \
    --no-build-isolation --no-deps --config-settings=cmake.define.AUVTRACK_WERROR=ON -w "$work/wheels" .
  wheel=$(ls "$work/wheels"/auvtrack-*-cp${version/./}-*.whl)
  newest="$work/py$version-numpy-newest"
  oldest="$work/py$version-numpy-oldest"
  rm -rf "$newest" "$oldest"
  # Run from an empty directory so that the installed package, not python/, is imported.
  # (A failing suite must not end the script under set -e: its status goes to a file.)
  # $2: pytest-xdist workers (none when the two suites of a Python run side by side).
  run_suite() {
    local rc=0
    (cd "$1" && "$1/bin/python" -m pytest -q -p no:cacheprovider -c "$root/pyproject.toml" \
      --rootdir "$root" ${2:+-n "$2"} -m "not slow and not embedded" "$root/tests/python") \
      >"$1/pytest.log" 2>&1 || rc=$?
    echo "$rc" >"$1/pytest.status"
  }
  envs=()
  if [ "$numpys" = both ]; then
    "$python" -m venv "$newest"
    "$newest/bin/python" -m pip install "${pip_flags[@]}" "$wheel" numpy pytest hypothesis
    # A copy of the venv (its scripts are not used: everything runs as bin/python -m ...), with
    # numpy replaced by the oldest supported one; the wheel is named again so that pip
    # re-resolves its dependencies (matplotlib) against that numpy, as a fresh venv would.
    cp -a "$newest" "$oldest"
    sed -i "s|$newest|$oldest|g" "$oldest/pyvenv.cfg"
    "$oldest/bin/python" -m pip install "${pip_flags[@]}" "$wheel" "numpy==$(oldest_numpy "$version")"
    envs=("$oldest" "$newest")
    if [ "${JOBS:-2}" -ge 2 ]; then
      run_suite "$oldest" &
      run_suite "$newest"
      wait
    else
      run_suite "$oldest"
      run_suite "$newest"
    fi
  else
    env=$newest
    numpy_req=numpy
    if [ "$numpys" = oldest ]; then env=$oldest numpy_req="numpy==$(oldest_numpy "$version")"; fi
    "$python" -m venv "$env"
    "$env/bin/python" -m pip install "${pip_flags[@]}" "$wheel" "$numpy_req" pytest pytest-xdist hypothesis
    envs=("$env")
    run_suite "$env" "${JOBS:-2}"
  fi
  for env in "${envs[@]}"; do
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
