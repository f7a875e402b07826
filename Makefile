# auvtrack: two commands from a fresh Debian machine (as root) to a result.
#   make reproduce   installs what is missing, builds, runs the paper reproduction (results/)
#   make test        installs what is missing, runs every check CI runs (lint, C++ and Python
#                    tests, sanitizers, the firmware path, the oldest and newest Python)
# For development: make check (incremental build, fast tests), make lint,
# make dev (an editable install of the package); CONTRIBUTING.md has the details.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
APT_PACKAGES := g++ cmake make git python3-venv libeigen3-dev libxsimd-dev libgtest-dev libbenchmark-dev clang-format ccache
JOBS ?= 2
# Every CMake build (the C++ tests, the sanitizers, the wheels, pip's builds of the package) goes
# through ccache when it is installed (CMake >= 3.17 reads the launcher from the environment).
# Within one `make test` no two builds share a compilation (each has its own flags or Python),
# so a cold cache gains nothing; a second run on the same machine (CI's next run, a developer's
# next `make test`) takes its unchanged objects from ~/.cache/ccache. CCACHE_BASEDIR and
# CCACHE_NOHASHDIR make hits possible between clones in different directories.
ifneq ($(shell command -v ccache 2>/dev/null),)
export CMAKE_CXX_COMPILER_LAUNCHER ?= ccache
export CCACHE_BASEDIR ?= $(CURDIR)
export CCACHE_NOHASHDIR ?= 1
endif
CPP_BUILD := build/cpp
PIP_FLAGS := --disable-pip-version-check -q --no-input
# The project's own builds (tests, CI) treat warnings as errors; a user's `pip install .` does not.
CMAKE_DEV_FLAGS := -DCMAKE_BUILD_TYPE=Release -DAUVTRACK_WERROR=ON

.PHONY: reproduce test test-cpp test-python system-deps venv install stubs clean

reproduce: install
	$(VENV)/bin/auvtrack reproduce --out results

# The full suite, as CI runs it, one stage after the other; each stage's wall time is printed
# when it ends ("== make test: <stage> took N s"), for CI's time budget
# (CONTRIBUTING.md). The firmware example is built once, by test-embedded, and the Python tests
# of it run against that build (AUVTRACK_FIRMWARE_BUILD). The package is installed once (the
# stamp $(VENV)/.installed): test-python, test-pil and docs reuse that install.
stage = @t0=$$(date +%s); $(MAKE) --no-print-directory $(1) && \
	echo "== make test: $(firstword $(1)) took $$(( $$(date +%s) - t0 )) s"
test:
	$(call stage,lint)
	$(call stage,tidy)
	$(call stage,test-cpp)
	$(call stage,test-sanitizers)
	$(call stage,test-embedded)
	$(call stage,test-python FIRMWARE_BUILD=$(CURDIR)/$(EMBEDDED_BUILD) PYTEST_MARKS="not pil")
	$(call stage,test-pil)
	$(call stage,test-sanitizers-python)
	$(call stage,test-pythons)

# Installs those of the Debian packages $(1) that are missing (apt-get -y, as root).
define apt_install
@missing=""; for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" != 0 ]; then echo "error: run as root (or install:$$missing)" >&2; exit 1; fi; \
	  DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
endef

system-deps:
	$(call apt_install,$(APT_PACKAGES))

$(VENV)/.deps: requirements-dev.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install $(PIP_FLAGS) -r requirements-dev.txt
	touch $@

venv: $(VENV)/.deps

# A regular (non-editable) install of the package into .venv; replaces an editable one. It is
# redone only when a file the package is built from (the tracked files below) is newer than the
# last install, so that the targets that need it (test-python, test-pil, docs, ...) do not each
# rebuild and reinstall it within one `make test`.
PACKAGE_SOURCES = $(shell git ls-files bindings cpp python scenarios cmake CMakeLists.txt pyproject.toml 2>/dev/null)
install: system-deps $(VENV)/.installed
$(VENV)/.installed: $(VENV)/.deps $(PACKAGE_SOURCES)
	$(PIP) install $(PIP_FLAGS) --no-build-isolation --no-deps \
	  -Ccmake.define.AUVTRACK_WERROR=ON .
	rm -f $(VENV)/.editable
	touch $@

test-cpp: system-deps
	cmake -S . -B $(CPP_BUILD) -G "Unix Makefiles" $(CMAKE_DEV_FLAGS) -DAUVTRACK_BUILD_TESTS=ON -DAUVTRACK_BUILD_PYTHON=OFF
	cmake --build $(CPP_BUILD) -j $(JOBS)
	ctest --test-dir $(CPP_BUILD) --output-on-failure

