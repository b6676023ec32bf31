// Reading the files a scene or model names: regular files only, within a size cap, opened once
// and (unless the user allows otherwise) only inside the folder of the file that names them, each
// file's bytes shared by every reference to it, the scene's total bytes within a budget.
#pragma once

#include <sys/stat.h>
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scene.h"
#include "terminal_text.h"  // printable(), for names in messages
#include "texel_budget.h"

namespace rt {

// No file a model reads may be larger: a GLB is limited to 4 GiB by its header, and a bigger
// file is far more likely hostile or mistaken than a scene this renderer can hold.
inline constexpr uint64_t kMaxModelFileBytes = uint64_t(2) << 30;  // 2 GiB

// All the bytes one scene's files may deliver (docs/scene-format.md, "Mesh files"): each file
// read counts, and so does each copy a loader must keep of its own (a glTF buffer naming a file
// another buffer of the model already named). A reference to a file whose bytes are still held
// shares them and costs nothing.
inline constexpr uint64_t kMaxSceneFileBytes = uint64_t(4) << 30;  // 4 GiB

// A file's bytes as read, shared by everyone who references the file.
using FileBytes = std::shared_ptr<const std::vector<unsigned char>>;

class SceneFiles;

// Whether files named by a scene or model may lie outside its folder (`rt render
// --allow-outside-paths`), and the reading of the scene's files the loaders share. Without
// `scene`, the file loaded is the user's own (opened as named) and its reading starts there. And
// what their images may decode to, all together (`rt render --max-texels`, texel_budget.h).
struct FileAccess {
  bool allowOutsidePaths = false;
  uint64_t maxTexels = kDefaultMaxTexels;
  std::shared_ptr<SceneFiles> scene;
};

// Why a file a scene names was not read.
enum class ReadFailure { None, Outside, Other };

struct ReadResult {
  FileBytes bytes;  // null on failure
  ReadFailure failure = ReadFailure::None;
  std::string reason;  // on failure: "lies outside …", "a loop of symbolic links", "not a …"
};

// One scene's reading of the files it names (mesh files, glTF files, buffers and images). Each is
// opened once and checked as opened: relative names with openat2(RESOLVE_BENEATH |
// RESOLVE_NO_MAGICLINKS) beneath the folder of the file naming them, itself reached beneath the
// scene's folder, so neither ".." nor a symbolic link (planted or swapped in at any moment) leads
// out; where the kernel lacks openat2, the opened descriptor's real path is checked instead. A
// file is identified by the device and inode opened: while its bytes are held, another reference
// shares them without reading again.
class SceneFiles {
 public:
  // `folder` is the scene's folder (of the file the user named).
  SceneFiles(const std::filesystem::path& folder, bool allowOutside);
  ~SceneFiles();
  SceneFiles(const SceneFiles&) = delete;
  SceneFiles& operator=(const SceneFiles&) = delete;

  // Reads `name`, as a file wrote it, relative to `folder` (the folder of that file). An absolute
  // name must lead inside `folder` unless outside paths are allowed. A name holding a NUL byte is
  // refused.
  ReadResult read(const std::filesystem::path& folder, const std::string& name);

  // As read, into `out` and not shared (the loader changes or keeps the bytes itself).
  bool readInto(const std::filesystem::path& folder, const std::string& name,
                std::vector<unsigned char>& out, ReadFailure& failure, std::string& reason);

  // Opens `name` as read() does, without reading: ReadFailure::None when it could be read.
  ReadFailure probe(const std::filesystem::path& folder, const std::string& name,
                    std::string& reason);

  // Counts `bytes` a loader copies from a file already read against kMaxSceneFileBytes; false
  // with the reason when over.
  bool charge(uint64_t bytes, std::string& reason);

  bool allowOutside() const { return allowOutside_; }
  // Every byte read or charged so far.
  uint64_t bytesCounted() const { return counted_; }
  // The number of files actually read (a shared reference reads none).
  size_t filesRead() const { return filesRead_; }

  // Tests: take the path without openat2 (open, then check the descriptor's real path).
  static void useOpenat2ForTesting(bool use);

 private:
  int open(const std::filesystem::path& folder, const std::string& name, struct stat& st,
           ReadFailure& failure, std::string& reason);
  int folderDescriptor(const std::filesystem::path& folder, std::string& reason,
                       ReadFailure& failure);

  std::filesystem::path root_;  // absolute, normal, without a trailing separator
  int rootFd_ = -1;             // O_PATH
  bool allowOutside_ = false;
  std::map<std::string, int> folders_;  // folder below root_ → its O_PATH descriptor
  std::map<std::pair<dev_t, ino_t>, std::weak_ptr<const std::vector<unsigned char>>> held_;
  uint64_t counted_ = 0;
  size_t filesRead_ = 0;
};

// What a scene file is, by its extension (in any case): .json or none, a JSON scene; .gltf and
// .glb, glTF 2.0; .obj, Wavefront OBJ.
enum class SceneFileKind { Json, Gltf, Obj };

// The kind of `file`. Throws InputError naming the kinds rt reads for any other extension (and,
// for the 3D formats it knows of but does not read, such as .ply or .stl, saying so).
SceneFileKind sceneFileKind(const std::filesystem::path& file);

// Reads `file` (named by the user: opened as named) whole into `out`: it must be a regular file
// (not a directory, FIFO or device) of at most kMaxModelFileBytes. On failure returns false with
// the reason in `error`.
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

// The file a loader is given, whole into `out`: the user's own when `access` has no scene reading
// (opened as named; the reading then begins in its folder), else one the scene named, read through
// access.scene. An InputError "<file>: cannot open: <reason>" when it cannot be read.
void readLoadedFile(const std::filesystem::path& file, FileAccess& access,
                    std::vector<unsigned char>& out);

}  // namespace rt
