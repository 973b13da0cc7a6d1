# motion_align: `make demo` runs the main job on the bundled samples, `make test` runs the tests.
# Both do all set-up first (Debian packages, .venv, build), so they work on a fresh machine.

VENV      := .venv
PY        := $(VENV)/bin/python
BUILD     := build
CMAKE     := $(shell test -x /usr/bin/cmake && echo /usr/bin/cmake || echo cmake)
CTEST     := $(shell test -x /usr/bin/ctest && echo /usr/bin/ctest || echo ctest)
JOBS      ?= $(shell nproc 2>/dev/null || echo 2)
export PYTHONPATH := $(CURDIR)/addon

.PHONY: setup build test test-cpp test-python demo bench lint format clean

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: CMakeLists.txt | setup
	@$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release \
	  -DPython_EXECUTABLE=$(CURDIR)/$(PY) \
	  -Dpybind11_DIR=$$($(PY) -m pybind11 --cmakedir) >/dev/null

build: setup $(BUILD)/CMakeCache.txt
	@$(CMAKE) --build $(BUILD) -j $(JOBS) -- --no-print-directory

test-cpp: build
	@$(CTEST) --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-python: build
	@$(PY) -m pytest -q tests/python

test: test-cpp test-python

demo: build
	@$(PY) -m motion_align demo --data tests/data --out out

bench: build
	@$(PY) bench/bench_align.py

CXX_SOURCES = $(wildcard native/include/motion_align/*.hpp native/src/*.cpp native/src/*.hpp \
                native/bindings/*.cpp tests/cpp/*.cpp)

lint: setup
	@$(VENV)/bin/ruff check addon tests bench
	@$(VENV)/bin/ruff format --check addon tests bench
	@clang-format --dry-run -Werror $(CXX_SOURCES)

format: setup
	@$(VENV)/bin/ruff format addon tests bench
	@clang-format -i $(CXX_SOURCES)

clean:
	rm -rf $(BUILD) addon/motion_align/_native*.so out
