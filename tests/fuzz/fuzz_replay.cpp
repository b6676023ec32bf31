// Replays a corpus directory through one loader and a tiny render of what it loaded: every file
// must load and render, or end in InputError.
//   fuzz_replay <json|obj|gltf> <dir>
// Files named valid-* must load and render. Another exception fails the run (exit 1); a crash or a
// sanitizer finding ends it by itself. One line per file, for the ctest log.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_input.h"
#include "input_error.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <json|obj|gltf> <corpus dir>\n", argv[0]);
    return 2;
  }
  const rt::fuzz::Loader loader = rt::fuzz::loaderNamed(argv[1]);
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(argv[2]))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "%s: no corpus files\n", argv[2]);
    return 1;
  }
  int failures = 0;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                     std::istreambuf_iterator<char>()};
    const bool mustLoad = file.filename().string().rfind("valid-", 0) == 0;
    const std::string name = file.filename().string();
    try {
      rt::fuzz::loadBytes(loader, bytes);
      std::printf("%s: loaded and rendered\n", name.c_str());
    } catch (const rt::InputError& e) {
      std::printf("%s: InputError: %s\n", name.c_str(), e.what());
      if (mustLoad) {
        std::printf("%s: FAILED: a valid-* file must load and render\n", name.c_str());
        ++failures;
      }
    } catch (const std::exception& e) {
      std::printf("%s: FAILED: %s\n", name.c_str(), e.what());
      ++failures;
    }
  }
  std::printf("%zu files, %d failed\n", files.size(), failures);
  return failures == 0 ? 0 : 1;
}
