# The README's two set-up commands: `make run` and `make test`.
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
MESH_DIR   ?= $(abspath data/meshes)
CMAKE_ARGS ?=
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
MUTANTS_BUILD ?= build-mutants
CLI        := $(BUILD)/conformod
SAMPLES    := $(BUILD)/samples

.PHONY: all deps build build-asan run test test-all test-release test-asan test-fuzz fuzz bench bench-brackets gallery install clean mutants

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DCONFORMOD_MESH_DIR=$(MESH_DIR) $(CMAKE_ARGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Only what the sanitized suite runs: no benchmarks, no viewer (Viewer.browser is Release-only: it tests the page in
# the browser, not the CLI), no Python module (CMakeLists.txt leaves it out of sanitizer builds).
$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONFORMOD_SANITIZE=ON \
	  -DCONFORMOD_BUILD_BENCH=OFF -DCONFORMOD_VIEWER=OFF -DCONFORMOD_MESH_DIR=$(MESH_DIR) $(CMAKE_ARGS)

build-asan: deps $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS)

# Main job: generated surfaces with known answers, then the real scans of data/meshes.
run: build
	@scripts/run-samples.sh $(CLI) $(SAMPLES) $(MESH_DIR)

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-asan: build-asan
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  CONFORMOD_SANITIZED=1 ctest --output-on-failure -j $(JOBS)

# libFuzzer harnesses of the readers and of read + clean + topology (clang-14, ASan + UBSan, only the mesh
# sources in their own small build folder): `make fuzz` runs each for FUZZ_SECONDS (default 60),
# `make test` for 10 s each, so every run fuzzes (tests/fuzz/README.md).
fuzz: deps
	tests/fuzz/run-fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

test-fuzz: deps
	tests/fuzz/run-fuzz.sh $(FUZZ_BUILD) 10

# Release suite, then the same suite under ASan + UBSan, then 10 s of fuzzing per reader (docs/tests.md "Time of make test":
# under ~15 minutes on 2 cores is the rule).
test: test-release test-asan test-fuzz

test-all: test

# The tests' mutation check (docs/mutants.md; not part of `make test`): every `// mutant` marker in src/, include/
# and cli/ is applied alone, rebuilt incrementally in $(MUTANTS_BUILD) and must be killed by a test other than the
# JSON snapshot; the table of killers goes to $(MUTANTS_BUILD)/mutants.md.
mutants: deps
	CONFORMOD_MESH_DIR=$(MESH_DIR) python3 scripts/mutants.py --build $(MUTANTS_BUILD) --jobs $(JOBS) \
	  --report $(MUTANTS_BUILD)/mutants.md

bench: build
	@scripts/run-bench.sh $(BUILD)

# Issue #10's bracket targets (width, time, memory per CLI process; JSON in $(BUILD)/bench/bracket_targets.json).
bench-brackets: build
	@CONFORMOD_MESH_DIR=$(MESH_DIR) python3 bench/bracket_targets.py $(BUILD)

# Issue #9's circle-domain speed against main's build (BASELINE=path/to/conformod); JSON beside the markdown.
.PHONY: bench-circle-domains
bench-circle-domains: build
	@CONFORMOD_MESH_DIR=$(MESH_DIR) python3 bench/circle_domain_process.py $(BUILD) $(if $(BASELINE),--baseline $(BASELINE)) --json $(BUILD)/bench/circle_domain_process.json

# Pictures of the maps of the real scans (PNG/SVG into $(BUILD)/gallery, not committed).
gallery: build
	@scripts/gallery.sh $(CLI) $(BUILD)/gallery $(MESH_DIR)

install: build
	cmake --install $(BUILD) --prefix $(or $(PREFIX),/usr/local)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) $(MUTANTS_BUILD)
