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
