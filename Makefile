# tmtrack — the two commands a newcomer needs are `make demo` and `make test`.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
TMTRACK := $(BUILD_DIR)/apps/tmtrack/tmtrack
DEMO_DIR ?= out/demo

.PHONY: all deps configure build test soak demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DTMTRACK_WERROR=ON >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The whole suite except the CTest label `soak` (tests/soak: the 100 000-frame stream, many minutes on a loaded
# machine); `make soak` runs those alone, each with an hour's limit.
test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) -LE soak

soak: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -L soak

demo: build
	@bash scripts/demo.sh $(TMTRACK) $(DEMO_DIR)

bench: build
	@$(BUILD_DIR)/bench/tmtrack_bench

clean:
	rm -rf $(BUILD_DIR)

.PHONY: eval
EVAL_DIR ?= out/eval
DATASETS ?= ../shared/datasets
eval: build
	@$(TMTRACK) eval $(DATASETS) --out $(EVAL_DIR) --jobs 1

# AddressSanitizer + UndefinedBehaviorSanitizer build (GCC, the compiler of `make test`) running the suite of `make
# test` except the long runs named in SANITIZE_EXCLUDE, which stay in `make test`: the 5 000-frame stream
# (FiveThousand: minutes under ASan, whose quarantine of freed memory also inflates the resident memory it bounds;
# the soak label, its 100 000-frame version, is not run here either) and the three closed-loop servo
# approaches of tests/synthetic/test_tsr_servo.cpp (401 render, track, control steps each, 2.5 min apiece under ASan;
# the same loop runs sanitized through CliServo), and the four rtm rover loops of tests/synthetic/test_rover_loop.cpp
# (RoverLoopSeed, 300–800 rendered steps each; the loop code runs sanitized through RoverFollow/RoverAvoid and
# CliRover with truth perception). -O2 -g1: sanitizer reports keep file:line, and the build is far cheaper than
# with -g. The GStreamer element (gst/) is left out of this build (TMTRACK_BUILD_GST=OFF) until its tests have run
# clean under ASan once (issue 33 item 7 is open); `make test` builds and runs them.
.PHONY: test-sanitize
SANITIZE_DIR ?= build-sanitize
SANITIZE_EXCLUDE ?= FiveThousand|TsrServo\.ControllerOn|TsrServo\.ControllerOff|TsrServo\.DeadZone|RoverLoopSeed
test-sanitize: deps
	@cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DTMTRACK_SANITIZE=ON -DTMTRACK_BUILD_BENCH=OFF -DTMTRACK_BUILD_GST=OFF >/dev/null
	@cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j $(JOBS) \
	  -LE soak -E '$(SANITIZE_EXCLUDE)'

# libFuzzer targets (clang, ASan + UBSan, the library instrumented for coverage), each run for FUZZ_SECONDS on its
# seed corpus; a finding fails the target. Line tables only, as above.
.PHONY: fuzz
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
fuzz: deps
	@CXX=clang++ cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" -DTMTRACK_SANITIZE=ON -DTMTRACK_FUZZ=ON \
	  -DTMTRACK_BUILD_TESTS=OFF -DTMTRACK_BUILD_BENCH=OFF -DTMTRACK_BUILD_GST=OFF >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_otb fuzz_config fuzz_update
	@bash scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS)
