# Entry commands: make render, make test, make bench. Each installs what is missing first.
SHELL := /bin/bash
BUILD ?= build
SCENE ?= scenes/whitted.json
OUT ?= out/$(basename $(notdir $(SCENE))).png out/$(basename $(notdir $(SCENE))).exr
JOBS ?= $(shell nproc)

# Debian 12 packages the build needs: the one list.
PACKAGES := cmake ninja-build g++ pkg-config libembree-dev libtbb-dev libglm-dev \
  libopenexr-dev libpng-dev libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev \
  libcli11-dev libgtest-dev libbenchmark-dev python3-matplotlib openexr

.PHONY: deps configure build render test bench clean

deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	fi

configure: deps
	@[ -f $(BUILD)/build.ninja ] || cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

render: build
	$(BUILD)/src/rt render $(SCENE) $(addprefix -o ,$(OUT))

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# aa.png is drawn by Debian's python3, the one python3-matplotlib installs into (a pyenv or venv
# python3 earlier on PATH would not see it).
bench: build
	mkdir -p bench/results
	$(BUILD)/bench/rt_bench --benchmark_out=bench/results/render.json --benchmark_out_format=json
	$(BUILD)/bench/aa_bench --out bench/results/aa.csv
	/usr/bin/python3 bench/plot_aa.py bench/results/aa.csv

clean:
	rm -rf $(BUILD)
