// glTF materials as Whitted materials, and the textures the placed ones use, decoded.
#pragma once

#include <map>
#include <vector>

#include "gltf_context.h"
#include "model_files.h"
#include "scene.h"

namespace rt::gltf {

// Scene::materials[0] is the glTF default material, [i + 1] the file's materials[i].
void addMaterials(const Context& c, Scene& scene);

// Decodes every image a placed mesh's material uses, once, into Scene::images, and points the
// materials' texture references there; a material no mesh uses loses its textures. `encoded`
// is what parseGltf kept, each image dropped once decoded.
void decodeUsedTextures(const Context& c, std::map<int, FileBytes>& encoded, Scene& scene);

// The first three numbers of v as a colour, each negative or non-finite one (or all, when
// fewer than three) from `fallback`.
Color colorOr(const std::vector<double>& v, Color fallback);

}  // namespace rt::gltf
