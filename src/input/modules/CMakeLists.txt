# rt_oiio: the image-decoder module, the one target that links OpenImageIO. rt_input decodes PNG and
# JPEG itself and dlopens the module on the first image of another format, from lib/rt/ relative to
# the binary's folder (BUILD/lib/rt/ here, PREFIX/lib/rt/ installed).
# pkg-config, not find_package(OpenImageIO CONFIG): Debian 12's OpenImageIOTargets.cmake names
# the command-line tools (/usr/bin/iconvert, ...) that libopenimageio-dev does not install, and
# configuring fails on them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)

add_library(rt_oiio MODULE oiio_image_decoder.cpp)
target_link_libraries(rt_oiio PRIVATE rt_flags PkgConfig::OpenImageIO)
# Export only the one C function, and resolve every symbol at link time rather than at dlopen.
set_target_properties(rt_oiio PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/rt)
target_link_options(rt_oiio PRIVATE LINKER:--no-undefined)
install(TARGETS rt_oiio LIBRARY DESTINATION lib/rt)
