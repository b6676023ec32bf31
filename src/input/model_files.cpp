#include "model_files.h"

#include <fcntl.h>
#include <linux/openat2.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstring>
#include <string_view>
#include <utility>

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

std::atomic<bool> gUseOpenat2{true};

// O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then rejects it.
constexpr int kReadFlags = O_RDONLY | O_CLOEXEC | O_NONBLOCK;
constexpr int kFolderFlags = O_PATH | O_DIRECTORY | O_CLOEXEC;

struct ClosingFd {
  int fd = -1;
  ~ClosingFd() {
    if (fd >= 0) ::close(fd);
  }
};

// The real path of what `fd` names (from /proc/self/fd), or "" when /proc cannot say.
std::string realPathOf(int fd) {
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  std::string target(PATH_MAX + 1, '\0');
  const ssize_t n = ::readlink(link.c_str(), target.data(), target.size());
  if (n <= 0 || size_t(n) >= target.size()) return {};
  target.resize(size_t(n));
  return target;
}

// True when `path` is `folder` or lies below it (both absolute, normal).
bool pathBelow(const fs::path& path, const fs::path& folder) {
  auto p = path.begin();
  for (const fs::path& part : folder) {
    if (part.empty()) continue;  // the trailing "" of a folder written with a final '/'
    if (p == path.end() || *p != part) return false;
    ++p;
  }
  return true;
}

// Opens `name` below the folder `dirFd` with openat2's RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS:
// ".." above the folder, an absolute symbolic link and a /proc magic link all fail (EXDEV,
// ELOOP). -1 with errno ENOSYS (or EPERM) where the kernel or a seccomp filter lacks openat2.
int openBeneath(int dirFd, const std::string& name, int flags) {
  if (!gUseOpenat2.load()) {
    errno = ENOSYS;
    return -1;
  }
  open_how how{};
  how.flags = uint64_t(flags);
  how.resolve = RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS;
  long fd;
  do fd = ::syscall(SYS_openat2, dirFd, name.c_str(), &how, sizeof how);
  while (fd < 0 && errno == EAGAIN);
  return int(fd);
}

// The reason for a failed open, as the messages give it.
ReadFailure openFailure(int error, std::string& reason) {
  if (error == EXDEV) {
    reason = "lies outside";
    return ReadFailure::Outside;
  }
  reason = error == ELOOP ? "a loop of symbolic links (or a link through /proc)"
                          : std::string(std::strerror(error));
  return ReadFailure::Other;
}

// Opens `name` inside the folder `dirFd` (whose real path the fallback compares against):
// openat2 beneath it, or, without openat2, openat and then the opened descriptor's real path.
int openInside(int dirFd, const std::string& name, int flags, ReadFailure& failure,
               std::string& reason) {
  int fd = openBeneath(dirFd, name, flags);
  // EPERM too: older seccomp profiles (containers) refuse unknown system calls with it.
  if (fd < 0 && (errno == ENOSYS || errno == EPERM)) {
    fd = ::openat(dirFd, name.c_str(), flags);
    if (fd >= 0) {
      const std::string folder = realPathOf(dirFd), opened = realPathOf(fd);
      if (folder.empty() || opened.empty() || !pathBelow(opened, folder)) {
        ::close(fd);
        failure = ReadFailure::Outside;
        reason = folder.empty() || opened.empty() ? "lies outside (its real path is unknown)"
                                                  : "lies outside";
        return -1;
      }
    }
  }
  if (fd < 0) failure = openFailure(errno, reason);
  return fd;
}

// The checks on what was opened: a regular file (not a directory, FIFO or device such as
// /dev/zero, which never ends) within the size cap.
bool checkOpened(int fd, struct stat& st, std::string& error) {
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
  return true;
}

