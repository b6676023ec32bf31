# Loader fuzzing: each input is loaded and what it loaded rendered as a tiny image with Embree.
# In the normal build (and the sanitizer build): fuzz_replay runs the committed corpus through
# the loaders and the renderer in ctest. With RT_FUZZ=ON (clang, build-fuzz): only the libFuzzer
# targets, which `make fuzz` builds and runs.

if(NOT RT_FUZZ)
  add_executable(fuzz_replay fuzz_replay.cpp fuzz_input.cpp)
  target_link_libraries(fuzz_replay PRIVATE rt_input rt_render)
  foreach(kind json obj gltf)
    add_test(NAME fuzz_replay_${kind}
             COMMAND fuzz_replay ${kind} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${kind})
    set_tests_properties(fuzz_replay_${kind} PROPERTIES LABELS fuzz-replay TIMEOUT 120)
  endforeach()
  add_executable(loader_limits_test loader_limits_test.cpp)
  target_link_libraries(loader_limits_test PRIVATE rt_input GTest::gtest_main)
  gtest_discover_tests(loader_limits_test PROPERTIES LABELS fuzz-replay)
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "RT_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14")
endif()

# The loaders and what they call, compiled with the sanitizers and libFuzzer's coverage
# instrumentation. tinygltf and tinyobjloader are compiled here from their headers rather than
# linked from Debian's uninstrumented .so, so that their parsing is instrumented too. The image
# decoder module is not needed: PNG and JPEG (glTF's formats) are decoded in process by libpng
# and libjpeg-turbo (Debian's, not instrumented; the decoders around them are); any other image
# would need the module, whose path below does not exist. The renderer (below) links Debian's
# Embree and TBB, uninstrumented: Embree's own assertions check every ray it is handed.
set(RT_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
set(src ${PROJECT_SOURCE_DIR}/src)
include(${src}/stage_sources.cmake)
# Each stage's files with its folder: RT_FILES_<stage>.
foreach(stage scene geometry output input accel render)
  list(TRANSFORM RT_SOURCES_${stage} PREPEND ${src}/${stage}/ OUTPUT_VARIABLE RT_FILES_${stage})
endforeach()
add_library(rt_fuzz_loaders STATIC ${RT_FILES_input} ${RT_FILES_scene}
  fuzz_input.cpp
  third_party_impl.cpp)
target_include_directories(rt_fuzz_loaders PUBLIC ${src}/scene ${src}/input PRIVATE ${src}/input/detail)
target_include_directories(rt_fuzz_loaders SYSTEM PRIVATE ${RAPIDJSON_INCLUDE_DIR})
target_link_libraries(rt_fuzz_loaders PUBLIC rt_flags rt_shaders glm::glm nlohmann_json::nlohmann_json
  PNG::PNG JPEG::JPEG ${CMAKE_DL_LIBS} rt_fuzz_render)

# The stages a render needs (geometry, accel, output, render), with the sanitizers.
add_library(rt_fuzz_render STATIC ${RT_FILES_geometry} ${RT_FILES_accel} ${RT_FILES_output}
  ${RT_FILES_render})
target_include_directories(rt_fuzz_render PUBLIC ${src}/scene ${src}/geometry ${src}/accel
  ${src}/output ${src}/render PRIVATE ${src}/accel/detail ${src}/output/detail)
target_link_libraries(rt_fuzz_render PUBLIC rt_flags rt_shaders glm::glm TBB::tbb
  PRIVATE embree OpenEXR::OpenEXR PNG::PNG)
target_compile_options(rt_fuzz_render PRIVATE ${RT_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
set_source_files_properties(${src}/render/camera.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# Images go to the loader's own callback: no stb_image (in every TU, as tinygltf's inline
# constructor refers to it otherwise).
target_compile_definitions(rt_fuzz_loaders PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE
  RT_OIIO_MODULE_NAME="librt_oiio_absent_in_fuzz_build.so" RT_BUILD_ID="rt-fuzz")
target_compile_options(rt_fuzz_loaders PUBLIC ${RT_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(rt_fuzz_loaders PUBLIC -fsanitize=address,undefined)
set_source_files_properties(third_party_impl.cpp PROPERTIES COMPILE_OPTIONS "-w")  # not our code
# RapidJSON 1.1.0's Stack::Reserve computes `null + n` before its first allocation (clang's
# pointer-overflow check stops every parse there; GCC's does not flag it): that one check is off
# in the one file that includes RapidJSON.
set_source_files_properties(${src}/input/detail/json_fast_reader.cpp PROPERTIES COMPILE_OPTIONS
  -fno-sanitize=pointer-overflow)

foreach(kind json obj gltf)
  add_executable(fuzz_${kind} loader_fuzzer.cpp)
  target_link_libraries(fuzz_${kind} PRIVATE rt_fuzz_loaders)
  target_link_options(fuzz_${kind} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_json PRIVATE RT_FUZZ_LOADER=rt::fuzz::Loader::JsonScene)
target_compile_definitions(fuzz_obj PRIVATE RT_FUZZ_LOADER=rt::fuzz::Loader::Obj)
target_compile_definitions(fuzz_gltf PRIVATE RT_FUZZ_LOADER=rt::fuzz::Loader::Gltf)