FIRMWARE_BUILD ?=
PYTEST_MARKS ?=
# The suite on JOBS worker processes (pytest-xdist): its long tests (a fresh venv's pip install,
# the firmware example's build, Dask clusters) wait on compilers and subprocesses, not only CPU.
test-python: install
	AUVTRACK_FIRMWARE_BUILD=$(FIRMWARE_BUILD) $(PY) -m pytest -n $(JOBS) $(if $(PYTEST_MARKS),-m "$(PYTEST_MARKS)")

# The fast suite on other CPythons (those under ~/.pyenv/versions), each with its oldest and
# newest numpy, or the one named: tools/test_pythons.sh. `make test` (CI) takes the two ends of
# both ranges, Python 3.9 with its oldest numpy (1.23.0) and 3.13 with the newest (the main
# Python, .venv's, runs the whole suite with the newest numpy in test-python): each other Python
# costs a wheel built from scratch, a venv and a suite, about 2.6 minutes of CI's 45, and each
# other numpy about half a minute more (CONTRIBUTING.md, "CI's time budget"). Every supported
# Python with both numpy versions: make test-pythons PYTHONS="3.9 3.10 3.11 3.12 3.13".
PYTHONS ?= 3.9:oldest 3.13:newest
.PHONY: test-pythons
test-pythons:
	JOBS=$(JOBS) tools/test_pythons.sh $(PYTHONS)

# ruff (lint and format), clang-format and mypy, as configured in pyproject.toml and
# .clang-format; `make format` rewrites what `make lint` would reject.
CXX_SOURCES = $(shell git ls-files '*.cpp' '*.hpp')
.PHONY: lint format
lint: system-deps venv
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	clang-format --dry-run -Werror $(CXX_SOURCES)
	$(VENV)/bin/mypy
	@echo "lint: clean"

format: system-deps venv
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .
	clang-format -i $(CXX_SOURCES)

# The developer loop: an editable install (Python files take effect at once; a changed C++ file
# is rebuilt incrementally when auvtrack is next imported), the C++ tests built incrementally,
# and the fast tests only (all of ctest, which takes seconds; pytest without the slow and embedded
# marks). `make test` is the full suite.
.PHONY: dev check
dev: system-deps venv $(VENV)/.editable
$(VENV)/.editable:
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(PIP) install $(PIP_FLAGS) --no-build-isolation --no-deps -e . \
	  -Ceditable.rebuild=true -Ceditable.verbose=false -Cbuild-dir=build/editable -Ccmake.define.AUVTRACK_WERROR=ON \
	  -Ccmake.define.AUVTRACK_UNITY_BUILD=OFF
	rm -f $(VENV)/.installed
	touch $@

check: dev
	cmake -S . -B $(CPP_BUILD) -G "Unix Makefiles" $(CMAKE_DEV_FLAGS) -DAUVTRACK_BUILD_TESTS=ON -DAUVTRACK_BUILD_PYTHON=OFF >/dev/null
	cmake --build $(CPP_BUILD) -j $(JOBS)
	ctest --test-dir $(CPP_BUILD) --output-on-failure -j $(JOBS)
	$(PY) -c "import auvtrack"  # rebuilds the extension now if a C++ file changed
	$(PY) -m pytest -q -m "not slow and not embedded"

# The firmware path: auvtrack installed with cmake --install into a fresh prefix, the stand-alone
# consumer examples/firmware_loop built against it and run, every public header compiled with
# -fno-exceptions -fno-rtti -Werror for float and double, and the Cortex-M4F images (sizes printed).
EMBEDDED_APT_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
EMBEDDED_BUILD := build/embedded

.PHONY: test-embedded
test-embedded: system-deps
	$(call apt_install,$(EMBEDDED_APT_PACKAGES))
	rm -rf $(EMBEDDED_BUILD)/prefix
	cmake -S . -B $(EMBEDDED_BUILD)/auvtrack -DAUVTRACK_BUILD_TESTS=OFF -DAUVTRACK_BUILD_PYTHON=OFF
	cmake --install $(EMBEDDED_BUILD)/auvtrack --prefix $(EMBEDDED_BUILD)/prefix
	cmake -S examples/firmware_loop -B $(EMBEDDED_BUILD)/firmware_loop -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_PREFIX_PATH=$(CURDIR)/$(EMBEDDED_BUILD)/prefix
	cmake --build $(EMBEDDED_BUILD)/firmware_loop -j $(JOBS)
	ctest --test-dir $(EMBEDDED_BUILD)/firmware_loop --output-on-failure
	$(EMBEDDED_BUILD)/firmware_loop/firmware_loop --controller 1+ --trajectory pitch_loop --duration 20 --every 5000
	tools/check_no_exceptions.sh
	AUVTRACK_PREFIX=$(EMBEDDED_BUILD)/prefix JOBS=$(JOBS) tools/cross_compile_cortex_m4.sh $(EMBEDDED_BUILD)/cortex-m4f

