# rt._rt, the Python extension module: an application beside the CLI (app/), linking the stage
# libraries below it and not rt_app. python/rt/ holds the package around it (the keywords,
# warnings, stubs); `pip install .` puts both in site-packages/rt/, with the image-decoder module
# at site-packages/rt/lib/rt/, where the loader looks relative to the binary holding it (_rt).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE found)
if(NOT found EQUAL 0)
  message(FATAL_ERROR "RT_PYTHON: nanobind is not importable by ${Python_EXECUTABLE} "
                      "(pip install nanobind, or make python)")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_rt NB_STATIC
  module.cpp py_scene.cpp py_render.cpp py_intersector.cpp py_arrays.cpp)
target_include_directories(_rt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(_rt PRIVATE rt_render rt_accel rt_input rt_output rt_geometry rt_scene
                      rt_flags TBB::tbb)
target_compile_definitions(_rt PRIVATE RT_VERSION="${PROJECT_VERSION}")
add_dependencies(_rt rt_oiio)

install(TARGETS _rt LIBRARY DESTINATION rt COMPONENT python)
install(TARGETS rt_oiio LIBRARY DESTINATION rt/lib/rt COMPONENT python)
