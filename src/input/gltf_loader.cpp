// glTF 2.0 loader on tinygltf (parsing, data URIs, external and GLB buffers): the steps of a load,
// each in detail/gltf_*.cpp; everything that reads buffer bytes is ours and bounds-checked first.
// The material, light and placement rules: docs/scene-format.md (glTF section).
#include "gltf_loader.h"

#include <malloc.h>

#include <new>

#include "gltf_context.h"
#include "gltf_lights_camera.h"
#include "gltf_materials.h"
#include "gltf_meshes.h"
#include "gltf_nodes.h"
#include "gltf_parse.h"
#include "model_framing.h"
#include "texel_budget.h"

namespace rt {
namespace {

namespace fs = std::filesystem;
using namespace gltf;

Scene loadGltfFile(const fs::path& file, std::vector<std::string>& warnings,
                   const GltfLoadOptions& options) {
  ParsedGltf parsed = parseGltf(file, options.files);
  const Context c{parsed.model, parsed.buffers, file.string(), warnings, options.maxDecodedBytes};
  if (!parsed.warnings.empty())
    c.warn("tinygltf: " + parsed.warnings.substr(0, parsed.warnings.find('\n')));
  checkExtensions(c);

  Scene scene;
  scene.name = file.stem().string();
  addMaterials(c, scene);

  const std::vector<size_t> parentOf = validateNodeForest(c);
  std::vector<Placement> placements = placeNodes(c, chooseRoots(c, parentOf, options.scene));
  if (options.root) placeUnder(*options.root, placements);
  // re-centring moves it with the rest
  const Placement* camera = placedCamera(c, placements, options.camera);
  PlacementCount ownCount;
  MeshUses meshes =
      collectMeshUses(c, placements, options.placements ? *options.placements : ownCount);
  reserveBuiltMeshes(c, placements, meshes);

  GeometryCache geometry;
  // else re-centred with its JSON scene
  if (!options.root) recentre(c, camera, placements, meshes, geometry, scene);
  buildMeshes(c, placements, meshes, geometry, scene);
  // The meshes hold their own copies now: the decoded accessors go before the textures decode.
  geometry.clear();
  c.decoded.clear();
  decodeUsedTextures(c, parsed.encodedImages, scene);
  addLights(c, placements, scene);
  setUpCamera(c, camera, scene);
  addHeadlight(scene);
  return scene;
}

}  // namespace

bool isGltfPath(const fs::path& file) {
  const std::string ext = gltf::lowercaseExtension(file);
  return ext == ".gltf" || ext == ".glb";
}

Scene loadGltf(const fs::path& file, std::vector<std::string>& warnings,
               const GltfLoadOptions& options) {
  const TexelBudgetScope texels(options.files.maxTexels);  // or the JSON scene's, if open
  const ReadFileLog log;
  Scene scene;
  try {
    scene = loadGltfFile(file, warnings, options);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(file.string() + ": out of memory while loading the file's data");
  } catch (const std::exception& e) {
    // whatever a library below throws is still this file's fault, not rt's
    throw InputError(file.string() + ": cannot load: " + e.what());
  }
  scene.inputFiles = log.files();
  // The file's bytes, tinygltf's copy of its buffers and our decoded accessors are freed by now,
  // but glibc keeps the pages: about 18 bytes per triangle of a 1M-triangle GLB. Hand them back.
  malloc_trim(0);
  return scene;
}

}  // namespace rt
