# The renderer as stage libraries, each depending only on the stages below it:
#
#   app → stability → render → accel → geometry → scene
#                   ↘ input ↗        output ↗
#
# A stage's public headers sit in its folder, its private ones in <stage>/detail/. A stage's
# include path holds its own folders and the public folders of the stages it names in DEPENDS,
# so a header of a stage above is not found; tests/layout_test.py checks the rest (no include of
# another stage's detail/, no public header including a private one) against the graph this file
# writes to ${CMAKE_BINARY_DIR}/layout.json.

# rt_stage(<name> [UNITY] SOURCES <cpp...> [DEPENDS <stage...>] [PUBLIC_LIBS <target...>]
#          [PRIVATE_LIBS <target...>]) makes the static library rt_<name> from src/<name>/. UNITY
# compiles its files seven to a unit (CMake's unity build): the stages that run once per render
# (reading files, the command line, the stability suite, image output), where the same headers
# (glm, nlohmann/json, tinygltf, the scene) would otherwise be compiled again for every file. It
# makes `make render` 30% quicker; the stages on the ray path (geometry, accel, render) compile
# file by file, as ever. Names in a unity stage's anonymous namespaces must differ across files.
function(rt_stage name)
  cmake_parse_arguments(S "UNITY" "" "SOURCES;DEPENDS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  list(TRANSFORM S_SOURCES PREPEND ${dir}/)
  add_library(rt_${name} STATIC ${S_SOURCES})
  if(S_UNITY)
    set_target_properties(rt_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
  endif()
  target_include_directories(rt_${name} PUBLIC ${dir})
  if(EXISTS ${dir}/detail)
    target_include_directories(rt_${name} PRIVATE ${dir}/detail)
  endif()
  set(deps "")
  foreach(dep IN LISTS S_DEPENDS)
    if(NOT TARGET rt_${dep})
      message(FATAL_ERROR "stage ${name} depends on ${dep}, which is not defined before it")
    endif()
    list(APPEND deps rt_${dep})
  endforeach()
  target_link_libraries(rt_${name} PUBLIC rt_flags ${deps} ${S_PUBLIC_LIBS} PRIVATE ${S_PRIVATE_LIBS})
  set_property(GLOBAL APPEND PROPERTY RT_STAGES ${name})
  set_property(GLOBAL PROPERTY RT_STAGE_DEPENDS_${name} ${S_DEPENDS})
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/stage_sources.cmake)
rt_stage(scene UNITY SOURCES ${RT_SOURCES_scene}
  PUBLIC_LIBS rt_shaders glm::glm
  PRIVATE_LIBS ${CMAKE_DL_LIBS})
rt_stage(geometry SOURCES ${RT_SOURCES_geometry}
  DEPENDS scene)
rt_stage(output UNITY SOURCES ${RT_SOURCES_output}
  DEPENDS scene
  PRIVATE_LIBS OpenEXR::OpenEXR PNG::PNG)
rt_stage(input UNITY SOURCES ${RT_SOURCES_input}
  DEPENDS scene
  PRIVATE_LIBS tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
               PNG::PNG JPEG::JPEG ${CMAKE_DL_LIBS})
target_include_directories(rt_input SYSTEM PRIVATE ${RAPIDJSON_INCLUDE_DIR})
rt_stage(accel SOURCES ${RT_SOURCES_accel}
  DEPENDS geometry scene
  PUBLIC_LIBS TBB::tbb
  PRIVATE_LIBS embree)
rt_stage(render SOURCES ${RT_SOURCES_render}
  DEPENDS accel geometry output scene
  PUBLIC_LIBS TBB::tbb)
rt_stage(stability UNITY
  SOURCES wilson.cpp stability_cases.cpp stability_report.cpp triangle_cases.cpp analytic_cases.cpp grazing_cases.cpp
          fresnel_cases.cpp degenerate_cases.cpp render_cases.cpp
          scene_cases.cpp closed_surface_cases.cpp
  DEPENDS render accel input geometry output scene
  PRIVATE_LIBS embree)
rt_stage(app UNITY SOURCES command_line.cpp render_command.cpp stability_command.cpp render_stats.cpp ray_tree_report.cpp
          memory_budget.cpp distributed_render.cpp mpi_communicator.cpp
  DEPENDS stability render accel input geometry output scene
  PUBLIC_LIBS CLI11::CLI11)
target_compile_definitions(rt_app PUBLIC RT_VERSION="${PROJECT_VERSION}")

# The camera's batch of rays vectorises its square roots only without errno (sqrt of a negative
# would set it; these are sums of squares). Value-safe: no result changes.
set_source_files_properties(render/camera.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# The command line is parsed once per run: CLI11's templates at -O1 compile in about half the time
# of -O3 (17 s here, the slowest file of the renderer) and run as fast for the purpose.
set_source_files_properties(app/command_line.cpp PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release>:-O1>)

# PNG and JPEG images are decoded by rt_input itself (libpng, libjpeg-turbo); any other format by
# the rt_oiio module, which rt_input dlopens on first use: no stage and not rt links OpenImageIO.
# The loader finds the module relative to the binary that holds it (image_decoder.cpp):
# <folder>/lib/rt/, then <folder>/../lib/rt/. The build tree is laid out so: BUILD/rt and
# BUILD/lib/rt/librt_oiio.so, like an installed PREFIX/bin/rt and PREFIX/lib/rt/librt_oiio.so.
# rt loads no module but one of its own build: both carry the build's id, random per build folder
# (kept in the cache, so rebuilding keeps it), which the module exports and rt compares on loading.
if(NOT DEFINED RT_BUILD_ID)
  string(RANDOM LENGTH 24 ALPHABET 0123456789abcdef id)
  set(RT_BUILD_ID "rt-${id}" CACHE INTERNAL "The id rt and its image-decoder module share")
endif()
add_subdirectory(input/modules)
# The MPI module, rt's one part that links MPI: loaded only when mpirun started rt
# (app/mpi_communicator.cpp). Without Open MPI it is not built, and rt under mpirun says so.
add_subdirectory(app/modules)
set_source_files_properties(app/mpi_communicator.cpp PROPERTIES COMPILE_DEFINITIONS
  "RT_MPI_MODULE_NAME=\"librt_mpi.so\";RT_BUILD_ID=\"${RT_BUILD_ID}\"")
set_source_files_properties(input/image_decoder.cpp PROPERTIES COMPILE_DEFINITIONS
  "RT_OIIO_MODULE_NAME=\"$<TARGET_FILE_NAME:rt_oiio>\";RT_BUILD_ID=\"${RT_BUILD_ID}\"")
add_dependencies(rt_input rt_oiio)  # so whatever links rt_input (rt, the tests) has the module built

# The executable is BUILD/rt, where the Makefile, the benchmarks and the docs name it.
add_executable(rt app/main.cpp)
target_link_libraries(rt PRIVATE rt_app)
set_target_properties(rt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# make install PREFIX=... (cmake --install): PREFIX/bin/rt and PREFIX/lib/rt/librt_oiio.so, fixed
# names rather than GNUInstallDirs' (a multiarch libdir would break the relative rule above). The
# module is installed by its own folder's rules.
install(TARGETS rt RUNTIME DESTINATION bin COMPONENT cli)

# The Python module (python/CMakeLists.txt) is an application beside app, on the stages below it;
# its place in the stage graph is recorded whether or not it is built.
set_property(GLOBAL APPEND PROPERTY RT_STAGES python)
set_property(GLOBAL PROPERTY RT_STAGE_DEPENDS_python render accel input output geometry scene)
if(RT_PYTHON)
  add_subdirectory(python)
endif()

# The stage graph for tests/layout_test.py: each stage, its folder and the stages it may use.
get_property(stages GLOBAL PROPERTY RT_STAGES)
set(graph "")
foreach(stage IN LISTS stages)
  get_property(deps GLOBAL PROPERTY RT_STAGE_DEPENDS_${stage})
  list(TRANSFORM deps REPLACE "(.+)" "\"\\1\"")
  list(JOIN deps ", " joined)
  list(APPEND graph "  \"${stage}\": [${joined}]")
endforeach()
list(JOIN graph ",\n" graph)
file(WRITE ${CMAKE_BINARY_DIR}/layout.json "{\n${graph}\n}\n")
