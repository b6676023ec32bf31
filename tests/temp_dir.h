// A fresh folder for one test: made by mkdtemp (so tests run in parallel, or again after a crash,
// never share one) and removed with everything in it when the TempDir goes.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace rt::test {

class TempDir {
 public:
  // The folder is <temp>/<prefix>_XXXXXX.
  explicit TempDir(const std::string& prefix = "rt_test") {
    std::string name = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (!::mkdtemp(name.data())) throw std::runtime_error("mkdtemp failed for " + name);
    path_ = name;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // `bytes` written to `file` (relative names are beneath the folder), whose path is returned.
  std::filesystem::path write(const std::filesystem::path& file, std::string_view bytes) const {
    const std::filesystem::path to = file.is_absolute() ? file : path_ / file;
    std::ofstream(to, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return to;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace rt::test
