# Entry commands: make render, make test, make bench. Each installs what is missing first.
SHELL := /bin/bash
BUILD ?= build
SCENE ?= scenes/whitted.json
OUT ?= out/$(basename $(notdir $(SCENE))).png out/$(basename $(notdir $(SCENE))).exr
JOBS ?= $(shell nproc)

# Debian 12 packages the build needs: the one list.
PACKAGES := cmake ninja-build g++ pkg-config libembree-dev libtbb-dev libglm-dev \
  libopenexr-dev libpng-dev libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev \
  libcli11-dev libgtest-dev libbenchmark-dev python3-matplotlib openexr libopenimageio-dev \
  libjpeg62-turbo-dev rapidjson-dev openmpi-bin libopenmpi-dev python3-dev python3-venv

.PHONY: deps configure build build-rt render test bench clean lint coverage format install uninstall python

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

# Everything: rt, its image module, the tests and the benchmarks.
build: configure
	cmake --build $(BUILD) -j $(JOBS)

# Only what rendering needs: rt and its image module (BUILD/rt, BUILD/lib/rt/librt_oiio.so).
build-rt: configure
	cmake --build $(BUILD) -j $(JOBS) --target rt rt_oiio

render: build-rt
	$(BUILD)/rt render $(SCENE) $(addprefix -o ,$(OUT))

# make install PREFIX=/opt/rt [DESTDIR=/stage]: PREFIX/bin/rt and PREFIX/lib/rt/librt_oiio.so, and
# PREFIX/lib/rt/installed-files listing them (relative to PREFIX) for make uninstall. The prefix
# can be moved afterwards: rt finds its module relative to itself. The prefix is made absolute in
# the shell (make's abspath would split a path with spaces).
PREFIX ?= /usr/local
INSTALLED_LIST := lib/rt/installed-files
install: build-rt
	@[ -n "$(strip $(PREFIX))" ] || { echo "make install: PREFIX is empty"; exit 2; }
	@set -e; prefix=$$(realpath -m -- "$(PREFIX)"); \
	DESTDIR="$(DESTDIR)" cmake --install $(BUILD) --prefix "$$prefix"; \
	root="$(DESTDIR)$$prefix"; \
	{ sed -e "s|^$$root/||" -e "s|^$$prefix/||" $(BUILD)/install_manifest.txt; echo; \
	  echo "$(INSTALLED_LIST)"; } | \
	  grep -v '^$$' > "$$root/$(INSTALLED_LIST)"; \
	echo "-- Installed the list: $$root/$(INSTALLED_LIST)"

