// Reading the files a scene or model names: regular files only, within a size cap, and (unless
// the user allows otherwise) only inside the folder of the file that names them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "texel_budget.h"
#include "scene.h"

namespace rt {

// No file a model reads may be larger: a GLB is limited to 4 GiB by its header, and a bigger
// file is far more likely hostile or mistaken than a scene this renderer can hold.
inline constexpr uint64_t kMaxModelFileBytes = uint64_t(2) << 30;  // 2 GiB

// Whether files named by a scene or model may lie outside its folder (`rt render
// --allow-outside-paths`). Absolute paths count as outside unless they lead inside. And what
// their images may decode to, all together (`rt render --max-texels`, texel_budget.h).
struct FileAccess {
  bool allowOutsidePaths = false;
  uint64_t maxTexels = kDefaultMaxTexels;
};

// What a scene file is, by its extension (in any case): .json or none, a JSON scene; .gltf and
// .glb, glTF 2.0; .obj, Wavefront OBJ.
enum class SceneFileKind { Json, Gltf, Obj };

// The kind of `file`. Throws InputError naming the kinds rt reads for any other extension (and,
// for the 3D formats it knows of but does not read, such as .ply or .stl, saying so).
SceneFileKind sceneFileKind(const std::filesystem::path& file);

// Reads `file` whole into `out`: it must be a regular file (not a directory, FIFO or device)
// of at most kMaxModelFileBytes. On failure returns false with the reason in `error`.
bool readModelFile(const std::filesystem::path& file, std::vector<unsigned char>& out,
                   std::string& error);

// While one lives, readModelFile records on this thread every file it reads (device and inode,
// each once) into the outermost log alive: a load learns all the files its readers opened.
class ReadFileLog {
 public:
  ReadFileLog();
  ~ReadFileLog();
  ReadFileLog(const ReadFileLog&) = delete;
  ReadFileLog& operator=(const ReadFileLog&) = delete;
  // The files read so far since the outermost log began.
  std::vector<FileIdentity> files() const;
};

// True when `file` is `folder` or lies below it, both resolved with weakly_canonical so
// that ".." and symbolic links cannot lead out.
bool liesInside(const std::filesystem::path& file, const std::filesystem::path& folder);

}  // namespace rt
