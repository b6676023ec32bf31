#include "rt_module.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <link.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace rt {

namespace fs = std::filesystem;

namespace {

// The folder of the binary this code is linked into: the shared object dladdr names, or for the
// executable (whose link-map name is empty, and whose dladdr name is only argv[0]) the target of
// /proc/self/exe. Symbolic links are resolved, so a link to rt on PATH finds the real install.
fs::path binaryFolder() {
  Dl_info info{};
  link_map* map = nullptr;
  std::error_code ec;
  if (dladdr1(reinterpret_cast<void*>(&binaryFolder), &info, reinterpret_cast<void**>(&map),
              RTLD_DL_LINKMAP) != 0 &&
      map && map->l_name && map->l_name[0] != '\0') {
    const fs::path library = fs::canonical(map->l_name, ec);
    if (!ec) return library.parent_path();
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::string notThisBuild(std::string_view buildId, const char* what) {
  return "it is not this build's module (it " + std::string(what) + " build id " +
         std::string(buildId) + "); install rt and its module together";
}

// Whether the file's bytes are a shared object holding this build's id, read before anything of
// it is loaded: another build's module (or any other file) runs no code in rt. The image module
// is about 60 KB; a sanitizer build's a few MB. Returns the reason it is not, or "".
std::string checkModuleBytes(int fd, off_t size, std::string_view buildId) {
  constexpr off_t kMaxModuleBytes = off_t(64) << 20;
  if (size > kMaxModuleBytes) return "it is larger than any module of rt (over 64 MiB)";
  std::string bytes(size_t(size), '\0');
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = pread(fd, bytes.data() + done, bytes.size() - done, off_t(done));
    if (n <= 0) return std::string("cannot read it: ") + (n < 0 ? std::strerror(errno) : "short");
    done += size_t(n);
  }
  if (!bytes.starts_with("\177ELF")) return "it is not a shared object";
  // with its terminating NUL, as the module stores it
  if (bytes.find(std::string(buildId) + '\0') == std::string::npos)
    return notThisBuild(buildId, "does not hold the");
  return "";
}

}  // namespace

std::string rtModulePath(const std::string& name, std::string& error) {
  const fs::path folder = binaryFolder();
  if (folder.empty()) {
    error = "the folder of rt's binary is unknown";
    return "";
  }
  std::string tried;
  for (const fs::path& dir : {folder / "lib" / "rt", folder.parent_path() / "lib" / "rt"}) {
    const std::string path = (dir / name).lexically_normal().string();
    struct stat status {};
    if (lstat(path.c_str(), &status) == 0) return path;
    tried += (tried.empty() ? "" : " nor ") + path;
  }
  error = "it is not installed: there is neither " + tried;
  return "";
}

void* loadRtModule(const std::string& path, const char* idSymbol, std::string_view buildId,
                   std::string& error) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    error = std::string("cannot open it: ") + std::strerror(errno);
    return nullptr;
  }
  struct stat status {};
  if (fstat(fd, &status) != 0 || !S_ISREG(status.st_mode)) {
    close(fd);
    error = "it is not a regular file";
    return nullptr;
  }
  if (std::string reason = checkModuleBytes(fd, status.st_size, buildId); !reason.empty()) {
    close(fd);
    error = reason;
    return nullptr;
  }
  const std::string byDescriptor = "/proc/self/fd/" + std::to_string(fd);
  // Never closed: the module's libraries stay mapped until the process exits, and a module of
  // another build is left mapped rather than unloaded (its libraries may not unload cleanly).
  void* handle = dlopen(byDescriptor.c_str(), RTLD_NOW | RTLD_LOCAL);
  close(fd);
  if (!handle) {
    const char* message = dlerror();
    std::string reason = message ? message : "unknown reason";
    if (reason.starts_with(byDescriptor + ": ")) reason.erase(0, byDescriptor.size() + 2);
    error = "it is not a loadable module (" + reason + ")";
    return nullptr;
  }
  const auto* id = static_cast<const char*>(dlsym(handle, idSymbol));
  if (!id || std::string_view(id) != buildId) {
    error = notThisBuild(buildId, "exports no");
    return nullptr;
  }
  return handle;
}

}  // namespace rt
