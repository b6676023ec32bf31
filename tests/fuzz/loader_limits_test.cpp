// Inputs found by fuzzing whose reproduction is too large for the corpus, or not a file's bytes:
// each must end in InputError, not in a crash or memory exhaustion.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gltf_loader.h"
#include "input_error.h"
#include "obj_loader.h"
#include "scene_loader.h"

namespace {

TEST(SpecialFiles, EndlessDeviceIsRefused) {
  std::vector<std::string> warnings;
  EXPECT_THROW(rt::loadScene("/dev/zero", warnings), rt::InputError);
  EXPECT_THROW(rt::loadObj("/dev/zero", warnings), rt::InputError);
  EXPECT_THROW(rt::loadGltf("/dev/zero", warnings), rt::InputError);
}

// 100,000 nested arrays in extras (200 KB) overflowed the stack in tinygltf's recursive parse.
TEST(DeepNesting, GltfExtrasNestedBeyondTheLimitAreRefused) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("rt-deep-nesting-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       ".gltf");
  {
    std::ofstream out(file);
    out << R"({"asset":{"version":"2.0"},"extras":)" << std::string(100000, '[')
        << std::string(100000, ']') << "}";
  }
  std::vector<std::string> warnings;
  EXPECT_THROW(rt::loadGltf(file, warnings), rt::InputError);
  std::filesystem::remove(file);
}

}  // namespace