// Reads the `size` bytes fstat gave into `out`, in a bounded loop: a file that grows meanwhile is
// read as it was.
bool readOpened(int fd, size_t size, std::vector<unsigned char>& out, std::string& error) {
  out.resize(size);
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

std::string budgetReason(uint64_t counted, uint64_t more) {
  return "the scene's files would come to " + std::to_string(counted + more) +
         " bytes in all, over the " + std::to_string(kMaxSceneFileBytes >> 30) +
         " GiB a scene may read (each file counts once while its bytes are held, a glTF buffer's "
         "own copy counts again)";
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
  ClosingFd fd{::open(file.c_str(), kReadFlags)};
  if (fd.fd < 0) {
    error = std::strerror(errno);
    return false;
  }
  struct stat st {};
  return checkOpened(fd.fd, st, error) && readOpened(fd.fd, size_t(st.st_size), out, error);
}

// ---- SceneFiles ----

SceneFiles::SceneFiles(const fs::path& folder, bool allowOutside) : allowOutside_(allowOutside) {
  std::error_code ec;
  root_ = fs::absolute(folder.empty() ? fs::path(".") : folder, ec).lexically_normal();
  if (!root_.has_filename() && root_.has_relative_path()) root_ = root_.parent_path();
  rootFd_ = ::open(root_.c_str(), kFolderFlags);  // the user's own folder, opened as named
}

SceneFiles::~SceneFiles() {
  for (const auto& [name, fd] : folders_) ::close(fd);
  if (rootFd_ >= 0) ::close(rootFd_);
}

void SceneFiles::useOpenat2ForTesting(bool use) { gUseOpenat2 = use; }

// `folder`'s descriptor: the scene's own, or one opened beneath it (a glTF in a subfolder of its
// JSON scene), kept for the scene. Outside the scene's folder only when outside paths are allowed.
int SceneFiles::folderDescriptor(const fs::path& folder, std::string& reason,
                                 ReadFailure& failure) {
  std::error_code ec;
  fs::path dir = fs::absolute(folder.empty() ? fs::path(".") : folder, ec).lexically_normal();
  if (!dir.has_filename() && dir.has_relative_path()) dir = dir.parent_path();
  if (dir == root_) {
    if (rootFd_ < 0) reason = "cannot open its folder " + root_.string();
    return rootFd_;
  }
  if (const auto it = folders_.find(dir.string()); it != folders_.end()) return it->second;
  const fs::path relative = dir.lexically_relative(root_);
  int fd = -1;
  if (allowOutside_)
    fd = ::open(dir.c_str(), kFolderFlags);
  else if (!relative.empty() && *relative.begin() != ".." && rootFd_ >= 0)
    fd = openInside(rootFd_, relative.string(), kFolderFlags, failure, reason);
  else {
    failure = ReadFailure::Outside;
    reason = "lies outside";
    return -1;
  }
  if (fd < 0) {
    if (reason.empty()) reason = std::strerror(errno);
    reason = "its folder " + dir.string() + ": " + reason;
    return -1;
  }
  folders_.emplace(dir.string(), fd);
  return fd;
}

// Opens `name` as read() describes and checks what was opened; -1 with the failure otherwise.
int SceneFiles::open(const fs::path& folder, const std::string& name, struct stat& st,
                     ReadFailure& failure, std::string& reason) {
  failure = ReadFailure::Other;
  if (name.find('\0') != std::string::npos) {
    reason = "the name holds a NUL byte";
    return -1;
  }
  if (name.empty()) {
    reason = "empty name";
    return -1;
  }
  ClosingFd fd;
  if (name.front() == '/') {
    // Absolute: opened as named, then (unless allowed) what was opened must lie inside `folder`.
    fd.fd = ::open(name.c_str(), kReadFlags);
    if (fd.fd < 0) {
      failure = openFailure(errno, reason);
      return -1;
    }
    if (!allowOutside_) {
      const int dirFd = folderDescriptor(folder, reason, failure);
      const std::string inside = dirFd >= 0 ? realPathOf(dirFd) : std::string();
      const std::string opened = realPathOf(fd.fd);
      if (inside.empty() || opened.empty() || !pathBelow(opened, inside)) {
        failure = ReadFailure::Outside;
        reason = "lies outside";
        return -1;
      }
    }
  } else {
    const int dirFd = folderDescriptor(folder, reason, failure);
    if (dirFd < 0) return -1;
    fd.fd = allowOutside_ ? ::openat(dirFd, name.c_str(), kReadFlags)
                          : openInside(dirFd, name, kReadFlags, failure, reason);
    if (fd.fd < 0 && allowOutside_) failure = openFailure(errno, reason);
    if (fd.fd < 0) return -1;
  }
  failure = ReadFailure::Other;
  if (!checkOpened(fd.fd, st, reason)) return -1;
  failure = ReadFailure::None;
  return std::exchange(fd.fd, -1);
}

ReadResult SceneFiles::read(const fs::path& folder, const std::string& name) {
  ReadResult r;
  struct stat st {};
  ClosingFd fd{open(folder, name, st, r.failure, r.reason)};
  if (fd.fd < 0) return r;
  const auto key = std::make_pair(st.st_dev, st.st_ino);
  if (auto held = held_[key].lock()) {
    r.bytes = std::move(held);
    return r;
  }
  auto bytes = std::make_shared<std::vector<unsigned char>>();
  if (!charge(uint64_t(st.st_size), r.reason) ||
      !readOpened(fd.fd, size_t(st.st_size), *bytes, r.reason)) {
    r.failure = ReadFailure::Other;
    return r;
  }
  ++filesRead_;
  held_[key] = bytes;
  r.bytes = std::move(bytes);
  return r;
}

bool SceneFiles::readInto(const fs::path& folder, const std::string& name,
                          std::vector<unsigned char>& out, ReadFailure& failure,
                          std::string& reason) {
  out.clear();
  struct stat st {};
  ClosingFd fd{open(folder, name, st, failure, reason)};
  if (fd.fd < 0) return false;
  failure = ReadFailure::Other;
  if (!charge(uint64_t(st.st_size), reason) || !readOpened(fd.fd, size_t(st.st_size), out, reason))
    return false;
  ++filesRead_;
  failure = ReadFailure::None;
  return true;
}

ReadFailure SceneFiles::probe(const fs::path& folder, const std::string& name,
                              std::string& reason) {
  struct stat st {};
  ReadFailure failure = ReadFailure::None;
  ClosingFd fd{open(folder, name, st, failure, reason)};
  return failure;
}

bool SceneFiles::charge(uint64_t bytes, std::string& reason) {
  if (bytes > kMaxSceneFileBytes - std::min(counted_, kMaxSceneFileBytes)) {
    reason = budgetReason(counted_, bytes);
    return false;
  }
  counted_ += bytes;
  return true;
}

void readLoadedFile(const fs::path& file, FileAccess& access, std::vector<unsigned char>& out) {
  std::string error;
  if (!access.scene) {
    if (!readModelFile(file, out, error))
      throw InputError(file.string() + ": cannot open: " + error);
    access.scene = std::make_shared<SceneFiles>(file.parent_path(), access.allowOutsidePaths);
    access.scene->charge(out.size(), error);  // at most 2 GiB: within the budget
    return;
  }
  ReadFailure failure = ReadFailure::None;
  if (!access.scene->readInto(file.parent_path(), file.filename().string(), out, failure, error))
    throw InputError(file.string() + ": cannot open: " + error +
                     (failure == ReadFailure::Outside ? " the scene's folder" : ""));
}

}  // namespace rt
