#include "output_target.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "input_error.h"
#include "temporary_file.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

std::string reasonOf(int err) { return std::error_code(err, std::generic_category()).message(); }

mode_t processUmask() {
  // /proc avoids umask()'s set-and-restore, which races with threads creating files.
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) return mode_t(std::stoul(line.substr(6), nullptr, 8));
  }
  const mode_t mask = ::umask(022);
  ::umask(mask);
  return mask;
}

fs::path folderOf(const fs::path& path) {
  const fs::path dir = path.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

// The nearest folder on the way to `dir` that exists (`dir` itself, or an ancestor to be created
// below); InputError when something on the way is not a folder or cannot be looked at.
fs::path nearestExistingFolder(const fs::path& target, const fs::path& dir) {
  fs::path at = dir;
  for (;;) {
    struct stat st {};
    if (::stat(at.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw InputError(target.string() + ": cannot write there: " + at.string() +
                         " is not a folder");
      return at;
    }
    if (errno != ENOENT)
      throw InputError(target.string() + ": cannot write there: " + at.string() + ": " +
                       reasonOf(errno));
    const fs::path up = at.parent_path();
    if (up.empty() || up == at) return fs::path(".");
    at = up;
  }
}

long nameMaxOf(const fs::path& folder) {
  errno = 0;
  const long n = ::pathconf(folder.c_str(), _PC_NAME_MAX);
  return n > 0 ? n : NAME_MAX;
}

// A symbolic link into /proc (/dev/stdout is one, to /proc/self/fd/1) stands for a descriptor:
// written in place, never replaced.
bool linksIntoProc(const fs::path& link) {
  char text[16] = {};
  const ssize_t n = ::readlink(link.c_str(), text, sizeof text - 1);
  return n > 0 && std::string(text, size_t(n)).rfind("/proc/", 0) == 0;
}

// Whether the existing target (if any) is written in place; InputError for what rt never writes.
bool isStreamTarget(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return false;  // a new file
    throw InputError(path.string() + ": cannot write: " + reasonOf(errno));
  }
  if (S_ISLNK(st.st_mode)) {
    if (linksIntoProc(path)) return true;
    struct stat to {};
    // A link to a stream is written through; any other link is replaced, not followed.
    return ::stat(path.c_str(), &to) == 0 && (S_ISCHR(to.st_mode) || S_ISFIFO(to.st_mode));
  }
  if (S_ISREG(st.st_mode)) return false;
  if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return true;
  const char* kind = S_ISDIR(st.st_mode)   ? "a folder"
                     : S_ISBLK(st.st_mode) ? "a block device"
                                           : "a socket";
  throw InputError(path.string() + ": cannot write: it is " + std::string(kind));
}

std::optional<FileIdentity> identityOf(const fs::path& path, bool followLinks) {
  struct stat st {};
  const int status = followLinks ? ::stat(path.c_str(), &st) : ::lstat(path.c_str(), &st);
  if (status != 0) return std::nullopt;
  return FileIdentity{uint64_t(st.st_dev), uint64_t(st.st_ino)};
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

void writeStream(const fs::path& path, const std::function<void(int)>& produce) {
  Descriptor fd(::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC));
  if (fd.get() < 0) throw std::runtime_error("cannot open: " + reasonOf(errno));
  produce(fd.get());
  if (::close(fd.release()) != 0) throw std::runtime_error("cannot close: " + reasonOf(errno));
}

void writeReplacing(const fs::path& path, bool noFollowFolder,
                    const std::function<void(int)>& produce) {
  const fs::path dir = folderOf(path);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create folder " + dir.string() + ": " + ec.message());
  // The temporary file and the rename in the one folder opened here.
  Descriptor dirFd(
      ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | (noFollowFolder ? O_NOFOLLOW : 0)));
  if (dirFd.get() < 0)
    throw std::runtime_error("cannot open folder " + dir.string() + ": " + reasonOf(errno));
  const std::string name = path.filename().string();
  TemporaryFile tmp(dirFd.get(), name, nameMaxOf(dir));
  // A replaced file keeps its permissions; a new one gets those of an ordinary new file.
  struct stat old {};
  const bool replacing =
      ::fstatat(dirFd.get(), name.c_str(), &old, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(old.st_mode);
  const mode_t mode = replacing ? (old.st_mode & 0777) : (0644 & ~processUmask());
  if (::fchmod(tmp.fd(), mode) != 0)
    throw std::runtime_error("cannot set permissions: " + reasonOf(errno));
  produce(tmp.fd());
  tmp.finish();
  tmp.commitTo(name);
}

}  // namespace

OutputTarget OutputTarget::prepare(const fs::path& path, const OutputTargetOptions& options) {
  const std::string name = path.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw InputError(path.string() + ": the path names no file");
  const fs::path dir = folderOf(path);
  if (options.refuseSymlinkedFolder) {
    struct stat st {};
    if (::lstat(dir.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
      throw InputError(dir.string() +
                       ": the default output folder is a symbolic link; rt does "
                       "not write through it (remove it, or name the output with -o)");
  }
  const fs::path existing = nearestExistingFolder(path, dir);
  if (const long nameMax = nameMaxOf(existing); long(name.size()) > nameMax)
    throw InputError(path.string() + ": the file name is " + std::to_string(name.size()) +
                     " bytes, longer than the file system's " + std::to_string(nameMax));
  OutputTarget target;
  target.path_ = path;
  std::error_code ec;
  target.absolute_ = fs::absolute(path, ec).lexically_normal();
  target.stream_ = isStreamTarget(path);
  target.refuseSymlinkedFolder_ = options.refuseSymlinkedFolder;
  if (!target.stream_ && ::faccessat(AT_FDCWD, existing.c_str(), W_OK | X_OK, AT_EACCESS) != 0)
    throw InputError(path.string() + ": cannot write in the folder " + existing.string() + ": " +
                     reasonOf(errno));
  return target;
}

void OutputTarget::refuseIfAnyOf(std::span<const FileIdentity> inputs,
                                 const std::string& what) const {
  if (stream_) return;  // inputs are regular files
  // The name is replaced, not followed: only a file at the name itself can be lost.
  const std::optional<FileIdentity> id = identityOf(path_, false);
  if (id && std::find(inputs.begin(), inputs.end(), *id) != inputs.end())
    throw InputError(path_.string() + ": " + what +
                     " would replace a file this render reads; choose another name");
}

bool OutputTarget::sameAs(const OutputTarget& other) const {
  if (absolute_ == other.absolute_) return true;
  const auto a = identityOf(path_, stream_), b = identityOf(other.path_, other.stream_);
  return a && b && *a == *b;
}

void OutputTarget::write(const std::function<void(int)>& produce) const {
  try {
    if (stream_)
      writeStream(path_, produce);
    else
      writeReplacing(path_, refuseSymlinkedFolder_, produce);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + path_.string() + ": " + e.what());
  }
}

int writeAll(int fd, const void* data, size_t size) noexcept {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) return ENOSPC;  // no progress and no errno: a full device
    p += n;
    size -= size_t(n);
  }
  return 0;
}

void writeTextFile(const OutputTarget& target, const std::string& text) {
  target.write([&](int fd) {
    if (const int err = writeAll(fd, text.data(), text.size()); err != 0)
      throw std::runtime_error(reasonOf(err));
  });
}

}  // namespace rt
