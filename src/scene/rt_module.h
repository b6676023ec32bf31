// rt's own modules, the shared objects that hold what the renderer does not link (OpenImageIO's
// image decoder, the MPI communicator): each found at one place relative to the binary that holds
// this code, a regular file, checked for this build's id before and after it is loaded.
#pragma once

#include <string>
#include <string_view>

namespace rt {

// A module's file: the first of <folder>/lib/rt/NAME and <folder>/../lib/rt/NAME that exists (as
// any kind of file; lib/rt first, so that a build tree inside an install prefix uses its own),
// where <folder> is the folder of the binary holding this code (BUILD/rt's, or BUILD/<folder>/'s
// for tests and benchmarks, PREFIX/bin/'s installed). No other place is tried, so a broken
// module is reported, never passed over. Empty, with the reason in `error`, when neither exists.
std::string rtModulePath(const std::string& name, std::string& error);

// Loads the module at `path`: opened once and loaded from that descriptor (/proc/self/fd/N), so
// what was checked is what is loaded; a regular file (opened without blocking, so a FIFO of that
// name cannot stall rt) whose bytes hold `buildId`, then a shared object whose exported string
// `idSymbol` is `buildId`. Never unloaded. Returns the handle, or null with the reason in `error`.
void* loadRtModule(const std::string& path, const char* idSymbol, std::string_view buildId,
                   std::string& error);

}  // namespace rt
