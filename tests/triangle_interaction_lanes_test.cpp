// triangleInteractions (geometry/surface_interaction.h) against the scalar surfaceInteraction it
// mirrors: for every hit, the same bits in every member, over meshes with and without vertex
// normals, texture coordinates and colours, blended normals that cancel to zero or nearly (the
// geometric normal kept) or are far from unit length, coordinates with signed zeros, near the
// origin and 1e5 from it, tiny triangles and slivers, barycentrics on the edges and corners, and
// a scene origin moved off zero, in batches of every length from 1 to 13 (whole lane blocks and
// a remainder).
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "lane_test_vectors.h"
#include "surface_interaction.h"

using glm::vec3;

namespace {

rt::TriangleMesh randomMesh(std::mt19937& rng, float scale, vec3 offset, bool normals, bool uvs,
                            bool colours, uint32_t material) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  rt::TriangleMesh mesh;
  const size_t vertices = 300;
  for (size_t i = 0; i < vertices; ++i) {
    vec3 p = offset + scale * vec3(u(rng), u(rng), u(rng));
    if (i % 17 == 0) p.y = i % 2 ? 0.0f : -0.0f;
    mesh.positions.push_back(p);
    if (normals) {
      vec3 n = rt::test::randomUnit(rng);
      if (i % 11 == 0) n = vec3(0.0f);                // a zero normal
      if (i % 13 == 0) n *= 1e3f;                     // far from unit length
      if (i % 29 == 0) n = vec3(1e-14f, 0.0f, 0.0f);  // a blend below 1e-12
      mesh.normals.push_back(n);
    }
    if (uvs) mesh.texcoords[0].push_back(glm::vec2(u(rng), u(rng)));
    if (colours) mesh.colors.push_back(rt::Color(0.5f + 0.5f * u(rng)));
  }
  for (size_t t = 0; t < 400; ++t) {
    glm::uvec3 tri(uint32_t(rng() % vertices), uint32_t(rng() % vertices),
                   uint32_t(rng() % vertices));
    if (t % 23 == 0 && normals) {  // two corners whose normals cancel: the blend can vanish
      mesh.normals[tri.y] = -mesh.normals[tri.x];
    }
    if (t % 7 == 0) {  // a sliver: the third corner almost on the first edge
      const vec3 a = mesh.positions[tri.x], b = mesh.positions[tri.y];
      mesh.positions.push_back(a + 0.5f * (b - a) + 1e-5f * scale * vec3(0.0f, 1.0f, 0.0f));
      if (normals) mesh.normals.push_back(rt::test::randomUnit(rng));
      if (uvs) mesh.texcoords[0].push_back(glm::vec2(u(rng), u(rng)));
      if (colours) mesh.colors.push_back(rt::Color(0.25f));
      tri.z = uint32_t(mesh.positions.size() - 1);
    }
    const vec3 e1 = mesh.positions[tri.y] - mesh.positions[tri.x],
               e2 = mesh.positions[tri.z] - mesh.positions[tri.x];
    if (glm::length(glm::cross(e1, e2)) == 0.0f) continue;  // the loaders drop these
    mesh.triangles.push_back(tri);
  }
  mesh.material = material;
  mesh.objectId = 40 + material;
  return mesh;
}

rt::Scene meshScene(std::mt19937& rng) {
  rt::Scene scene;
  scene.materials.resize(4);
  scene.origin = glm::dvec3(-512.25, 3e3, 1e5);
  scene.meshes.push_back(randomMesh(rng, 1.0f, vec3(0.0f), false, false, false, 0));
  scene.meshes.push_back(randomMesh(rng, 2.0f, vec3(0.0f, 0.0f, -5.0f), true, true, true, 1));
  scene.meshes.push_back(randomMesh(rng, 30.0f, vec3(1e5f, -2e4f, 7.5f), true, false, false, 2));
  scene.meshes.push_back(randomMesh(rng, 1e-4f, vec3(0.5f, 0.0f, 0.0f), true, true, false, 3));
  return scene;
}

TEST(TriangleInteractionLanes, EveryHitHasTheScalarInteractionsBits) {
  std::mt19937 rng(20261225);
  const rt::Scene scene = meshScene(rng);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  size_t checked = 0, onEdge = 0, smooth = 0;
  for (int round = 0; round < 4000; ++round) {
    const size_t count = 1 + size_t(round % 13);
    std::vector<rt::Ray> rays(count);
    std::vector<rt::Hit> hits(count);
    for (size_t k = 0; k < count; ++k) {
      rt::Hit& hit = hits[k];
      hit.kind = rt::ShapeKind::Triangle;
      hit.shape = uint32_t(rng() % scene.meshes.size());
      hit.prim = uint32_t(rng() % scene.meshes[hit.shape].triangles.size());
      hit.u = u01(rng);
      hit.v = (1.0f - hit.u) * u01(rng);
      switch (rng() % 8) {  // the corners and edges
        case 0:
          hit.u = 0.0f;
          ++onEdge;
          break;
        case 1:
          hit.v = 0.0f;
          ++onEdge;
          break;
        case 2:
          hit.v = 1.0f - hit.u;
          ++onEdge;
          break;
        case 3:
          hit.u = 1.0f, hit.v = 0.0f;
          ++onEdge;
          break;
        default: break;
      }
      hit.t = 1.0f;
      smooth += !scene.meshes[hit.shape].normals.empty();
      ASSERT_TRUE(rt::laneTriangleHit(hit));
    }
    ASSERT_EQ(rt::test::firstLaneMismatch(scene, rays, hits, rt::triangleInteractions), count)
        << "round " << round;
    checked += count;
  }
  EXPECT_GT(checked, 25000u);
  EXPECT_GT(onEdge, 10000u);
  EXPECT_GT(smooth, 15000u);
}

TEST(TriangleInteractionLanes, AnInstancedHitIsNotTaken) {
  rt::Hit hit;
  hit.kind = rt::ShapeKind::Triangle;
  EXPECT_TRUE(rt::laneTriangleHit(hit));
  hit.instance = 0;
  EXPECT_FALSE(rt::laneTriangleHit(hit));
  hit.instance = rt::kNoInstance;
  hit.kind = rt::ShapeKind::Sphere;
  EXPECT_FALSE(rt::laneTriangleHit(hit));
}

}  // namespace