# Removes exactly the files make install listed under PREFIX, then its folders if they are empty.
# Needs no build tree; exits non-zero when nothing was installed there or a file cannot be removed.
uninstall:
	@[ -n "$(strip $(PREFIX))" ] || { echo "make uninstall: PREFIX is empty"; exit 2; }
	@prefix=$$(realpath -m -- "$(PREFIX)"); root="$(DESTDIR)$$prefix"; \
	list="$$root/$(INSTALLED_LIST)"; \
	[ -f "$$list" ] || { echo "make uninstall: no rt installed at $$root (no $(INSTALLED_LIST))"; exit 1; }; \
	status=0; \
	while read -r f; do \
	  [ -n "$$f" ] || continue; \
	  case "$$f" in /*|*..*) echo "make uninstall: skipping the odd entry '$$f' of $$list"; status=1; continue;; esac; \
	  if [ -e "$$root/$$f" ] || [ -L "$$root/$$f" ]; then \
	    if rm -f -- "$$root/$$f"; then echo "removed $$root/$$f"; else status=1; fi; \
	  fi; \
	done < "$$list"; \
	for d in lib/rt lib bin; do rmdir -- "$$root/$$d" 2> /dev/null || true; done; \
	exit $$status

# The Python module (docs/python.md) in the project's own virtual environment $(VENV): pip builds it
# with scikit-build-core in build-python/ (kept, so a second run rebuilds only what changed) and
# installs it with numpy and pytest. Debian's pip refuses installs into the system's python3.
VENV ?= .venv
PYTHON_TOOLS := nanobind==3.1.0 scikit-build-core==1.2.1 numpy==2.4.6 pytest==9.2.0
python: deps
	@[ -x $(VENV)/bin/pip ] || /usr/bin/python3 -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check $(PYTHON_TOOLS)
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(VENV)/bin/pip install --quiet --disable-pip-version-check \
	  --no-build-isolation .

# ctest's python_* tests (tests/python) import rt from $(VENV), which make python has just updated.
test: build python
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# aa.png is drawn by Debian's python3, the one python3-matplotlib installs into (a pyenv or venv
# python3 earlier on PATH would not see it).
# The peers make bench compares against (POV-Ray 3.7, Embree's viewer tutorial): a list of their
# own, installed by make bench only.
BENCH_PACKAGES := povray embree-tools python3-pil python3-numpy valgrind libllvm19
# make bench BASELINE_RT=/path/to/old/rt: texture_startup.md and json_load.md report that binary beside this one.
CALLGRIND_BUILD ?= build-callgrind
# The Python peers bench/python_bench.py measures rt.Intersector against, in a venv of their own.
PEER_VENV ?= build-tools/peers
# rt built as the module's stages are (position-independent), for what that costs the CLI.
PIC_BUILD ?= build-pic
PEER_PACKAGES := open3d-cpu==0.20.0 embreex==4.4.0.post1 numpy==2.4.6
# Mitsuba 3 (bench/peers/mitsuba_peer.py) in a venv of its own; its LLVM variant needs Debian's
# libllvm19, named by DRJIT_LIBLLVM_PATH.
MITSUBA_VENV ?= build-tools/mitsuba
MITSUBA_PACKAGES := mitsuba==3.9.1 numpy==2.4.6

bench: build
	$(call install-missing,$(BENCH_PACKAGES))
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
	$(BUILD)/rt stability --out bench/results
	/usr/bin/python3 bench/plot_stability.py bench/results $(BUILD)/rt
	/usr/bin/python3 bench/contact_sheet.py $(BUILD)/rt bench/results/gltf_contact_sheet.png
	/usr/bin/python3 bench/startup.py $(BUILD)/rt bench/results
	/usr/bin/python3 bench/texture_startup.py $(BUILD)/rt bench/results $(if $(BASELINE_RT),--baseline $(BASELINE_RT))
	/usr/bin/python3 bench/texture_filtering.py $(BUILD)/rt bench/results
	/usr/bin/python3 bench/peers/povray_peer.py $(BUILD)/rt bench/results
	/usr/bin/python3 bench/peers/povray_mesh_peer.py $(BUILD)/rt $(BUILD)/bench/rt_gen_mesh bench/results
	$(BUILD)/bench/rt_gen_mesh $(BUILD)/bench-data
	$(BUILD)/bench/rt_png_encoding_bench --data $(BUILD)/bench-data --out bench/results/png_encoding.csv
	$(BUILD)/bench/rt_load_bench --data $(BUILD)/bench-data --out bench/results/load.csv --md bench/results/load.md
	/usr/bin/python3 bench/instancing.py $(BUILD)/rt $(BUILD)/bench/rt_instancing_bare $(BUILD)/bench/rt_gen_mesh bench/results
	$(BUILD)/bench/rt_shape_loop_bench --out bench/results/shape_loop.csv
	/usr/bin/python3 bench/plot_shape_loop.py bench/results/shape_loop.csv bench/results
	/usr/bin/python3 bench/json_load_scaling.py $(BUILD)/rt bench/results $(if $(BASELINE_RT),--baseline $(BASELINE_RT))
	/usr/bin/python3 bench/mpi_scaling.py $(BUILD)/rt $(BUILD)/bench-data/mesh1m.json bench/results
	$(BUILD)/bench/rt_overhead_bench --out bench/results/overhead.csv --md bench/results/overhead.md --threads 1,2,4
	$(BUILD)/bench/rt_overhead_bench --scene $(BUILD)/bench-data/mesh1m.json \
	  --out bench/results/overhead_mesh1m.csv --md bench/results/overhead_mesh1m.md
	$(MAKE) --no-print-directory python
	/usr/bin/python3 bench/peers/viewer_peer.py $(BUILD)/rt $(VENV)/bin/python $(BUILD)/bench-data bench/results \
	  $(BUILD)/bench/rt_overhead_bench
	@[ -x $(PEER_VENV)/bin/pip ] || /usr/bin/python3 -m venv $(PEER_VENV)
	$(PEER_VENV)/bin/pip install --quiet --disable-pip-version-check $(PEER_PACKAGES)
	@[ -x $(MITSUBA_VENV)/bin/pip ] || /usr/bin/python3 -m venv $(MITSUBA_VENV)
	$(MITSUBA_VENV)/bin/pip install --quiet --disable-pip-version-check $(MITSUBA_PACKAGES)
	DRJIT_LIBLLVM_PATH=$$(dpkg -L libllvm19 | grep -m1 '/libLLVM-19\.so$$') /usr/bin/python3 bench/peers/mitsuba_peer.py \
	  $(BUILD)/rt $(VENV)/bin/python $(MITSUBA_VENV)/bin/python $(BUILD)/bench-data bench/results \
	  $(BUILD)/bench/rt_overhead_bench
	@[ -f $(PIC_BUILD)/build.ninja ] || cmake -S . -B $(PIC_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DBUILD_TESTING=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DCMAKE_CXX_VISIBILITY_PRESET=hidden \
	  -DCMAKE_CXX_FLAGS=-fno-semantic-interposition
	cmake --build $(PIC_BUILD) -j $(JOBS) --target rt
	/usr/bin/python3 bench/python_bench.py $(BUILD)/rt $(VENV)/bin/python $(PEER_VENV)/bin/python \
	  $(BUILD)/bench/rt_intersect_bench $(BUILD)/bench-data/mesh1m.json bench/results \
	  --pic-rt $(PIC_BUILD)/rt
	$(MAKE) --no-print-directory callgrind
	/usr/bin/python3 bench/write_results.py bench/results $(BUILD)/bench/rt_embree_info
	/usr/bin/python3 bench/check_doc_figures.py .

# Instructions per ray of rt's own code under valgrind's callgrind (bench/callgrind_profile.py), from an
# x86-64-v3 build of rt (valgrind decodes no AVX-512) in $(CALLGRIND_BUILD). The report compares
# against the previous bench/results/callgrind.csv when there is one: stable figures for comparing two
# versions of the hot loop on a noisy machine. Needs the mesh make bench generates.
.PHONY: callgrind
callgrind: build
	$(call install-missing,valgrind)
	cmake -S . -B $(CALLGRIND_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DRT_PORTABLE=ON -DBUILD_TESTING=OFF > /dev/null
	cmake --build $(CALLGRIND_BUILD) -j $(JOBS) --target rt
	@[ -f $(BUILD)/bench-data/mesh1m.glb ] || $(BUILD)/bench/rt_gen_mesh $(BUILD)/bench-data
	mkdir -p bench/results
	/usr/bin/python3 bench/callgrind_profile.py $(CALLGRIND_BUILD)/rt $(BUILD)/bench-data bench/results \
	  $$([ -f bench/results/callgrind.csv ] && echo --baseline bench/results/callgrind.csv)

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
	rm -rf $(BUILD) $(CALLGRIND_BUILD) $(COVERAGE_BUILD) $(TOOLS)

# Code-health tools from PyPI (lizard for function lengths, gcovr for coverage), in a virtual
# environment of their own: Debian 12's pip refuses to install into the system's Python.
TOOLS ?= build-tools
TOOL_PACKAGES := python3-venv
$(TOOLS)/bin/lizard $(TOOLS)/bin/gcovr:
	$(call install-missing,$(TOOL_PACKAGES))
	[ -x $(TOOLS)/bin/pip ] || /usr/bin/python3 -m venv $(TOOLS)
	$(TOOLS)/bin/pip install --quiet lizard==1.26.2 gcovr==8.9

FORMAT_PACKAGES := clang-format-14
FORMATTED_FILES := git ls-files 'src/*.h' 'src/*.cpp' 'shaders/*.h' 'tests/*.h' 'tests/*.cpp' 'bench/*.h' 'bench/*.cpp'

# The size limits of src/ and shaders/: no function over 120 lines (lizard), no file over 600;
# and every C++ file as `make format` leaves it.
lint: $(TOOLS)/bin/lizard
	$(TOOLS)/bin/lizard --length 120 --CCN 1000 --arguments 100 --warnings_only src shaders
	@over=$$(find src shaders -name '*.h' -o -name '*.cpp' | xargs wc -l | awk '$$2 != "total" && $$1 > 600'); \
	if [ -n "$$over" ]; then echo "files over 600 lines:"; echo "$$over"; exit 1; fi
	@echo "lint: no function over 120 lines, no file over 600 in src/ and shaders/"
	$(call install-missing,$(FORMAT_PACKAGES))
	$(FORMATTED_FILES) | xargs clang-format-14 --dry-run -Werror
	@echo "lint: every C++ file formatted as .clang-format says"

# Line, function and branch coverage of src/ per stage, from the test suite built with --coverage
# at -O0 in $(COVERAGE_BUILD) (throw branches excluded: an exception's unwinding path is not a
# decision of ours).
COVERAGE_BUILD ?= build-coverage
STAGES := scene geometry output input accel render stability app
# Hot loops run billions of times at -O0, which gcovr takes for gcov's counter bug (GCC 68080).
GCOVR = $(TOOLS)/bin/gcovr --root . --object-directory $(COVERAGE_BUILD) --exclude-throw-branches \
  --gcov-ignore-parse-errors=negative_hits.warn_once_per_file --gcov-ignore-parse-errors=suspicious_hits.warn_once_per_file
coverage: deps $(TOOLS)/bin/gcovr
	@[ -f $(COVERAGE_BUILD)/build.ninja ] || cmake -S . -B $(COVERAGE_BUILD) -G Ninja \
	  -DCMAKE_BUILD_TYPE=Debug -DRT_COVERAGE=ON
	cmake --build $(COVERAGE_BUILD) -j $(JOBS)
	@# Objects of sources that no longer exist, and their notes files, would fail gcov.
	ninja -C $(COVERAGE_BUILD) -t cleandead > /dev/null
	find $(COVERAGE_BUILD) -name '*.gcno' | while read -r f; do [ -f "$${f%.gcno}.o" ] || rm -f "$$f"; done
	find $(COVERAGE_BUILD) -name '*.gcda' -delete
	@# With --coverage the image module exports gcov's symbols too, which the export test forbids.
	cd $(COVERAGE_BUILD) && ctest -j $(JOBS) -E '^ImageDecoder.ModuleExportsOneFunction$$' > ctest.log 2>&1 || \
	  (tail -20 ctest.log; exit 1)
	@# gcovr replaces its -o file, so the per-stage reports go to files of their own.
	@for stage in $(STAGES); do \
	  $(GCOVR) --filter src/$$stage/ --print-summary -o $(COVERAGE_BUILD)/$$stage.txt \
	    > $(COVERAGE_BUILD)/summary.txt || exit 1; \
	  printf '%-10s ' $$stage; tr '\n' ' ' < $(COVERAGE_BUILD)/summary.txt; echo; \
	done
	@$(GCOVR) --filter src/ --exclude src/stability/ --print-summary \
	  --html-details $(COVERAGE_BUILD)/coverage.html > $(COVERAGE_BUILD)/summary.txt
	@printf '%-10s ' "src/ but stability"; tr '\n' ' ' < $(COVERAGE_BUILD)/summary.txt; echo
	@echo "per file: $(COVERAGE_BUILD)/coverage.html"

# clang-format (.clang-format) over src/, shaders/, tests/ and bench/, in place.
format:
	$(call install-missing,$(FORMAT_PACKAGES))
	$(FORMATTED_FILES) | xargs clang-format-14 -i

# Loader fuzzing and the sanitizer build. Their packages are a list of their own: the normal
# build does not need clang.
FUZZ_PACKAGES := clang-14 libclang-rt-14-dev
FUZZ_BUILD ?= build-fuzz
ASAN_BUILD ?= build-asan
FUZZ_SECONDS ?= 600
FUZZ_KINDS := json obj gltf

# $(call install-missing,packages): apt-get installs those of the packages not installed.
define install-missing
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	fi
endef

.PHONY: fuzz-deps fuzz-build fuzz $(addprefix fuzz-,$(FUZZ_KINDS)) test-asan
fuzz-deps: deps
	$(call install-missing,$(FUZZ_PACKAGES))

fuzz-build: fuzz-deps
	@[ -f $(FUZZ_BUILD)/build.ninja ] || CXX=clang++-14 cmake -S . -B $(FUZZ_BUILD) -G Ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRT_FUZZ=ON -DBUILD_TESTING=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS)

# Each target fuzzes for FUZZ_SECONDS from the committed corpus (tests/fuzz/corpus/<kind>, read
# only); new inputs go to $(FUZZ_BUILD)/corpus/<kind>, crashes, leaks and timeouts to
# fuzz-crashes/<kind>/ and fail the target. `make -j2 fuzz` runs two at a time.
fuzz: $(addprefix fuzz-,$(FUZZ_KINDS))
$(addprefix fuzz-,$(FUZZ_KINDS)): fuzz-%: fuzz-build
	mkdir -p $(FUZZ_BUILD)/corpus/$* fuzz-crashes/$*
	$(FUZZ_BUILD)/tests/fuzz/fuzz_$* $(FUZZ_BUILD)/corpus/$* tests/fuzz/corpus/$* \
	  -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
	  -print_final_stats=1 -artifact_prefix=fuzz-crashes/$*/ 2>&1 | tee $(FUZZ_BUILD)/fuzz-$*.log; \
	  status=$${PIPESTATUS[0]}; \
	  if [ -n "$$(ls -A fuzz-crashes/$*)" ]; then echo "fuzz-$*: findings in fuzz-crashes/$*/"; exit 1; fi; \
	  exit $$status

