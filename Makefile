# dupin: the two commands a new machine needs are `make demo` and `make test`.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test test-sanitize fuzz fuzz-short bench format clean

all: build

deps:
	@bash tools/scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || \
	  (cat $(BUILD).configure.log; exit 1)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	bash tools/scripts/demo.sh $(BUILD) out/demo

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The whole suite built with AddressSanitizer + UndefinedBehaviorSanitizer (RelWithDebInfo).
test-sanitize: deps
	@cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDUPIN_SANITIZERS=ON $(CMAKE_FLAGS) \
	  > $(BUILD)-asan.configure.log 2>&1 || (cat $(BUILD)-asan.configure.log; exit 1)
	cmake --build $(BUILD)-asan -j$(JOBS)
	cd $(BUILD)-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j$(JOBS)

# libFuzzer targets for the readers (docs/fuzzing.md), built with clang in $(BUILD)-fuzz and run one
# after the other: FUZZ_SECONDS each (make fuzz), or 60 s each (make fuzz-short, in CI).
FUZZ_SECONDS ?= 600
fuzz: deps
	FUZZ_BUILD=$(BUILD)-fuzz JOBS=$(JOBS) bash tools/scripts/fuzz.sh $(FUZZ_SECONDS)

fuzz-short: deps
	FUZZ_BUILD=$(BUILD)-fuzz JOBS=$(JOBS) bash tools/scripts/fuzz.sh 60

bench: build
	$(BUILD)/tools/bench/dupin_bench_cas 1000 5

format:
	clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf $(BUILD) $(BUILD).configure.log out
