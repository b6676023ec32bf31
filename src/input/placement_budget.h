// The placement budget: how many mesh placements a scene's glTF files may make (every mesh
// primitive a node or a GPU instance places, baked or instanced, summed over a JSON scene's glTF
// objects) and how many triangles those placements put in the world (placements × the primitive's
// triangles). Both are counted from the file's declared counts before anything is allocated for
// the placements. They admit 10^6 placements of a 100,000-triangle mesh (10^11 triangles).
#pragma once

#include <cstdint>
#include <limits>
#include <string>

namespace rt {

inline constexpr uint64_t kMaxPlacements = 1'000'000;
inline constexpr uint64_t kMaxPlacedTriangles = uint64_t(1) << 37;  // about 1.37e11

// Running totals of placements and placed triangles, saturating instead of wrapping.
struct PlacementCount {
  uint64_t placements = 0, triangles = 0;

  // Counts `count` placements of a primitive of `trianglesEach` triangles.
  void add(uint64_t count, uint64_t trianglesEach) {
    constexpr uint64_t kAll = std::numeric_limits<uint64_t>::max();
    placements = count > kAll - placements ? kAll : placements + count;
    const uint64_t placed =
        trianglesEach != 0 && count > kAll / trianglesEach ? kAll : count * trianglesEach;
    triangles = placed > kAll - triangles ? kAll : triangles + placed;
  }
  // Empty when both totals are within budget, else which one is over: "1048576 mesh placements,
  // over the budget of 1000000".
  std::string excess() const {
    if (placements > kMaxPlacements)
      return std::to_string(placements) + " mesh placements, over the budget of " +
             std::to_string(kMaxPlacements);
    if (triangles > kMaxPlacedTriangles)
      return std::to_string(triangles) + " placed triangles, over the budget of 2^37 (" +
             std::to_string(kMaxPlacedTriangles) + ")";
    return {};
  }
};

}  // namespace rt