# The whole project and its tests with AddressSanitizer and UBSan (GCC), corpus replay included.
# The full malloc stacks reach through Debian's libraries (built without frame pointers) to the
# frames the suppressions name. The tests that cap the address space with setrlimit (no room for
# ASan's shadow memory) rely on ASan's own cap here: an allocation over 2 GiB returns null.
# Leak detection is off: LeakSanitizer's own exit-time scan dies (signal 11 in its thread) in
# every test that has loaded the OpenImageIO module (the decoder comparisons, the WebP tests).
test-asan: deps
	@[ -f $(ASAN_BUILD)/build.ninja ] || cmake -S . -B $(ASAN_BUILD) -G Ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRT_SANITIZE=ON
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:fast_unwind_on_malloc=0:max_allocation_size_mb=2048:allocator_may_return_null=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS)

# ThreadSanitizer (GCC): rt and its image module built with -fsanitize=thread in $(TSAN_BUILD), then
# the renders whose threads share data, with 4 threads: the default scene, a textured glTF,
# adaptive antialiasing and AOVs. Debian's TBB and Embree are not instrumented: TSan cannot see
# TBB hand a task from the main thread to a worker, and reports each such pair.
# tests/tsan_reports.py counts those and fails the target on any report between two workers.
# Not part of ctest.
TSAN_BUILD ?= build-tsan
TSAN_FLAGS := -q --threads 4 --width 160 --height 120
.PHONY: tsan
tsan: deps
	@[ -f $(TSAN_BUILD)/build.ninja ] || cmake -S . -B $(TSAN_BUILD) -G Ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRT_TSAN=ON -DBUILD_TESTING=OFF
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target rt rt_oiio
	mkdir -p $(TSAN_BUILD)/out
	rm -f $(TSAN_BUILD)/out/tsan.*
	@set -e; export TSAN_OPTIONS="suppressions=$(CURDIR)/tests/tsan.supp log_path=$(CURDIR)/$(TSAN_BUILD)/out/tsan exitcode=0 history_size=4"; \
	for args in "scenes/whitted.json -o $(TSAN_BUILD)/out/whitted.png" \
	    "scenes/models/box-textured/BoxTextured.glb -o $(TSAN_BUILD)/out/box.png" \
	    "scenes/whitted.json --aa adaptive -o $(TSAN_BUILD)/out/adaptive.png" \
	    "scenes/whitted.json --aov z,n,albedo,id -o $(TSAN_BUILD)/out/aov.exr"; do \
	  echo "tsan: rt render $$args"; \
	  $(TSAN_BUILD)/rt render $$args $(TSAN_FLAGS) > /dev/null; \
	done
	python3 tests/tsan_reports.py $(TSAN_BUILD)/out/tsan.* /dev/null
