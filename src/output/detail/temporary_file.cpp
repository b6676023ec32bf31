#include "temporary_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace rt {

namespace {

std::string errnoMessage(int err) {
  return std::error_code(err, std::generic_category()).message();
}

// Temporary files being written, so a terminating signal can unlink them before the process
// dies: an interrupted render leaves nothing behind. Fixed slots of (folder, name): the handler
// may only make async-signal-safe calls (unlinkat is one), and may run in any thread.
class SignalCleanup {
 public:
  static constexpr int kSlots = 8;
  static constexpr size_t kNameMax = 256;

  // A slot holding the name, or -1 when all are busy (the file is then still removed on every
  // exit but a signal).
  static int add(int dirFd, const std::string& name) {
    installOnce();
    if (name.size() >= kNameMax) return -1;
    for (int i = 0; i < kSlots; ++i) {
      bool expected = false;
      if (!claimed_[i].compare_exchange_strong(expected, true)) continue;
      std::memcpy(names_[i], name.c_str(), name.size() + 1);
      dirFds_[i] = dirFd;
      active_[i].store(true);
      return i;
    }
    return -1;
  }

  static void remove(int slot) {
    if (slot < 0) return;
    active_[slot].store(false);
    claimed_[slot].store(false);
  }

 private:
  static void installOnce() {
    static const bool installed = [] {
      for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
        struct sigaction previous {};
        // nohup, or a caller's own handler: left as they are
        if (::sigaction(sig, nullptr, &previous) == 0 && previous.sa_handler != SIG_DFL) continue;
        struct sigaction action {};
        action.sa_handler = onSignal;
        sigemptyset(&action.sa_mask);
        action.sa_flags = SA_RESETHAND;  // the re-raised signal takes its default action
        ::sigaction(sig, &action, nullptr);
      }
      // A write past RLIMIT_FSIZE then fails with EFBIG, and the writer removes its file.
      struct sigaction previous {};
      if (::sigaction(SIGXFSZ, nullptr, &previous) == 0 && previous.sa_handler == SIG_DFL)
        ::signal(SIGXFSZ, SIG_IGN);
      return true;
    }();
    (void)installed;
  }

  static void onSignal(int sig) {
    for (int i = 0; i < kSlots; ++i)
      if (active_[i].load()) ::unlinkat(dirFds_[i], names_[i], 0);
    ::raise(sig);
  }

  static inline std::atomic<bool> claimed_[kSlots] = {};
  static inline std::atomic<bool> active_[kSlots] = {};
  static inline int dirFds_[kSlots] = {};
  static inline char names_[kSlots][kNameMax] = {};
};

std::string randomSuffix() {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  unsigned char bytes[6];
  if (::getrandom(bytes, sizeof bytes, 0) != ssize_t(sizeof bytes))
    throw std::runtime_error("cannot name a temporary file: " + errnoMessage(errno));
  std::string suffix;
  for (unsigned char b : bytes) suffix += kAlphabet[b % (sizeof kAlphabet - 1)];
  return suffix;
}

}  // namespace

std::string temporaryNameFor(const std::string& name, const std::string& suffix, long nameMax) {
  const std::string tail = ".tmp-" + suffix;
  const long room = nameMax - 1 - long(tail.size());
  size_t keep = room > 0 ? std::min(name.size(), size_t(room)) : 0;
  // Not in the middle of a UTF-8 sequence: back off over continuation bytes.
  while (keep > 0 && keep < name.size() && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80)
    --keep;
  std::string result(1, '.');
  result.append(name, 0, keep).append(tail);
  return result;
}

TemporaryFile::TemporaryFile(int dirFd, const std::string& name, long nameMax) : dirFd_(dirFd) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    name_ = temporaryNameFor(name, randomSuffix(), nameMax);
    // Registered first: a signal between here and the open unlinks a name not yet there.
    slot_ = SignalCleanup::add(dirFd_, name_);
    fd_ = ::openat(dirFd_, name_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (fd_ >= 0) break;
    const int err = errno;
    SignalCleanup::remove(slot_);
    slot_ = -1;
    if (err != EEXIST)
      throw std::runtime_error("cannot create a temporary file: " + errnoMessage(err));
  }
  if (fd_ < 0) throw std::runtime_error("cannot create a temporary file: every name taken");
  if (afterCreate) afterCreate();
}

TemporaryFile::~TemporaryFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlinkat(dirFd_, name_.c_str(), 0);
  SignalCleanup::remove(slot_);
}

void TemporaryFile::finish() {
  if (::fsync(fd_) != 0) throw std::runtime_error("cannot flush to disk: " + errnoMessage(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error("cannot close: " + errnoMessage(errno));
}

void TemporaryFile::commitTo(const std::string& target) {
  if (::renameat(dirFd_, name_.c_str(), dirFd_, target.c_str()) != 0)
    throw std::runtime_error("cannot rename the temporary file into place: " + errnoMessage(errno));
  committed_ = true;
  SignalCleanup::remove(slot_);
  slot_ = -1;
}

}  // namespace rt
