// Normal maps and the other glTF textures against closed forms: a quad whose normal map encodes a
// known tilt shades as that tilt predicts, with tangents given or generated; the facing rule; and
// the metallic-roughness and occlusion textures through the material rule.
#include <cmath>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "mip_pyramid.h"
#include "naive_intersector.h"
#include "normal_mapping.h"
#include "renderer.h"
#include "scene_builder.h"
#include "tangent_space.h"

using glm::dvec3;
using glm::vec3;
using glm::vec4;

namespace {

// A quad in the plane y = 0 facing +y, uv = (x, z) / 2 + 0.5 (u along +x, v along +z).
rt::TriangleMesh quad() {
  rt::TriangleMesh m;
  m.name = "quad";
  m.positions = {vec3(-1, 0, -1), vec3(1, 0, -1), vec3(1, 0, 1), vec3(-1, 0, 1)};
  m.triangles = {glm::uvec3(0, 2, 1), glm::uvec3(0, 3, 2)};
  m.normals.assign(4, vec3(0, 1, 0));
  m.texcoords[0] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return m;
}

rt::TextureImage constant(const vec4& texel) {
  rt::TextureImage image;
  image.width = image.height = 2;
  image.texels.assign(4, texel);
  rt::buildMipPyramid(image);
  return image;
}

// The pixel at the image's centre of a 3 × 3 render looking straight down at the quad, lit by a
// directional light travelling along `lightTravel` (intensity 1, k_d 0.8, no specular).
float centrePixel(rt::TriangleMesh mesh, const vec4& normalTexel, const vec3& lightTravel,
                  bool naive = false) {
  rt::test::SceneBuilder b(3, 3);
  rt::Material m;
  m.diffuse = rt::Color(0.8f);
  m.normalTexture.image = 0;
  b.material("mapped", m);
  b.mesh(std::move(mesh), "mapped");
  b.light(rt::DirectionalLight{glm::normalize(lightTravel), rt::Color(1.0f)});
  b.camera().from = vec3(0, 5, 0);
  b.camera().to = vec3(0, 0, 0);
  b.camera().up = vec3(0, 0, -1);
  b.camera().fovY = 10.0f;
  rt::Scene scene = b.build();
  scene.images.push_back(constant(normalTexel));
  if (naive) return rt::render(scene, rt::NaiveIntersector(scene)).image.at(1, 1).x;
  return rt::render(scene, rt::EmbreeIntersector(scene)).image.at(1, 1).x;
}

// The texel that encodes tangent-space normal n: (n + 1) / 2.
vec4 encode(const dvec3& n) { return vec4(vec3((n + 1.0) * 0.5), 1.0f); }

TEST(NormalMap, AQuadWhoseMapEncodesATiltShadesAsThatTilt) {
  rt::TriangleMesh given = quad();
  given.tangents.assign(4, vec4(1, 0, 0, 1));  // T = +x = ∂p/∂u; B = N × T = −z = ∂p/∂(−v)
  for (const double tilt : {0.0, 0.3, 0.7, 1.2}) {
    SCOPED_TRACE(tilt);
    // Tilted towards +T by `tilt`: the world normal is (sin, cos, 0). A light straight down.
    const vec4 texel = encode({std::sin(tilt), 0.0, std::cos(tilt)});
    const double expected = 0.8 * std::cos(tilt);
    // the 8-bit-free texel still rounds to float: (n + 1)/2 and back loses ~1e-7
    EXPECT_NEAR(centrePixel(given, texel, vec3(0, -1, 0)), expected, 1e-5);
    // A light from the tilt's side: the angle between them is 45° − tilt.
    EXPECT_NEAR(centrePixel(given, texel, vec3(-1, -1, 0)),
                0.8 * std::max(0.0, std::cos(M_PI / 4 - tilt)), 1e-5);
    EXPECT_NEAR(centrePixel(given, texel, vec3(-1, -1, 0), true),
                0.8 * std::max(0.0, std::cos(M_PI / 4 - tilt)), 1e-5);
    // Towards +B (the texture's +Y, up the image: −z here).
    const vec4 up = encode({0.0, std::sin(tilt), std::cos(tilt)});
    EXPECT_NEAR(centrePixel(given, up, vec3(0, -1, 1)),
                0.8 * std::max(0.0, std::cos(M_PI / 4 - tilt)), 1e-5);
  }
}

TEST(NormalMap, GeneratedTangentsShadeAsTheGivenOnes) {
  rt::TriangleMesh generated = quad();
  generated.cornerTangents =
      rt::generateTangents(std::span(generated.positions.data(), generated.positions.size()),
                           generated.normals, generated.texcoords[0], generated.triangles);
  for (const vec4& t : generated.cornerTangents) {
    EXPECT_NEAR(t.x, 1.0f, 1e-6);
    EXPECT_EQ(t.w, 1.0f);
  }
  const vec4 texel = encode({std::sin(0.5), std::sin(0.2), std::cos(0.5) * std::cos(0.2)});
  rt::TriangleMesh given = quad();
  given.tangents.assign(4, vec4(1, 0, 0, 1));
  EXPECT_NEAR(centrePixel(generated, texel, vec3(-1, -2, 1)),
              centrePixel(given, texel, vec3(-1, -2, 1)), 1e-6);
}

TEST(NormalMap, AMirroredFrameTurnsTheBitangent) {
  rt::TriangleMesh mirrored = quad();
  mirrored.tangents.assign(4, vec4(1, 0, 0, -1));  // B = −(N × T) = +z
  const vec4 up = encode({0.0, std::sin(0.6), std::cos(0.6)});
  EXPECT_NEAR(centrePixel(mirrored, up, vec3(0, -1, -1)), 0.8 * std::cos(M_PI / 4 - 0.6), 1e-5);
}

TEST(NormalMap, TheScaleMultipliesTheMapsXAndY) {
  const dvec3 n =
      rt::tangentSpaceNormal(vec3(0.75f, 0.5f, 0.75f), 2.0f, dvec3(1, 0, 0), 1.0, dvec3(0, 0, 1));
  // (2·0.75 − 1)·2 = 1 in x, 0 in y, 0.5 in z: normalised (1, 0, 0.5) / √1.25
  EXPECT_NEAR(n.x, 1.0 / std::sqrt(1.25), 1e-7);
  EXPECT_NEAR(n.y, 0.0, 1e-7);
  EXPECT_NEAR(n.z, 0.5 / std::sqrt(1.25), 1e-7);
  // A tangent not perpendicular to the normal is made so first.
  const dvec3 m =
      rt::tangentSpaceNormal(vec3(1.0f, 0.5f, 0.5f), 1.0f, dvec3(1, 0, 1), 1.0, dvec3(0, 0, 1));
  EXPECT_NEAR(m.x, 1.0, 1e-7);
  // A degenerate frame keeps the interpolated normal.
  EXPECT_EQ(
      rt::tangentSpaceNormal(vec3(1.0f, 0.5f, 0.5f), 1.0f, dvec3(0, 0, 2), 1.0, dvec3(0, 0, 1)),
      dvec3(0, 0, 1));
}

TEST(NormalMap, TheFacingRuleKeepsTheNormalAboveTheSurfaceAndTowardTheViewer) {
  const dvec3 ng(0, 0, 1), v = glm::normalize(dvec3(1, 0, 1));
  // Already fine: unchanged.
  const dvec3 fine = glm::normalize(dvec3(0.2, 0.1, 1.0));
  EXPECT_EQ(rt::keepFacing(fine, ng, ng, v), fine);
  // Below the geometric surface: bent back above it.
  const dvec3 below = glm::normalize(dvec3(-1.0, 0.0, -0.2));
  const dvec3 bent = rt::keepFacing(below, ng, ng, v);
  EXPECT_GT(glm::dot(bent, ng), 0.004);
  EXPECT_GT(glm::dot(bent, v), 0.004);
  EXPECT_NEAR(glm::length(bent), 1.0, 1e-12);
  // Facing away from a grazing viewer: bent toward it.
  const dvec3 grazing = glm::normalize(dvec3(1.0, 0.0, 0.01));
  const dvec3 away = glm::normalize(dvec3(-0.8, 0.0, 0.6));
  EXPECT_GT(glm::dot(rt::keepFacing(away, ng, ng, grazing), grazing), 0.004);
  // Seen from the back: the whole normal field is negated, the bump mirrored.
  const dvec3 back = rt::keepFacing(fine, ng, ng, -v);
  EXPECT_EQ(back, -fine);
}

TEST(MaterialTextures, MetallicRoughnessAndOcclusionFollowTheRulePerHit) {
  // Ambient only: the pixel is k_a · I_a, k_a = k_d × occlusion; a second light-free render with
  // a mirror shows k_r through the background.
  for (const float metal : {0.0f, 0.25f, 1.0f})
    for (const float occlusion : {1.0f, 0.25f}) {
      SCOPED_TRACE(std::to_string(metal) + " " + std::to_string(occlusion));
      rt::test::SceneBuilder b(3, 3);
      rt::Material m;
      m.baseColorFactor = rt::Color(0.5f, 0.6f, 0.7f);
      m.metallicFactor = 1.0f;
      m.roughnessFactor = 1.0f;
      m.diffuse = rt::Color(123.0f);  // replaced per hit by the rule
      m.metallicRoughnessTexture.image = 0;
      m.occlusionTexture.image = 1;
      m.occlusionStrength = 0.5f;
      b.material("pbr", m);
      b.mesh(quad(), "pbr");
      b.camera().from = vec3(0, 5, 0);
      b.camera().to = vec3(0, 0, 0);
      b.camera().up = vec3(0, 0, -1);
      b.camera().fovY = 10.0f;
      b.render().ambient = rt::Color(1.0f);
      b.render().background = rt::Color(2.0f);
      rt::Scene scene = b.build();
      scene.images.push_back(constant(vec4(0.0f, 0.5f, metal, 1.0f)));  // G roughness, B metal
      scene.images.push_back(constant(vec4(occlusion, 0.0f, 0.0f, 1.0f)));
      const rt::Color pixel = rt::render(scene, rt::EmbreeIntersector(scene)).image.at(1, 1);
      const float ao = 1.0f + 0.5f * (occlusion - 1.0f);
      for (int c = 0; c < 3; ++c) {
        const float base = m.baseColorFactor[c];
        // k_a I_a + k_r · background (the mirror sees the background, 2)
        EXPECT_NEAR(pixel[c], base * (1.0f - metal) * ao + metal * base * 2.0f, 1e-6);
      }
    }
}

}  // namespace
