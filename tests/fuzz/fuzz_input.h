// One fuzz input through one loader, shared by the libFuzzer targets and the corpus replay test.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace rt::fuzz {

enum class Loader { JsonScene, Obj, Gltf };

// The loader named "json", "obj" or "gltf"; throws std::invalid_argument for any other name.
Loader loaderNamed(std::string_view name);

// Writes `bytes` to a file in this process's scratch directory, loads it with the production
// loader (loadScene, loadObjScene, loadGltf) and renders what it loaded as a tiny image (8x6,
// max depth 2, at most 4 samples per pixel, the Embree backend), as `rt render` would: so every
// ray a loaded scene can send reaches Embree, whose assertions stop the process on an invalid
// one. glTF input starting with the GLB magic is written as .glb, anything else as .gltf.
// Returns on success; bad input must throw rt::InputError, and anything else escaping is a bug.
// The JSON scene's directory also holds small valid files it may reference: mesh.obj and
// mesh.gltf.
void loadBytes(Loader loader, std::span<const uint8_t> bytes);

}  // namespace rt::fuzz
