# The benchmark harness (make bench); never part of CI.
add_executable(rt_bench render_bench.cpp)
target_link_libraries(rt_bench PRIVATE rt_core benchmark::benchmark)
target_compile_definitions(rt_bench PRIVATE RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
