# tmtrack — the two commands a newcomer needs are `make demo` and `make test`.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
TMTRACK := $(BUILD_DIR)/apps/tmtrack/tmtrack
DEMO_DIR ?= out/demo

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DTMTRACK_WERROR=ON >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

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

# AddressSanitizer + UndefinedBehaviorSanitizer: one clang build (build-sanitize) serves both `make test-sanitize`
# (the test suite) and `make fuzz` (the libFuzzer targets), so the library is compiled once. -O2 with line tables
# only: sanitizer reports keep file:line, and the build is far cheaper than with full debug info.
SANITIZE_DIR ?= build-sanitize
.PHONY: configure-sanitize
configure-sanitize: deps
	@CXX=clang++ cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" -DTMTRACK_SANITIZE=ON -DTMTRACK_FUZZ=ON \
	  -DTMTRACK_BUILD_BENCH=OFF >/dev/null

# The whole test suite under the sanitizers, except the tests named in SANITIZE_EXCLUDE: the 100 000-frame soak
# (HundredThousand) runs in `make test`; under ASan it would take an hour.
.PHONY: test-sanitize
SANITIZE_EXCLUDE ?= HundredThousand
test-sanitize: configure-sanitize
	@cmake --build $(SANITIZE_DIR) -j $(JOBS) --target tmtrack_tests tmtrack_cli
	@ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j $(JOBS) \
	  -E '$(SANITIZE_EXCLUDE)'

# libFuzzer targets, each run for FUZZ_SECONDS on its seed corpus; a finding fails the target.
.PHONY: fuzz
FUZZ_SECONDS ?= 60
fuzz: configure-sanitize
	@cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzz_otb fuzz_config fuzz_update
	@bash scripts/fuzz.sh $(SANITIZE_DIR) $(FUZZ_SECONDS)
