cmake_minimum_required(VERSION 3.25)
project(rt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # build/compile_commands.json, for clangd and clang-tidy
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RT_PORTABLE "Build for x86-64-v3 instead of the host CPU (portable binaries, valgrind)" OFF)
option(RT_SANITIZE "Build everything with AddressSanitizer and UBSan (make test-asan, build-asan)" OFF)
option(RT_TSAN "Build everything with ThreadSanitizer (make tsan, build-tsan)" OFF)
option(RT_FUZZ "Build only the loaders' libFuzzer targets, tests/fuzz (clang; make fuzz, build-fuzz)" OFF)
option(RT_COVERAGE "Build everything with gcov instrumentation at -O0 (make coverage, build-coverage)" OFF)
# The Python module (src/python, python/rt): `pip install .` (scikit-build-core) turns it on. Its
# stage libraries are built position-independent; the CLI's build (make build) keeps its own
# non-PIC copy, so a build for Python is a build folder of its own (make python: build-python).
option(RT_PYTHON "Build the Python extension module rt._rt (needs nanobind)" OFF)
if(SKBUILD)
  set(RT_PYTHON ON)
endif()
if(RT_PYTHON)
  # Measured on the CLI: plain -fPIC stages cost its renders 0.8-1.8%; with hidden symbols (calls
  # between the stages stay direct: no PLT, no exported renderer) and -fno-semantic-interposition
  # (GCC inlines within a file as without -fPIC: nothing interposes the renderer's symbols) the
  # cost is under 1% (bench/results/python.md). The CLI's own build stays non-PIC regardless.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  set(CMAKE_CXX_VISIBILITY_PRESET hidden)
  set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Flags shared by every target of ours, through one interface library.
add_library(rt_flags INTERFACE)
target_compile_options(rt_flags INTERFACE
  -Wall -Wextra
  # Designated initialisers name only what differs from the members' defaults; GCC 12's -Wextra
  # warns about every member left out.
  -Wno-missing-field-initializers
  # A switch over an enum that misses a value does not compile: every dispatch over shape kinds,
  # backends and options names each case, and none hides behind a default.
  -Werror=switch
  # No FMA contraction: GCC 12 fuses a*b - c*d into an FMA by default, which breaks the
  # watertight triangle test (measured: 29,350 leaks per million rays instead of 0) and shifts
  # every float-versus-reference accuracy figure. Never add -ffast-math either.
  -ffp-contract=off
  # GCC 12.2's SLP vectoriser (-O2 and up) can drop a rounding to float that is widened back to
  # double within one function: double → float → double of x and y came back as the unrounded
  # doubles (measured here with plain structs, not only glm). -fno-tree-slp-vectorize cures it
  # but costs 12% of the whitted.json render (0.157 against 0.140 s, 1 thread, medians of 9) and
  # changes no render and no stability figure, so it stays on: a round trip whose rounding
  # matters goes through an out-of-line helper (widen/narrow in src/geometry/float_error.h).
  $<$<CONFIG:Release>:-O3>)
if(RT_PORTABLE)
  target_compile_options(rt_flags INTERFACE -march=x86-64-v3)
else()
  target_compile_options(rt_flags INTERFACE -march=native)
endif()
if(RT_COVERAGE)
  # Atomic counters: the renderer's threads would otherwise race on them (negative counts, GCC bug 68080).
  target_compile_options(rt_flags INTERFACE --coverage -O0 -fprofile-update=atomic)
  target_link_options(rt_flags INTERFACE --coverage)
endif()
if(RT_SANITIZE)
  target_compile_options(rt_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(rt_flags INTERFACE -fsanitize=address,undefined)
endif()

if(RT_TSAN)
  # Debian's TBB and Embree are not instrumented: tests/tsan.supp names their own handover.
  target_compile_options(rt_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(rt_flags INTERFACE -fsanitize=thread)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
# Debian 12's ImathTargets.cmake names libPyImath (the Python binding, another package) and prints
# a status message about the missing file on every configure; it is not a problem of ours and a
# reader cannot tell it from one, so status messages are quiet while OpenEXR and Imath are found
# (warnings and errors still print).
set(CMAKE_MESSAGE_LOG_LEVEL NOTICE)
find_package(OpenEXR REQUIRED)
unset(CMAKE_MESSAGE_LOG_LEVEL)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# RapidJSON (header-only) reads JSON scenes' well-formed text; its Debian config names no target.
find_path(RAPIDJSON_INCLUDE_DIR rapidjson/reader.h REQUIRED)

if(RT_FUZZ)
  add_subdirectory(shaders)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(shaders)
add_subdirectory(src)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
