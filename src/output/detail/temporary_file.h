// The temporary file an output is written to before it is renamed into place, removed on every
// path that does not commit it: an exception, and SIGINT, SIGTERM, SIGHUP or SIGQUIT (the
// handler unlinks it, then the signal takes its default action). SIGXFSZ is ignored, so a write
// past the file-size limit fails with EFBIG, which the writer reports, instead of killing rt.
#pragma once

#include <string>

namespace rt {

class TemporaryFile {
 public:
  // Creates ".<name>.tmp-XXXXXX" (the name shortened so the whole fits `nameMax`) in the folder
  // `dirFd` with mode 0600. The name is registered for the signal handler before the file is
  // created, so no signal, in any thread, can leave it behind. std::runtime_error on failure.
  TemporaryFile(int dirFd, const std::string& name, long nameMax);
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile();

  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

  // Flushes to disk and closes, reporting the errors a full or failing disk gives only here.
  void finish();
  // Renames the file to `target` in the same folder; from then on it is no longer removed.
  void commitTo(const std::string& target);

  // Tests only: called right after the file is created, before anything is written.
  static inline void (*afterCreate)() = nullptr;

 private:
  int dirFd_;
  std::string name_;
  int fd_ = -1;
  int slot_ = -1;
  bool committed_ = false;
};

// The temporary name for `name`: "." + name + ".tmp-" + `suffix`, with `name` cut (at a UTF-8
// character boundary) so the result is at most `nameMax` bytes.
std::string temporaryNameFor(const std::string& name, const std::string& suffix, long nameMax);

}  // namespace rt
