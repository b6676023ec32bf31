// Where an output file goes, checked before any work, and written there safely: a regular file
// is replaced atomically (a temporary file beside it, then rename), a stream (a character device
// such as /dev/null or a terminal, a FIFO) is written in place, with every write checked.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <span>
#include <string>

#include "scene.h"

namespace rt {

struct OutputTargetOptions {
  // The default output folder (`out/`): it may not be a symbolic link, which an unpacked archive
  // could plant to send the image elsewhere.
  bool refuseSymlinkedFolder = false;
};

class OutputTarget {
 public:
  // Checks, without creating anything: the nearest existing folder on the way is a folder rt may
  // write in, the name fits the file system (NAME_MAX) and the target, if present, is a regular
  // file or a stream (not a folder, block device or socket). InputError naming the path otherwise.
  static OutputTarget prepare(const std::filesystem::path& path,
                              const OutputTargetOptions& options = {});

  // InputError if the target is now one of `inputs` (the same device and inode): an output may
  // not replace a file the render read (its scene, mesh or texture).
  void refuseIfAnyOf(std::span<const FileIdentity> inputs, const std::string& what) const;
  // True when both name one file: the same path, or the same device and inode.
  bool sameAs(const OutputTarget& other) const;

  const std::filesystem::path& path() const { return path_; }
  bool isStream() const { return stream_; }

  // Writes the file: `produce` gets a descriptor to write to and must write everything (through
  // writeAll, or its own checked writes); a failure (an exception from `produce`, a short write,
  // fsync, rename) leaves any old file as it was and no temporary file. A replaced regular file
  // keeps its permission bits; a new one gets 0644 less the umask. Missing folders are created.
  // std::runtime_error "cannot write <path>: <reason>".
  void write(const std::function<void(int fd)>& produce) const;

 private:
  std::filesystem::path path_;
  std::filesystem::path absolute_;  // lexically normal, for comparing names
  bool stream_ = false;
  bool refuseSymlinkedFolder_ = false;
};

// Writes all of `size` bytes to `fd` (retrying short writes and EINTR); returns 0 or the errno.
int writeAll(int fd, const void* data, size_t size) noexcept;

// Writes `text` to `path` as OutputTarget::write does.
void writeTextFile(const OutputTarget& target, const std::string& text);

}  // namespace rt
