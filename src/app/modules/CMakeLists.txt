# rt_mpi: the MPI module (rt_mpi_module.h), built when Open MPI is found. GLOBAL: the
# tests check for the target.
find_package(MPI COMPONENTS CXX)
if(NOT MPI_CXX_FOUND)
  message(STATUS "MPI not found: rt is built without its MPI module (mpirun -np N rt render)")
  return()
endif()
add_library(rt_mpi MODULE rt_mpi_module.cpp)
target_link_libraries(rt_mpi PRIVATE rt_flags MPI::MPI_CXX)
target_compile_definitions(rt_mpi PRIVATE RT_BUILD_ID="${RT_BUILD_ID}")
set_target_properties(rt_mpi PROPERTIES
  OUTPUT_NAME rt_mpi
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/rt)
target_link_options(rt_mpi PRIVATE LINKER:--no-undefined)
add_dependencies(rt_app rt_mpi)  # whatever links the app (rt, the tests) has the module built
install(TARGETS rt_mpi LIBRARY DESTINATION lib/rt COMPONENT cli)
