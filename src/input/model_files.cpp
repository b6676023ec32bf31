#include "model_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <string_view>

#include "input_error.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

// 3D formats a user may well hand to rt: refused with a hint to convert them.
constexpr std::string_view kOtherModelFormats[] = {".ply", ".stl",   ".fbx",  ".dae",
                                                   ".3ds", ".usd",   ".usda", ".usdz",
                                                   ".abc", ".blend", ".x3d",  ".wrl"};

struct ReadFiles {
  std::vector<FileIdentity> files;
  int depth = 0;
};
thread_local ReadFiles readFiles;

void recordRead(const struct stat& st) {
  if (readFiles.depth == 0) return;
  const FileIdentity id{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  if (std::find(readFiles.files.begin(), readFiles.files.end(), id) == readFiles.files.end())
    readFiles.files.push_back(id);
}

}  // namespace

ReadFileLog::ReadFileLog() {
  if (readFiles.depth++ == 0) readFiles.files.clear();
}
ReadFileLog::~ReadFileLog() { --readFiles.depth; }
std::vector<FileIdentity> ReadFileLog::files() const { return readFiles.files; }

SceneFileKind sceneFileKind(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return char(std::tolower(ch)); });
  if (ext.empty() || ext == ".json") return SceneFileKind::Json;
  if (ext == ".gltf" || ext == ".glb") return SceneFileKind::Gltf;
  if (ext == ".obj") return SceneFileKind::Obj;
  const bool model = std::find(std::begin(kOtherModelFormats), std::end(kOtherModelFormats), ext) !=
                     std::end(kOtherModelFormats);
  throw InputError(file.string() + ": rt does not read " + file.extension().string() +
                   " files; it reads JSON scenes (.json, or no extension), glTF 2.0 (.gltf, .glb) "
                   "and Wavefront OBJ (.obj)" +
                   (model ? "; convert the model to glTF or OBJ" : ""));
}

bool readModelFile(const fs::path& file, std::vector<unsigned char>& out, std::string& error) {
  out.clear();
  // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then rejects it.
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    error = std::strerror(errno);
    return false;
  }
  struct Close {
    int fd;
    ~Close() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error = std::strerror(errno);
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    error = "is a directory";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    error = "not a regular file";
    return false;
  }
  if (st.st_size < 0 || uint64_t(st.st_size) > kMaxModelFileBytes) {
    error = "larger than " + std::to_string(kMaxModelFileBytes >> 30) + " GiB";
    return false;
  }
  recordRead(st);
  out.resize(size_t(st.st_size));
  // The size fstat gave bounds the read: a file that grows meanwhile is read as it was.
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = std::string("read error: ") + std::strerror(errno);
      return false;
    }
    if (n == 0) break;
    done += size_t(n);
  }
  out.resize(done);
  return true;
}

bool liesInside(const fs::path& file, const fs::path& folder) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(fs::absolute(file, ec), ec);
  if (ec) return false;
  const fs::path d = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  if (ec) return false;
  auto fi = f.begin();
  for (const fs::path& part : d) {
    if (part.empty()) continue;  // the trailing "" of a folder written with a final '/'
    if (fi == f.end() || *fi != part) return false;
    ++fi;
  }
  return true;
}

}  // namespace rt
