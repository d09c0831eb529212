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

# The whole suite built with AddressSanitizer + UndefinedBehaviorSanitizer (RelWithDebInfo): any
# report fails its test (UBSan halts, ASan and LeakSanitizer abort); the only suppressions are the
# third-party leaks listed and justified in tools/sanitizers/lsan.supp (docs/sanitizers.md).
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tools/sanitizers/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
test-sanitize: deps
	@cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDUPIN_SANITIZERS=ON $(CMAKE_FLAGS) \
	  > $(BUILD)-asan.configure.log 2>&1 || (cat $(BUILD)-asan.configure.log; exit 1)
	cmake --build $(BUILD)-asan -j$(JOBS)
	cd $(BUILD)-asan && $(SANITIZER_ENV) ctest --output-on-failure -j$(JOBS)

# libFuzzer targets for the readers (docs/fuzzing.md), built with clang in $(BUILD)-fuzz and run one
# after the other: FUZZ_SECONDS each (make fuzz), or FUZZ_SHORT_SECONDS (30 s) each (make fuzz-short, in CI).
FUZZ_SECONDS ?= 600
FUZZ_SHORT_SECONDS ?= 30
fuzz: deps
	FUZZ_BUILD=$(BUILD)-fuzz JOBS=$(JOBS) bash tools/scripts/fuzz.sh $(FUZZ_SECONDS)

fuzz-short: deps
	FUZZ_BUILD=$(BUILD)-fuzz JOBS=$(JOBS) bash tools/scripts/fuzz.sh $(FUZZ_SHORT_SECONDS)

bench: build
	$(BUILD)/tools/bench/dupin_bench_cas 1000 5

format:
	clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf $(BUILD) $(BUILD).configure.log out
