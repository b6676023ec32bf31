// A stand-in for a hostile OpenImageIO plugin (`*.imageio.so`) shipped in a scene's folder: loading
// it runs its constructor, which appends a line to the file RT_PLANTED_MARKER names.
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>

namespace {

__attribute__((constructor)) void leaveMark() {
  const char* marker = std::getenv("RT_PLANTED_MARKER");
  if (!marker) return;
  const int fd = open(marker, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;
  [[maybe_unused]] const ssize_t written = write(fd, "loaded\n", 7);
  close(fd);
}

}  // namespace
