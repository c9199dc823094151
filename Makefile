# The README's two commands: `make demo` (the main job on the bundled default) and `make test`.
# Both install what is missing (apt-get), then build into build/.
BUILD ?= build
JOBS  ?= $(shell nproc)
BUILD_TYPE ?= Release

.PHONY: all deps configure build test demo bench fuzz clean install

all: build

deps:
	@scripts/install_deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900

# only the t4t tool (the library and the command), no test programs
demo: configure
	cmake --build $(BUILD) --target t4t_cli -j$(JOBS)
	@scripts/demo.sh $(BUILD)

# the t4t tool, its data files (share/t4t: demo model, configs, phone page) and the C++ API:
# make install PREFIX=$$HOME/.local (docs/install.md)
PREFIX ?= /usr/local
install: configure
	cmake --build $(BUILD) --target t4t_cli -j$(JOBS)
	cmake --install $(BUILD) --prefix $(PREFIX)

bench: build
	$(BUILD)/t4t bench --model pvt_tiny --classes 12,13 --random-weights --size 512x512 --runs 20 --warmup 3

# libFuzzer targets of every reader of outside input (clang + ASan/UBSan; docs/fuzz.md), one after
# the other, FUZZ_SECONDS each: make fuzz FUZZ_SECONDS=600 [FUZZ_TARGETS="config_fuzz web_fuzz"]
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz: deps
	@command -v clang++ >/dev/null || apt-get install -y -qq clang libclang-rt-14-dev
	cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ > build-fuzz.configure.log
	cmake --build build-fuzz -j$(JOBS)
	mkdir -p build-fuzz/seeds/checkpoint && build-fuzz/make_seeds build-fuzz/seeds/checkpoint
	build-fuzz/make_input_seeds build-fuzz/seeds $(CURDIR)
	fuzz/voice_seeds.sh build-fuzz/seeds/voice_fuzz
	fuzz/run.sh $(FUZZ_SECONDS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD)
