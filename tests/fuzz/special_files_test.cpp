// Loaders given paths that are not regular files end in InputError rather than reading forever.
#include <gtest/gtest.h>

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

}  // namespace
