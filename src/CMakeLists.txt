# rt_core: everything but main, so tests link the same code the renderer runs.
add_library(rt_core STATIC
  scene_loader.cpp
  obj_loader.cpp
  gltf_loader.cpp
  model_files.cpp
  mesh_validation.cpp
  json_reader.cpp
  transform_reader.cpp
  image_output.cpp
  image_compare.cpp
  camera.cpp
  surface_interaction.cpp
  texture_sampling.cpp
  image_decoder.cpp
  coverage.cpp
  surface_material.cpp
  exposure.cpp
  embree_intersector.cpp
  naive_intersector.cpp
  integrator.cpp
  renderer.cpp
  process_clock.cpp
  render_stats.cpp
  ray_tree_report.cpp
  stability/wilson.cpp
  stability/stability_cases.cpp
  stability/stability_report.cpp
  stability/triangle_cases.cpp
  stability/analytic_cases.cpp
  stability/render_cases.cpp
  stability/scene_cases.cpp
)
target_include_directories(rt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt_core
  PUBLIC rt_flags rt_shaders glm::glm TBB::tbb
  PRIVATE embree OpenEXR::OpenEXR PNG::PNG tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_compile_definitions(rt_core PUBLIC RT_VERSION="${PROJECT_VERSION}")

# Images are decoded by the rt_oiio module, which rt_core dlopens on first use; neither rt_core nor
# rt links OpenImageIO. The loader looks beside the executable, then at the build tree's copy.
add_subdirectory(modules)
target_link_libraries(rt_core PRIVATE ${CMAKE_DL_LIBS})
set_source_files_properties(image_decoder.cpp PROPERTIES COMPILE_DEFINITIONS
  "RT_OIIO_MODULE_NAME=\"$<TARGET_FILE_NAME:rt_oiio>\";RT_OIIO_MODULE_BUILD_PATH=\"$<TARGET_FILE:rt_oiio>\"")
add_dependencies(rt_core rt_oiio)  # so whatever links rt_core (rt, the tests) has the module built

add_executable(rt main.cpp render_command.cpp)
target_link_libraries(rt PRIVATE rt_core CLI11::CLI11 nlohmann_json::nlohmann_json)

# The camera's batch of rays vectorises its square roots only without errno (sqrt of a negative
# would set it; these are sums of squares). Value-safe: no result changes.
set_source_files_properties(camera.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
