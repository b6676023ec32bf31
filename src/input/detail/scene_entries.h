// One entry of a JSON scene's "materials" and "lights" sections, read with its range rules; each
// error is the member's located message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "json_reader.h"
#include "scene.h"

namespace rt {

class SceneFiles;

// Where the materials' image files are read (through the scene's files, relative to its folder)
// and what they decode into: each file name once, its image shared by every material naming it.
struct MaterialImages {
  SceneFiles& files;
  std::filesystem::path sceneDir;
  std::vector<TextureImage>& images;  // Scene::images
  std::map<std::string, int32_t> byName{};
};

// A material entry (docs/scene-format.md, Materials); its "texture" image joins `images`.
Material readMaterial(const JsonValue& entry, MaterialImages& images);

// A light entry, appended to scene.lights; positions are taken relative to scene.origin.
void readLight(const JsonValue& entry, Scene& scene);

}  // namespace rt
