#include "fuzz_input.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "gltf_loader.h"
#include "make_intersector.h"
#include "obj_loader.h"
#include "renderer.h"
#include "scene_loader.h"

namespace fs = std::filesystem;

namespace rt::fuzz {
namespace {

// A one-triangle OBJ and glTF beside the scene, so that `mesh` objects naming them get past
// the file lookup into the code that places them.
constexpr char kMeshObj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
constexpr char kMeshGltf[] =
    R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
    R"("min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
    R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)"
    R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})";

void writeFile(const fs::path& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Per process, so that parallel fuzzing jobs and ctest -j do not share files.
const fs::path& scratchDir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("rt-fuzz-" + std::to_string(getpid()));
    fs::create_directories(d);
    writeFile(d / "mesh.obj", kMeshObj, std::strlen(kMeshObj));
    writeFile(d / "mesh.gltf", kMeshGltf, std::strlen(kMeshGltf));
    return d;
  }();
  return dir;
}

struct RemoveScratchDir {
  ~RemoveScratchDir() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("rt-fuzz-" + std::to_string(getpid())), ec);
  }
} removeAtExit;

// The tiny render of a loaded scene: its camera, lights and materials, at 8x6 and depth 2.
void renderTiny(Scene scene) {
  scene.image.width = 8;
  scene.image.height = 6;
  scene.image.spp = std::min(scene.image.spp, 4);
  scene.image.aaDepth = std::min(scene.image.aaDepth, 1);
  scene.render.maxDepth = std::min(scene.render.maxDepth, 2);
  BackendOptions backend;
  backend.backend = Backend::Embree;
  const std::unique_ptr<Intersector> intersector = makeIntersector(scene, backend);
  render(scene, *intersector);
}

}  // namespace

Loader loaderNamed(std::string_view name) {
  if (name == "json") return Loader::JsonScene;
  if (name == "obj") return Loader::Obj;
  if (name == "gltf") return Loader::Gltf;
  throw std::invalid_argument("unknown loader " + std::string(name) + " (json, obj or gltf)");
}

void loadBytes(Loader loader, std::span<const uint8_t> bytes) {
  std::vector<std::string> warnings;
  fs::path file;
  switch (loader) {
    case Loader::JsonScene: file = scratchDir() / "input.json"; break;
    case Loader::Obj: file = scratchDir() / "input.obj"; break;
    case Loader::Gltf: {
      const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
      file = scratchDir() / (glb ? "input.glb" : "input.gltf");
      break;
    }
  }
  writeFile(file, bytes.data(), bytes.size());
  switch (loader) {
    case Loader::JsonScene: renderTiny(loadScene(file, warnings)); break;
    case Loader::Obj: renderTiny(loadObjScene(file, warnings)); break;
    case Loader::Gltf: renderTiny(loadGltf(file, warnings)); break;
  }
}

}  // namespace rt::fuzz
