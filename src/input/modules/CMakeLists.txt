# rt_oiio: the image-decoder module, the one target that links OpenImageIO. rt_input decodes PNG and
# JPEG itself and dlopens the module on the first image of another format, from lib/rt/ relative to
# the binary's folder (BUILD/lib/rt/ here, PREFIX/lib/rt/ installed).
# pkg-config, not find_package(OpenImageIO CONFIG): Debian 12's OpenImageIOTargets.cmake names
# the command-line tools (/usr/bin/iconvert, ...) that libopenimageio-dev does not install, and
# configuring fails on them. GLOBAL: tests/ builds a module of another build id from this source.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO>=2.4)

# rt_oiio_module(<target> <build id> <folder>): the module from this folder's source, carrying
# <build id>, written to <folder>.
function(rt_oiio_module target build_id folder)
  add_library(${target} MODULE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/oiio_image_decoder.cpp)
  target_link_libraries(${target} PRIVATE rt_flags PkgConfig::OpenImageIO)
  target_compile_definitions(${target} PRIVATE RT_BUILD_ID="${build_id}")
  # Export only the interface's symbols, and resolve every symbol at link time rather than at dlopen.
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME rt_oiio
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${folder})
  target_link_options(${target} PRIVATE LINKER:--no-undefined)
endfunction()

rt_oiio_module(rt_oiio ${RT_BUILD_ID} ${CMAKE_BINARY_DIR}/lib/rt)
install(TARGETS rt_oiio LIBRARY DESTINATION lib/rt COMPONENT cli)
