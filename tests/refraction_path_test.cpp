// The integrator carries each secondary ray's direction in double (the Ray it hands the
// intersector holds its rounding to float): through a glass slab entered near grazing, the ray
// that leaves is parallel to the one that came in within 1e-6 rad, the bar of stability case S9.
// Leaving glass near grazing multiplies a direction error inside by η·cos θ_i / cos θ_t (64× at
// 89° for η = 1.5), so a direction rounded to float between the faces would miss that bar; the
// test shows it would on these very rays.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "embree_intersector.h"
#include "float_error.h"  // narrow: a float rounding GCC cannot skip
#include "integrator.h"
#include "refraction.h"
#include "scene_loader.h"

namespace {

namespace fs = std::filesystem;
using glm::dvec3;
using glm::vec3;

double angleBetween(const dvec3& a, const dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

TEST(RefractionPath, SlabExitIsParallelToTheEntryNearGrazing) {
  // A 1-unit slab of glass (η = 1.5, no Fresnel split, so each face passes the ray on), tilted
  // about an oblique axis: its face normals come from the transform in double.
  const fs::path file =
      fs::temp_directory_path() / ("rt_slab_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file)
      << nlohmann::json{{"materials",
                         {{"glass",
                           {{"diffuse", {0, 0, 0}}, {"transmit", {1, 1, 1}}, {"ior", 1.5}}}}},
                        {"objects",
                         nlohmann::json::array(
                             {{{"type", "box"},
                               {"min", {-1000, -0.5, -1000}},
                               {"max", {1000, 0.5, 1000}},
                               {"material", "glass"},
                               {"transform",
                                nlohmann::json::array({{{"rotate", {{0.3, 0.5, 0.8}, 37}}}})}}})}}
             .dump();
  std::vector<std::string> warnings;
  const rt::Scene scene = rt::loadScene(file, warnings);
  fs::remove(file);
  ASSERT_EQ(scene.boxes.size(), 1u);
  ASSERT_EQ(scene.transforms.size(), 1u);
  const rt::AffineTransform& slab = scene.transforms[0];
  // the top face's outward normal
  const dvec3 n = glm::normalize(slab.normalToWorld(dvec3(0, 1, 0)));
  const dvec3 top = slab.pointToWorld(dvec3(0, 0.5, 0));
  const rt::EmbreeIntersector intersector(scene);
  rt::WhittedIntegrator integrator(scene, intersector);

  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const dvec3 tangent = glm::normalize(glm::cross(n, dvec3(0.6, 0.0, 0.8)));
  const dvec3 bitangent = glm::cross(n, tangent);
  int rays = 0, exits = 0, overBar = 0, roundedOverBar = 0;
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const double theta = (86.0 + 3.0 * uniform(rng)) * M_PI / 180.0,
                 phi = 2.0 * M_PI * uniform(rng);
    const dvec3 along = std::cos(phi) * tangent + std::sin(phi) * bitangent;
    const vec3 d(std::sin(theta) * along - std::cos(theta) * n);
    const vec3 o(top + 0.2 * (uniform(rng) - 0.5) * along - 3.0 * dvec3(d));
    const rt::Ray ray{o, d};
    rt::Hit hit;
    if (!intersector.intersect(ray, hit)) continue;
    ++rays;
    std::vector<rt::RayRecord> log;
    integrator.setRayLog(&log);
    rt::RayCounters counters;
    integrator.shadeCameraRay(ray, hit, counters);
    integrator.setRayLog(nullptr);
    // The ray that leaves through the bottom face: a refraction two levels down.
    std::optional<vec3> exit;
    for (const rt::RayRecord& r : log)
      if (r.kind == rt::RayRecord::Kind::Refraction && r.depth == 2) exit = r.direction;
    if (!exit) continue;
    ++exits;
    const double error = angleBetween(dvec3(*exit), dvec3(d));
    worst = std::max(worst, error);
    overBar += error > 1e-6;
    // The same two refractions with the direction between the faces rounded to float.
    const auto inside = rt::shade::refract(dvec3(d), n, 1.0 / 1.5);
    ASSERT_TRUE(inside.has_value());
    const auto out = rt::shade::refract(dvec3(rt::narrow(*inside)), n, 1.5);
    ASSERT_TRUE(out.has_value());
    roundedOverBar += angleBetween(dvec3(rt::narrow(*out)), dvec3(d)) > 1e-6;
  }
  std::printf("%d rays, %d exits: %d over 1e-6 rad (worst %.3g); rounded inside: %d over\n", rays,
              exits, overBar, worst, roundedOverBar);
  EXPECT_GT(exits, 1900);  // a few may leave through the far side of a grazing hit's own face
  EXPECT_EQ(overBar, 0);
  EXPECT_LT(worst, 2e-7);
  EXPECT_GT(roundedOverBar, 0);  // the check sees what a float direction inside would do
}

}  // namespace
