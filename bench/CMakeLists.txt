# The benchmark harness (make bench); never part of CI.

# rt_bench_program(<target> SOURCES <cpp...> [LIBS <target...>]): one bench program, built with
# rt_flags, CLI11 (bench_cli.h) and RT_SOURCE_DIR (where its default inputs and outputs are).
function(rt_bench_program name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE rt_flags CLI11::CLI11 ${B_LIBS})
  target_compile_definitions(${name} PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# Whole-render throughput and the BVH build on the default scene (Google Benchmark).
rt_bench_program(rt_bench SOURCES render_bench.cpp LIBS rt_app benchmark::benchmark)

# Antialiasing cost against image error (a plain executable; bench/plot_aa.py draws its CSV).
rt_bench_program(aa_bench SOURCES aa_bench.cpp LIBS rt_app)

# Nanoseconds per ray-primitive test, every triangle test and both quadratic forms (Google Benchmark).
rt_bench_program(rt_ray_primitive_bench SOURCES ray_primitive_bench.cpp LIBS rt_app benchmark::benchmark)

# Time per ray against triangle count, naive and Embree (a plain executable; bench/plot_scaling.py draws its CSV).
rt_bench_program(rt_scaling_bench SOURCES scaling_bench.cpp LIBS rt_app)

# Accuracy against cost: triangle-test leaks and errors, quadric root errors, render depth/weight cut-offs
# (a plain executable; bench/plot_accuracy.py draws its CSVs).
rt_bench_program(rt_accuracy_bench
  SOURCES accuracy_bench.cpp accuracy_geometry.cpp accuracy_triangles.cpp accuracy_quadratics.cpp accuracy_render.cpp
  LIBS rt_app)

# What Embree reports about this machine (ISA, version), for bench/results/results.md.
rt_bench_program(rt_embree_info SOURCES embree_info.cpp LIBS embree)

# The million-triangle test mesh (GLB, OBJ and a JSON scene) for the loading and viewer benchmarks;
# written into the build tree, never committed: rt_gen_mesh build/bench-data.
rt_bench_program(rt_gen_mesh SOURCES gen_mesh.cpp)

# Loading that mesh: rt's glTF load and BVH build against a bare Embree build, rt's OBJ load against
# tinyobjloader's parse, memory per triangle, 1 and 2 threads (a plain executable; writes CSV and markdown).
rt_bench_program(rt_load_bench SOURCES load_bench.cpp load_child.cpp LIBS rt_app embree tinyobjloader::tinyobjloader)

# rt's overhead over bare Embree on the rays of one whitted.json render (a plain executable; it writes
# bench/results/overhead.csv and overhead.md). Links Embree itself for the bare calls.
rt_bench_program(rt_overhead_bench
  SOURCES overhead_bench.cpp overhead_record.cpp overhead_bare.cpp overhead_ceiling.cpp overhead_runs.cpp
    overhead_report.cpp
  LIBS rt_app embree)

# The C++ side of the Python module's overhead: a ray file through intersectBatch in one call,
# the loop rt.Intersector.intersect runs (bench/python_bench.py compares the two).
rt_bench_program(rt_intersect_bench SOURCES intersect_bench.cpp LIBS rt_app)

# Bare Embree's cost per placement of one mesh, as its own instances or as one user geometry
# (bench/instancing.py sets rt's figures beside it).
rt_bench_program(rt_instancing_bare SOURCES instancing_bare.cpp LIBS embree)

# PNG filters and deflate levels on rt's renders, time against size (a plain executable; it writes
# bench/results/png_encoding.csv and png_encoding.md).
rt_bench_program(rt_png_encoding_bench SOURCES png_encoding_bench.cpp LIBS rt_app PNG::PNG)

# Few analytic shapes as Embree user geometry against a loop beside the BVH, by count (a plain
# executable; bench/plot_shape_loop.py writes the table and chart).
rt_bench_program(rt_shape_loop_bench SOURCES shape_loop_bench.cpp LIBS rt_app)