# C++ tests under ASan + UBSan (build/asan) and 60 s of fuzzing every controller (build/fuzz);
# installs clang's libFuzzer when missing (docs/robustness.md). FUZZ_SECONDS=N to change the budget.
.PHONY: test-sanitizers
test-sanitizers: system-deps
	JOBS=$(JOBS) bash tools/run_sanitizers.sh

# The bindings under ASan + UBSan: the extension built with the sanitizers (build/asan-python),
# the fast Python tests run against it with the runtimes preloaded, then PY_FUZZ_SECONDS (60) of
# the Python-level fuzzer (tests/fuzz/fuzz_python.py) under them; tools/run_sanitizers_python.sh
# says which tests and why. `make fuzz-python` is the fuzzer alone against the regular install
# (about 75 cases a second instead of about 30 under ASan, on a busy 2-core machine).
PY_FUZZ_SECONDS ?= 60
.PHONY: test-sanitizers-python fuzz-python
test-sanitizers-python: system-deps venv
	JOBS=$(JOBS) PY_FUZZ_SECONDS=$(PY_FUZZ_SECONDS) bash tools/run_sanitizers_python.sh

fuzz-python: install
	$(PY) tests/fuzz/fuzz_python.py --seconds $(PY_FUZZ_SECONDS) --out build/fuzz-python

# Regenerates the checked-in type stub of the compiled module (tests/python/test_stubs.py checks it).
stubs: install
	$(PY) tools/generate_stubs.py

clean:
	rm -rf build $(VENV) results

# The Monte-Carlo robustness study of docs/robustness-study.md: the four paper controllers on the
# shipped suite robustness of `auvtrack compare` (not part of `make test`), its report in
# results/study/ (report.md, report.html, results.csv, runs.csv, results.json, figures).
.PHONY: study
study: install
	$(PY) -m auvtrack compare 1 1+ 2 2+ --suite robustness --out results/study --force

# Re-identifies the vehicle of the paper from its Tables 3-4 (tools/identify_vehicle.py, scipy;
# about 4 minutes on one core) and rewrites python/auvtrack/data/vehicles/odin_identified*.toml.
.PHONY: identify
identify: install
	$(PY) tools/identify_vehicle.py --out python/auvtrack/data/vehicles

# Benchmarks (figures only; tests never assert timings): builds the Google Benchmark executables
# in Release, runs them, callgrind instruction counts and bench/bench_python.py, and writes
# bench/RESULTS.md; then bench/bench_peers.py (Numba and JAX beside simulate and simulate_batch,
# with requirements-bench.txt installed) adds its Peers section to it.
# `make bench BENCH_FLAGS=--quick` is a short smoke run (PEERS_FLAGS for bench_peers.py).
BENCH_BUILD := build/bench
BENCH_FLAGS ?=
PEERS_FLAGS ?=
.PHONY: bench
bench: system-deps install
	$(call apt_install,valgrind)
	$(PIP) install $(PIP_FLAGS) -r requirements-bench.txt
	cmake -S . -B $(BENCH_BUILD) -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=Release -DAUVTRACK_BUILD_BENCH=ON -DAUVTRACK_BUILD_TESTS=OFF -DAUVTRACK_BUILD_PYTHON=OFF
	cmake --build $(BENCH_BUILD) -j $(JOBS)
	$(PY) bench/run_bench.py --build $(BENCH_BUILD) --out bench/RESULTS.md $(BENCH_FLAGS)
	$(PY) bench/bench_peers.py --out bench/RESULTS.md $(PEERS_FLAGS)

# Processor in the loop (docs/embedded.md): the Cortex-M4F image on qemu-system-arm -M
# netduinoplus2 flies the simulated vehicle over the emulated UART (tests/python/test_pil.py,
# about a minute on 2 idle cores). Installs qemu-system-arm and the arm-none-eabi toolchain when
# missing. `make tidy`: clang-tidy over the public headers (.clang-tidy, tools/run_clang_tidy.sh).
PIL_APT_PACKAGES := qemu-system-arm $(EMBEDDED_APT_PACKAGES)

.PHONY: test-pil tidy
test-pil: system-deps install
	$(call apt_install,$(PIL_APT_PACKAGES))
	$(PY) -m pytest tests/python/test_pil.py -v

tidy: system-deps
	$(call apt_install,clang-tidy)
	bash tools/run_clang_tidy.sh

# The documentation site: the README and docs/*.md, an API reference of every public name
# (docs/api, from the docstrings), the C++ headers (Doxygen, Debian's doxygen, installed when
# missing) and the examples run with their figures; Sphinx with warnings as errors, offline,
# into build/docs/html (about half a minute).
DOCS_BUILD := build/docs
.PHONY: docs
docs: install
	$(call apt_install,doxygen)
	rm -rf $(DOCS_BUILD) docs/api/generated docs/_generated
	$(PY) -m sphinx -E -a -W --keep-going -q -b html docs $(DOCS_BUILD)/html
	@echo "docs: $(DOCS_BUILD)/html/index.html"
