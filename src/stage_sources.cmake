# The source files of each stage, relative to its folder under src/: the stage libraries
# (src/CMakeLists.txt) and the fuzz build (tests/fuzz/CMakeLists.txt) compile the same lists.
set(RT_SOURCES_scene texture.cpp texture_sampling.cpp mip_pyramid.cpp tangent_space.cpp terminal_text.cpp camera_frame.cpp
  rt_module.cpp)
set(RT_SOURCES_geometry surface_interaction.cpp ray_differential.cpp)
set(RT_SOURCES_output image_output.cpp image_compare.cpp output_target.cpp
  detail/temporary_file.cpp)
# In unity order: the JSON scene reader, the glTF reader, the rest.
set(RT_SOURCES_input scene_loader.cpp detail/json_reader.cpp detail/json_document_builder.cpp
  detail/json_fast_reader.cpp detail/scene_values.cpp detail/scene_entries.cpp detail/transform_reader.cpp
  detail/error_list.cpp unlit_scene.cpp gltf_loader.cpp
  detail/gltf_parse.cpp detail/gltf_buffer_plan.cpp detail/gltf_json_check.cpp
  detail/gltf_buffers.cpp detail/gltf_materials.cpp detail/gltf_nodes.cpp
  detail/gltf_meshes.cpp detail/gltf_tangents.cpp detail/gltf_lights_camera.cpp detail/model_framing.cpp
  obj_loader.cpp detail/obj_scan.cpp detail/obj_materials.cpp model_files.cpp mesh_validation.cpp
  image_decoder.cpp
  detail/png_decoder.cpp detail/jpeg_decoder.cpp detail/texel_conversion.cpp texel_budget.cpp)
set(RT_SOURCES_accel embree_intersector.cpp naive_intersector.cpp make_intersector.cpp ray_batch.cpp
  coverage.cpp)
set(RT_SOURCES_render camera.cpp integrator.cpp integrator_wavefront.cpp normal_mapping.cpp eye_light.cpp aov_shader.cpp renderer.cpp
  surface_material.cpp exposure.cpp process_clock.cpp pixel_trace.cpp
  scene_overrides.cpp)
