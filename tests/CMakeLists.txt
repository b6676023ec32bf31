include(GoogleTest)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The stage layout: every include of src/ against the graph src/CMakeLists.txt wrote.
add_test(NAME layout COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.py ${CMAKE_BINARY_DIR}/layout.json)

# One executable per suite; each runs from the project root so scenes/ and ../shared resolve.
# rt_test(<name> [DETAIL <stage...>]): DETAIL lets a suite include those stages' private headers.
function(rt_test name)
  cmake_parse_arguments(T "" "" "DETAIL" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE rt_app GTest::gtest_main nlohmann_json::nlohmann_json)
  foreach(stage IN LISTS T_DETAIL)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/${stage}/detail)
  endforeach()
  target_compile_definitions(${name} PRIVATE
    RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RT_BINARY="$<TARGET_FILE:rt>")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
endfunction()

rt_test(shaders_test)
rt_test(bench_stats_test)  # the bootstrap interval of the bench's ratios
target_include_directories(bench_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)
rt_test(surface_material_test)
rt_test(fresnel_test)
rt_test(sphere_plane_intersect_test)
rt_test(cylinder_box_intersect_test)
rt_test(quadratic_forms_test)
rt_test(closed_surface_exit_test)  # shadow rays leaving closed quadrics from inside (stability case S13)
rt_test(triangle_tests_test)
rt_test(tangent_space_test)  # MikkTSpace: planes, curved meshes, mikktspace.c, an exporter's TANGENT
target_link_libraries(tangent_space_test PRIVATE TinyGLTF::TinyGLTF)  # reads the sample's TANGENT
rt_test(shadow_accumulator_test DETAIL accel)
rt_test(translucent_shadow_test)
rt_test(absorption_test DETAIL accel)  # Beer–Lambert inside translucent objects: closed forms
rt_test(camera_test)
rt_test(ray_range_test DETAIL input)  # rays in Embree's range: cameras, framings, spawned rays
rt_test(transform_test)
rt_test(antialiasing_test)
rt_test(scene_loader_test)
rt_test(obj_attributes_test DETAIL input)  # OBJ vn, vt and .mtl materials; renders that use them
rt_test(scene_mistakes_test)  # several mistakes in one file, file kinds, the unlit-scene warning
rt_test(json_reader_test DETAIL input)  # the reader against nlohmann; 10^5-entry scenes
rt_test(gltf_loader_test)
rt_test(gltf_accessor_test)
rt_test(gltf_errors_test)
rt_test(gltf_texture_maps_test)  # normal, occlusion, metallic-roughness textures; filters
target_link_libraries(gltf_texture_maps_test PRIVATE PNG::PNG JPEG::JPEG)  # encodes its textures
rt_test(json_textures_test)
target_link_libraries(json_textures_test PRIVATE PNG::PNG)  # encodes its test texture
rt_test(gltf_render_test)
target_link_libraries(gltf_render_test PRIVATE PNG::PNG)  # encodes its test textures
rt_test(image_output_test)
target_link_libraries(image_output_test PRIVATE OpenEXR::OpenEXR PNG::PNG)  # reads the files back
rt_test(image_compare_test)
target_link_libraries(image_compare_test PRIVATE OpenEXR::OpenEXR)  # writes tiled and offset EXRs to read back
rt_test(closed_form_render_test)
rt_test(refraction_path_test)
rt_test(ray_budget_test)
rt_test(wavefront_test)
rt_test(naive_backend_test)
rt_test(instancing_test)
rt_test(stability_analytic_test)
rt_test(stability_triangles_test)
rt_test(stability_framework_test)
rt_test(stability_scene_test)
rt_test(stability_render_test)
# The whole suite in quick mode, as `make bench` runs it in full: it must run through and write a
# CSV with every case S1–S13, the expected header and trials in every row.
add_test(NAME stability_quick COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/stability_csv_test.py
         $<TARGET_FILE:rt> ${CMAKE_BINARY_DIR}/stability)
rt_test(cli_test)
rt_test(terminal_text_test)
rt_test(output_target_test DETAIL output)
rt_test(cli_outputs_test)  # outputs, signals, memory and escaping through the rt binary
target_link_libraries(cli_test PRIVATE OpenEXR::OpenEXR)  # reads the EXR header --exr-half writes
rt_test(aov_crop_pixel_test)
rt_test(distributed_render_test)  # the ranks' protocol over threads: the same image, settled failures
# mpirun -np 3 rt render against rt render, and the faults, where Open MPI and rt's MPI module are
# built. Not in the sanitizer builds: Debian's Open MPI is not instrumented, and the protocol's
# own test above runs there.
find_program(MPIRUN mpirun)
if(TARGET rt_mpi AND MPIRUN AND NOT RT_SANITIZE AND NOT RT_TSAN)
  add_test(NAME mpi_render COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/mpi_render_test.py
           $<TARGET_FILE:rt> ${PROJECT_SOURCE_DIR})
  set_tests_properties(mpi_render PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS mpi)
