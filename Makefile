# lcpr: two commands for a fresh Debian 12 machine.
#   make demo            installs what is missing, builds, runs the main job on the synthetic default
#   make test            installs what is missing, builds, runs every test
# Reliability, in a second build folder with clang, ASan + UBSan and the fuzz targets:
#   make test-sanitize   every test under AddressSanitizer + UndefinedBehaviorSanitizer (but the two
#                        learning tests and the allocator's, SANITIZE_SKIP)
#   make fuzz            every libFuzzer target for FUZZ_SECONDS (default 60) each
BUILD ?= build
SANITIZE_BUILD ?= build-sanitize
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=
FUZZ_SECONDS ?= 60
FUZZ_JOBS ?= 1
# Extra ctest arguments for the sanitized run, e.g. "-R Parity". Default: every test (as CI).
SANITIZE_CTEST_ARGS ?=
# Layers whose tests the sanitizer build builds and runs, for a quicker local check, e.g.
# SANITIZE_LAYERS="core data checkpoint" (without the CLI tests). Default: every layer and the CLI.
SANITIZE_LAYERS ?=
empty :=
space := $(empty) $(empty)
# The two learning tests (each trains a network, 10 and 5 minutes under ASan on 2 cores) run in
# the Release stage only, to keep CI within its time: what they run is sanitized by the other
# tests (TrainRun trains and resumes; the loop layer's own tests register, optimise and write edges).
# AllocatorTuning checks glibc's malloc settings, which AddressSanitizer's allocator replaces.
SANITIZE_SKIP ?= TrainLearns|LoopClosure|AllocatorTuning
ifneq ($(strip $(SANITIZE_LAYERS)),)
SANITIZE_TARGETS = --target fuzzers $(addprefix test_,$(SANITIZE_LAYERS))
# Without the lcpr executable: the tests that run it (GoogleTest suites named *Cli) are left out.
SANITIZE_LABELS = -L '^($(subst $(space),|,$(strip $(SANITIZE_LAYERS))))$$' -E 'Cli(\.|$$)|^($(SANITIZE_SKIP))$$'
SANITIZE_CLI = OFF
else
SANITIZE_LABELS = -E '^($(SANITIZE_SKIP))$$'
SANITIZE_CLI = ON
endif
# -O1: faster to compile than -O3 and reports stay readable; -g1: line numbers in reports.
# Asserts stay on (no NDEBUG). No benchmarks (they measure nothing under sanitizers), no Python
# module (python3 is not instrumented: ASan's runtime would have to be preloaded into it), no
# installable shared library (its consumer test builds against an uninstrumented install).
SANITIZE_CMAKE_FLAGS = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DLCPR_BUILD_FUZZERS=ON -DLCPR_BUILD_BENCHMARKS=OFF \
  -DLCPR_BUILD_PYTHON=OFF -DLCPR_BUILD_LIBRARY=OFF

.PHONY: all setup build test demo clean format bench sanitize-build test-sanitize fuzz

all: build

setup:
	@./scripts/setup.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1800

demo: build
	./scripts/demo.sh $(BUILD)

$(SANITIZE_BUILD)/build.ninja:
	CXX=clang++-14 CC=clang-14 cmake -S . -B $(SANITIZE_BUILD) -G Ninja $(SANITIZE_CMAKE_FLAGS) $(CMAKE_FLAGS)

sanitize-build: setup $(SANITIZE_BUILD)/build.ninja
	cmake -S . -B $(SANITIZE_BUILD) -DLCPR_TESTS_BUILD_CLI=$(SANITIZE_CLI) > /dev/null
	cmake --build $(SANITIZE_BUILD) -j $(JOBS) $(SANITIZE_TARGETS)

test-sanitize: sanitize-build
	cd $(SANITIZE_BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 3600 $(SANITIZE_LABELS) $(SANITIZE_CTEST_ARGS)

# Only the fuzz targets and the layers they read with (not the tests).
fuzz: setup $(SANITIZE_BUILD)/build.ninja
	cmake --build $(SANITIZE_BUILD) --target fuzzers -j $(JOBS)
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_JOBS=$(FUZZ_JOBS) ./scripts/fuzz.sh $(SANITIZE_BUILD)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD)
