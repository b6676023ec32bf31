// The error a scene file's load gives, or "(no error)".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "input_error.h"
#include "model_files.h"
#include "scene_loader.h"

namespace rt::test {

inline std::string sceneLoadError(const std::filesystem::path& file,
                                  const FileAccess& access = {}) {
  std::vector<std::string> warnings;
  try {
    loadScene(file, warnings, access);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace rt::test
