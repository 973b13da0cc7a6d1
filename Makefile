# motion_align: `make demo` runs the main job on the bundled samples, `make test` runs the tests.
# Both do all set-up first (Debian packages, .venv, build), so they work on a fresh machine.

VENV      := .venv
PY        := $(VENV)/bin/python
BUILD     := build
CMAKE     := $(shell test -x /usr/bin/cmake && echo /usr/bin/cmake || echo cmake)
CTEST     := $(shell test -x /usr/bin/ctest && echo /usr/bin/ctest || echo ctest)
JOBS      ?= $(shell nproc 2>/dev/null || echo 2)
export PYTHONPATH := $(CURDIR)/addon

BLENDER   ?= blender
XVFB      := xvfb-run -a -s "-screen 0 1600x1000x24"
VERSION   := $(shell sed -n 's/^version = "\(.*\)"/\1/p' pyproject.toml)

.PHONY: setup build test test-cpp test-python test-blender test-bpy test-blender-gui \
        test-sanitize fuzz demo bench \
        lint format clean addon-zip blend-samples screenshot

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

# Inside Debian's Blender 3.4 (legacy actions) ...
test-blender: build
	@$(BLENDER) -b --factory-startup --python-exit-code 1 \
	  --python tests/blender/run_in_blender.py -- tests/blender -q

# ... with the bpy module from PyPI (Blender 5.0, slotted actions) ...
test-bpy: build
	@.venv-bpy/bin/python -m pytest -q -p no:cacheprovider tests/blender

# ... and the checks that need Blender's window (undo), on a virtual screen.
test-blender-gui: build
	@$(XVFB) $(BLENDER) --factory-startup --python tests/blender/gui_checks.py

test: test-cpp test-python test-blender test-bpy test-blender-gui

# libFuzzer targets (clang from Debian) for the BVH reader, align() and the joint mapping across
# rigs: FUZZ_SECONDS each, from the committed corpus; new interesting inputs land in
# build-fuzz/corpus-* (merge the ones worth keeping into fuzz/corpus, which tests/cpp replays in
# every build). FUZZ_TARGETS picks some of them.
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= bvh align rig
fuzz: setup
	@command -v clang++ >/dev/null || (apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev >/dev/null)
	@CXX=clang++ CC=clang $(CMAKE) -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DMOTION_ALIGN_FUZZ=ON -DMOTION_ALIGN_PYTHON=OFF -DMOTION_ALIGN_TESTS=OFF >/dev/null
	@$(CMAKE) --build build-fuzz -j $(JOBS) -- --no-print-directory
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p build-fuzz/corpus-$$t && cp -n fuzz/corpus/$$t/* build-fuzz/corpus-$$t/ 2>/dev/null; \
	  echo "fuzzing $$t for $(FUZZ_SECONDS) s"; \
	  build-fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -max_len=20000 -rss_limit_mb=2048 \
	    -timeout=10 -print_final_stats=1 build-fuzz/corpus-$$t 2>&1 | \
	    grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|crash-|Done' || exit 1; \
	done

# The C++ core and its tests built with AddressSanitizer and UndefinedBehaviorSanitizer.
test-sanitize: setup
	@$(CMAKE) -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOTION_ALIGN_PYTHON=OFF \
	  -DMOTION_ALIGN_SANITIZE=address,undefined >/dev/null
	@$(CMAKE) --build build-asan -j $(JOBS) -- --no-print-directory
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 $(CTEST) --test-dir build-asan \
	  --output-on-failure -j $(JOBS)

demo: build
	@$(PY) -m motion_align demo --data tests/data --out out
	@echo "headless Blender: aligning blend_samples/cmu_131_pair.blend"
	@$(BLENDER) -b blend_samples/cmu_131_pair.blend --python-exit-code 1 \
	  --python tools/blender_align.py -- --save out/cmu_131_aligned.blend \
	  --plot out/cmu_131_warp.png 2>&1 | grep -v '^Blender\|^Read\|^Info:\|^$$'
	@echo "headless Blender: another rig (Rigify names, other proportions) in karate_rigify_pair.blend"
	@$(BLENDER) -b blend_samples/karate_rigify_pair.blend --python-exit-code 1 \
	  --python tools/blender_align.py -- --save out/karate_rigify_aligned.blend \
	  2>&1 | grep -v '^Blender\|^Read\|^Info:\|^$$'

# An add-on zip for Preferences > Add-ons > Install (Blender 3.4-4.1) or Get Extensions >
# Install from Disk (4.2+), with the module compiled for Python 3.11.
addon-zip: build
	@$(PY) scripts/make_addon_zip.py --out out/motion_align-$(VERSION)-linux-x64-cp311.zip

# Regenerates blend_samples/*.blend with Debian's Blender 3.4 (the oldest supported).
blend-samples: build
	@$(BLENDER) -b --factory-startup --python-exit-code 1 --python blend_samples/make_samples.py

# The panel screenshot of the README.
screenshot: build
	@$(XVFB) $(BLENDER) --factory-startup --python tests/blender/gui_checks.py -- \
	  --screenshot docs/panel.png

bench: build
	@$(PY) bench/table1_times.py
	@echo; $(PY) bench/peers.py
	@echo; $(PY) bench/scaling.py
	@echo; $(PY) bench/batch.py
	@echo; $(PY) bench/cross_rig.py
	@echo; echo "Blender (headless), the 1247-frame CMU 131 take against the 994-frame one:"
	@$(BLENDER) -b blend_samples/cmu_131_pair.blend --python-exit-code 1 \
	  --python tools/blender_align.py 2>&1 | grep '^aligned'
	@$(BLENDER) -b blend_samples/cmu_131_pair.blend --python-exit-code 1 \
	  --python tools/blender_align.py -- --retime RESAMPLE 2>&1 | grep '^aligned'


CXX_SOURCES = $(wildcard native/include/motion_align/*.hpp native/src/*.cpp native/src/*.hpp \
                native/bindings/*.cpp tests/cpp/*.cpp fuzz/*.cpp fuzz/*.hpp)

lint: setup
	@$(VENV)/bin/ruff check addon tests bench tools blend_samples scripts
	@$(VENV)/bin/ruff format --check addon tests bench tools blend_samples scripts
	@clang-format --dry-run -Werror $(CXX_SOURCES)

format: setup
	@$(VENV)/bin/ruff format addon tests bench tools blend_samples scripts
	@clang-format -i $(CXX_SOURCES)

clean:
	rm -rf $(BUILD) build-asan build-fuzz addon/motion_align/_native*.so out
