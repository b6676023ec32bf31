# rt_core: everything but main, so tests link the same code the renderer runs.
add_library(rt_core STATIC
  scene_loader.cpp
  obj_loader.cpp
  gltf_loader.cpp
  mesh_validation.cpp
  json_reader.cpp
  transform_reader.cpp
  image_output.cpp
  image_compare.cpp
  camera.cpp
  surface_interaction.cpp
  texture_sampling.cpp
  coverage.cpp
  embree_intersector.cpp
  naive_intersector.cpp
  integrator.cpp
  renderer.cpp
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

# The image decoder module, the one target linking OpenImageIO.
add_subdirectory(modules)

add_executable(rt main.cpp render_command.cpp)
target_link_libraries(rt PRIVATE rt_core CLI11::CLI11 nlohmann_json::nlohmann_json)
