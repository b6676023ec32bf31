// The fuzz build's tinygltf and tinyobjloader: their implementations compiled from Debian's
// headers with the sanitizers, instead of Debian's uninstrumented shared libraries (no
// stb_image: TINYGLTF_NO_STB_IMAGE is set for the whole library, see CMakeLists.txt).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
