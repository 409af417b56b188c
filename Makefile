# ArborSLAM developer entry points. `make demo` and `make test` work from a fresh clone on Debian 12:
# both install what is missing (scripts/install-deps.sh), configure and build first.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
DATA_DIR ?= $(abspath ../shared/data)
DEMO_DIR ?= demo-out
ARBOR := $(BUILD_DIR)/apps/arbor/arbor

.PHONY: all deps bench-deps configure build test test-sanitize test-sanitize-quick test-arm64 demo bench bench-serpentine bench-realtime bench-frontends bench-loops format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

configure:
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DARBOR_DATA_DIR=$(DATA_DIR) >/dev/null

build: deps configure
	@cmake --build $(BUILD_DIR) -j$(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), in its own
# build dir: ~30 min to build and ~1 h to run on 2 cores (the end-to-end tests run 9-19x slower, so
# their timeouts are x10). Too long for `make test`; see docs/testing.md, "Sanitizers".
SAN_BUILD_DIR ?= build-sanitize
test-sanitize: deps
	@cmake -S . -B $(SAN_BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DARBOR_SANITIZE=ON -DARBOR_TEST_TIMEOUT_SCALE=10 \
	  -DARBOR_DATA_DIR=$(DATA_DIR) >/dev/null
	@cmake --build $(SAN_BUILD_DIR) -j$(JOBS)
	@cd $(SAN_BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

# The unit tests of every library (core, io, sim, frontend, registration, loop, backend, eval, the
# ROS 1 and ROS 2 readers, the fuzz regressions) under ASan + UBSan + LSan at -O1, in their own build
# dir; no `arbor`, node or end-to-end test. CI runs it after `make test` (docs/testing.md).
SANQ_BUILD_DIR ?= build-sanitize-quick
test-sanitize-quick: deps
	@cmake -S . -B $(SANQ_BUILD_DIR) -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_C_FLAGS=-O1 \
	  -DARBOR_SANITIZE=ON -DARBOR_UNIT_TESTS_ONLY=ON -DARBOR_TEST_TIMEOUT_SCALE=10 -DARBOR_DATA_DIR=$(DATA_DIR) >/dev/null
	@cmake --build $(SANQ_BUILD_DIR) -j$(JOBS)
	@cd $(SANQ_BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

# Cross-builds everything but the ROS 1 parts for aarch64 (a Jetson) with Debian's cross compiler
# against an arm64 sysroot of Debian's packages (install-deps.sh --arm64 makes it), then runs the
# unit tests under qemu-user (about 17 min on 2 cores; docs/testing.md, "ARM64"). Not part of CI.
ARM64_BUILD_DIR ?= build-arm64
ARM64_LABELS ?= ^(core|io|sim|frontend|registration|loop|backend|eval|ros2)$$
test-arm64:
	@bash scripts/install-deps.sh --arm64
	@cmake -S . -B $(ARM64_BUILD_DIR) -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake \
	  -DCMAKE_BUILD_TYPE=Release -DARBOR_WITH_ROS=OFF -DARBOR_BUILD_BENCH=OFF -DARBOR_TEST_TIMEOUT_SCALE=10 \
	  -DARBOR_DATA_DIR=$(DATA_DIR) >/dev/null
	@cmake --build $(ARM64_BUILD_DIR) -j$(JOBS)
	@cd $(ARM64_BUILD_DIR) && ctest --output-on-failure -j$(JOBS) -L '$(ARM64_LABELS)' -E '^Cli'

demo: build
	@bash scripts/demo.sh $(ARBOR) $(DATA_DIR) $(DEMO_DIR)

bench-deps:
	@bash scripts/install-deps.sh --bench

bench: bench-deps configure
	@cmake --build $(BUILD_DIR) -j$(JOBS) --target all bench_all
	@bash scripts/bench.sh $(BUILD_DIR) $(DATA_DIR)

# The full serpentine route in the three modes (35 min, 20 GB under BENCH_DIR).
BENCH_DIR ?= bench-out
bench-serpentine: build
	@bash scripts/bench_serpentine.sh $(ARBOR) $(BENCH_DIR)

# What loop closure costs the scan thread: loam, lego, sc-ndt-icp (loop thread) and sc-ndt-icp with
# loop closure inline, on one simulated recording, one table with ratios to loam.
# ROUTE=short (default, ~3 min) or serpentine (~45 min); SENSOR=os1-64 (default) or hdl-64e.
ROUTE ?= short
SENSOR ?= os1-64
bench-realtime: build
	@bash scripts/bench_realtime.sh $(ARBOR) $(BENCH_DIR)/realtime $(ROUTE) $(SENSOR)

# The two front ends side by side (mode loam): the vineyard alley's along/across/height error, the
# short routes' RMSE, the real KITTI clips, time per scan; HDL=1 adds 600 HDL-64E scans (~5 min).
bench-frontends: build
	@bash scripts/bench_frontends.sh $(ARBOR) $(BENCH_DIR)/frontends

bench-loops: build
	@bash scripts/bench_loops.sh $(ARBOR) $(BENCH_DIR)/loops $(RECORDINGS)

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

format-check:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror

clean:
	@rm -rf $(BUILD_DIR)

# libFuzzer targets for every reader (clang, ASan + UBSan, own build dir build-fuzz): each runs
# FUZZ_SECONDS, then a table of runs and crashes. FUZZ_TARGETS="pcd ply" runs a subset.
FUZZ_SECONDS ?= 60
.PHONY: fuzz
fuzz: deps
	@FUZZ_SECONDS=$(FUZZ_SECONDS) JOBS=$(JOBS) bash scripts/fuzz.sh
