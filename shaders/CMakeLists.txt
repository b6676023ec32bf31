# Shading models: pure functions of normals, directions, materials and lights. No Embree.
add_library(rt_shaders INTERFACE)
target_include_directories(rt_shaders INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt_shaders INTERFACE glm::glm)