endif()
target_link_libraries(aov_crop_pixel_test PRIVATE OpenEXR::OpenEXR)  # reads the AOVs back
rt_test(image_decoder_test)
target_link_libraries(image_decoder_test PRIVATE PNG::PNG)  # encodes its input images
target_compile_definitions(image_decoder_test PRIVATE RT_OIIO_MODULE="$<TARGET_FILE:rt_oiio>")
add_dependencies(image_decoder_test rt)  # reads rt's dynamic section
rt_test(normal_mapping_test)  # normal maps, metallic-roughness and occlusion textures
rt_test(texture_filtering_test)  # mip pyramids, footprints, differentials, box-filtered checker
rt_test(srgb_table_test DETAIL input)  # the 8-bit sRGB table against the formula
rt_test(image_decoder_paths_test)
target_link_libraries(image_decoder_paths_test PRIVATE PNG::PNG JPEG::JPEG)  # encodes its input images
target_compile_definitions(image_decoder_paths_test PRIVATE RT_OIIO_MODULE="$<TARGET_FILE:rt_oiio>")
rt_test(loader_hostile_input_test)
rt_test(gltf_buffer_files_test DETAIL input)  # buffers' bytes: BIN chunk in place, files read once
target_link_libraries(gltf_buffer_files_test PRIVATE PNG::PNG)  # encodes its texture
rt_test(scene_files_test)  # files a scene names: opened beneath its folder, shared, budgeted
# The fuzz corpus replayed through the loaders (label fuzz-replay); the fuzz targets: make fuzz.
add_subdirectory(fuzz)
rt_test(packet_test)
rt_test(analytic_loop_test)
rt_test(light_sample_lanes_test)  # light samples eight points at a time: the scalar rule's bits
rt_test(direct_light_lanes_test)  # Phong and Blinn sums eight points at a time: the scalar bits
rt_test(plane_lanes_test)  # planes against a packet of rays in double lanes: the scalar bits
rt_test(sphere_interaction_lanes_test)  # sphere hits rebuilt in double lanes: the scalar bits
rt_test(triangle_interaction_lanes_test)  # triangle hits rebuilt in double lanes: the scalar bits
rt_test(embree_build_quality_test)
rt_test(embree_device_test)
rt_test(embree_ray_start_test)
target_link_libraries(embree_device_test PRIVATE embree)  # traces through the backend's own RTCScene
rt_test(docs_test)  # docs/cli.md and docs/scene-format.md against --help and the reader's keys

# Every shell command of the README's and docs' code blocks, run as written (rules in the script).
add_test(NAME doc_commands COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/doc_commands_test.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(doc_commands PROPERTIES TIMEOUT 1800)
# make install into a scratch prefix, moved, then a render that needs the image module.
add_test(NAME install COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py
         ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR})

# The image module's loading and the texel budget through `rt render`, with two builds of their own:
# the module of another build id, and a would-be OpenImageIO plugin that leaves a mark if loaded.
rt_test(image_loading_cli_test)
target_link_libraries(image_loading_cli_test PRIVATE PNG::PNG JPEG::JPEG)  # encodes its images
rt_oiio_module(rt_oiio_other_build "another build" ${CMAKE_CURRENT_BINARY_DIR}/other_build)
add_library(planted_plugin MODULE planted_plugin.cpp)
set_target_properties(planted_plugin PROPERTIES PREFIX "" OUTPUT_NAME planted SUFFIX ".imageio.so")
add_dependencies(image_loading_cli_test rt rt_oiio_other_build planted_plugin)
target_compile_definitions(image_loading_cli_test PRIVATE
  RT_OIIO_MODULE="$<TARGET_FILE:rt_oiio>"
  RT_OTHER_BUILD_MODULE="$<TARGET_FILE:rt_oiio_other_build>"
  RT_PLANTED_PLUGIN="$<TARGET_FILE:planted_plugin>")

# The Python module (tests/python): each pytest file a test of its own, run with the project's
# virtual environment, which make test fills first (make python). Skipped (with the reason) in
# the sanitizer builds and where no make python has run.
set(RT_SANITIZED OFF)
if(RT_SANITIZE OR RT_TSAN)
  set(RT_SANITIZED ON)
endif()
foreach(suite IN ITEMS scene render intersect errors threads docs)
  add_test(NAME python_${suite} COMMAND Python3::Interpreter
           ${CMAKE_CURRENT_SOURCE_DIR}/python/run_pytest.py ${PROJECT_SOURCE_DIR} $<TARGET_FILE:rt>
           ${RT_SANITIZED} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
  set_tests_properties(python_${suite} PROPERTIES SKIP_RETURN_CODE 77 LABELS python TIMEOUT 900)
endforeach()
