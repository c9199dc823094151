# The README's two commands: `make demo` (the main job on the bundled default) and `make test`.
# Both install what is missing (apt-get), then build into build/.
BUILD ?= build
JOBS  ?= $(shell nproc)
BUILD_TYPE ?= Release

.PHONY: all deps configure build test demo bench fuzz clean

all: build

deps:
	@scripts/install_deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900

demo: build
	@scripts/demo.sh $(BUILD)

bench: build
	$(BUILD)/t4t bench --model pvt_tiny --classes 12,13 --size 512x512 --runs 20 --warmup 3

# libFuzzer target for the checkpoint reader (clang + ASan/UBSan): make fuzz FUZZ_SECONDS=300
FUZZ_SECONDS ?= 60
fuzz: deps
	@command -v clang++ >/dev/null || apt-get install -y -qq clang libclang-rt-14-dev
	cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ > build-fuzz.configure.log
	cmake --build build-fuzz -j$(JOBS)
	mkdir -p build-fuzz/corpus build-fuzz/seeds && build-fuzz/make_seeds build-fuzz/seeds
	ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 build-fuzz/checkpoint_fuzz -max_total_time=$(FUZZ_SECONDS) \
	  -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 build-fuzz/corpus build-fuzz/seeds

clean:
	rm -rf $(BUILD)
