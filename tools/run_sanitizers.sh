#!/usr/bin/env bash
# Sanitizers and fuzzing for the C++ core (docs/robustness.md).
#   1. Builds every C++ test with AddressSanitizer and UndefinedBehaviorSanitizer
#      (-fsanitize=address,undefined -fno-sanitize-recover=all, -O1, Eigen's assertions on) in
#      build/asan and runs them with ctest: any out-of-bounds access, leak, use after free,
#      signed overflow, bad float-to-int cast or failed eigen_assert aborts the test.
#   2. Builds tests/fuzz/fuzz_controllers.cpp and runs it for FUZZ_SECONDS (default 60):
#      with libFuzzer (clang, -fsanitize=fuzzer,address,undefined) when available, else as the
#      seeded stand-alone driver tests/fuzz/standalone_main.cpp under the same sanitizers.
# Run as root on Debian, it installs clang and its runtime (libFuzzer) when they are missing;
# set AUVTRACK_NO_INSTALL=1 to skip that. Environment: JOBS (default 2), FUZZ_SECONDS,
# FUZZ_SEED (default 1), CXX_SAN (compiler for step 1; default clang++ if present, else c++).
set -euo pipefail
cd "$(dirname "$0")/.."

JOBS=${JOBS:-2}
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
FUZZ_SEED=${FUZZ_SEED:-1}
BUILD=build/asan
SANITIZE="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
EIGEN_INCLUDE=$(pkg-config --cflags-only-I eigen3 2>/dev/null || echo -I/usr/include/eigen3)

have_libfuzzer() {
  command -v clang++ >/dev/null 2>&1 || return 1
  local probe
  probe=$(mktemp -d)
  printf '#include <cstdint>\n#include <cstddef>\nextern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n' \
    >"$probe/probe.cpp"
  clang++ -fsanitize=fuzzer "$probe/probe.cpp" -o "$probe/probe" >/dev/null 2>&1
  local ok=$?
  rm -rf "$probe"
  return $ok
}
# FUZZER: what step 2 builds, decided here once (the probe compiles and links a program).
FUZZER=standalone
if have_libfuzzer; then
  FUZZER=libfuzzer
