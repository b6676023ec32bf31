# Entry commands: make render, make test, make bench. Each installs what is missing first.
SHELL := /bin/bash
BUILD ?= build
SCENE ?= scenes/whitted.json
OUT ?= out/$(basename $(notdir $(SCENE))).png out/$(basename $(notdir $(SCENE))).exr
JOBS ?= $(shell nproc)

# Debian 12 packages the build needs: the one list.
PACKAGES := cmake ninja-build g++ pkg-config libembree-dev libtbb-dev libglm-dev \
  libopenexr-dev libpng-dev libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev \
  libcli11-dev libgtest-dev libbenchmark-dev python3-matplotlib openexr libopenimageio-dev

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
	$(BUILD)/bench/rt_ray_primitive_bench --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
	  --benchmark_min_time=0.1 --benchmark_out=bench/results/ray_primitive.json --benchmark_out_format=json \
	  --csv bench/results/ray_primitive.csv
	$(BUILD)/bench/rt_scaling_bench --out bench/results/scaling.csv
	/usr/bin/python3 bench/plot_scaling.py bench/results/scaling.csv
	$(BUILD)/bench/rt_accuracy_bench --out-dir bench/results
	/usr/bin/python3 bench/plot_accuracy.py bench/results
	$(BUILD)/src/rt stability --out bench/results
	/usr/bin/python3 bench/plot_stability.py bench/results $(BUILD)/src/rt
	/usr/bin/python3 bench/contact_sheet.py $(BUILD)/src/rt bench/results/gltf_contact_sheet.png
	/usr/bin/python3 bench/write_results.py bench/results $(BUILD)/bench/rt_embree_info

# The ray-primitive and scaling benchmarks with fewer rays and repetitions (a few minutes), into
# bench/results/*.quick.* so that the full results stay.
.PHONY: bench-quick
bench-quick: build
	mkdir -p bench/results
	$(BUILD)/bench/rt_ray_primitive_bench --benchmark_repetitions=3 --benchmark_enable_random_interleaving=true \
	  --benchmark_min_time=0.03 --csv bench/results/ray_primitive.quick.csv
	$(BUILD)/bench/rt_scaling_bench --quick --sizes 10,100,1000,10000,100000,1000000 --out bench/results/scaling.quick.csv
	/usr/bin/python3 bench/plot_scaling.py bench/results/scaling.quick.csv \
	  --ray-primitive bench/results/ray_primitive.quick.csv

clean:
	rm -rf $(BUILD)
