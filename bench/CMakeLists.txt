# The benchmark harness (make bench); never part of CI.
add_executable(rt_bench render_bench.cpp)
target_link_libraries(rt_bench PRIVATE rt_app benchmark::benchmark)
target_compile_definitions(rt_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Antialiasing cost against image error (a plain executable; bench/plot_aa.py draws its CSV).
add_executable(aa_bench aa_bench.cpp)
target_link_libraries(aa_bench PRIVATE rt_app)
target_compile_definitions(aa_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Nanoseconds per ray-primitive test, every triangle test and both quadratic forms (Google Benchmark).
add_executable(rt_ray_primitive_bench ray_primitive_bench.cpp)
target_link_libraries(rt_ray_primitive_bench PRIVATE rt_app benchmark::benchmark)
target_compile_definitions(rt_ray_primitive_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Time per ray against triangle count, naive and Embree (a plain executable; bench/plot_scaling.py draws its CSV).
add_executable(rt_scaling_bench scaling_bench.cpp)
target_link_libraries(rt_scaling_bench PRIVATE rt_app)
target_compile_definitions(rt_scaling_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Accuracy against cost: triangle-test leaks and errors, quadric root errors, render depth/weight cut-offs
# (a plain executable; bench/plot_accuracy.py draws its CSVs).
add_executable(rt_accuracy_bench accuracy_bench.cpp)
target_link_libraries(rt_accuracy_bench PRIVATE rt_app)
target_compile_definitions(rt_accuracy_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# What Embree reports about this machine (ISA, version), for bench/results/results.md.
add_executable(rt_embree_info embree_info.cpp)
target_link_libraries(rt_embree_info PRIVATE rt_flags embree)

# The million-triangle test mesh (GLB, OBJ and a JSON scene) for the loading and viewer benchmarks;
# written into the build tree, never committed: rt_gen_mesh build/bench-data.
add_executable(rt_gen_mesh gen_mesh.cpp)
target_link_libraries(rt_gen_mesh PRIVATE rt_flags)

# Loading that mesh: rt's glTF load and BVH build against a bare Embree build, rt's OBJ load against
# tinyobjloader's parse, memory per triangle, 1 and 2 threads (a plain executable; writes CSV and markdown).
add_executable(rt_load_bench load_bench.cpp)
target_link_libraries(rt_load_bench PRIVATE rt_app embree tinyobjloader::tinyobjloader)
target_compile_definitions(rt_load_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# rt's overhead over bare Embree on the rays of one whitted.json render (a plain executable; it writes
# bench/results/overhead.csv and overhead.md). Links Embree itself for the bare calls.
add_executable(rt_overhead_bench overhead_bench.cpp)
target_link_libraries(rt_overhead_bench PRIVATE rt_app embree)
target_compile_definitions(rt_overhead_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