elif [ "${AUVTRACK_NO_INSTALL:-0}" != 1 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  echo "installing clang and its runtime (libFuzzer) from Debian"
  if DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null 2>&1 ||
     { DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null 2>&1 &&
       DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null 2>&1; }; then
    major=$(clang++ -dumpversion | cut -d. -f1)
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "libclang-rt-${major}-dev" >/dev/null 2>&1 ||
      echo "libclang-rt-${major}-dev is not available: falling back to the seeded driver"
  else
    echo "clang could not be installed: falling back to the seeded driver"
  fi
  if have_libfuzzer; then FUZZER=libfuzzer; fi
fi

# The tests are built with clang when it is there (it compiles these Eigen-heavy tests about a
# third faster than g++ under the sanitizers), else with the system's c++. clang's -Wpedantic
# rejects GoogleTest's TYPED_TEST_SUITE(Suite, Types) (an empty variadic macro argument) under
# the project's -Werror, and flags in CMAKE_CXX_FLAGS come before the targets' -Wpedantic, so a
# compiler launcher appends the one -Wno- flag needed at the end of each command line.
if [ -z "${CXX_SAN:-}" ]; then
  if command -v clang++ >/dev/null 2>&1; then CXX_SAN=clang++; else CXX_SAN=c++; fi
fi
# Compilations go through ccache when it is installed (the Makefile's CMAKE_CXX_COMPILER_LAUNCHER;
# hits come from an earlier run on the same machine, not from within one run).
CCACHE=
if [ -n "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && command -v "$CMAKE_CXX_COMPILER_LAUNCHER" >/dev/null; then
  CCACHE=$CMAKE_CXX_COMPILER_LAUNCHER
fi
LAUNCHER=$CCACHE
if "$CXX_SAN" --version | grep -qi clang; then
  DEBUG_INFO=-gline-tables-only
  mkdir -p build
  LAUNCHER=$PWD/build/asan-launcher.sh
  printf '#!/bin/sh\nexec %s "$@" -Wno-gnu-zero-variadic-macro-arguments\n' "$CCACHE" >"$LAUNCHER"
  chmod +x "$LAUNCHER"
else
  DEBUG_INFO=-g1
fi

echo "== 1/2: C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer ($BUILD, $CXX_SAN)"
# A build directory configured with another compiler is started afresh.
if [ -f "$BUILD/.compiler" ] && [ "$(cat "$BUILD/.compiler")" != "$CXX_SAN" ]; then rm -rf "$BUILD"; fi
mkdir -p "$BUILD" && echo "$CXX_SAN" >"$BUILD/.compiler"
# No CMAKE_BUILD_TYPE: the flags below are the whole optimisation setting, and NDEBUG stays
# undefined so that Eigen's bounds assertions are active too.
cmake -S . -B "$BUILD" -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_COMPILER="$CXX_SAN" -DCMAKE_CXX_COMPILER_LAUNCHER="$LAUNCHER" \
  -DCMAKE_CXX_FLAGS="$SANITIZE -O1 $DEBUG_INFO" \
  -DCMAKE_EXE_LINKER_FLAGS="$SANITIZE" \
  -DAUVTRACK_BUILD_TESTS=ON -DAUVTRACK_BUILD_PYTHON=OFF >/dev/null
# Tests that replace malloc and operator new to count allocations (those that include
# tests/cpp/allocation_counter.hpp: test_no_heap, test_baselines_no_heap, test_plant, ...)
# cannot coexist with ASan's own allocator: they are left out here (they run in the normal
# build, `make test-cpp`), and ctest skips their placeholders (<target>_NOT_BUILT). The target
# sanitizable_tests (tests/cpp/CMakeLists.txt) is every other test program, the README's C++
# quickstart and the own-controller example of docs/controllers.md; one target, so that its
# programs are built JOBS at a time (targets named one by one were built one after the other).
echo "not built under ASan (they replace malloc): $(cat "$BUILD/tests/cpp/malloc_hook_tests.txt")"
# Step 2's fuzzer is compiled in the background from here on: one more compilation beside the
# tests' build fills its tail (its last, longest units) instead of following it.
FUZZ_BUILD=build/fuzz
mkdir -p "$FUZZ_BUILD/corpus"
CXXFLAGS_FUZZ="-std=c++17 -O1 -g1 -Wall -Wextra -Wpedantic -Werror -Icpp/include $EIGEN_INCLUDE"
build_fuzzer() {
  if [ "$FUZZER" = libfuzzer ]; then
    # shellcheck disable=SC2086
    $CCACHE clang++ $CXXFLAGS_FUZZ -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
      tests/fuzz/fuzz_controllers.cpp -o "$FUZZ_BUILD/fuzz_controllers"
  else
    # shellcheck disable=SC2086
    $CCACHE c++ $CXXFLAGS_FUZZ -Wno-array-bounds $SANITIZE tests/fuzz/fuzz_controllers.cpp \
      tests/fuzz/standalone_main.cpp -o "$FUZZ_BUILD/fuzz_standalone"
  fi
}
build_fuzzer >"$FUZZ_BUILD/build.log" 2>&1 &
fuzzer_build=$!
trap 'kill "$fuzzer_build" 2>/dev/null || true' EXIT  # a failed step 1 ends the build too
cmake --build "$BUILD" -j "$JOBS" --target sanitizable_tests
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" -E "_NOT_BUILT$"

echo "== 2/2: fuzzing every controller's step() and VirtualVelocity for ${FUZZ_SECONDS} s"
if ! wait "$fuzzer_build"; then
  cat "$FUZZ_BUILD/build.log" >&2
  echo "error: the fuzzer did not build" >&2
  exit 1
fi
trap - EXIT
if [ "$FUZZER" = libfuzzer ]; then
  echo "libFuzzer: $(clang++ --version | head -n1)"
  (cd "$FUZZ_BUILD" && ./fuzz_controllers -max_total_time="$FUZZ_SECONDS" -seed="$FUZZ_SEED" \
    -max_len=4096 -print_final_stats=1 corpus)
else
  echo "libFuzzer not available: seeded stand-alone driver ($(c++ --version | head -n1))"
  (cd "$FUZZ_BUILD" && ./fuzz_standalone -max_total_time="$FUZZ_SECONDS" -seed="$FUZZ_SEED")
fi
echo "sanitizers and fuzzing: no error"
